#!/usr/bin/env python3
"""Skinned-mesh benchmark: a walking skinned character under many lights, motion-blurred, for
multidimensional lightcuts and per-gather-point lightcuts in the same run, with the share of
the frame time spent deforming the skinned mesh (stats `time_deform_s`: morphing and skinning
its vertices at the frame time and at every Embree step).

Scene: the Khronos RiggedFigure sample (tests/data/gltf-samples/RiggedFigure, 370 vertices,
19 joints, a 1.25 s walk), written into a wrapper glTF next to the outputs that adds a floor,
--lights small point lights above it (seeded), and a camera; the figure's buffer is referenced
by a relative path. Motion blur: --shutter 0.5 at 24 fps over --time-instants instants.

Usage: tests/bench/skinned_bench.py [--build build] [--width 128] [--spp 1,16,64]
                                    [--lights 800] [--time-instants 32] [--markdown FILE]
"""
import argparse
import base64
import json
import os
import random
import struct
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
FIGURE = os.path.join(ROOT, "tests", "data", "gltf-samples", "RiggedFigure", "RiggedFigure.gltf")


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return p.stdout


def write_scene(path, lights, seed):
    """RiggedFigure plus a floor quad, `lights` point lights and a camera."""
    d = json.load(open(FIGURE))
    d["buffers"][0]["uri"] = os.path.relpath(os.path.join(os.path.dirname(FIGURE), d["buffers"][0]["uri"]),
                                             os.path.dirname(os.path.abspath(path)))
    # Floor: a 6 m quad at y = 0 facing +Y, in its own data-URI buffer.
    pos = [(-3, 0, -3), (3, 0, -3), (3, 0, 3), (-3, 0, 3)]
    nrm = [(0, 1, 0)] * 4
    idx = [0, 2, 1, 0, 3, 2]
    blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n) for n in nrm)
    blob += struct.pack("<6H", *idx) + b"\0\0"
    b = len(d["buffers"])
    d["buffers"].append({"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()})
    v0 = len(d["bufferViews"])
    d["bufferViews"] += [{"buffer": b, "byteOffset": 0, "byteLength": 48},
                         {"buffer": b, "byteOffset": 48, "byteLength": 48},
                         {"buffer": b, "byteOffset": 96, "byteLength": 12}]
    a0 = len(d["accessors"])
    d["accessors"] += [{"bufferView": v0, "componentType": 5126, "count": 4, "type": "VEC3",
                        "min": [-3, 0, -3], "max": [3, 0, 3]},
                       {"bufferView": v0 + 1, "componentType": 5126, "count": 4, "type": "VEC3"},
                       {"bufferView": v0 + 2, "componentType": 5123, "count": 6, "type": "SCALAR"}]
    mat = len(d["materials"])
    d["materials"].append({"pbrMetallicRoughness": {"baseColorFactor": [0.6, 0.6, 0.6, 1],
                                                    "metallicFactor": 0, "roughnessFactor": 0.7}})
    floor_mesh = len(d["meshes"])
    d["meshes"].append({"primitives": [{"attributes": {"POSITION": a0, "NORMAL": a0 + 1},
                                        "indices": a0 + 2, "material": mat}]})
    roots = d["scenes"][d.get("scene", 0)]["nodes"]
    d["nodes"].append({"mesh": floor_mesh, "name": "floor"})
    roots.append(len(d["nodes"]) - 1)
    rng = random.Random(seed)
    d.setdefault("extensions", {})["KHR_lights_punctual"] = {"lights": []}
    d.setdefault("extensionsUsed", []).append("KHR_lights_punctual")
    for i in range(lights):
        d["extensions"]["KHR_lights_punctual"]["lights"].append(
            {"type": "point", "intensity": 1.5 / lights ** 0.5 * (0.5 + rng.random()),
             "color": [0.4 + 0.6 * rng.random(), 0.4 + 0.6 * rng.random(), 0.4 + 0.6 * rng.random()]})
        d["nodes"].append({"translation": [4 * rng.random() - 2, 1.6 + rng.random(), 3 * rng.random() - 1],
                           "extensions": {"KHR_lights_punctual": {"light": i}}})
        roots.append(len(d["nodes"]) - 1)
    d.setdefault("cameras", []).append({"type": "perspective",
                                        "perspective": {"yfov": 0.7, "znear": 0.05}})
    # Camera at (0, 0.9, 3.2) looking slightly down at the figure (about 1.4 m tall).
    d["nodes"].append({"camera": len(d["cameras"]) - 1, "translation": [0, 0.9, 3.2],
                       "rotation": [-0.0499792, 0, 0, 0.9987503]})
    roots.append(len(d["nodes"]) - 1)
    json.dump(d, open(path, "w"))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--width", type=int, default=128)
    ap.add_argument("--spp", default="1,16,64")
    ap.add_argument("--lights", type=int, default=800)
    ap.add_argument("--time", default="0.6", help="frame time (s) in the 1.25 s walk")
    ap.add_argument("--time-instants", default="32")
    ap.add_argument("--threshold", default="0.02")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench-skinned"))
    ap.add_argument("--markdown")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    scene = os.path.join(args.out, "rigged_lights.gltf")
    write_scene(scene, args.lights, args.seed)
    width, height = args.width, args.width * 3 // 4
    rows = []
    for spp in [int(s) for s in args.spp.split(",")]:
        row = {"spp": spp}
        base = [mdlc, "render", scene, "--width", str(width), "--height", str(height),
                "--spp", str(spp), "--quiet", "--threshold", args.threshold, "--time", args.time,
                "--shutter", "0.5", "--time-instants", args.time_instants]
        for m in ["mdlc", "lightcuts"]:
            f = os.path.join(args.out, "%s_%d" % (m, spp))
            run(base + ["--method", m, "-o", f + ".exr", "--stats", f + ".json"])
            s = json.load(open(f + ".json"))
            row[m] = {"render": s["time_render_s"], "build": s["time_build_s"],
                      "total": s["time_total_s"], "deform": s["time_deform_s"],
                      "deformations": s["deformations"],
                      "pairs_px": s["pairs_evaluated"] / s["pixels"]}
        rows.append(row)
        print(json.dumps(row), flush=True)
    lines = ["RiggedFigure (370 vertices, 19 joints) + floor, %d point lights, %dx%d, --time %s "
             "--shutter 0.5 --time-instants %s (one Embree step per instant), --threshold %s"
             % (args.lights, width, height, args.time, args.time_instants, args.threshold), "",
             "| spp | mdlc pairs/px | mdlc render (s) | lightcuts pairs/px | lightcuts render (s) | mdlc speed-up | deform (ms) | primitive poses | deform share of mdlc frame | of lightcuts frame |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md, lc = r["mdlc"], r["lightcuts"]
        lines.append("| %d | %.0f | %.2f | %.0f | %.2f | %.1fx | %.2f | %d | %.3f%% | %.3f%% |" % (
            r["spp"], md["pairs_px"], md["render"], lc["pairs_px"], lc["render"],
            lc["render"] / max(md["render"], 1e-9), 1000 * md["deform"], md["deformations"],
            100 * md["deform"] / max(md["total"], 1e-9), 100 * lc["deform"] / max(lc["total"], 1e-9)))
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)


if __name__ == "__main__":
    main()
