#!/usr/bin/env python3
"""sparring-lab as an MPI job (mpirun -np 2 on loopback): data-parallel training equals
one process with the same envs and seed within a stated tolerance, a killed rank stops
the job with a clear error and --resume continues from the last checkpoint, grid spreads
its runs, gait its searches and explore its episodes over the ranks, and what cannot run as a job says so.
Usage: lab_mpi_test.py MPIEXEC SPARRING_LAB"""
import csv, json, os, shutil, signal, subprocess, sys, tempfile, time

mpiexec, lab = sys.argv[1], sys.argv[2]
tmp = tempfile.mkdtemp(prefix="sparring-mpi-test-")
env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1",
           OMPI_MCA_btl="self,vader", OMPI_MCA_btl_vader_single_copy_mechanism="none")
job = [mpiexec, "-np", "2", "--oversubscribe"]


def call(*args, mpi=True, expect=0):
    p = subprocess.run([*(job if mpi else []), lab, *args], capture_output=True, text=True, timeout=300, env=env)
    if (p.returncode == 0) != (expect == 0) or (expect > 0 and p.returncode != expect):
        sys.exit(f"{' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stdout}\n{p.stderr}")
    return p


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


def parameters(policy):
    with open(policy) as f:
        doc = json.load(f)
    out = []
    def walk(x):
        if isinstance(x, list):
            for v in x:
                walk(v)
        elif isinstance(x, float):
            out.append(x)
        elif isinstance(x, dict):
            for v in x.values():
                walk(v)
    walk(doc)
    return out


def relative(a, b):
    return abs(a - b) / max(abs(b), 1e-12)


