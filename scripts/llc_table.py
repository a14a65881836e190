#!/usr/bin/env python3
"""The LLC paper's results table, measured with sparring-lab: rows env x task, columns
raw actions (the env's target angles; --torque adds joint torques) and each given LLC, for each high-level controller (offline sep-CMA-ES,
online random shooting, PPO). PPO trains with the paper's settings (n_steps 500, lr 1e-4, 20 minibatches, 25 epochs,
clip 0.2; no entropy bonus here) for --ppo-steps, then its policy's mean action runs the same episode as the
other controllers (rollout from the env's reset(1), 4 s, standup 5 s), whose return fills the cell. Runs what is missing (a run is DIR/HLC-ENV-TASK-ACTIONS-SEED,
skipped when its result.json exists, so an interrupted table continues), then prints
a markdown table of the seeds' returns and their median, and the falls.

  scripts/llc_table.py --lab build/bin/sparring-lab --runs runs/table \\
      --envs hopper,walker2d --tasks walk,run,balance,standup --seeds 1,2,3 \\
      --llc naive=runs/llc-{env}-naive/llc.json --llc contact=runs/llc-{env}-contact/llc.json

--collect-only prints the table from the runs there without running anything."""
import argparse
import csv
import json
import os
import statistics
import subprocess
import sys


def run_name(hlc, env, task, actions, seed):
    return f"{hlc}-{env}-{task}-{actions}-{seed}"


def episode_seconds(args, task):
    return args.seconds if args.seconds else 5.0 if task == "standup" else 4.0


def run_ppo(args, env, task, llc, seed, out):
    """Trains PPO in the column's action space, rolls its policy out over the table's episode, and
    writes out/result.json as the other controllers do (with "fell" from the episode's end)."""
    train = [args.lab, "train", "--env", env, "--task", task, "--seed", str(seed), "--steps", str(args.ppo_steps),
             "--iteration-steps", "500", "--lr", "1e-4", "--minibatch", "25", "--epochs", "25", "--clip", "0.2",
             "--eval-every", "100000", "--snapshot-every", "100000", "--out", out]
    train += ["--llc", llc] if llc else ["--action-repeat", "12"]
    r = subprocess.run(train, capture_output=True, text=True)
    return r if r.returncode != 0 else score_ppo(args, env, task, llc, seed, out)


def score_ppo(args, env, task, llc, seed, out):
    """Rolls the trained policy in out/ over the table's episode into out/result.json."""
    r = subprocess.run([args.lab, "rollout", "--policy", os.path.join(out, "policy.json"), "--seed", "1",
                        "--seconds", str(episode_seconds(args, task)), "--out", os.path.join(out, "rollout.csv")],
                       capture_output=True, text=True)
    if r.returncode != 0:
        return r
    with open(os.path.join(out, "rollout.csv")) as f:
        rows = list(csv.DictReader(f))
    fallen = bool(rows) and rows[-1]["terminated"] == "1"
    result = {"format": "sparring-llc-table-ppo", "method": "ppo", "env": env, "task": task, "llc": llc or "",
              "seed": seed, "ppo_steps": args.ppo_steps, "return": sum(float(row["reward"]) for row in rows),
              "episode_steps": len(rows), "fell": fallen}
    with open(os.path.join(out, "result.json.tmp"), "w") as f:
        json.dump(result, f)
    os.replace(os.path.join(out, "result.json.tmp"), os.path.join(out, "result.json"))
    return r


def fell(result):
    """Whether a fall ended the run's episode: PPO's result says so, an hlc result by ending early."""
    return result["fell"] if "fell" in result else result["episode_steps"] < result["steps"]


