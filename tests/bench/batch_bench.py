#!/usr/bin/env python3
"""Batch benchmark: a 24-frame range of an animated scene rendered as one range (`mdlc render
--frames`: the scene is loaded once, static parts are reused) against 24 separate invocations
(`mdlc render --frames F`, one process per frame: the same images, bit for bit), in the same
run; then the same range through a one-node Slurm cluster started for the purpose
(tests/slurm/farm_slurm_test.py's Cluster), with the scheduling overhead per array task.

Scene: scenes/roulette.gltf (the wheel spins: the render scene is rebuilt every frame; the 2000
lights are static: light points and light trees are built once).

Usage: tests/bench/batch_bench.py [--build build] [--frames 1-24] [--width 96] [--spp 2]
                                  [--chunk 6] [--no-slurm] [--markdown FILE]
"""
import argparse
import importlib.util
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))


def run(cmd, env=None):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    if p.returncode != 0:
        sys.exit("failed: %s\n%s\n%s" % (" ".join(cmd), p.stdout, p.stderr))
    return p.stdout


def timed(cmd, env=None):
    t = time.time()
    out = run(cmd, env)
    return time.time() - t, out


def frames_of(text):
    out = []
    for item in text.split(","):
        a, _, b = item.partition("-")
        out += list(range(int(a), int(b or a) + 1))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--build", default=os.path.join(ROOT, "build"))
    ap.add_argument("--scene", default=os.path.join(ROOT, "scenes", "roulette.gltf"))
    ap.add_argument("--frames", default="1-24")
    ap.add_argument("--width", type=int, default=96)
    ap.add_argument("--spp", type=int, default=2)
    ap.add_argument("--render-args", default="", help="extra options for every mdlc render")
    ap.add_argument("--chunk", type=int, default=6, help="frames per Slurm array task")
    ap.add_argument("--no-slurm", action="store_true")
    ap.add_argument("--markdown")
    args = ap.parse_args()
    mdlc = os.path.join(args.build, "bin", "mdlc")
    frames = frames_of(args.frames)
    n = len(frames)
    work = tempfile.mkdtemp(prefix="mdlc-batch-bench-")
    opts = ["--width", str(args.width), "--height", str(args.width * 3 // 4), "--spp",
            str(args.spp), "--quiet"] + args.render_args.split()
    try:
        # One range in one process.
        os.makedirs(f"{work}/range")
        t_range, _ = timed([mdlc, "render", args.scene, "--frames", args.frames, "-o",
                            f"{work}/range/f.####.exr"] + opts)
        man = json.load(open(f"{work}/range/f.manifest.json"))
        rebuilt = {}
        for r in man["frame_records"]:
            for part in r["rebuilt"]:
                rebuilt[part] = rebuilt.get(part, 0) + 1
        # One process per frame.
        os.makedirs(f"{work}/alone")
        t_alone = 0.0
        for f in frames:
            t, _ = timed([mdlc, "render", args.scene, "--frames", str(f), "-o",
                          f"{work}/alone/f.####.exr"] + opts)
            t_alone += t
        same = all(subprocess.run(["idiff", "-fail", "0", "-warn", "0", f"{work}/range/f.{f:04d}.exr",
                                   f"{work}/alone/f.{f:04d}.exr"], capture_output=True).returncode == 0
                   for f in frames)
        rows = {"frames": n, "range_s": t_range, "alone_s": t_alone, "speedup": t_alone / t_range,
                "range_per_frame_s": t_range / n, "alone_per_frame_s": t_alone / n,
                "bit_identical": same, "builds": rebuilt}
        # Slurm.
        if not args.no_slurm:
            spec = importlib.util.spec_from_file_location(
                "farm_slurm_test", os.path.join(ROOT, "tests", "slurm", "farm_slurm_test.py"))
            fst = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(fst)
            cluster = fst.Cluster(os.path.join(work, "cluster"))
            os.makedirs(cluster.root)
            try:
                cluster.start()
                os.makedirs(f"{work}/slurm")
                cpus = 1
                cmd = [mdlc, "farm", "slurm", args.scene, "--frames", args.frames, "--chunk",
                       str(args.chunk), "-o", f"{work}/slurm/f.####.exr", "--cpus-per-task",
                       str(cpus), "--wait"] + opts
                t_slurm, out = timed(cmd, env=cluster.env)
                tasks = (n + args.chunk - 1) // args.chunk
                mans = [json.load(open(f"{work}/slurm/f.farm/manifests/task-{t}.json"))
                        for t in range(tasks)]
                run_s = [m["updated"] - m["started"] for m in mans]
                parallel = max(1, min(tasks, (os.cpu_count() or 2) // cpus, 2))
                # Overhead per task: the array's wall time beyond its tasks' own run time
                # (from the end of its scene load to its last frame), spread over the tasks:
                # Slurm scheduling, process start and scene load.
                overhead = (t_slurm * parallel - sum(run_s)) / tasks
                same_slurm = all(subprocess.run(
                    ["idiff", "-fail", "0", "-warn", "0", f"{work}/range/f.{f:04d}.exr",
                     f"{work}/slurm/f.{f:04d}.exr"], capture_output=True).returncode == 0
                    for f in frames)
                rows["slurm"] = {"tasks": tasks, "chunk": args.chunk, "parallel": parallel,
                                 "cpus_per_task": cpus, "wall_s": t_slurm,
                                 "task_run_s": run_s, "overhead_per_task_s": overhead,
                                 "per_frame_s": t_slurm / n, "bit_identical": same_slurm}
            finally:
                cluster.stop()
        print(json.dumps(rows, indent=2))
        if args.markdown:
            with open(args.markdown, "w") as md:
                md.write("| run | wall time | per frame | speed-up |\n|---|---|---|---|\n")
                md.write(f"| {n} separate invocations | {t_alone:.1f} s | {t_alone / n:.2f} s | 1.00 |\n")
                md.write(f"| one range (`--frames {args.frames}`) | {t_range:.1f} s | {t_range / n:.2f} s | "
                         f"{t_alone / t_range:.2f} |\n")
                if "slurm" in rows:
                    s = rows["slurm"]
                    md.write(f"| Slurm array, {s['tasks']} tasks × {s['chunk']} frames, {s['parallel']} at once, "
                             f"{s['cpus_per_task']} CPU each | {s['wall_s']:.1f} s | {s['per_frame_s']:.2f} s | "
                             f"{t_alone / s['wall_s']:.2f} |\n")
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
