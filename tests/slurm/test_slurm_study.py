#!/usr/bin/env python3
"""Studies through a real Slurm (issue 17, point 6; ctest label `slurm`).

Starts a private single-node Slurm on this host in a temporary directory: munged with its own key, socket,
pid and log files; slurmctld and slurmd with their own slurm.conf (SLURM_CONF), state and spool folders, ports
free at start, proctrack/linuxproc and task/none (no cgroups), the node being this host as `slurmd -C` sees
it. It never reads or writes /etc/slurm or /etc/munge and stops exactly the PIDs it started (also when the
test fails; the daemons also get SIGTERM if this script dies: PR_SET_PDEATHSIG).

Then:
1. campaigns/smoke.json (8 runs) through `runout run --executor slurm --array-limit 2`: every run done,
   ingested once, and its run ids and metrics equal those of a local-executor run of the same study.
2. A one-run study with checkpoints (a dry column, checkpoint every 0.5 tau_c): while its task runs,
   `runout status` shows it running in Slurm (and, without squeue on PATH, says so); after its first checkpoint the task is scancel'ed; the
   submitter releases it (exit 1, "ended unfinished"); a second submission resumes it from its checkpoint
   (the runner's line, the run's provenance: resumed, from t >= the checkpoint's), submitted with --no-wait
   and ingested by `runout collect`, and its metrics equal the local executor's uninterrupted run.
3. A dry run on two ranks (--ranks-per-run 2: srun --mpi=pmix -n 2): done, its provenance says 2 ranks.
   `runout collect` afterwards ingests nothing (idempotent).

With `--study PATH` only point 1 runs, on that study instead of the smoke study: how a heavier study (e.g.
tests/slurm/quick_submerged.json, issue 17's quick-scale submerged acceptance) is checked both ways by hand.

Exit 77 (ctest: skipped) only when the Slurm or munge binaries are absent, saying which.
"""

import ctypes
import json
import os
import shutil
import signal
import socket
import sqlite3
import subprocess
import sys
import tempfile
import time

SKIP = 77
DAEMONS = ["munged", "slurmctld", "slurmd"]
CLIENTS = ["sbatch", "squeue", "scancel", "sinfo"]


def fail(message):
    raise AssertionError(message)


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def die_with_parent():
    """preexec_fn: the daemon gets SIGTERM when this script dies (PR_SET_PDEATHSIG = 1)."""
    ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)


def read(path):
    try:
        with open(path, errors="replace") as f:
            return f.read()
    except OSError:
        return "(no file %s)" % path


