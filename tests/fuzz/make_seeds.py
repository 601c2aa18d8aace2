#!/usr/bin/env python3
"""Makes the committed glTF seed corpus, tests/fuzz/seeds/gltf/, from the Khronos samples in
tests/data/gltf-samples/ (run from anywhere; rewrites the folder's sample-* files).

The fuzz target loads its input from an empty folder, so the samples' external buffers and
images would not resolve there. Each sample becomes two self-contained seeds:
  sample-NAME.gltf  every buffer and image as a data: URI (images over 4 KiB are replaced by a
                    2x2 PNG, to keep the seeds small: the image decoder has its own target);
  sample-NAME.glb   the same with the buffers concatenated into the GLB BIN chunk (bufferViews
                    re-based, each buffer 4-byte aligned).
The JSON is written compactly (no indentation), so mutations spend their time on content.
"""
import base64
import json
import pathlib
import struct
import zlib

ROOT = pathlib.Path(__file__).resolve().parents[2]
SAMPLES = ROOT / "tests" / "data" / "gltf-samples"
OUT = ROOT / "tests" / "fuzz" / "seeds" / "gltf"


def tiny_png():
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))
    raw = b"".join(b"\x00" + bytes([200, 100, 50] * 2) for _ in range(2))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", 2, 2, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def data_uri(mime, data):
    return "data:%s;base64,%s" % (mime, base64.b64encode(data).decode())


def main():
    OUT.mkdir(parents=True, exist_ok=True)
    for old in OUT.glob("sample-*"):
        old.unlink()
    for path in sorted(SAMPLES.glob("*/*.gltf")):
        doc = json.loads(path.read_text())
        buffers = [(path.parent / b["uri"]).read_bytes() if not b["uri"].startswith("data:")
                   else base64.b64decode(b["uri"].split(",", 1)[1]) for b in doc.get("buffers", [])]
        for im in doc.get("images", []):
            if "uri" in im and not im["uri"].startswith("data:"):
                data = (path.parent / im["uri"]).read_bytes()
                im["uri"] = data_uri("image/png", data if len(data) <= 4096 else tiny_png())
        name = path.stem

        embedded = json.loads(json.dumps(doc))
        for b, data in zip(embedded.get("buffers", []), buffers):
            b["uri"] = data_uri("application/octet-stream", data)
        (OUT / ("sample-%s.gltf" % name)).write_text(json.dumps(embedded, separators=(",", ":")))

        # GLB: one BIN buffer, the others' views moved into it.
        offsets, bin_ = [], b""
        for data in buffers:
            offsets.append(len(bin_))
            bin_ += data + b"\x00" * (-len(data) % 4)
        for v in doc.get("bufferViews", []):
            v["byteOffset"] = v.get("byteOffset", 0) + offsets[v["buffer"]]
            v["buffer"] = 0
        doc["buffers"] = [{"byteLength": len(bin_)}] if buffers else []
        js = json.dumps(doc, separators=(",", ":")).encode()
        js += b" " * (-len(js) % 4)
        chunks = struct.pack("<II", len(js), 0x4E4F534A) + js
        if bin_:
            chunks += struct.pack("<II", len(bin_), 0x004E4942) + bin_
        glb = struct.pack("<III", 0x46546C67, 2, 12 + len(chunks)) + chunks
        (OUT / ("sample-%s.glb" % name)).write_bytes(glb)


if __name__ == "__main__":
    main()
