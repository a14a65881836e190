#!/usr/bin/env python3
"""sparring-lab end to end: train, refuse to overwrite, resume, rollout, plot, and clear
errors for bad input. Usage: lab_cli_test.py SPARRING_LAB"""
import csv, glob, json, os, shutil, subprocess, sys, tempfile

lab = sys.argv[1]
tmp = tempfile.mkdtemp(prefix="sparring-lab-test-")
run = os.path.join(tmp, "run")


def call(*args, expect=0):
    p = subprocess.run([lab, *args], capture_output=True, text=True, timeout=300)
    if p.returncode != expect:
        sys.exit(f"{' '.join(args)}: exit {p.returncode}, expected {expect}\n{p.stdout}\n{p.stderr}")
    return p


def rows(path):
    with open(path) as f:
        return list(csv.DictReader(f))


try:
    base = ["--env", "quadratic2d", "--iteration-steps", "500", "--snapshot-every", "2", "--critic-loss", "l1",
            "--observation-scaling", "shrinking", "--out", run]
    call("train", *base, "--steps", "3000")
    first = rows(os.path.join(run, "progress.csv"))
    assert [int(r["steps"]) for r in first] == list(range(500, 3001, 500)), first
    assert os.path.exists(os.path.join(run, "policy.json"))
    assert os.path.exists(os.path.join(run, "snapshots", "policy-3000.json"))
    # An existing run is not overwritten by accident.
    p = call("train", *base, "--steps", "3000", expect=1)
    assert "--resume" in p.stderr, p.stderr
    # Resume continues where the checkpoint stopped.
    call("train", "--resume", "--steps", "5000", "--out", run)
    after = rows(os.path.join(run, "progress.csv"))
    assert [int(r["steps"]) for r in after] == list(range(500, 5001, 500)), after
    assert float(after[-1]["mean_return"]) > float(first[0]["mean_return"]), "the return did not improve"
    with open(os.path.join(run, "config.json")) as f:
        config = json.load(f)
        assert config["critic_loss"] == "l1", "the resumed run lost its critic loss"
        assert config["observation_scaling"] == "shrinking", "the resumed run lost its observation scaling"
        # Every parameter as the run used it: given, or the algorithm's default.
        assert config["version"] == 2 and config["iteration_steps"] == 500, config
        assert config["learning_rate"] == 3e-4 and config["hidden"] == "64,64" and config["minibatch"] == 64, config
    # A run of an older build (config.json version 1: 0 or "" for "the default") resumes
    # with the defaults, not with a learning rate of 0.
    old = dict(config, version=1, learning_rate=0, hidden="", minibatch=0, envs=0, return_lambda=-1)
    with open(os.path.join(run, "config.json"), "w") as f:
        json.dump(old, f)
    call("train", "--resume", "--steps", "5500", "--out", run)
    with open(os.path.join(run, "config.json")) as f:
        config = json.load(f)
        assert config["version"] == 2 and config["learning_rate"] == 3e-4 and config["minibatch"] == 64, config
        assert config["critic_loss"] == "l1" and config["return_lambda"] == 0.95, config
    # Rollout: one episode as CSV.
    out = os.path.join(tmp, "episode.csv")
    call("rollout", "--policy", os.path.join(run, "policy.json"), "--out", out)
    ep = rows(out)
    assert len(ep) == 1 and {"action_0", "action_1", "reward", "terminated"} <= set(ep[0]), ep
    actions = os.path.join(tmp, "actions.csv")
    with open(actions, "w") as f:
        f.write("a0,a1\n5,5\n")
    call("rollout", "--env", "quadratic2d", "--actions", actions, "--out", out)
    assert float(rows(out)[0]["reward"]) == 0.0
    # Plot through gnuplot.
    png = os.path.join(tmp, "curves.png")
    call("plot", run, "--out", png)
    with open(png, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
    # Bad input: named, no crash.
    bad = os.path.join(tmp, "bad.json")
    with open(bad, "w") as f:
        f.write('{"format": "sparring-policy", "version": 1, "env": ')
    p = call("rollout", "--policy", bad, expect=2)
    assert bad in p.stderr and "not valid JSON" in p.stderr, p.stderr
    p = call("train", "--env", "nosuch", "--steps", "10", "--out", os.path.join(tmp, "x"), expect=1)
    assert "unknown environment 'nosuch'" in p.stderr, p.stderr
    p = call("train", "--env", "quadratic2d", "--hidden", "64,x", "--out", os.path.join(tmp, "y"), expect=105)  # CLI11's ValidationError
    assert "--hidden" in p.stderr, p.stderr
    p = call("grid", "--vary", "history", "--out", os.path.join(tmp, "g"), expect=1)
    assert "NAME=V1,V2" in p.stderr, p.stderr
    # A small grid: every configuration x seed runs and gets a normalized score.
    grid = os.path.join(tmp, "grid")
    p = call("grid", "--env", "quadratic2d", "--algo", "ppo,ppo-cma-m", "--vary", "iteration-steps=500,1000",
             "--vary", "history=2,4", "--seeds", "2", "--steps", "2000", "--hidden", "16,16", "--update-steps", "10",
             "--out", grid)
    table = open(os.path.join(grid, "grid.md")).read()
    configs = [l for l in table.splitlines() if l.startswith("| ppo")]
    assert len(configs) == 2 + 4, table  # ppo: 2 N; ppo-cma-m: 2 N x 2 H
    assert "1.00" in table and len(rows(os.path.join(grid, "grid.csv"))) == 12, table
    # Every configuration has a score in [0, 1] for the env and as its mean, and every
    # seed's raw score is a number.
    for line in configs:
        cells = [c.strip() for c in line.strip("|").split("|")]
        env_score, mean = float(cells[1].split()[0]), float(cells[2])
        assert 0 <= env_score <= 1 and 0 <= mean <= 1, line
    for r in rows(os.path.join(grid, "grid.csv")):
        assert r["score"] not in ("", "nan", "-nan"), r
        float(r["score"])
    # One curve per configuration, median over its seeds.
    seeds = sorted(glob.glob(os.path.join(grid, "quadratic2d", "*", "seed-*")))
    p = call("plot", "--group", *seeds, "--out", png)
    assert "(6 curves from 12 runs)" in p.stdout, p.stdout
    # Every trainer parameter that grid may sweep is one the CLI knows (one declaration each).
    g2 = os.path.join(tmp, "grid-critic")
    call("grid", "--env", "quadratic2d", "--algo", "ppo", "--vary", "critic-loss=l1,l2", "--seeds", "1",
         "--steps", "500", "--iteration-steps", "250", "--hidden", "8", "--out", g2)
    swept = sorted(json.load(open(c))["critic_loss"] for c in glob.glob(os.path.join(g2, "quadratic2d", "*", "seed-1", "config.json")))
    assert swept == ["l1", "l2"], swept
    p = call("grid", "--vary", "seed=1,2", "--out", os.path.join(tmp, "g3"), expect=1)
    assert "not a grid axis" in p.stderr, p.stderr
    # Gaits: an unknown character is named with the ones that exist; a run too short to
    # find a cycle says so, exits non-zero and still writes what it found.
    p = call("gait", "--character", "dragon", "--seconds", "2", "--out", os.path.join(tmp, "dragon"), expect=1)
    assert "unknown character 'dragon'" in p.stderr and "mech, orc, wolf" in p.stderr, p.stderr
    p = call("gait", "--character", "hopper", "--seconds", "2", "--out", os.path.join(tmp, "hopper"), expect=1)
    assert "hopper" in p.stderr and "no end effectors" in p.stderr, p.stderr
    short = os.path.join(tmp, "gait")
    p = call("gait", "--character", "mech", "--seconds", "1", "--settle-seconds", "0.5", "--trajectories", "6",
             "--horizon", "4", "--out", short, expect=1)
    assert "no gait cycle was found within 1 s" in p.stderr, p.stderr
    assert "gait mech: cycle NOT FOUND" in p.stdout, p.stdout
    g = rows(os.path.join(short, "gait.csv"))
    assert len(g) == 30 and {"time_s", "speed_mps", "falls", "cost"} <= set(g[0]), g[:1]
    assert abs(float(g[-1]["time_s"]) - 1.0) < 1e-6
    summary = json.load(open(os.path.join(short, "summary.json")))
    assert summary["cycle_found"] is False and summary["character"] == "mech", summary
    assert not os.path.exists(os.path.join(short, "cycle.json"))
    call("gait", "--help")
    # Imitation (self-imitation locomotion, part 2): train on the mech's cycle, roll the
    # policy out for 2 s from a given frame; a reference that does not fit is refused
    # before anything is written.
    cycle = os.path.join(os.path.dirname(os.path.abspath(__file__)), "data", "mech-cycle.json")
    imit = os.path.join(tmp, "imitate")
    call("train", "--env", "imitate", "--character", "mech", "--reference", cycle, "--preset", "sil", "--steps", "400",
         "--iteration-steps", "200", "--hidden", "16,16", "--eval-every", "1", "--eval-episodes", "2", "--out", imit)
    prog = rows(os.path.join(imit, "progress.csv"))
    assert len(prog) == 2 and 0 < float(prog[-1]["eval_reward_per_step"]) <= 1, prog
    config = json.load(open(os.path.join(imit, "config.json")))
    assert config["termination"] == "curriculum" and config["character"] == "mech" and config["preset"] == "sil", config
    policy = json.load(open(os.path.join(imit, "policy.json")))
    assert "observation_normalizer" not in policy, "the sil preset reads raw observations"
    assert policy["env_options"]["reference"] == cycle, policy["env_options"]
    ep = os.path.join(tmp, "walk.csv")
    call("rollout", "--policy", os.path.join(imit, "policy.json"), "--seconds", "2", "--start-frame", "3", "--out", ep)
    walk = rows(ep)
    assert {"time_s", "speed_mps", "fallen", "frame"} <= set(walk[0]), walk[:1]
    # Each row holds the state after its step: the reference has moved on to frame 4.
    assert walk[0]["frame"] == "4" and abs(float(walk[0]["time_s"]) - 1 / 30) < 1e-6 and 1 <= len(walk) <= 60, walk[0]
    assert len(walk) == 60 or (walk[-1]["terminated"] == "1" and walk[-1]["fallen"] == "1"), walk[-1]
    # A file that does not fit exits 2, as every bad file does; a missing option 1.
    p = call("train", "--env", "imitate", "--character", "orc", "--reference", cycle, "--steps", "10",
             "--out", os.path.join(tmp, "i2"), expect=2)
    assert cycle in p.stderr and "'mech'" in p.stderr, p.stderr
    assert not os.path.exists(os.path.join(tmp, "i2"))
    p = call("train", "--env", "imitate", "--character", "mech", "--reference", os.path.join(tmp, "none.json"),
             "--steps", "10", "--out", os.path.join(tmp, "i3"), expect=2)
    assert "none.json" in p.stderr and "cannot open" in p.stderr, p.stderr
    p = call("train", "--env", "imitate", "--character", "mech", "--steps", "10", "--out", os.path.join(tmp, "i4"), expect=1)
    assert "--reference" in p.stderr, p.stderr
    p = subprocess.run([lab, "train", "--env", "imitate", "--termination", "sometimes", "--out", os.path.join(tmp, "i5")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "curriculum, curriculum:FROM:TO, none or constant:X" in p.stderr, p.stderr
    # Random pushes: a rollout under pushes is another episode than without; bad ranges
    # and pushes on an env without them are refused.
    pushed = os.path.join(tmp, "pushed.csv")
    call("rollout", "--policy", os.path.join(imit, "policy.json"), "--seconds", "2", "--start-frame", "3",
         "--pushes", "2500:2500:5:5", "--out", pushed)
    assert [r["com_y"] for r in rows(pushed)] != [r["com_y"] for r in walk], "the pushes changed nothing"
    p = subprocess.run([lab, "train", "--env", "imitate", "--pushes", "500:200:60:150", "--out", os.path.join(tmp, "i6")],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "FMIN <= FMAX" in p.stderr, p.stderr
    p = call("train", "--env", "hopper", "--pushes", "on", "--steps", "10", "--out", os.path.join(tmp, "i7"), expect=1)
    assert "pushes are for env 'imitate'" in p.stderr, p.stderr
    # progress.csv tells how episodes ended, and the imitate evaluation's 20-s episodes and falls.
    assert {"mean_length", "ended_by_fall", "ended_by_low_reward", "ended_by_time_limit", "eval_length",
            "eval_falls"} <= set(prog[-1]), prog[-1]
    ends = sum(float(prog[-1][k]) for k in ("ended_by_fall", "ended_by_low_reward", "ended_by_time_limit"))
    assert abs(ends - 1) < 0.01 or prog[-1]["episodes"] == "0", prog[-1]
    assert 0 < float(prog[-1]["eval_length"]) <= 600 and 0 <= int(prog[-1]["eval_falls"]) <= 2, prog[-1]
    # The recipe's options: residual actions and the heading observation reach the policy
    # file, so a rollout rebuilds the same env; options of the imitate env elsewhere fail.
    resid = os.path.join(tmp, "residual")
    call("train", "--env", "imitate", "--character", "mech", "--reference", cycle, "--preset", "sil", "--steps", "200",
         "--iteration-steps", "200", "--hidden", "8,8", "--eval-episodes", "1", "--actions", "residual", "--observation",
         "heading", "--task-speed", "reference", "--policy-std", "fixed", "--init-std", "0.1", "--max-steps", "300",
         "--max-steps-start", "15", "--max-steps-iterations", "10", "--anneal-iterations", "5000", "--out", resid)
    options = json.load(open(os.path.join(resid, "policy.json")))["env_options"]
    assert options["actions"] == "residual" and options["observation"] == "heading" and options["task_speed"] == "reference", options
    first = rows(os.path.join(resid, "progress.csv"))[0]
    assert float(first["policy_std"]) == 0.1 and float(first["mean_length"]) <= 15, first
    call("rollout", "--policy", os.path.join(resid, "policy.json"), "--seconds", "1", "--out", os.path.join(tmp, "r.csv"))
    p = call("train", "--env", "pendulum", "--observation", "heading", "--steps", "10", "--out", os.path.join(tmp, "i8"), expect=1)
    assert "options of env 'imitate'" in p.stderr, p.stderr
    # The cycle report: closure and the reference's own controls replayed.
    p = call("cycle", "--character", "mech", "--reference", cycle, "--starts", "2", "--seconds", "2")
    assert "closing jump" in p.stdout and "its controls from frame  0" in p.stdout, p.stdout
    # self-imitate: an unknown character before anything is written; a gait budget too
    # short for a cycle is named; with a cycle in place the run trains, evaluates and
    # writes evaluation.json, and a finished run continues with --resume.
    p = call("self-imitate", "--character", "dragon", "--out", os.path.join(tmp, "si0"), expect=1)
    assert "unknown character 'dragon'" in p.stderr and not os.path.exists(os.path.join(tmp, "si0")), p.stderr
    p = call("self-imitate", "--character", "mech", "--gait-seconds", "1", "--out", os.path.join(tmp, "si1"), expect=1)
    assert "found no cycle within its budget" in p.stderr, p.stderr
    si = os.path.join(tmp, "si2")
    os.makedirs(os.path.join(si, "gait"))
    shutil.copy(cycle, os.path.join(si, "gait", "cycle.json"))
    p = call("self-imitate", "--character", "mech", "--resume", "--steps", "4096", "--episodes", "2", "--set", "hidden=8,8",
             "--out", si)
    ev = json.load(open(os.path.join(si, "evaluation.json")))
    for key in ("character", "episodes", "walked", "mean_speed_mps", "reference_speed_mps", "pushed_episodes", "pushed_walked",
                "wall_seconds"):
        assert key in ev, (key, ev)
    assert ev["episodes"] == 2 and 0 <= ev["walked"] <= 2 and ev["pushed_episodes"] == 2, ev
    assert 0.5 < ev["reference_speed_mps"] < 1.5 and "train" in ev["wall_seconds"], ev
    assert "walked" in p.stdout and "1/3 gait: " in p.stdout, p.stdout
    p = call("self-imitate", "--character", "mech", "--out", si, expect=1)
    assert "--resume" in p.stderr, p.stderr
    # walk: the same test on the trained policy, its figures naming the episodes' length
    # (an episode that falls is shorter; the 8 x 8 policy falls within 6 s).
    figures = os.path.join(tmp, "walk.json")
    p = call("walk", "--policy", os.path.join(si, "train", "policy.json"), "--episodes", "2", "--seconds", "6", "--json", figures)
    walked = json.load(open(figures))
    assert walked["episodes"] == 2 == walked["pushed_episodes"] and walked["episode_seconds"] == 6, walked
    assert "walked" in p.stdout and "under pushes" in p.stdout, p.stdout
    # Landscapes: the pendulum gain sweep's optimum, a slice of a trained policy's
    # weights, the Hessian of a trajectory, and clear errors.
    ls = os.path.join(tmp, "landscape")
    call("landscape", "--env", "pendulum", "--policy", "linear", "--grid", "41", "--episodes", "4", "--out", ls)
    summary = json.load(open(os.path.join(ls, "summary.json")))
    assert summary["kind"] == "pendulum-gain" and summary["task"] == "thesis" and -1 <= summary["optimum"] <= 1, summary
    curve = rows(os.path.join(ls, "curve.csv"))
    assert len(curve) == 41 and abs(min(float(r["cost"]) for r in curve) - summary["optimum_cost"]) < 1e-6 * summary["optimum_cost"], curve[:2]
    assert os.path.getsize(os.path.join(ls, "curve.png")) > 1000
    ls2 = os.path.join(tmp, "landscape-policy")
    call("landscape", "--policy", os.path.join(run, "policy.json"), "--grid", "5", "--episodes", "2", "--no-plot", "--out", ls2)
    summary = json.load(open(os.path.join(ls2, "summary.json")))
    assert summary["env"] == "quadratic2d" and summary["kind"] == "policy" and summary["slice"]["grid"] == 5, summary
    assert len(rows(os.path.join(ls2, "landscape.csv"))) == 25
    ls3 = os.path.join(tmp, "landscape-hessian")
    call("landscape", "--env", "pendulum", "--horizon", "12", "--grid", "9", "--hessian", "--out", ls3)
    summary = json.load(open(os.path.join(ls3, "summary.json")))
    assert summary["hessian"]["coordinates"] == 12 and summary["hessian"]["diagonal_share"] > 0.9, summary
    assert all(os.path.getsize(os.path.join(ls3, f)) > 1000 for f in ("contour.png", "surface.png", "hessian.png"))
    p = call("landscape", "--env", "walker2d", "--horizon", "400", "--hessian", "--no-slice", "--out", ls3, expect=1)
    assert "--hessian-coords" in p.stderr, p.stderr
    p = call("landscape", "--env", "pendulum", "--policy", os.path.join(tmp, "none.json"), "--out", ls3, expect=2)
    assert "none.json" in p.stderr, p.stderr
    p = call("landscape", "--env", "hopper", "--policy", os.path.join(run, "policy.json"), "--out", ls3, expect=1)
    assert "quadratic2d" in p.stderr, p.stderr
    p = subprocess.run([lab, "landscape", "--env", "hopper", "--actions", "force", "--out", ls3], capture_output=True, text=True, timeout=60)
    assert p.returncode != 0 and "force" in p.stderr, p.stderr
    # Exploration for LLCs: contact-based data at the paper's 10 Hz, the naive baseline,
    # and what it cannot explore, named before any work.
    data = os.path.join(tmp, "data", "hopper-contact.bin")
    p = call("explore", "--env", "hopper", "--method", "contact", "--states", "300", "--threads", "2", "--out", data)
    assert "300 tuples (60 episodes of 5 steps, an action every 12 env steps = 0.096 s)" in p.stdout, p.stdout
    with open(data, "rb") as f:
        assert f.readline() == b"sparring-exploration 1\n"
        header = json.loads(f.readline())
    assert header["env"] == "hopper" and header["tuples"] == 300 and len(header["observation_names"]) == header["observations"], header
    assert os.path.getsize(data) > 300 * 8 * (2 * header["observations"] + header["actions"])
    p = call("explore", "--env", "hopper", "--method", "naive", "--states", "150", "--action-repeat", "4",
             "--out", os.path.join(tmp, "naive.bin"))
    assert "2 episodes of 100 steps, an action every 4 env steps = 0.032 s" in p.stdout, p.stdout
    p = call("explore", "--env", "pendulum", "--states", "10", "--out", os.path.join(tmp, "p.bin"), expect=1)
    assert "ODE locomotion envs" in p.stderr and not os.path.exists(os.path.join(tmp, "p.bin")), p.stderr
    p = call("explore", "--env", "hopper", "--method", "lucky", "--out", os.path.join(tmp, "x.bin"), expect=105)
    # An LLC from that data: progress, checkpoint, resume; an env acting through it; and
    # data of another layout refused before any work.
    llc = os.path.join(tmp, "llc-h2")
    p = call("llc", "--data", data, "--horizon", "2", "--steps", "300", "--eval-every", "200", "--eval-pairs", "20",
             "--hidden", "16", "--rl-iterations", "0", "--out", llc)
    assert "llc hopper H=2 (contact data): tracking error" in p.stdout, p.stdout
    prog = rows(os.path.join(llc, "progress.csv"))
    assert [r["step"] for r in prog] == ["200", "300"] and all(float(r["tracking_error"]) > 0 for r in prog), prog
    p = call("llc", "--data", data, "--horizon", "2", "--steps", "300", "--out", llc, expect=1)
    assert "--resume" in p.stderr, p.stderr
    p = call("llc", "--data", data, "--horizon", "2", "--steps", "500", "--eval-every", "200", "--eval-pairs", "20",
             "--hidden", "16", "--rl-iterations", "0", "--resume", "--out", llc)
    assert "resuming" in p.stderr and [r["step"] for r in rows(os.path.join(llc, "progress.csv"))] == ["200", "300", "400", "500"]
    # With the RL stage: horizons 1 and 2 in turn, each pre-trained then reinforced, and a
    # resume that adds an iteration to the last horizon.
    rl = os.path.join(tmp, "llc-rl")
    small = ["--data", data, "--horizon", "2", "--steps", "100", "--eval-every", "100", "--eval-pairs", "10", "--hidden", "16",
             "--rl-samples", "64", "--rl-updates", "4", "--batch", "32", "--out", rl]
    p = call("llc", *small, "--rl-iterations", "2")
    assert os.path.exists(os.path.join(rl, "llc-h1.json")) and "H=2 (contact data)" in p.stdout, p.stdout
    assert json.load(open(os.path.join(rl, "llc-h1.json")))["horizon"] == 1
    prog = [(r["horizon"], r["phase"], r["step"]) for r in rows(os.path.join(rl, "progress.csv"))]
    assert prog == [("1", "pretrain", "100"), ("1", "rl", "1"), ("1", "rl", "2"), ("2", "pretrain", "100"), ("2", "rl", "1"), ("2", "rl", "2")], prog
    p = call("llc", *small, "--rl-iterations", "3", "--resume")
    prog = [(r["horizon"], r["phase"], r["step"]) for r in rows(os.path.join(rl, "progress.csv"))]
    assert "resuming" in p.stderr and prog[6:] == [("2", "rl", "3")], (p.stderr, prog)
    p = call("llc", *small, "--rl-iterations", "0", "--resume", expect=1)
    assert "same --horizon and --rl-iterations" in p.stderr, p.stderr
    via = os.path.join(tmp, "via-llc")
    call("train", "--env", "hopper", "--llc", os.path.join(llc, "llc.json"), "--task", "walk", "--steps", "200",
         "--iteration-steps", "100", "--out", via)
    assert json.load(open(os.path.join(via, "policy.json")))["env_options"]["llc"].endswith("llc.json")
    call("rollout", "--policy", os.path.join(via, "policy.json"), "--out", os.path.join(tmp, "via.csv"))
    p = call("train", "--env", "walker2d", "--llc", os.path.join(llc, "llc.json"), "--steps", "100", "--out", os.path.join(tmp, "w"), expect=1)
    assert "is an LLC of 'hopper', not of 'walker2d'" in p.stderr, p.stderr
    with open(data, "rb") as f:
        magic, header, body = f.readline(), f.readline(), f.read()
    foreign = os.path.join(tmp, "foreign.bin")
    with open(foreign, "wb") as f:
        f.write(magic + header.replace(b'"root_z"', b'"root_height"') + body)
    p = call("llc", "--data", foreign, "--out", os.path.join(tmp, "llc-foreign"), expect=2)
    assert "observation layout" in p.stderr and not os.path.exists(os.path.join(tmp, "llc-foreign")), p.stderr
    p = call("llc", "--env", "walker2d", "--data", data, "--out", os.path.join(tmp, "llc-w"), expect=1)
    assert "explores 'hopper', not 'walker2d'" in p.stderr, p.stderr
    # High-level control: offline sep-CMA-ES on raw actions and through the LLC.
    for extra, name in (([], "raw"), (["--llc", os.path.join(llc, "llc.json")], "llc")):
        hlc = os.path.join(tmp, "hlc-" + name)
        p = call("hlc", "--method", "cmaes", "--env", "hopper", "--task", "walk", *extra, "--iterations", "3",
                 "--population", "6", "--seconds", "1", "--out", hlc)
        result = json.load(open(os.path.join(hlc, "result.json")))
        assert result["format"] == "sparring-hlc-result" and f"return {result['return']:.4f}" in p.stdout, (result, p.stdout)
        assert len(result["trajectory"]) == result["episode_steps"] <= result["steps"] == 10, result
        assert len(rows(os.path.join(hlc, "progress.csv"))) == 3
        # Online random shooting: one progress row per executed step, the same result file.
        shoot = os.path.join(tmp, "shoot-" + name)
        p = call("hlc", "--method", "shooting", "--env", "hopper", "--task", "walk", *extra, "--rollouts", "6",
                 "--horizon-seconds", "0.3", "--seconds", "0.5", "--out", shoot)
        result = json.load(open(os.path.join(shoot, "result.json")))
        assert result["method"] == "shooting" and f"return {result['return']:.4f}" in p.stdout, (result, p.stdout)
        progress = rows(os.path.join(shoot, "progress.csv"))
        assert len(progress) == len(result["trajectory"]) == result["episode_steps"] <= 5, (progress, result)
        assert abs(float(progress[-1]["return"]) - result["return"]) < 1e-4, (progress[-1], result["return"])
    # The results table script: it runs what is missing and prints the table.
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "scripts", "llc_table.py")
    table = subprocess.run([sys.executable, script, "--lab", lab, "--runs", os.path.join(tmp, "table"), "--envs", "hopper",
                            "--tasks", "walk", "--seeds", "1,2", "--llc", "h2=" + os.path.join(llc, "llc.json"),
                            "--iterations", "2", "--population", "4", "--rollouts", "4", "--horizon-seconds", "0.2",
                            "--seconds", "0.3", "--threads", "1"], capture_output=True, text=True, timeout=600)
    assert table.returncode == 0, table.stderr
    lines = [line for line in table.stdout.splitlines() if line.startswith("| hopper | walk |")]
    assert len(lines) == 2 and all(line.count("(") == 2 for line in lines), table.stdout
    assert len(os.listdir(os.path.join(tmp, "table"))) == 8, os.listdir(os.path.join(tmp, "table"))
    # Its PPO column: trained in each action space, then rolled out over the same episode.
    table = subprocess.run([sys.executable, script, "--lab", lab, "--runs", os.path.join(tmp, "ppo"), "--envs", "hopper",
                            "--tasks", "walk", "--seeds", "1", "--hlcs", "ppo", "--ppo-steps", "500", "--seconds", "0.5",
                            "--llc", "h2=" + os.path.join(llc, "llc.json")], capture_output=True, text=True, timeout=600)
    assert table.returncode == 0, table.stderr
    lines = [line for line in table.stdout.splitlines() if line.startswith("| hopper | walk |")]
    assert len(lines) == 1 and lines[0].count("(") == 2, table.stdout
    for column in ("raw", "h2"):
        result = json.load(open(os.path.join(tmp, "ppo", f"ppo-hopper-walk-{column}-1", "result.json")))
        assert result["ppo_steps"] == 500 and 0 < result["episode_steps"] <= 6, result
    p = call("hlc", "--method", "shooting", "--env", "hopper", "--actions", "torque", "--rollouts", "4",
             "--horizon-seconds", "0.2", "--seconds", "0.3", "--out", os.path.join(tmp, "torque"))
    assert "raw torques" in p.stdout and json.load(open(os.path.join(tmp, "torque", "result.json")))["actions"] == "torque"
    p = call("hlc", "--env", "hopper", "--actions", "torque", "--llc", os.path.join(llc, "llc.json"), "--out", os.path.join(tmp, "t2"), expect=1)
    assert "an LLC's actions are its own" in p.stderr, p.stderr
    p = call("hlc", "--env", "pendulum", "--iterations", "1", "--out", os.path.join(tmp, "hlc-p"), expect=1)
    assert "ODE locomotion envs" in p.stderr, p.stderr
    # An env option for the LLC's 10 Hz control: 1000 steps of 0.008 s become 83 of 0.096 s.
    rep = os.path.join(tmp, "repeat")
    call("train", "--env", "hopper", "--action-repeat", "12", "--steps", "300", "--iteration-steps", "100", "--out", rep)
    assert json.load(open(os.path.join(rep, "config.json")))["action_repeat"] == 12
    assert json.load(open(os.path.join(rep, "policy.json")))["env_options"]["action_repeat"] == 12
    p = call("train", "--env", "pendulum", "--action-repeat", "3", "--steps", "300", "--out", os.path.join(tmp, "pr"), expect=1)
    assert "action repeat is for the ODE locomotion envs" in p.stderr, p.stderr
    call("--help")
    print("sparring-lab: train, resume, rollout, plot, gait, imitate, landscape, explore, llc, hlc and errors OK")
finally:
    shutil.rmtree(tmp, ignore_errors=True)
