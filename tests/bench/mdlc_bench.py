#!/usr/bin/env python3
"""MDLC benchmark: pairs evaluated per pixel and render time against gather points per pixel,
for multidimensional lightcuts and per-gather-point lightcuts, with brute force on a crop for
the error, all measured in the same run.

Scene: scenes/roulette.gltf (the MDLC paper's Roulette idea: a spinning roulette wheel under
2000 small static lights) with motion blur (--shutter 0.5 at 24 fps, 128 time instants: Embree 3 allows 129 time steps), or
any --scene with --render-args. --wheel-lights N generates the roulette with N more point lights
on the spinning wheel (scenes/generate.py --wheel-lights): moving lights, which MDLC cuts per
instant against a gather tree of that instant's gather points (mdlc/product_cut.h).

Usage: tests/bench/mdlc_bench.py [--build build] [--width 160] [--spp 1,4,16,64,256]
                                 [--crop-size 16] [--threshold T] [--wheel-lights N]
                                 [--markdown FILE]
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return p.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "roulette.gltf"))
    ap.add_argument("--render-args", default="--shutter 0.5 --time-instants 128",
                    help="extra options for every mdlc render")
    ap.add_argument("--mdlc-args", default="",
                    help="extra options for the mdlc renders only (e.g. --moving-lights per-instant)")
    ap.add_argument("--threshold", default="0.02", help="passed to mdlc render (both methods)")
    ap.add_argument("--width", type=int, default=160)
    ap.add_argument("--spp", default="1,4,16,64,256")
    ap.add_argument("--crop-size", type=int, default=16)
    ap.add_argument("--brute-max-spp", type=int, default=64, help="skip brute force above this")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench-mdlc"))
    ap.add_argument("--wheel-lights", type=int, default=0,
                    help="generate the roulette with this many lights on the spinning wheel")
    ap.add_argument("--markdown")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    if args.wheel_lights:
        args.scene = os.path.join(args.out, "roulette_wheel_%d.gltf" % args.wheel_lights)
        run([sys.executable, os.path.join(ROOT, "scenes", "generate.py"), "roulette",
             "--wheel-lights", str(args.wheel_lights), "--out", args.scene])
    width, height = args.width, args.width * 3 // 4
    c = args.crop_size
    x0, y0 = width // 2 - c // 2, height * 5 // 8 - c // 2
    crop = ["--crop", str(x0), str(y0), str(x0 + c), str(y0 + c)]
    rows = []
    for spp in [int(s) for s in args.spp.split(",")]:
        row = {"spp": spp}
        base = ([mdlc, "render", args.scene, "--width", str(width), "--height", str(height),
                 "--spp", str(spp), "--quiet", "--filter", "box", "--threshold", args.threshold] +
                crop + args.render_args.split())
        for m in ["mdlc", "lightcuts"] + (["brute"] if spp <= args.brute_max_spp else []):
            f = os.path.join(args.out, "%s_%d" % (m, spp))
            run(base + ["--method", m, "-o", f + ".exr", "--stats", f + ".json"] +
                (args.mdlc_args.split() if m == "mdlc" else []))
            s = json.load(open(f + ".json"))
            row[m] = {"time": s["time_render_s"], "pairs_px": s["pairs_evaluated"] / s["pixels"],
                      "rays_px": s["shadow_rays_per_pixel"]}
        if "brute" in row:
            for m in ["mdlc", "lightcuts"]:
                j = os.path.join(args.out, "%s_%d_cmp.json" % (m, spp))
                run([mdlc, "compare", os.path.join(args.out, "%s_%d.exr" % (m, spp)),
                     os.path.join(args.out, "brute_%d.exr" % spp), "--json", j])
                cmp = json.load(open(j))
                row[m]["within"] = cmp["fraction_within"]
                row[m]["mean_err"] = cmp["mean_rel_error"]
        rows.append(row)
        print(json.dumps(row), flush=True)
    lines = ["%s, --threshold %s, %s %s" % (os.path.basename(args.scene), args.threshold,
                                            args.render_args, args.mdlc_args), "",
             "| gather points/px | mdlc pairs/px | mdlc time (s) | lightcuts pairs/px | lightcuts time (s) | mdlc speed-up over lightcuts | mdlc within 2% | lightcuts within 2% | brute time (s) |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md, lc = r["mdlc"], r["lightcuts"]
        br = r.get("brute")
        lines.append("| %d | %.0f | %.2f | %.0f | %.2f | %.1fx | %s | %s | %s |" % (
            r["spp"], md["pairs_px"], md["time"], lc["pairs_px"], lc["time"], lc["time"] / max(md["time"], 1e-9),
            ("%.1f%%" % (100 * md["within"])) if "within" in md else "-",
            ("%.1f%%" % (100 * lc["within"])) if "within" in lc else "-",
            ("%.2f" % br["time"]) if br else "-"))
    first = rows[0]["mdlc"]["pairs_px"]
    lines.append("")
    lines.append("mdlc pairs/px relative to %d gather point(s)/px: %s" % (rows[0]["spp"], ", ".join(
        "%dx%.2f" % (r["spp"], r["mdlc"]["pairs_px"] / first) for r in rows)))
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        open(args.markdown, "w").write(text)


if __name__ == "__main__":
    main()
