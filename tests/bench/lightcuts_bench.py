#!/usr/bin/env python3
"""Lightcuts benchmark: the many-lights scene with emissive panels at 1 gather point per pixel,
rendered with 10k, 100k and 1M light points (area samples). For each count it reports build
time, average cut size, shadow rays per pixel and render time, and renders brute force on a
crop in the same run for the error and the speed ratio (measured on the crop, per pixel).
--crop-size 0 compares the whole frame instead (at --width 160 and 100k light points, brute
force takes about a minute on 2 cores).

Usage: tests/bench/lightcuts_bench.py [--build build] [--width 320] [--counts 10000,100000,1000000]
                                      [--crop-size 32] [--layout ceiling|floating] [--threshold T]
                                      [--stop-rule pixel|max|rss] [--out bench-out] [--markdown FILE]
Needs the built mdlc program (scripts/setup.sh) and python3. Not a test: run it by hand; the
latest figures are in docs/benchmarks.md.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def run(cmd):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return p.stdout, time.time() - t0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--width", type=int, default=320)
    ap.add_argument("--counts", default="10000,100000,1000000")
    ap.add_argument("--crop-size", type=int, default=32,
                    help="side of the square compared with brute force; 0 = the whole frame")
    ap.add_argument("--panels", type=int, default=2000, help="emissive panels in the scene")
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench-lightcuts"))
    ap.add_argument("--markdown", help="also write the table to this file")
    ap.add_argument("--stop-rule", default="pixel", help="passed to mdlc render (pixel, max or rss)")
    ap.add_argument("--threshold", default="0.02", help="passed to mdlc render")
    ap.add_argument("--layout", default="ceiling", choices=["floating", "ceiling"],
                    help="many_lights layout: panels on one ceiling (the default), or at random "
                         "heights and in clusters that shadow each other (scenes/generate.py)")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    scene = os.path.join(args.out, "panels.gltf")
    run([sys.executable, os.path.join(ROOT, "scenes", "generate.py"), "many_lights", "--emitters",
         "--count", str(args.panels), "--layout", args.layout, "--out", scene])
    width = args.width
    height = width * 3 // 4
    # The crop: a square in the middle of the lower half (floor, objects, highlights).
    c = args.crop_size
    if c > 0:
        x0, y0 = width // 2 - c // 2, height * 5 // 8 - c // 2
        crop = ["--crop", str(x0), str(y0), str(x0 + c), str(y0 + c)]
    else:  # the whole frame
        crop = []
    rows = []
    for n in [int(s) for s in args.counts.split(",")]:
        base = [mdlc, "render", scene, "--width", str(width), "--height", str(height),
                "--spp", "1", "--area-samples", str(n), "--quiet", "--stop-rule", args.stop_rule,
                "--threshold", args.threshold]
        lc = os.path.join(args.out, "lc_%d" % n)
        run(base + ["--method", "lightcuts", "-o", lc + ".exr", "--stats", lc + ".json",
                    "--png", lc + ".png", "--heatmap", lc + "_cut.png"])
        lcc = os.path.join(args.out, "lc_crop_%d" % n)
        run(base + ["--method", "lightcuts"] + crop + ["-o", lcc + ".exr", "--stats", lcc + ".json"])
        bf = os.path.join(args.out, "brute_crop_%d" % n)
        run(base + ["--method", "brute"] + crop + ["-o", bf + ".exr", "--stats", bf + ".json"])
        out, _ = run([mdlc, "compare", lcc + ".exr", bf + ".exr", "--json", lcc + "_cmp.json",
                      "--error-map", lcc + "_err.png"])
        s = json.load(open(lc + ".json"))
        sc = json.load(open(lcc + ".json"))
        sb = json.load(open(bf + ".json"))
        cmp = json.load(open(lcc + "_cmp.json"))
        # Speed ratio per pixel on the same crop, both measured in this run.
        ratio = sb["time_render_s"] / max(sc["time_render_s"], 1e-9)
        rows.append({
            "lights": s["light_points"], "build_s": s["time_build_s"], "cut": s["avg_cut_size"],
            "rays_px": s["shadow_rays_per_pixel"], "render_s": s["time_render_s"],
            "crop_lc_s": sc["time_render_s"], "crop_brute_s": sb["time_render_s"],
            "speedup": ratio, "within": cmp["fraction_within"], "p99": cmp["rel_error_p99"],
            "mean_err": cmp["mean_rel_error"],
            "max_err": cmp["max_rel_error"]})
        print(json.dumps(rows[-1]), flush=True)
    region = "%dx%d crop" % (c, c) if c > 0 else "whole frame"
    lines = ["layout %s, --stop-rule %s, --threshold %s, %dx%d, brute force on the %s" % (
                 args.layout, args.stop_rule, args.threshold, width, height, region), "",
             "| light points | build (s) | avg cut | shadow rays/px | render (s) | compared: lightcuts (s) | compared: brute (s) | speed-up | pixels within 2% | 99% within | mean rel. error |",
             "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        lines.append("| %d | %.2f | %.1f | %.1f | %.2f | %.3f | %.2f | %.0fx | %.1f%% | %.1f%% | %.4f |" % (
            r["lights"], r["build_s"], r["cut"], r["rays_px"], r["render_s"], r["crop_lc_s"],
            r["crop_brute_s"], r["speedup"], 100 * r["within"], 100 * r["p99"], r["mean_err"]))
    for a, b in zip(rows, rows[1:]):
        lines.append("")
        lines.append("render time x%.2f from %d to %d light points" % (b["render_s"] / a["render_s"], a["lights"], b["lights"]))
    text = "\n".join(lines) + "\n"
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
