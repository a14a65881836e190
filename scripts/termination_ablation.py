#!/usr/bin/env python3
"""The termination ablation of self-imitation at the pipeline's final settings: for each
character's cycle, each termination variant and each seed, `sparring-lab self-imitate`
trains on that cycle with only the termination changed, then walks 20-s episodes with
and without pushes. Prints the table (walked, pushed walked, speed and reward per step,
medians over seeds) and draws it with gnuplot.

  scripts/termination_ablation.py --lab build/bin/sparring-lab --out runs/ablation \\
      --cycle mech=runs/mech/gait/cycle.json --cycle orc=runs/orc/gait/cycle.json \\
      --variants curriculum,none,constant:0.5 --seeds 1,2,3 [--steps N] [--png docs/termination-ablation.png]

Finished runs are reused (each run directory is resumable)."""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys


def run(lab, character, cycle, variant, seed, out, steps, threads):
    d = os.path.join(out, character, variant.replace(":", "-"), f"seed-{seed}")
    result = os.path.join(d, "evaluation.json")
    if not os.path.exists(result):
        os.makedirs(os.path.join(d, "gait"), exist_ok=True)
        shutil.copy(cycle, os.path.join(d, "gait", "cycle.json"))
        cmd = [lab, "self-imitate", "--character", character, "--out", d, "--resume", "--seed", str(seed),
               "--threads", str(threads), "--set", f"termination={variant}"]
        if steps:
            cmd += ["--steps", str(steps)]
        print(" ".join(cmd), flush=True)
        with open(os.path.join(d, "log.txt"), "w") as log:
            subprocess.run(cmd, check=True, stdout=log, stderr=subprocess.STDOUT)
    with open(result) as f:
        return json.load(f)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--lab", required=True)
    p.add_argument("--out", required=True)
    p.add_argument("--cycle", action="append", required=True, help="CHARACTER=cycle.json (repeatable)")
    p.add_argument("--variants", default="curriculum,none,constant:0.75,constant:0.5,constant:0.25")
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--steps", type=int, default=0, help="training steps (default: the recipe's)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--png", help="draw the table's walked columns into this PNG (gnuplot)")
    a = p.parse_args()
    cycles = [c.split("=", 1) for c in a.cycle]
    variants, seeds = a.variants.split(","), [int(s) for s in a.seeds.split(",")]
    rows = []
    for character, cycle in cycles:
        for variant in variants:
            results = [run(a.lab, character, cycle, variant, s, a.out, a.steps, a.threads) for s in seeds]
            rows.append({
                "character": character, "variant": variant, "seeds": len(results),
                "walked": [r["walked"] for r in results], "pushed_walked": [r["pushed_walked"] for r in results],
                "speed": statistics.median(r["mean_speed_mps"] for r in results),
                "reward": statistics.median(r["mean_reward_per_step"] for r in results),
                "episodes": results[0]["episodes"],
            })
    print(f"\n| character | termination | walked (per seed, of {rows[0]['episodes']}) | pushed walked | speed m/s | reward per step |")
    print("|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['character']} | {r['variant']} | {' '.join(map(str, r['walked']))} | "
              f"{' '.join(map(str, r['pushed_walked']))} | {r['speed']:.2f} | {r['reward']:.3f} |")
    with open(os.path.join(a.out, "ablation.json"), "w") as f:
        json.dump(rows, f, indent=2)
    if a.png:
        data = os.path.join(a.out, "ablation.dat")
        with open(data, "w") as f:
            for r in rows:
                f.write(f"\"{r['character']} {r['variant']}\" {statistics.median(r['walked'])} {statistics.median(r['pushed_walked'])} "
                        f"{10 * r['reward']:.3f}\n")
        script = f"""set terminal pngcairo noenhanced size 1100,500
set output '{a.png}'
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set ylabel 'episodes of {rows[0]["episodes"]} (median over seeds)'
set yrange [0:{rows[0]["episodes"] + 1}]
set xtics rotate by -30
set key outside right top
set title 'Termination variants: 20-s walks without and with pushes, and reward per step x 10'
plot '{data}' using 2:xtic(1) title 'walked', '' using 3 title 'walked under pushes', '' using 4 title 'reward per step x 10'
"""
        subprocess.run(["gnuplot"], input=script, text=True, check=True)
        print("wrote", a.png)


if __name__ == "__main__":
    sys.exit(main())