class PrivateSlurm:
    """munged, slurmctld and slurmd in `root`, stopped by the PIDs started here."""

    def __init__(self, root):
        self.root = root
        self.procs = []  # (name, Popen)
        self.conf = os.path.join(root, "slurm.conf")
        self.munge_socket = os.path.join(root, "munge", "munge.socket.2")
        self.env = dict(os.environ, SLURM_CONF=self.conf)

    def start(self):
        munge_dir = os.path.join(self.root, "munge")
        os.makedirs(munge_dir, mode=0o700)
        key = os.path.join(munge_dir, "munge.key")
        with open(key, "wb") as f:
            f.write(os.urandom(1024))
        os.chmod(key, 0o400)
        # --force: the temporary directory's parents (/tmp) are world-writable, which munged refuses
        # otherwise; the key and socket directory are this test's own (0700).
        self.spawn("munged", ["munged", "--foreground", "--force", "--key-file=" + key,
                              "--socket=" + self.munge_socket,
                              "--pid-file=" + os.path.join(munge_dir, "munged.pid"),
                              "--log-file=" + os.path.join(munge_dir, "munged.log"),
                              "--seed-file=" + os.path.join(munge_dir, "munged.seed")])
        self.wait_for(lambda: os.path.exists(self.munge_socket), 20, "munged's socket",
                      os.path.join(munge_dir, "munged.log"))
        node = subprocess.run(["slurmd", "-C"], capture_output=True, text=True, check=True).stdout.splitlines()[0]
        host = node.split()[0].split("=", 1)[1]
        for d in ("state", "spool"):
            os.makedirs(os.path.join(self.root, d))
        conf = {
            "ClusterName": "runouttest",
            "SlurmctldHost": "%s(127.0.0.1)" % host,
            "SlurmUser": "root",
            "SlurmdUser": "root",
            "SlurmctldPort": str(free_port()),
            "SlurmdPort": str(free_port()),
            "AuthType": "auth/munge",
            "CredType": "cred/munge",
            "AuthInfo": "socket=" + self.munge_socket,
            "StateSaveLocation": os.path.join(self.root, "state"),
            "SlurmdSpoolDir": os.path.join(self.root, "spool"),
            "SlurmctldPidFile": os.path.join(self.root, "slurmctld.pid"),
            "SlurmdPidFile": os.path.join(self.root, "slurmd.pid"),
            "SlurmctldLogFile": os.path.join(self.root, "slurmctld.log"),
            "SlurmdLogFile": os.path.join(self.root, "slurmd.log"),
            "ProctrackType": "proctrack/linuxproc",
            "TaskPlugin": "task/none",
            "SelectType": "select/cons_tres",
            "SelectTypeParameters": "CR_CPU",
            "SchedulerType": "sched/builtin",
            "AccountingStorageType": "accounting_storage/none",
            "JobAcctGatherType": "jobacct_gather/none",
            "JobCompType": "jobcomp/none",
            "MpiDefault": "none",
            "ReturnToService": "2",
            "KillWait": "5",
            "MinJobAge": "300",
            "InactiveLimit": "0",
        }
        with open(self.conf, "w") as f:
            for k, v in conf.items():
                f.write("%s=%s\n" % (k, v))
            # The node as slurmd sees it (CPUs, memory): no draining for a mismatch.
            f.write(node + " NodeAddr=127.0.0.1 State=UNKNOWN\n")
            f.write("PartitionName=test Nodes=%s Default=YES MaxTime=INFINITE State=UP\n" % host)
        # -D: in the foreground, so that the PID started is the daemon's; -c: no state from elsewhere.
        self.spawn("slurmctld", ["slurmctld", "-D", "-c", "-f", self.conf])
        self.spawn("slurmd", ["slurmd", "-D", "-f", self.conf])

        def idle():
            r = subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True, env=self.env)
            return r.returncode == 0 and r.stdout.strip() == "idle"

        self.wait_for(idle, 60, "the node to be idle",
                      os.path.join(self.root, "slurmctld.log"), os.path.join(self.root, "slurmd.log"))

    def spawn(self, name, argv):
        log = open(os.path.join(self.root, name + ".out"), "w")
        p = subprocess.Popen(argv, stdout=log, stderr=subprocess.STDOUT, env=self.env, preexec_fn=die_with_parent)
        self.procs.append((name, p))

    def wait_for(self, condition, seconds, what, *logs):
        end = time.time() + seconds
        while time.time() < end:
            if condition():
                return
            for name, p in self.procs:
                if p.poll() is not None:
                    break
            time.sleep(0.25)
        self.dump(logs)
        fail("timed out waiting for %s" % what)

    def dump(self, logs=()):
        for name, p in self.procs:
            sys.stderr.write("--- %s (pid %d, %s)\n%s\n" % (name, p.pid, "exit %s" % p.returncode
                                                             if p.poll() is not None else "running",
                                                             read(os.path.join(self.root, name + ".out"))[-3000:]))
        for log in logs:
            sys.stderr.write("--- %s\n%s\n" % (log, read(log)[-3000:]))

    def stop(self):
        if any(name == "slurmctld" and p.poll() is None for name, p in self.procs):
            # Jobs of this private cluster only (SLURM_CONF): no slurmstepd is left behind.
            subprocess.run(["scancel", "--me"], env=self.env, capture_output=True)
            end = time.time() + 20
            while time.time() < end:
                r = subprocess.run(["squeue", "--me", "-h"], capture_output=True, text=True, env=self.env)
                if r.returncode != 0 or not r.stdout.strip():
                    break
                time.sleep(0.5)
        for name, p in reversed(self.procs):  # slurmd, slurmctld, then munged
            if p.poll() is None:
                p.terminate()
                try:
                    p.wait(10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


def runout(exe, args, env, cwd, name, check_rc=None):
    with open(os.path.join(cwd, name + ".out"), "w") as out, open(os.path.join(cwd, name + ".err"), "w") as err:
        rc = subprocess.run([exe] + args, stdout=out, stderr=err, env=env, cwd=cwd).returncode
    text = read(os.path.join(cwd, name + ".out")) + read(os.path.join(cwd, name + ".err"))
    if check_rc is not None and rc != check_rc:
        fail("runout %s: exit %d, expected %d\n%s" % (" ".join(args), rc, check_rc, text))
    return rc, text


def db_view(path, study):
    """Run ids of the study with their metrics; attempts per run."""
    con = sqlite3.connect(path)
    ids = [r[0] for r in con.execute("SELECT run_id FROM study_runs WHERE study = ? ORDER BY position", (study,))]
    status = dict(con.execute("SELECT id, status FROM runs"))
    metrics = {}
    for run_id, name, value, text in con.execute("SELECT run_id, name, value, text_value FROM metrics"):
        metrics.setdefault(run_id, {})[name] = (value, text)
    attempts = {}
    for run_id, runner, outcome in con.execute(
            "SELECT run_id, runner, outcome FROM run_attempts ORDER BY run_id, attempt"):
        attempts.setdefault(run_id, []).append((runner, outcome))
    prov = {k: json.loads(v) for k, v in con.execute("SELECT id, provenance_json FROM runs") if v}
    series = dict(con.execute("SELECT run_id, count(*) FROM series GROUP BY run_id"))
    con.close()
    return {"ids": ids, "status": status, "metrics": metrics, "attempts": attempts, "provenance": prov,
            "series": series}


def physics(metrics):
    """The metrics without those that measure the machine (the rule of tests/collapse/test_checkpoint_resume:
    wall_time_*, atom_steps_per_s, time_fraction_*): they differ between any two runs."""
    return {k: v for k, v in metrics.items()
            if not k.startswith("wall_time") and k != "atom_steps_per_s" and not k.startswith("time_fraction")}


def check_same_as_local(local, slurm, study):
    if local["ids"] != slurm["ids"]:
        fail("%s: run ids differ:\nlocal %s\nslurm %s" % (study, local["ids"], slurm["ids"]))
    for run_id in slurm["ids"]:
        if slurm["status"][run_id] != "done":
            fail("%s: run %s is %s through Slurm" % (study, run_id, slurm["status"][run_id]))
        done = [a for a in slurm["attempts"][run_id] if a[1] == "done"]
        if len(done) != 1:
            fail("%s: run %s has %d done attempts (ingested once expected): %s" %
                 (study, run_id, len(done), slurm["attempts"][run_id]))
        if not done[0][0].startswith("slurm:"):
            fail("%s: run %s: the done attempt's runner is %r, not its Slurm task" % (study, run_id, done[0][0]))
        a, b = physics(local["metrics"][run_id]), physics(slurm["metrics"][run_id])
        if a != b:
            diff = {k: (a.get(k), b.get(k)) for k in set(a) | set(b) if a.get(k) != b.get(k)}
            fail("%s: run %s: metrics differ (local, slurm): %s" % (study, run_id, diff))
        if local["series"].get(run_id) != slurm["series"].get(run_id):
            fail("%s: run %s: series rows %s local, %s slurm" %
                 (study, run_id, local["series"].get(run_id), slurm["series"].get(run_id)))



def checkpoint_resume_and_ranks(exe, env, work, t0):
    """Points 2 and 3 of the module docstring."""

    # 2. Cancelled mid-run, resubmitted, resumed from its checkpoint.
    study = os.path.join(work, "ckpt.json")
    with open(study, "w") as f:
        json.dump({"name": "slurm_ckpt", "description": "a run cancelled in Slurm and resumed",
                   "base": {"volume_cm3": 10000, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 3,
                            "grains": {"scale": 4.0}, "output": {"checkpoint_interval_tau_c": 0.5}},
                   "vary": {"seed": [7]}}, f)
    runout(exe, ["run", study, "--db", "local.db"], env, work, "ckpt-local", 0)
    out = open(os.path.join(work, "ckpt-slurm1.out"), "w")
    submitter = subprocess.Popen([exe, "run", study, "--db", "slurm.db", "--executor", "slurm"],
                                 stdout=out, stderr=subprocess.STDOUT, env=env, cwd=work)
    runs = os.path.join(work, "slurm.runs", "runs")
    local_view = db_view(os.path.join(work, "local.db"), "slurm_ckpt")
    run_id = local_view["ids"][0]
    run_dir = os.path.join(runs, run_id)
    manifest = os.path.join(run_dir, "checkpoint", "manifest.json")

    def checkpoint_time():  # the manifest is replaced by rename: complete or absent
        try:
            with open(manifest) as f:
                return json.load(f)["t_tau_c"]
        except (OSError, ValueError, KeyError):
            return None

    # A checkpoint past the start (the first is written at t = 0), so that the resume skips real work.
    end = time.time() + 120
    while time.time() < end and (checkpoint_time() or 0) < 0.5 and submitter.poll() is None:
        time.sleep(0.05)
    t_ckpt = checkpoint_time()
    if t_ckpt is None or t_ckpt < 0.5:
        cluster.dump()
        fail("no checkpoint past t = 0 appeared in %s\n%s" % (run_dir, read(out.name)))
    task = read(os.path.join(run_dir, "slurm_task")).split()[0]
    _, status = runout(exe, ["status", "--db", "slurm.db"], env, work, "status-running", 0)
    if "Slurm task %s: running" % task not in status:
        fail("runout status does not show the task running:\n" + status)
    _, status = runout(exe, ["status", "--db", "slurm.db"], dict(env, PATH="/nonexistent"), work,
                       "status-no-squeue", 0)
    if "squeue is not on PATH" not in status or "the database view only" not in status:
        fail("runout status without squeue does not say so:\n" + status)
    subprocess.run(["scancel", task], env=env, check=True)
    rc = submitter.wait(60)
    out.close()
    text = read(out.name)
    if rc != 1 or "1 ended unfinished" not in text:
        fail("the submitter of the cancelled task: exit %d\n%s" % (rc, text))
    if os.path.exists(os.path.join(run_dir, "metrics.json")):
        fail("the cancelled task finished before scancel (make the run longer)")
    # Released once: a collect now finds nothing held by a Slurm task (not the released run again).
    _, text = runout(exe, ["collect", "--db", "slurm.db"], env, work, "collect-released", 0)
    if "0 ingested, 0 failed, 0 ended unfinished" not in text or "0 still queued" not in text:
        fail("collect after the release:\n" + text)
    # Resubmitted without waiting; `runout collect` ingests it once its task has ended.
    rc, text = runout(exe, ["run", study, "--db", "slurm.db", "--executor", "slurm", "--no-wait"], env, work,
                      "ckpt-slurm2", 0)
    if "resumed from its checkpoint" not in text:
        fail("the resubmission did not resume:\n" + text)
    end = time.time() + 120
    collected = ""
    while time.time() < end:
        _, collected = runout(exe, ["collect", "--db", "slurm.db", "--study", "slurm_ckpt"], env, work,
                              "collect-ckpt", 0)
        if "1 ingested" in collected:
            break
        if "0 ingested, 0 failed, 0 ended unfinished" not in collected or \
                "1 still queued or running" not in collected:
            fail("collect while the resumed task runs:\n" + collected)
        time.sleep(1)
    if "1 ingested" not in collected:
        fail("collect never ingested the resumed run:\n" + collected)
    slurm_view = db_view(os.path.join(work, "slurm.db"), "slurm_ckpt")
    prov = slurm_view["provenance"][run_id]
    if prov.get("resumed") is not True or prov.get("resumed_from_t_tau_c", -1) < t_ckpt - 1e-9:
        fail("provenance does not say resumed from t >= %s: %s" % (t_ckpt, prov))
    outcomes = [a[1] for a in slurm_view["attempts"][run_id]]
    if outcomes != ["interrupted", "done"]:
        fail("attempts of the cancelled run: %s (expected interrupted, done)" % slurm_view["attempts"][run_id])
    check_same_as_local(local_view, slurm_view, "slurm_ckpt")
    print("cancelled task %s after its checkpoint at t = %s tau_c; resubmitted, resumed, metrics equal "
          "(%.1f s)" % (task, t_ckpt, time.time() - t0), flush=True)

    # 3. Two MPI ranks per run: srun -n 2 (PMIx) starts one run on both ranks.
    ranks_study = os.path.join(work, "ranks.json")
    with open(ranks_study, "w") as f:
        json.dump({"name": "slurm_ranks", "description": "one dry run on two ranks",
                   "base": {"volume_cm3": 2000, "aspect_ratio": 0.2, "fluid": "none", "t_end_tau_c": 0.5,
                            "grains": {"scale": 4}},
                   "vary": {"seed": [1]}}, f)
    runout(exe, ["run", ranks_study, "--db", "slurm.db", "--executor", "slurm", "--ranks-per-run", "2"], env,
           work, "ranks-slurm", 0)
    ranks_view = db_view(os.path.join(work, "slurm.db"), "slurm_ranks")
    ranks_run = ranks_view["ids"][0]
    if ranks_view["status"][ranks_run] != "done" or ranks_view["provenance"][ranks_run].get("mpi_ranks") != 2:
        fail("the two-rank run: %s, provenance %s" % (ranks_view["status"][ranks_run],
                                                       ranks_view["provenance"].get(ranks_run)))
    print("a run on 2 ranks through srun: done, mpi_ranks 2 (%.1f s)" % (time.time() - t0), flush=True)

    # Nothing left to ingest: collect is idempotent.
    _, text = runout(exe, ["collect", "--db", "slurm.db"], env, work, "collect", 0)
    if "0 ingested" not in text:
        fail("collect after everything was ingested:\n" + text)


def study_name(path):
    with open(path) as f:
        return json.load(f)["name"]


def main():
    exe, source = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    only_study = None
    if len(sys.argv) == 5 and sys.argv[3] == "--study":
        only_study = os.path.abspath(sys.argv[4])
    elif len(sys.argv) != 3:
        print("usage: test_slurm_study.py RUNOUT SOURCE_DIR [--study STUDY.json]")
        return 2
    missing = [b for b in DAEMONS + CLIENTS if shutil.which(b) is None]
    if missing:
        print("SKIPPED: the Slurm/munge binaries %s are not installed (scripts/install-deps.sh installs "
              "slurmctld slurmd slurm-client munge)" % ", ".join(missing))
        return SKIP
    root = tempfile.mkdtemp(prefix="runout-slurm-")
    cluster = PrivateSlurm(os.path.join(root, "slurm"))
    os.makedirs(cluster.root)
    work = os.path.join(root, "work")
    os.makedirs(work)
    env = dict(cluster.env, OMP_NUM_THREADS="1", OMP_WAIT_POLICY="passive")
    ok = False
    try:
        t0 = time.time()
        cluster.start()
        print("private Slurm up in %.1f s (%s)" % (time.time() - t0, cluster.conf), flush=True)

        # 1. The smoke study (or --study), both ways.
        first = only_study or os.path.join(source, "campaigns", "smoke.json")
        name = study_name(first)
        t_start = time.time()
        runout(exe, ["run", first, "--db", "local.db", "--jobs", "2"], env, work, name + "-local", 0)
        t_local = time.time()
        local = db_view(os.path.join(work, "local.db"), name)
        count = len(local["ids"])  # the runner's own expansion of the study (vary and zip)
        if not only_study and count != 8:  # smoke: 2 volumes x dry/submerged x 2 seeds
            fail("smoke study: %d runs in the local database, 8 expected" % count)
        rc, text = runout(exe, ["run", first, "--db", "slurm.db", "--executor", "slurm", "--array-limit", "2"],
                          env, work, name + "-slurm", 0)
        if "submitted %d run(s) as Slurm job" % count not in text or "%d done" % count not in text:
            fail("%s through Slurm:\n%s" % (name, text))
        check_same_as_local(local, db_view(os.path.join(work, "slurm.db"), name), name)
        print("%s: %d runs through Slurm, ids and metrics equal to the local executor's (local %.1f s, "
              "Slurm %.1f s)" % (name, count, t_local - t_start, time.time() - t_local), flush=True)
        if not only_study:
            checkpoint_resume_and_ranks(exe, env, work, t0)
        ok = True
    finally:
        cluster.stop()
        left = [daemon for daemon, p in cluster.procs if p.poll() is None]
        if not ok:
            cluster.dump([os.path.join(cluster.root, "slurmctld.log"), os.path.join(cluster.root, "slurmd.log")])
            sys.stderr.write("work folder kept: %s\n" % work)
        else:
            shutil.rmtree(root, ignore_errors=True)
        if left:
            fail("daemons still running: %s" % left)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
