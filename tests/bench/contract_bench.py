#!/usr/bin/env python3
"""The error contract, measured: for each scene, the share of pixels within 2% of brute force
against the speed-up over brute force, over the stop rules and thresholds (the curve that says
what a threshold buys). Brute force renders each scene once, over the same light points and
gather points, in the same run; every fast render is compared with it by `mdlc compare`
(per channel, relative error with the absolute floor 1e-3, tolerance 2%).

Scenes (the error-contract issue's list, as far as the repository has them):
  ceiling     the benchmark's panels on one ceiling (scenes/generate.py many_lights --emitters
              --layout ceiling), 100k area-light points, lightcuts at 1 gather point per pixel
  floating    the same panels at random heights and in clusters that shadow each other
  room        scenes/generate.py many_lights --count 20000: 20,000 point and spot lights
              scattered among spheres and boxes (the scene's own layout), mdlc at 4 gather
              points per pixel
  roulette    scenes/roulette.gltf spinning under 2000 lights with motion blur (--frame 10
              --shutter 1, 8 instants), mdlc at 16 gather points per pixel
  opening     scenes/opening.gltf: a floor lit by 2000 point lights through a 0.8 m opening in
              the roof above it (the rest of the floor in the roof's shadow), mdlc at 4 gather
              points per pixel
  opening_lc  the same with lightcuts at 1 gather point per pixel
  opening_100k  the same scene with 100,000 lights (scenes/generate.py opening --count 100000,
              the same total intensity), lightcuts at 1 gather point per pixel

Usage: tests/bench/contract_bench.py [--build build]
                                     [--cases ceiling,floating,room,roulette,opening,opening_lc]
                                     [--width 96] [--out DIR] [--markdown FILE]
About 15 minutes on 2 cores at the default width. Not a test: run it by hand; the latest
figures are in docs/benchmarks.md.
"""
import argparse
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

# (rule, threshold, max cut) swept for every scene; the first is the default. None keeps the
# method's cap (1000 per gather point for lightcuts, 10000 per pixel for mdlc); 0 lifts it. The
# pixel rule at τ is the max rule at f·τ (f = 1/4 for lightcuts, 1/8 for mdlc), so the sweep
# names both where they meet.
SETTINGS = [("variance", "0.02", None), ("variance", "0.02", 0),
            ("pixel", "0.02", None), ("pixel", "0.04", None), ("pixel", "0.01", None),
            ("pixel", "0.005", None), ("pixel", "0.01", 0), ("pixel", "0.005", 0),
            ("max", "0.02", None), ("max", "0.01", None), ("max", "0.005", None),
            ("rss", "0.02", None), ("rss", "0.01", None), ("rss", "0.02", 0)]


def run(cmd):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return p.stdout


