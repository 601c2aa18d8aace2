#!/usr/bin/env python3
"""Reconstruction cuts benchmark: --method recon against full per-pixel MDLC (--method mdlc),
with brute force (--method brute) as the reference, all rendered in the same run with the same
seed and size. For every scene and gather-point count it reports shadow rays and pairs per
pixel, render time, the error against brute force (relMSE, p99, mean, from `mdlc compare`) and
recon's counters (anchor pixels and their rays, reconstructed pixels and theirs, nodes skipped,
interpolated, evaluated and refined).

Scenes (one static many-lights scene, one motion-blurred, one with many area samples):
  many_lights   scenes/many_lights.gltf, 2000 point and spot lights, static, whole frame;
  roulette      scenes/roulette.gltf, the spinning wheel under 2000 lights, --frame 10
                --shutter 1 (motion blur over one frame interval, 8 time instants), whole frame;
  cornell_area  scenes/cornell_area.gltf, the ceiling emitter as --area-samples 20000 light
                points, on a crop (brute force at 64 gather points costs 20000 rays each).

Why recon saves what it saves (or not) is measured per pixel from the AOVs: recon's `anchor`
and `rays`, mdlc's `rays` (dumped with oiiotool). A reconstructed pixel whose colour and rays
are identical to mdlc's is one recon rendered with full MDLC (next to a silhouette or material
edge, or its gather points see what its anchors do not); the others were walked, and their rays
are compared with mdlc's at the same pixels.

A size sweep (--size-widths; brute force only at the --size-brute widths, on the centred
--size-brute-crop fraction of the frame when below 1) renders the whole frame of some scenes at
the --size-spp gather points per pixel and larger widths, to show how the anchor share changes
with the image size. --ablation renders the whole frame of the scenes named with recon's
split criteria relaxed one by one (and on the finest coarse grid):
an attribution of the anchors, not a tuning.

Usage: tests/bench/recon_bench.py [--build build] [--spp 4,16,64] [--scenes a,b,c]
                                  [--size-widths 64,128,256] [--size-scenes many_lights,cornell_area]
                                  [--size-brute 256] [--size-spp 4,16] [--size-brute-crop 0.25] [--repeat 2] [--ablation many_lights] [--ablation-width 128]
                                  [--threshold T] [--out DIR] [--markdown FILE]
Needs the built mdlc program, oiiotool and python3. Not a test: run it by hand; the latest
figures are in docs/benchmarks.md.
"""
import argparse
import json
import os
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))

# name -> (file, kind, extra render options, width, height or None, crop or None)
SCENES = {
    "many_lights": ("many_lights.gltf", "static, 2000 lights", [], 64, None, None),
    "roulette": ("roulette.gltf", "motion blur, 2000 lights",
                 ["--frame", "10", "--shutter", "1"], 64, None, None),
    "cornell_area": ("cornell_area.gltf", "static, 20000 area samples",
                     ["--area-samples", "20000"], 64, 64, [16, 16, 48, 56]),
}


def run(cmd):
    t0 = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s" % (" ".join(cmd), p.stderr))
    return p.stdout, time.time() - t0


def dump_channels(exr):
    """Pixels of an EXR as {(x, y): {channel: value}}, through oiiotool --dumpdata."""
    info, _ = run(["oiiotool", "--info", "-v", exr])
    names = None
    for line in info.splitlines():
        line = line.strip()
        if line.startswith("channel list:"):
            names = [c.strip() for c in line[len("channel list:"):].split(",")]
    if names is None:
        sys.exit("no channel list in oiiotool --info for %s" % exr)
    out, _ = run(["oiiotool", "--dumpdata", exr])
    pixels = {}
    for line in out.splitlines():
        line = line.strip()
        if not line.startswith("Pixel ("):
            continue
        coord, values = line[len("Pixel ("):].split("):")
        x, y = (int(v) for v in coord.split(","))
        pixels[(x, y)] = dict(zip(names, values.split()))  # strings: compared exactly
    return pixels


