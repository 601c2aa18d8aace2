#!/usr/bin/env python3
"""mdlc farm slurm through a real one-node Slurm cluster on localhost, started and stopped here.

Usage: farm_slurm_test.py MDLC_BINARY SCENES_DIR

Starts munged (its own socket) and slurmctld + slurmd (a slurm.conf in a temporary folder, free
ports; docs/farm.md and /work/shared/reference/slurm-local.md), then:
  1. renders a small range of scenes/roulette.gltf through a job array and checks every frame
     bit for bit against the same frames rendered without Slurm, and the merged manifest;
  2. submits a slower range, cancels one array task midway (scancel JOB_TASK), checks that no
     frame is corrupt and that `mdlc farm status` reports the missing frames, resubmits, and
     checks that only the missing frames were rendered (task manifests, modification times)
     and that every frame again equals the one rendered without Slurm.
Stops the daemons by their own pids. Needs root and Debian's slurm-wlm and munge (installed by
scripts/setup.sh). Where the cluster cannot start: exit 77 (ctest: skipped), except under CI=1,
where it is a failure.
"""

import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time

SKIP = 77
CI = os.environ.get("CI", "") not in ("", "0", "false")


def log(msg):
    print(f"[slurm-test] {msg}", flush=True)


class CannotStart(Exception):
    pass


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def run(cmd, env=None, check=True, timeout=120):
    r = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=timeout)
    if check and r.returncode != 0:
        raise AssertionError(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


class Cluster:
    def __init__(self, root):
        self.root = root
        self.conf = os.path.join(root, "slurm.conf")
        self.sock = os.path.join(root, "munge.sock")
        self.pids = {}
        self.env = dict(os.environ, SLURM_CONF=self.conf)

    def start(self):
        for tool in ("munged", "slurmctld", "slurmd", "sbatch", "scancel", "squeue", "sinfo"):
            if not shutil.which(tool):
                raise CannotStart(f"{tool} is not installed (Debian: slurm-wlm, munge)")
        if os.geteuid() != 0:
            raise CannotStart("the test cluster runs its daemons as root")
        r = subprocess.run(["munged", "--force", f"--socket={self.sock}",
                            f"--pid-file={self.root}/munged.pid",
                            f"--log-file={self.root}/munged.log",
                            f"--seed-file={self.root}/munged.seed"],
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise CannotStart(f"munged did not start: {r.stderr.strip()}")
        self.pids["munged"] = self.read_pid("munged.pid")
        r = subprocess.run(f"munge -n -S {self.sock} | unmunge -S {self.sock}", shell=True,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise CannotStart(f"munge does not work: {r.stderr.strip()}")
        for d in ("state", "spool", "logs"):
            os.makedirs(os.path.join(self.root, d), exist_ok=True)
        cpus = min(os.cpu_count() or 2, 2)
        with open(self.conf, "w") as f:
            f.write(f"""ClusterName=mdlctest
SlurmctldHost=localhost
SlurmctldPort={free_port()}
SlurmdPort={free_port()}
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket={self.sock}
SlurmUser=root
SlurmdUser=root
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
ReturnToService=2
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
StateSaveLocation={self.root}/state
SlurmdSpoolDir={self.root}/spool
SlurmctldPidFile={self.root}/slurmctld.pid
SlurmdPidFile={self.root}/slurmd.pid
SlurmctldLogFile={self.root}/logs/slurmctld.log
SlurmdLogFile={self.root}/logs/slurmd.log
KillWait=2
MinJobAge=2
NodeName=localhost CPUs={cpus} RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
""")
        r = subprocess.run(["slurmctld", "-f", self.conf], env=self.env, capture_output=True,
                           text=True)
        if r.returncode != 0:
            raise CannotStart(f"slurmctld did not start: {r.stderr.strip()}")
        self.wait_pid("slurmctld")
        r = subprocess.run(["slurmd", "-f", self.conf, "-N", "localhost"], env=self.env,
                           capture_output=True, text=True)
        if r.returncode != 0:
            raise CannotStart(f"slurmd did not start: {r.stderr.strip()}")
        self.wait_pid("slurmd")
        deadline = time.time() + 30
        while time.time() < deadline:
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], env=self.env, capture_output=True,
                               text=True)
            if r.returncode == 0 and r.stdout.strip() in ("idle", "mixed", "allocated"):
                log(f"cluster up: node {r.stdout.strip()}")
                return
            time.sleep(0.3)
        raise CannotStart("the node did not come up: " + self.tail_logs())

    def read_pid(self, name):
        with open(os.path.join(self.root, name)) as f:
            return int(f.read().split()[0])

    def wait_pid(self, daemon):
        deadline = time.time() + 10
        while time.time() < deadline:
            try:
                self.pids[daemon] = self.read_pid(f"{daemon}.pid")
                return
            except (OSError, ValueError, IndexError):
                time.sleep(0.1)
        raise CannotStart(f"{daemon} wrote no pid file: " + self.tail_logs())

    def tail_logs(self):
        out = ""
        for name in ("slurmctld.log", "slurmd.log"):
            p = os.path.join(self.root, "logs", name)
            if os.path.exists(p):
                with open(p) as f:
                    out += f"\n--- {name}\n" + "".join(f.readlines()[-15:])
        return out

    def stop(self):
        subprocess.run(["scancel", "--full", "-u", "root"], env=self.env, capture_output=True)
        for daemon in ("slurmd", "slurmctld", "munged"):
            pid = self.pids.get(daemon)
            if not pid:
                continue
            try:
                os.kill(pid, signal.SIGTERM)
            except ProcessLookupError:
                continue
            for _ in range(50):
                try:
                    os.kill(pid, 0)
                except ProcessLookupError:
                    break
                time.sleep(0.1)
            else:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass

    def queue_empty(self, job):
        r = run(["squeue", "-h", "-j", str(job)], env=self.env, check=False)
        return r.returncode != 0 or r.stdout.strip() == ""


def identical(a, b):
    r = subprocess.run(["idiff", "-fail", "0", "-warn", "0", a, b], capture_output=True,
                       text=True)
    return r.returncode == 0


def load(path):
    with open(path) as f:
        return json.load(f)


def main():
    mdlc, scenes = os.path.abspath(sys.argv[1]), sys.argv[2]
    scene = os.path.join(scenes, "roulette.gltf")
    root = tempfile.mkdtemp(prefix="mdlc-slurm-")
    cluster = Cluster(os.path.join(root, "cluster"))
    os.makedirs(cluster.root)
    try:
        try:
            cluster.start()
        except CannotStart as e:
            msg = f"the one-node Slurm cluster cannot start: {e}"
            if CI:
                log("FAIL: " + msg)
                return 1
            log("SKIP: " + msg)
            return SKIP
        env = cluster.env
        opts = ["--width", "48", "--height", "36", "--spp", "1", "--quiet"]
        t0 = time.time()

        # 1. A range through a job array, against the same frames rendered without Slurm.
        ref = os.path.join(root, "ref")
        os.makedirs(ref)
        run([mdlc, "render", scene, "--frames", "1-6", "-o", f"{ref}/shot.####.exr"] + opts)
        out = os.path.join(root, "farm")
        os.makedirs(out)
        r = run([mdlc, "farm", "slurm", scene, "--frames", "1-6", "--chunk", "2", "-o",
                 f"{out}/shot.####.exr", "--cpus-per-task", "1", "--max-parallel", "2",
                 "--wait"] + opts, env=env, check=False)
        assert r.returncode == 0, f"farm slurm --wait failed:\n{r.stdout}\n{r.stderr}" + \
            cluster.tail_logs()
        assert "6 frames: 6 done, 0 failed, 0 missing" in r.stdout, r.stdout
        for f in range(1, 7):
            a, b = f"{ref}/shot.{f:04d}.exr", f"{out}/shot.{f:04d}.exr"
            assert identical(a, b), f"frame {f} differs from the render without Slurm"
        merged = load(f"{out}/shot.farm/merged.manifest.json")
        assert [r["status"] for r in merged["frame_records"]] == ["done"] * 6, merged
        assert merged["summary"]["done"] == 6
        for t in range(3):
            m = load(f"{out}/shot.farm/manifests/task-{t}.json")
            assert "Slurm job" in m["host"], m["host"]
            assert len(m["frame_records"]) == 2
        log(f"job array of 3 tasks: 6 frames bit-identical to the local render "
            f"({time.time() - t0:.1f} s)")

        # 2. Cancel one array task midway, then resubmit: only its missing frames render.
        slow = ["--width", "64", "--height", "48", "--spp", "24", "--quiet"]
        ref2 = os.path.join(root, "ref2")
        os.makedirs(ref2)
        run([mdlc, "render", scene, "--frames", "1-6", "-o", f"{ref2}/k.####.exr"] + slow)
        out2 = os.path.join(root, "farm2")
        os.makedirs(out2)
        farm_cmd = [mdlc, "farm", "slurm", scene, "--frames", "1-6", "--chunk", "3", "-o",
                    f"{out2}/k.####.exr", "--cpus-per-task", "1"] + slow
        r = run(farm_cmd + ["--submit"], env=env)
        job = load(f"{out2}/k.farm/farm.json")["jobs"][-1]
        manifest1 = f"{out2}/k.farm/manifests/task-1.json"
        deadline = time.time() + 60
        done = 0
        while time.time() < deadline:
            try:
                done = sum(r["status"] == "done" for r in load(manifest1)["frame_records"])
            except (OSError, ValueError, KeyError):
                done = 0
            if done >= 1:
                break
            time.sleep(0.05)
        assert done >= 1, "task 1 rendered no frame" + cluster.tail_logs()
        time.sleep(0.15)  # into its next frame
        run(["scancel", f"{job}_1"], env=env)
        deadline = time.time() + 60
        while time.time() < deadline and not cluster.queue_empty(job):
            time.sleep(0.2)
        assert cluster.queue_empty(job), "the job array did not finish"
        killed = {r["frame"]: r["status"] for r in load(manifest1)["frame_records"]}
        assert "pending" in killed.values(), f"task 1 finished before it was cancelled: {killed}"
        mtimes = {}
        for f in range(1, 7):
            p = f"{out2}/k.{f:04d}.exr"
            if os.path.exists(p):
                assert identical(f"{ref2}/k.{f:04d}.exr", p), f"frame {f} is corrupt"
                mtimes[f] = os.stat(p).st_mtime_ns
        r = run([mdlc, "farm", "status", f"{out2}/k.farm"], env=env, check=False)
        assert r.returncode == 1 and "missing" in r.stdout, r.stdout
        log(f"task 1 cancelled: frames {sorted(mtimes)} on disk; status:\n{r.stdout.strip()}")
        time.sleep(0.05)
        r = run(farm_cmd + ["--wait"], env=env, check=False)
        assert r.returncode == 0, f"resubmission failed:\n{r.stdout}\n{r.stderr}"
        assert "6 frames: 6 done, 0 failed, 0 missing" in r.stdout, r.stdout
        rendered_again = []
        for t in range(2):
            for rec in load(f"{out2}/k.farm/manifests/task-{t}.json")["frame_records"]:
                f = rec["frame"]
                if f in mtimes:
                    assert rec["status"] == "skipped", f"frame {f} was rendered again: {rec}"
                else:
                    assert rec["status"] == "done", rec
                    rendered_again.append(f)
        for f in range(1, 7):
            p = f"{out2}/k.{f:04d}.exr"
            assert identical(f"{ref2}/k.{f:04d}.exr", p), f"frame {f} differs after resuming"
            if f in mtimes:
                assert os.stat(p).st_mtime_ns == mtimes[f], f"frame {f} was written again"
        leftovers = [n for n in os.listdir(out2) if ".tmp" in n]
        assert not leftovers, f"temporary files left: {leftovers}"
        log(f"resubmitted: rendered only frames {rendered_again}; all 6 bit-identical "
            f"({time.time() - t0:.1f} s in all)")
        return 0
    finally:
        cluster.stop()
        shutil.rmtree(root, ignore_errors=True)


if __name__ == "__main__":
    try:
        sys.exit(main())
    except AssertionError as e:
        log(f"FAIL: {e}")
        sys.exit(1)