def cases(width, out):
    """The scenes: glTF file, method, render options (the panel scenes are generated)."""
    w = width
    panels = ["--width", str(w), "--height", str(w * 3 // 4), "--spp", "1",
              "--area-samples", "100000"]
    return {
        "ceiling": {"scene": os.path.join(out, "panels_ceiling.gltf"), "layout": "ceiling",
                    "method": "lightcuts", "args": panels,
                    "what": "100k area-light points, lightcuts, 1 gather point/px"},
        "floating": {"scene": os.path.join(out, "panels_floating.gltf"), "layout": "floating",
                     "method": "lightcuts", "args": panels,
                     "what": "100k area-light points, lightcuts, 1 gather point/px"},
        "room": {"scene": os.path.join(out, "room_20000.gltf"), "count": 20000, "method": "mdlc",
                 "args": ["--width", str(w), "--height", str(w * 2 // 3), "--spp", "4"],
                 "what": "20,000 point and spot lights, mdlc, 4 gather points/px"},
        "roulette": {"scene": os.path.join(ROOT, "scenes", "roulette.gltf"), "method": "mdlc",
                     "args": ["--width", str(w * 2 // 3), "--height", str(w // 2), "--spp", "16",
                              "--frame", "10", "--shutter", "1"],
                     "what": "2000 lights, motion blur (8 instants), mdlc, 16 gather points/px"},
        "opening": {"scene": os.path.join(ROOT, "scenes", "opening.gltf"), "method": "mdlc", "lit": True,
                    "args": ["--width", str(w), "--height", str(w * 3 // 4), "--spp", "4"],
                    "what": "2000 point lights through an opening, mdlc, 4 gather points/px"},
        "opening_lc": {"scene": os.path.join(ROOT, "scenes", "opening.gltf"), "lit": True,
                       "method": "lightcuts",
                       "args": ["--width", str(w), "--height", str(w * 3 // 4), "--spp", "1"],
                       "what": "2000 point lights through an opening, lightcuts, 1 gather point/px"},
        "opening_100k": {"scene": os.path.join(out, "opening_100k.gltf"), "opening": 100000, "lit": True,
                         "method": "lightcuts",
                         "args": ["--width", str(w), "--height", str(w * 3 // 4), "--spp", "1"],
                         "what": "100,000 point lights through an opening, lightcuts, 1 gather "
                                 "point/px"},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--cases", default="ceiling,floating,room,roulette,opening,opening_lc")
    ap.add_argument("--width", type=int, default=96)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench-contract"))
    ap.add_argument("--markdown", help="also write the tables to this file")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    table = cases(args.width, args.out)
    lines = []
    for name in args.cases.split(","):
        c = table[name]
        if "layout" in c:
            run([sys.executable, os.path.join(ROOT, "scenes", "generate.py"), "many_lights",
                 "--emitters", "--count", "2000", "--layout", c["layout"], "--out", c["scene"]])
        if "opening" in c:
            run([sys.executable, os.path.join(ROOT, "scenes", "generate.py"), "opening",
                 "--count", str(c["opening"]), "--out", c["scene"]])
        if "count" in c:
            run([sys.executable, os.path.join(ROOT, "scenes", "generate.py"), "many_lights",
                 "--count", str(c["count"]), "--out", c["scene"]])
        base = [mdlc, "render", c["scene"], "--quiet", "--filter", "box", "--seed", "0"] + c["args"]
        bf = os.path.join(args.out, "%s_brute" % name)
        run(base + ["--method", "brute", "-o", bf + ".exr", "--stats", bf + ".json"])
        brute_s = json.load(open(bf + ".json"))["time_render_s"]
        rows = []
        for rule, tau, cap in SETTINGS:
            f = os.path.join(args.out, "%s_%s_%s_%s" % (name, rule, tau, cap))
            run(base + ["--method", c["method"], "--stop-rule", rule, "--threshold", tau] +
                (["--max-cut", str(cap)] if cap is not None else []) +
                ["-o", f + ".exr", "--stats", f + ".json"])
            run([mdlc, "compare", f + ".exr", bf + ".exr", "--json", f + "_cmp.json"])
            s = json.load(open(f + ".json"))
            cmp = json.load(open(f + "_cmp.json"))
            lit = None
            if c.get("lit"):
                # The lit pixels alone (reference at least half the mean): the shadowed floor is
                # exactly black in brute force, so over every pixel it counts as within.
                run([mdlc, "compare", f + ".exr", bf + ".exr", "--lit", "0.5",
                     "--json", f + "_cmp_lit.json"])
                lit = json.load(open(f + "_cmp_lit.json"))["fraction_within"]
            rows.append({"case": name, "rule": rule, "threshold": float(tau), "max_cut": cap,
                         "time_s": s["time_render_s"], "brute_s": brute_s,
                         "speedup": brute_s / max(s["time_render_s"], 1e-9),
                         "pairs_px": s["pairs_evaluated"] / s["pixels"],
                         "rays_px": s["shadow_rays_per_pixel"],
                         "within": cmp["fraction_within"], "p99": cmp["rel_error_p99"],
                         "mean_err": cmp["mean_rel_error"], "lit_within": lit})
            print(json.dumps(rows[-1]), flush=True)
        lines += ["%s: %s, `%s` (brute force %.1f s)" % (name, c["what"], " ".join(c["args"]),
                                                          brute_s), "",
                  "| stop rule | τ | max cut | pairs/px | render (s) | speed-up | within 2% | 99% within | mean rel. error |" +
                  (" lit px within 2% |" if c.get("lit") else ""),
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|" + ("---:|" if c.get("lit") else "")]
        for i, r in enumerate(rows):
            lines.append("| %s%s | %g | %s | %.0f | %.2f | %.1fx | %.1f%% | %.2f%% | %.4f |" % (
                r["rule"], " (default)" if i == 0 else "", r["threshold"],
                "default" if r["max_cut"] is None else ("none" if r["max_cut"] == 0 else r["max_cut"]),
                r["pairs_px"], r["time_s"], r["speedup"], 100 * r["within"], 100 * r["p99"],
                r["mean_err"]) + (" %.1f%% |" % (100 * r["lit_within"]) if c.get("lit") else ""))
        # Where the scene's shadows are black, the lit pixels decide.
        ok = [r for r in rows if (r["lit_within"] if c.get("lit") else r["within"]) >= 0.99]
        if ok:
            best = max(ok, key=lambda r: r["speedup"])
            lines.append("")
            lines.append("fastest with at least 99%% %swithin 2%%: --stop-rule %s --threshold %g%s, "
                         "%.1fx" % ("of lit pixels " if c.get("lit") else "", best["rule"], best["threshold"],
                                    "" if best["max_cut"] is None else " --max-cut %d" % best["max_cut"],
                                    best["speedup"]))
        else:
            lines.append("")
            lines.append("no setting swept reaches 99% within 2%")
        lines.append("")
        with open(os.path.join(args.out, "%s.json" % name), "w") as f:
            json.dump(rows, f, indent=1)
    text = "\n".join(lines)
    print(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
