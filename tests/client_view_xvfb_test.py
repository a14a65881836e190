#!/usr/bin/env python3
"""The gait viewer as a person would use it: under Xvfb, `sparring --view cycle.json`
draws the creature on the ground (the screenshot is not blank), --strip writes six
snapshots side by side, and a broken or
foreign file is refused with exit code 2 and a message naming it. With the lab binary,
`sparring --view policy.json` plays a (briefly) trained imitation policy the same way,
and `sparring --view result.json` replays a (tiny) `sparring-lab hlc` episode.
Usage: client_view_xvfb_test.py SPARRING_BINARY CYCLE_JSON [SPARRING_LAB_BINARY]"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from screen_tools import VirtualDisplay, colour_counts, decode_png_rgb  # noqa: E402

DISPLAY = None  # the script's one VirtualDisplay, set in main()


def run(binary, tmp, *args):
    cmd = [binary, "--width", "960", "--height", "540", "--no-save", *args]
    return subprocess.run(cmd, env=DISPLAY.env(XDG_CONFIG_HOME=tmp), capture_output=True, text=True, timeout=300)


def check_creature_drawn(shot, min_share=0.01):
    width, height, rows = decode_png_rgb(shot)
    assert (width, height) == (960, 540), (width, height)
    counts = colour_counts(rows)
    reddish = sum(n for c, n in counts.items() if c[0] > c[1] + 40 and c[0] > c[2] + 40)
    total = sum(counts.values())
    print(f"{os.path.basename(shot)}: {len(counts)} colours, {reddish / total:.1%} of it the creature")
    assert len(counts) >= 30, "the screenshot is nearly uniform: nothing was drawn"
    assert reddish / total > min_share, "no creature in the picture"


def check_policy_view(binary, lab, cycle, tmp):
    run_dir = os.path.join(tmp, "run")
    r = subprocess.run([lab, "train", "--env", "imitate", "--character", "mech", "--reference", cycle,
                        "--steps", "400", "--iteration-steps", "200", "--eval-every", "1", "--eval-episodes", "1",
                        "--out", run_dir], capture_output=True, text=True, timeout=300,
                       env=dict(os.environ, ASAN_OPTIONS="detect_leaks=0"))
    assert r.returncode == 0, f"training the policy failed: {r.stderr}"
    policy = os.path.join(run_dir, "policy.json")
    shot = os.path.join(tmp, "policy.png")
    r = run(binary, tmp, "--view", policy, "--frames", "45", "--frame-time", "0.0333", "--screenshot", shot)
    assert r.returncode == 0, f"the policy viewer exited with {r.returncode}: {r.stderr}"
    check_creature_drawn(shot)
    r = run(binary, tmp, "--view", policy, "--strip", os.path.join(tmp, "no.png"))
    assert r.returncode == 2 and "policy file" in r.stderr, (r.returncode, r.stderr)
    print("policy --strip:", r.stderr.strip())


def check_hlc_view(binary, lab, tmp):
    out = os.path.join(tmp, "hlc")
    r = subprocess.run([lab, "hlc", "--method", "shooting", "--env", "hopper", "--task", "walk", "--rollouts", "8",
                        "--horizon-seconds", "0.3", "--seconds", "1", "--out", out], capture_output=True, text=True,
                       timeout=300, env=dict(os.environ, ASAN_OPTIONS="detect_leaks=0"))
    assert r.returncode == 0, f"hlc failed: {r.stderr}"
    result = os.path.join(out, "result.json")
    shot = os.path.join(tmp, "hlc.png")
    r = run(binary, tmp, "--view", result, "--frames", "45", "--frame-time", "0.0333", "--screenshot", shot)
    assert r.returncode == 0, f"the result viewer exited with {r.returncode}: {r.stderr}"
    check_creature_drawn(shot, min_share=0.003)  # the hopper is thinner than the mech
    doc = json.load(open(result))
    doc["trajectory"][2] = doc["trajectory"][2][:-1]
    broken = os.path.join(tmp, "broken-result.json")
    with open(broken, "w") as f:
        json.dump(doc, f)
    r = run(binary, tmp, "--view", broken, "--frames", "2")
    assert r.returncode == 2 and "broken-result.json" in r.stderr and "takes 3" in r.stderr, (r.returncode, r.stderr)
    print("broken result:", r.stderr.strip())


def main():
    binary, cycle = sys.argv[1], sys.argv[2]
    lab = sys.argv[3] if len(sys.argv) > 3 else None
    global DISPLAY
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as DISPLAY:
        shot = os.path.join(tmp, "view.png")
        r = run(binary, tmp, "--view", cycle, "--frames", "30", "--frame-time", "0.0333", "--screenshot", shot)
        assert r.returncode == 0, f"the viewer exited with {r.returncode}: {r.stderr}"
        check_creature_drawn(shot)

        strip = os.path.join(tmp, "strip.png")
        r = run(binary, tmp, "--view", cycle, "--strip", strip)
        assert r.returncode == 0, f"--strip exited with {r.returncode}: {r.stderr}"
        width, height, _ = decode_png_rgb(strip)
        assert (width, height) == (6 * 320, 540), (width, height)

        broken = os.path.join(tmp, "broken.json")
        with open(cycle) as f:
            doc = json.load(f)
        doc["frames"][1]["bones"] = doc["frames"][1]["bones"][:-1]
        with open(broken, "w") as f:
            json.dump(doc, f)
        r = run(binary, tmp, "--view", broken, "--frames", "2")
        assert r.returncode == 2, f"a broken cycle file gave exit code {r.returncode}"
        assert "broken.json" in r.stderr and "frames[1].bones" in r.stderr, r.stderr
        print("broken file:", r.stderr.strip())
        doc = json.load(open(cycle))
        doc["character"] = "wolf"
        with open(broken, "w") as f:
            json.dump(doc, f)
        r = run(binary, tmp, "--view", broken, "--frames", "2")
        assert r.returncode == 2 and "but 'wolf' has" in r.stderr, (r.returncode, r.stderr)
        print("foreign file:", r.stderr.strip())
        if lab:
            check_policy_view(binary, lab, cycle, tmp)
            check_hlc_view(binary, lab, tmp)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