def hlc_command(args, hlc, env, task, llc, seed, out, torque=False):
    cmd = [args.lab, "hlc", "--method", hlc, "--env", env, "--task", task, "--seed", str(seed),
           "--threads", str(args.threads), "--out", out]
    if llc:
        cmd += ["--llc", llc]
    if torque:
        cmd += ["--actions", "torque"]
    if args.seconds:
        cmd += ["--seconds", str(args.seconds)]
    if hlc == "cmaes":
        cmd += ["--population", str(args.population), "--iterations", str(args.iterations)]
    else:
        cmd += ["--rollouts", str(args.rollouts), "--horizon-seconds", str(args.horizon_seconds)]
    return cmd


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--lab", default="build/bin/sparring-lab", help="the sparring-lab binary")
    p.add_argument("--runs", required=True, help="directory of the runs")
    p.add_argument("--envs", default="hopper,walker2d")
    p.add_argument("--tasks", default="walk,run,balance,standup")
    p.add_argument("--hlcs", default="cmaes,shooting")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--llc", action="append", default=[], metavar="NAME=TEMPLATE",
                   help="a column acting through an LLC file; {env} in the path is replaced by the env")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--population", type=int, default=32, help="cmaes population (the paper's 32)")
    p.add_argument("--iterations", type=int, default=200, help="cmaes iterations (the paper's 200)")
    p.add_argument("--rollouts", type=int, default=250, help="shooting rollouts (the paper's 250)")
    p.add_argument("--horizon-seconds", type=float, default=5, help="shooting horizon (the paper's 5 s)")
    p.add_argument("--ppo-steps", type=int, default=1000000, help="ppo: training steps (the paper's 1M)")
    p.add_argument("--seconds", type=float, default=0, help="episode length (default: the paper's 4 s, standup 5 s)")
    p.add_argument("--torque", action="store_true",
                   help="add a column of raw joint torques (the paper's raw actions; raw is the env's target angles)")
    p.add_argument("--collect-only", action="store_true", help="print the table of the runs there; run nothing")
    args = p.parse_args()
    columns = [("raw", None)] + ([("torque", None)] if args.torque else [])
    for spec in args.llc:
        name, sep, template = spec.partition("=")
        if not sep or not name or not template or name in ("raw", "torque") or "-" in name:
            p.error(f"--llc {spec!r}: expected NAME=PATH with {{env}} in the path (NAME without '-', not 'raw')")
        columns.append((name, template))
    envs, tasks, hlcs = args.envs.split(","), args.tasks.split(","), args.hlcs.split(",")
    seeds = [int(s) for s in args.seeds.split(",")]
    for hlc in hlcs:
        if hlc not in ("cmaes", "shooting", "ppo"):
            p.error(f"--hlcs: unknown high-level controller {hlc!r} (cmaes, shooting, ppo)")
    os.makedirs(args.runs, exist_ok=True)

    results = {}
    total = len(hlcs) * len(envs) * len(tasks) * len(columns) * len(seeds)
    done = 0
    for hlc in hlcs:
        for env in envs:
            for task in tasks:
                for name, template in columns:
                    llc = template.replace("{env}", env) if template else None
                    for seed in seeds:
                        done += 1
                        if hlc == "ppo" and name == "torque":
                            continue  # train acts on the env's actions or an LLC's, not torques
                        out = os.path.join(args.runs, run_name(hlc, env, task, name, seed))
                        result = os.path.join(out, "result.json")
                        if not os.path.exists(result) and not args.collect_only:
                            if llc and not os.path.exists(llc):
                                sys.exit(f"llc_table: {llc} (column {name}, env {env}) does not exist")
                            print(f"[{done}/{total}] {os.path.basename(out)}", file=sys.stderr, flush=True)
                            if hlc == "ppo":
                                r = run_ppo(args, env, task, llc, seed, out)
                            else:
                                r = subprocess.run(hlc_command(args, hlc, env, task, llc, seed, out, name == "torque"),
                                                   capture_output=True, text=True)
                            if r.returncode != 0:
                                sys.exit(f"llc_table: {os.path.basename(out)} failed ({r.returncode}): {r.stderr.strip()[-500:]}")
                        if os.path.exists(result):
                            with open(result) as f:
                                results[(hlc, env, task, name, seed)] = json.load(f)

    for hlc in hlcs:
        print(f"\n**{hlc}** (returns of seeds {args.seeds}, median in brackets; * a fall ended the episode)\n")
        print("| env | task | " + " | ".join(name for name, _ in columns) + " | best |")
        print("| --- | --- | " + " | ".join("---" for _ in columns) + " | --- |")
        for env in envs:
            for task in tasks:
                cells, medians = [], {}
                for name, _ in columns:
                    rs = [results.get((hlc, env, task, name, s)) for s in seeds]
                    got = [r for r in rs if r]
                    if not got:
                        cells.append("-")
                        continue
                    text = " ".join(f"{r['return']:.3f}" + ("*" if fell(r) else "") for r in got)
                    medians[name] = statistics.median(r["return"] for r in got)
                    cells.append(f"{text} ({medians[name]:.3f})")
                best = max(medians, key=medians.get) if medians else "-"
                print(f"| {env} | {task} | " + " | ".join(cells) + f" | {best} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