def classify(recon_exr, mdlc_exr):
    """Per-pixel split of recon's pixels: anchors, reconstructed with full MDLC (colour and
    rays identical to mdlc's), walked, and empty (no light reaches them in mdlc either)."""
    rp, mp = dump_channels(recon_exr), dump_channels(mdlc_exr)
    c = {k: 0 for k in ["anchor", "full", "walked", "empty"]}
    rays = {k: 0.0 for k in c}
    mdlc_rays = {k: 0.0 for k in c}
    for xy, r in rp.items():
        m = mp[xy]
        rr, mr = float(r["rays"]), float(m["rays"])
        if float(r["anchor"]) == 1.0:
            k = "anchor"
        elif mr == 0.0 and rr == 0.0:
            k = "empty"
        elif all(r[ch] == m[ch] for ch in ("R", "G", "B", "rays")):
            k = "full"
        else:
            k = "walked"
        c[k] += 1
        rays[k] += rr
        mdlc_rays[k] += mr
    return {"pixels": c, "rays": rays, "mdlc_rays": mdlc_rays}


def render(base, method, f, aov):
    run(base + ["--method", method, "-o", f + ".exr", "--stats", f + ".json"] +
        (["--aov", aov] if aov else []))
    s = json.load(open(f + ".json"))
    return {"time": s["time_render_s"], "rays_px": s["shadow_rays_per_pixel"],
            "pairs_px": s["pairs_evaluated"] / s["pixels"], "pixels": s["pixels"],
            "counters": s.get("counters", {})}


def render_pair(base, f, repeat):
    """mdlc and recon, alternated `repeat` times; the time is each method's fastest."""
    res = {}
    for i in range(repeat):
        for m, aov in [("mdlc", "rays"), ("recon", "rays,anchor")]:
            r = render(base, m, "%s_%s" % (f, m), aov)
            if m not in res or r["time"] < res[m]["time"]:
                res[m] = r
    return res


