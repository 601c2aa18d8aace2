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


def write_scene(path, lights, seed, floor_cells=1):
    """RiggedFigure plus a floor (a grid of floor_cells² quads), `lights` point lights and a
    camera."""
    d = json.load(open(FIGURE))
    d["buffers"][0]["uri"] = os.path.relpath(os.path.join(os.path.dirname(FIGURE), d["buffers"][0]["uri"]),
                                             os.path.dirname(os.path.abspath(path)))
    # Floor: a 6 m square at y = 0 facing +Y, floor_cells² quads, in its own data-URI buffer.
    n = floor_cells
    pos = [(-3 + 6 * i / n, 0, -3 + 6 * j / n) for j in range(n + 1) for i in range(n + 1)]
    nrm = [(0, 1, 0)] * len(pos)
    idx = []
    for j in range(n):
        for i in range(n):
            a, b_, c, e = j * (n + 1) + i, j * (n + 1) + i + 1, (j + 1) * (n + 1) + i + 1, (j + 1) * (n + 1) + i
            idx += [a, c, b_, a, e, c]
    blob = b"".join(struct.pack("<3f", *p) for p in pos) + b"".join(struct.pack("<3f", *n_) for n_ in nrm)
    nb = len(blob)
    blob += struct.pack("<%dI" % len(idx), *idx)
    b = len(d["buffers"])
    d["buffers"].append({"byteLength": len(blob),
                         "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()})
    v0 = len(d["bufferViews"])
    d["bufferViews"] += [{"buffer": b, "byteOffset": 0, "byteLength": nb // 2},
                         {"buffer": b, "byteOffset": nb // 2, "byteLength": nb // 2},
                         {"buffer": b, "byteOffset": nb, "byteLength": 4 * len(idx)}]
    a0 = len(d["accessors"])
    d["accessors"] += [{"bufferView": v0, "componentType": 5126, "count": len(pos), "type": "VEC3",
                        "min": [-3, 0, -3], "max": [3, 0, 3]},
                       {"bufferView": v0 + 1, "componentType": 5126, "count": len(pos), "type": "VEC3"},
                       {"bufferView": v0 + 2, "componentType": 5125, "count": len(idx), "type": "SCALAR"}]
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
    ap.add_argument("--range", action="store_true",
                    help="instead: a 24-frame batch range (frames 1-24 at 24 fps, mdlc, 1 spp) over "
                         "a floor of --floor-cells² quads: the build time of the first frame (builds "
                         "everything) against the later ones (share the static floor)")
    ap.add_argument("--floor-cells", type=int, default=300)
    args = ap.parse_args()
    if args.range:
        return run_range(args)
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


def run_range(args):
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    scene = os.path.join(args.out, "rigged_floor.gltf")
    write_scene(scene, args.lights, args.seed, args.floor_cells)
    width, height = args.width, args.width * 3 // 4
    pat = os.path.join(args.out, "range.####")
    run([mdlc, "render", scene, "--width", str(width), "--height", str(height), "--spp", "1",
         "--quiet", "--method", "mdlc", "--threshold", args.threshold, "--frames", "1-24",
         "--fps", "24", "--shutter", "0.5", "--time-instants", args.time_instants,
         "-o", pat + ".exr", "--stats", pat + ".json"])
    frames = []
    for f in range(1, 25):
        s = json.load(open("%s/range.%04d.json" % (args.out, f)))
        frames.append({"build": s["time_build_s"], "deform": s["time_deform_s"],
                       "render": s["time_render_s"], "total": s["time_total_s"],
                       "shared": s["batch"]["shared_meshes"], "rebuilt": s["batch"]["rebuilt"]})
    later = frames[1:]
    mean = lambda k: sum(f[k] for f in later) / len(later)
    tris = 2 * args.floor_cells ** 2
    print(json.dumps(frames[0]), json.dumps(later[-1]))
    lines = ["RiggedFigure walking over a static floor of %d triangles, %d point lights, %dx%d, "
             "frames 1-24 at 24 fps as one range, --shutter 0.5 --time-instants %s, mdlc, 1 spp"
             % (tris, args.lights, width, height, args.time_instants), "",
             "| frames | scene rebuilt | static meshes shared | build (ms) | deform (ms) | render (s) |",
             "|---|---:|---:|---:|---:|---:|",
             "| 1 (builds everything) | yes | %d | %.1f | %.2f | %.2f |" % (
                 frames[0]["shared"], 1000 * frames[0]["build"], 1000 * frames[0]["deform"],
                 frames[0]["render"]),
             "| 2-24, mean | %d of 23 | %.1f | %.1f | %.2f | %.2f |" % (
                 sum("scene" in f["rebuilt"] for f in later), mean("shared"), 1000 * mean("build"),
                 1000 * mean("deform"), mean("render"))]
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)


if __name__ == "__main__":
    main()