try:
    # 1. Two ranks of two envs each against one process of four envs.
    # In double precision, so that the split sums are all that differs (the float update's
    # rounding of each rank's share is pinned by data_parallel_test.cpp).
    train = ["train", "--env", "pendulum", "--envs", "4", "--iteration-steps", "2048", "--steps", "10240", "--seed", "5",
             "--eval-every", "5", "--precision", "double"]
    p = call(*train, "--out", os.path.join(tmp, "job"))
    assert "data-parallel over 2 ranks, 2 envs each" in p.stderr, p.stderr
    assert p.stdout.count("pendulum ppo seed 5") == 1, "only rank 0 prints the summary:\n" + p.stdout
    call(*train, "--out", os.path.join(tmp, "one"), mpi=False)
    job_rows, one_rows = rows(os.path.join(tmp, "job", "progress.csv")), rows(os.path.join(tmp, "one", "progress.csv"))
    assert [r["steps"] for r in job_rows] == [r["steps"] for r in one_rows], (job_rows, one_rows)
    # The first iteration's experience is collected before any update: identical.
    assert job_rows[0]["mean_return"] == one_rows[0]["mean_return"], (job_rows[0], one_rows[0])
    # After that only the split gradient sums round differently (tolerance: 1e-6 relative).
    for a, b in zip(job_rows, one_rows):
        assert relative(float(a["mean_return"]), float(b["mean_return"])) < 1e-6, (a, b)
        if b["eval_return"]:
            assert relative(float(a["eval_return"]), float(b["eval_return"])) < 1e-6, (a, b)
    pa, pb = parameters(os.path.join(tmp, "job", "policy.json")), parameters(os.path.join(tmp, "one", "policy.json"))
    assert len(pa) == len(pb) and len(pa) > 1000, (len(pa), len(pb))
    worst = max(abs(a - b) for a, b in zip(pa, pb)) / max(abs(b) for b in pb)
    assert worst < 1e-6, f"policy parameters differ by {worst:.3g} of their largest"
    # Rank 0 alone writes the run directory.
    assert sorted(os.listdir(os.path.join(tmp, "job"))) == sorted(os.listdir(os.path.join(tmp, "one")))

    # 2. A rank killed mid-run stops the job with a clear error; --resume continues.
    run = os.path.join(tmp, "killed")
    long = ["train", "--env", "pendulum", "--envs", "2", "--iteration-steps", "1024", "--steps", "60000",
            "--snapshot-every", "1", "--seed", "2", "--out", run]
    mpirun = subprocess.Popen([*job, lab, *long], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)
    deadline = time.time() + 120
    while not os.path.exists(os.path.join(run, "checkpoint.json")):
        assert time.time() < deadline and mpirun.poll() is None, "no checkpoint appeared"
        time.sleep(0.05)
    ranks = {}
    for pid in os.listdir("/proc"):
        try:
            with open(f"/proc/{pid}/environ", "rb") as f:
                environ = dict(e.split(b"=", 1) for e in f.read().split(b"\0") if b"=" in e)
            with open(f"/proc/{pid}/cmdline", "rb") as f:
                if run.encode() not in f.read():
                    continue
        except (OSError, ValueError):
            continue
        if b"OMPI_COMM_WORLD_RANK" in environ:
            ranks[int(environ[b"OMPI_COMM_WORLD_RANK"])] = int(pid)
    assert sorted(ranks) == [0, 1], ranks
    os.kill(ranks[1], signal.SIGKILL)
    out, err = mpirun.communicate(timeout=60)
    assert mpirun.returncode != 0, "the job went on without its rank"
    assert "stopped: the MPI job is ending" in err and "--resume" in err, err
    before = rows(os.path.join(run, "progress.csv"))
    with open(os.path.join(run, "checkpoint.json")) as f:
        checkpoint = json.load(f)
    resumed = call("train", "--resume", "--out", run)
    assert f"at {checkpoint['steps']} steps (iteration {checkpoint['iteration']})" in resumed.stderr, resumed.stderr
    after = rows(os.path.join(run, "progress.csv"))
    iterations = [int(r["iteration"]) for r in after]
    # The rows up to the checkpoint are kept, the ones after it replayed once.
    assert iterations == list(range(1, len(after) + 1)), iterations
    assert after[:checkpoint["iteration"]] == before[:checkpoint["iteration"]]
    assert int(after[-1]["steps"]) >= 60000, after[-1]

    # 3. grid: the ranks share the runs, rank 0 writes the tables.
    grid = os.path.join(tmp, "grid")
    p = call("grid", "--env", "pendulum", "--algo", "ppo", "--seeds", "2", "--jobs", "1", "--steps", "2048",
             "--iteration-steps", "1024", "--out", grid)
    assert "rank 1 of 2" in p.stderr, p.stderr
    scores = rows(os.path.join(grid, "grid.csv"))
    assert [r["seed"] for r in scores] == ["1", "2"] and all(r["score"] != "nan" for r in scores), scores
    assert p.stdout.count("Normalized score") == 1, p.stdout

    # 4. gait: one search per rank (seeds 1 and 2); too short to find a cycle, which
    # ends the job normally with an error, every search's files kept.
    gait = os.path.join(tmp, "gait")
    p = call("gait", "--character", "mech", "--seconds", "4", "--threads", "1", "--trajectories", "8", "--quiet",
             "--out", gait, expect=1)
    assert "none of the 2 searches found a gait cycle" in p.stderr and "stopped:" not in p.stderr, p.stderr
    with open(os.path.join(gait, "job.json")) as f:
        searches = json.load(f)["searches"]
    assert [s["seed"] for s in searches] == [1, 2] and not any(s["cycle_found"] for s in searches), searches
    assert all(os.path.exists(os.path.join(gait, f"seed-{k}", "gait.csv")) for k in (1, 2))

    # 5. explore: the ranks share the episodes; rank 0 writes the same bytes one process does.
    ex1, ex2 = os.path.join(tmp, "one.bin"), os.path.join(tmp, "job.bin")
    call("explore", "--env", "hopper", "--states", "600", "--out", ex1, mpi=False)
    p = call("explore", "--env", "hopper", "--states", "600", "--out", ex2)
    assert "2 ranks share the episodes" in p.stderr and p.stdout.count("600 tuples") == 1, (p.stdout, p.stderr)
    with open(ex1, "rb") as a, open(ex2, "rb") as b:
        assert a.read() == b.read(), "the job's exploration differs from one process's"

    # 6. What a job cannot do gets a clear error, never a hang.
    p = call("train", "--env", "pendulum", "--envs", "3", "--steps", "2048", "--out", os.path.join(tmp, "odd"), expect=1)
    assert "--envs 3 cannot be split over 2 ranks" in p.stderr, p.stderr
    p = call("train", "--env", "pendulum", "--algo", "ppo-cma-m", "--envs", "2", "--steps", "2048",
             "--out", os.path.join(tmp, "cma"), expect=1)
    assert "runs PPO only" in p.stderr, p.stderr
    p = call("plot", "runs", "--out", os.path.join(tmp, "x.png"), expect=1)
    assert "runs as one process" in p.stderr, p.stderr
    print("lab MPI job: ok")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