def recon_derived(row):
    md, rc = row["mdlc"], row["recon"]
    k = rc["counters"]
    ap, rp = k["anchor_pixels"], k["reconstructed_pixels"]
    cl = row["classes"]
    d = {"anchor_share": ap / max(ap + rp, 1),
         "anchor_rays_share": k["anchor_rays"] / max(k["anchor_rays"] + k["reconstructed_rays"], 1),
         "rays_per_anchor": k["anchor_rays"] / max(ap, 1),
         "rays_per_recon": k["reconstructed_rays"] / max(rp, 1),
         # The ray ratio if reconstructed pixels cost nothing: mdlc's rays over the anchors'.
         "ray_bound": md["rays_px"] * md["pixels"] / max(k["anchor_rays"], 1),
         "full_share": cl["pixels"]["full"] / max(rp, 1),
         "walked_share": cl["pixels"]["walked"] / max(rp, 1)}
    w = cl["pixels"]["walked"]
    d["walked_rays"] = cl["rays"]["walked"] / max(w, 1)
    d["walked_mdlc_rays"] = cl["mdlc_rays"]["walked"] / max(w, 1)
    return d


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--spp", default="4,16,64")
    ap.add_argument("--scenes", default="many_lights,roulette,cornell_area")
    ap.add_argument("--threshold", default="0.02", help="passed to mdlc render (mdlc and recon)")
    ap.add_argument("--seed", default="0")
    ap.add_argument("--repeat", type=int, default=2,
                    help="mdlc and recon renders alternated this many times, fastest kept")
    ap.add_argument("--size-widths", default="64,128,256", help="size sweep widths ('' = none)")
    ap.add_argument("--size-spp", default="4", help="sweep gather points per pixel (a list)")
    ap.add_argument("--size-brute-crop", type=float, default=1.0,
                    help="brute force in the sweep renders only the centred crop of this fraction "
                         "of the width and the height; the errors are measured there")
    ap.add_argument("--size-scenes", default="many_lights,cornell_area")
    ap.add_argument("--size-brute", default="", help="sweep widths also rendered with brute force")
    ap.add_argument("--ablation", default="",
                    help="scenes whose whole frame is also rendered with recon's split criteria "
                         "relaxed one by one (an attribution of the anchors, not a tuning)")
    ap.add_argument("--ablation-width", type=int, default=128)
    ap.add_argument("--out", default=os.path.join(ROOT, "out", "bench-recon"))
    ap.add_argument("--markdown", help="also write the tables to this file")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    os.makedirs(args.out, exist_ok=True)
    t_start = time.time()

    def base_cmd(name, spp, width, height, crop):
        fname, _, extra, _, _, _ = SCENES[name]
        return ([mdlc, "render", os.path.join(ROOT, "scenes", fname), "--width", str(width)] +
                (["--height", str(height)] if height else []) +
                ["--spp", str(spp), "--quiet", "--filter", "box", "--seed", args.seed,
                 "--threshold", args.threshold] +
                (["--crop"] + [str(v) for v in crop] if crop else []) + extra)

    rows = []
    scenes = [n for n in args.scenes.split(",") if n]
    for name in scenes:
        _, kind, extra, width, height, crop = SCENES[name]
        for spp in [int(s) for s in args.spp.split(",")]:
            base = base_cmd(name, spp, width, height, crop)
            f = os.path.join(args.out, "%s_%d" % (name, spp))
            row = {"scene": name, "spp": spp}
            row["brute"] = render(base, "brute", f + "_brute", None)
            row.update(render_pair(base, f, args.repeat))
            for m in ["mdlc", "recon"]:
                j = "%s_%s_cmp.json" % (f, m)
                run([mdlc, "compare", "%s_%s.exr" % (f, m), f + "_brute.exr", "--json", j])
                cmp = json.load(open(j))
                row[m]["cmp"] = {k: cmp[k] for k in ["rel_mse", "rel_error_p99", "mean_rel_error",
                                                      "rmse", "fraction_within"]}
            row["classes"] = classify(f + "_recon.exr", f + "_mdlc.exr")
            row["derived"] = recon_derived(row)
            rows.append(row)
            print(json.dumps(row), flush=True)

    sweep = []
    widths = [int(w) for w in args.size_widths.split(",") if w]
    size_spps = [int(v) for v in args.size_spp.split(",")]
    for name in (args.size_scenes.split(",") if widths else []):
        _, _, _, _, height, _ = SCENES[name]
        for width in widths:
          for spp in size_spps:
            h = width if height else None  # the square scenes stay square
            base = base_cmd(name, spp, width, h, None)
            f = os.path.join(args.out, "size_%s_%d_%d" % (name, width, spp))
            row = {"scene": name, "width": width, "spp": spp}
            row.update(render_pair(base, f, 1))
            if str(width) in args.size_brute.split(","):
                bbase = base
                if args.size_brute_crop < 1.0:
                    H = row["mdlc"]["pixels"] // width
                    cw, ch = int(width * args.size_brute_crop), int(H * args.size_brute_crop)
                    x0, y0 = (width - cw) // 2, (H - ch) // 2
                    row["brute_crop"] = [x0, y0, x0 + cw, y0 + ch]
                    bbase = base + ["--crop"] + [str(v) for v in row["brute_crop"]]
                # mdlc compare measures the full images over the crop (their overlap).
                row["brute"] = render(bbase, "brute", f + "_brute", None)
                for m in ["mdlc", "recon"]:
                    j = "%s_%s_cmp.json" % (f, m)
                    run([mdlc, "compare", "%s_%s.exr" % (f, m), f + "_brute.exr", "--json", j])
                    row[m]["cmp"] = json.load(open(j))
            row["classes"] = classify(f + "_recon.exr", f + "_mdlc.exr")
            row["derived"] = recon_derived(row)
            sweep.append(row)
            print(json.dumps(row), flush=True)

    ablation = []
    variants = [("defaults", []),
                ("the finest coarse grid (--recon-spacing 2)", ["--recon-spacing", "2"]),
                ("no visibility split (--recon-visibility 1)", ["--recon-visibility", "1"]),
                ("no normal or depth split (--recon-normal-angle 180 --recon-depth-ratio 100)",
                 ["--recon-normal-angle", "180", "--recon-depth-ratio", "100"]),
                ("none of the three", ["--recon-visibility", "1", "--recon-normal-angle", "180",
                                       "--recon-depth-ratio", "100"])]
    for name in [n for n in args.ablation.split(",") if n]:
        _, _, _, _, height, _ = SCENES[name]
        w = args.ablation_width
        base = base_cmd(name, size_spps[0], w, w if height else None, None)
        f = os.path.join(args.out, "abl_%s_%d" % (name, w))
        md = render(base, "mdlc", f + "_mdlc", "rays")
        for i, (label, opts) in enumerate(variants):
            rc = render(base + opts, "recon", "%s_recon%d" % (f, i), "rays,anchor")
            row = {"scene": name, "width": w, "variant": label, "mdlc": md, "recon": rc,
                   "classes": classify("%s_recon%d.exr" % (f, i), f + "_mdlc.exr")}
            row["derived"] = recon_derived(row)
            ablation.append(row)
            print(json.dumps(row), flush=True)

    def size_of(name):
        _, kind, extra, width, height, crop = SCENES[name]
        s = "%d px wide%s" % (width, (", %d high" % height) if height else "")
        if crop:
            s += ", crop %d..%d x %d..%d (%dx%d)" % (crop[0], crop[2] - 1, crop[1], crop[3] - 1,
                                                    crop[2] - crop[0], crop[3] - crop[1])
        return "%s: %s; %s; %s" % (name, kind, " ".join(extra) or "no extra options", s)

    lines = ["--threshold %s, --seed %s, box filter; mdlc and recon at their defaults; times "
             "the fastest of %d alternated renders" % (args.threshold, args.seed, args.repeat), ""]
    lines += ["- " + size_of(n) for n in scenes]
    lines += ["",
              "| scene | spp | brute (s) | mdlc rays/px | recon rays/px | rays mdlc/recon | mdlc pairs/px | recon pairs/px | mdlc (s) | recon (s) | speed-up | mdlc relMSE | recon relMSE | relMSE recon/mdlc | mdlc p99 | recon p99 | anchors |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
    for r in rows:
        md, rc, d = r["mdlc"], r["recon"], r["derived"]
        lines.append("| %s | %d | %.1f | %.0f | %.0f | %.2fx | %.0f | %.0f | %.2f | %.2f | %.2fx | %.2e | %.2e | %.2f | %.2f%% | %.2f%% | %.0f%% |" % (
            r["scene"], r["spp"], r["brute"]["time"], md["rays_px"], rc["rays_px"],
            md["rays_px"] / max(rc["rays_px"], 1e-9), md["pairs_px"], rc["pairs_px"],
            md["time"], rc["time"], md["time"] / max(rc["time"], 1e-9),
            md["cmp"]["rel_mse"], rc["cmp"]["rel_mse"],
            rc["cmp"]["rel_mse"] / md["cmp"]["rel_mse"] if md["cmp"]["rel_mse"] > 0 else float("inf"),
            100 * md["cmp"]["rel_error_p99"], 100 * rc["cmp"]["rel_error_p99"],
            100 * d["anchor_share"]))

    def why_table(rs, first):
        out = ["| %s | anchors | anchor rays / all recon rays | rays/anchor px | rays/reconstructed px | ray ratio if reconstructed px were free | reconstructed px with full MDLC | walked | rays/walked px: recon | mdlc at the same px | nodes skipped / interpolated / evaluated / refined |" % first,
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|"]
        for r in rs:
            d, k = r["derived"], r["recon"]["counters"]
            out.append("| %s | %.0f%% | %.0f%% | %.0f | %.0f | %.2fx | %.0f%% | %.0f%% | %.0f | %.0f | %d / %d / %d / %d |" % (
                "%s %s" % (r["scene"], ("%d spp" % r["spp"]) if first == "scene, spp" else
                           ("%d px, %d spp" % (r["width"], r["spp"]))),
                100 * d["anchor_share"], 100 * d["anchor_rays_share"], d["rays_per_anchor"],
                d["rays_per_recon"], d["ray_bound"], 100 * d["full_share"],
                100 * d["walked_share"], d["walked_rays"], d["walked_mdlc_rays"],
                k["nodes_skipped"], k["nodes_interpolated"], k["nodes_evaluated"],
                k["nodes_refined"]))
        return out

    lines += ["", "Where recon's rays go (shares of reconstructed pixels: full MDLC = colour and "
              "rays identical to mdlc's; the rest were walked, or see no light):", ""]
    lines += why_table(rows, "scene, spp")
    if sweep:
        crop = ("; the errors over the centred crop of %g of the width and height, the only "
                "part brute force renders" % args.size_brute_crop) if args.size_brute_crop < 1 else ""
        lines += ["", "Size sweep, whole frame (brute force only where the error is shown%s):" % crop, "",
                  "| scene | width | spp | mdlc rays/px | recon rays/px | rays mdlc/recon | mdlc (s) | recon (s) | speed-up | anchors | mdlc relMSE | recon relMSE | relMSE recon/mdlc | mdlc p99 | recon p99 |",
                  "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|"]
        for r in sweep:
            md, rc = r["mdlc"], r["recon"]
            err = "| - | - | - | - | - |"
            if "cmp" in md:
                a, b = md["cmp"], rc["cmp"]
                err = "| %.2e | %.2e | %.2f | %.2f%% | %.2f%% |" % (
                    a["rel_mse"], b["rel_mse"], b["rel_mse"] / a["rel_mse"] if a["rel_mse"] > 0
                    else float("inf"), 100 * a["rel_error_p99"], 100 * b["rel_error_p99"])
            lines.append("| %s | %d | %d | %.0f | %.0f | %.2fx | %.2f | %.2f | %.2fx | %.1f%% %s" % (
                r["scene"], r["width"], r["spp"], md["rays_px"], rc["rays_px"],
                md["rays_px"] / max(rc["rays_px"], 1e-9), md["time"], rc["time"],
                md["time"] / max(rc["time"], 1e-9), 100 * r["derived"]["anchor_share"], err))
        lines += [""]
        lines += why_table(sweep, "scene, width")
    if ablation:
        lines += ["", "Attribution of the anchors: whole frame, %d px wide, %d gather points per "
                  "pixel, recon's split criteria relaxed one by one (mesh, material, background "
                  "and motion splits cannot be switched off):" % (args.ablation_width, size_spps[0]), "",
                  "| scene | recon | anchors | recon rays/px | rays mdlc/recon | rays/walked px (mdlc there) | mdlc (s) | recon (s) | speed-up |",
                  "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
        for r in ablation:
            md, rc, d = r["mdlc"], r["recon"], r["derived"]
            lines.append("| %s | %s | %.1f%% | %.0f | %.2fx | %.0f (%.0f) | %.2f | %.2f | %.2fx |" % (
                r["scene"], r["variant"], 100 * d["anchor_share"], rc["rays_px"],
                md["rays_px"] / max(rc["rays_px"], 1e-9), d["walked_rays"], d["walked_mdlc_rays"],
                md["time"], rc["time"], md["time"] / max(rc["time"], 1e-9)))
    lines += ["", "benchmark wall time %.0f s" % (time.time() - t_start)]
    text = "\n".join(lines) + "\n"
    print(text)
    json.dump({"rows": rows, "sweep": sweep, "ablation": ablation}, open(os.path.join(args.out, "results.json"), "w"), indent=1)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
