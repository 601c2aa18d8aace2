#!/usr/bin/env python3
"""Writes moving_lights.gltf (next to this file) from scenes/default.gltf: the same box with
animated lights, for scripts/regression-renders.sh (the repo's own scenes have no moving light;
roulette.gltf moves geometry only).

Two animations, one second long, LINEAR keys:
  "lights": the fill point light (fill_front) and the cyan glow translate, and the emissive
            ceiling quad (ceiling_light, a moving emissive mesh) slides along x;
  "sphere": the metal sphere translates (moving geometry, static lights).
Deterministic: rerunning gives a byte-identical file.
"""
import base64
import json
import os
import struct
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.join(HERE, "..", "..", "scenes", "default.gltf")
OUT = os.path.join(HERE, "moving_lights.gltf")
PREFIX = "data:application/octet-stream;base64,"


def f32(x):
    return struct.unpack("<f", struct.pack("<f", x))[0]


def main():
    doc = json.load(open(SRC))
    buf = doc["buffers"][0]
    assert buf["uri"].startswith(PREFIX), buf["uri"][:40]
    blob = bytearray(base64.b64decode(buf["uri"][len(PREFIX):]))
    nodes = {n.get("name"): i for i, n in enumerate(doc["nodes"])}

    def accessor(values, typ, bounds):
        flat = [f32(c) for v in values for c in (v if isinstance(v, (list, tuple)) else [v])]
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        blob.extend(struct.pack("<%df" % len(flat), *flat))
        doc["bufferViews"].append({"buffer": 0, "byteOffset": off, "byteLength": 4 * len(flat)})
        acc = {"bufferView": len(doc["bufferViews"]) - 1, "componentType": 5126,
               "count": len(values), "type": typ}
        if bounds:
            acc["min"], acc["max"] = [min(flat)], [max(flat)]
        doc["accessors"].append(acc)
        return len(doc["accessors"]) - 1

    times = [0.0, 0.5, 1.0]
    t_acc = accessor(times, "SCALAR", True)

    def animation(name, tracks):
        samplers, channels = [], []
        for node, keys in tracks:
            samplers.append({"input": t_acc, "output": accessor(keys, "VEC3", False),
                             "interpolation": "LINEAR"})
            channels.append({"sampler": len(samplers) - 1,
                             "target": {"node": nodes[node], "path": "translation"}})
        doc.setdefault("animations", []).append(
            {"name": name, "samplers": samplers, "channels": channels})

    animation("lights", [
        ("fill_front", [(-0.5, 1.5, 1.8), (0.3, 1.7, 1.6), (0.8, 1.4, 1.8)]),
        ("glow_cyan", [(0.8, 0.9, -0.6), (0.2, 0.5, -0.3), (-0.6, 0.9, -0.6)]),
        ("ceiling_light", [(-0.3, 0.0, 0.0), (0.0, 0.0, 0.1), (0.3, 0.0, 0.0)]),
    ])
    animation("sphere", [
        ("metal_sphere", [(0.0, 0.0, 0.0), (0.25, 0.1, 0.0), (0.5, 0.0, 0.2)]),
    ])

    buf["byteLength"] = len(blob)
    buf["uri"] = PREFIX + base64.b64encode(bytes(blob)).decode("ascii")
    doc.setdefault("asset", {})["generator"] = "scripts/regression-scenes/make_moving_lights.py"
    with open(OUT, "w") as f:
        json.dump(doc, f, indent=1, sort_keys=True)
        f.write("\n")
    print("wrote", os.path.relpath(OUT), file=sys.stderr)


if __name__ == "__main__":
    main()
