#!/usr/bin/env python3
"""Replays as a player uses them, under Xvfb: F5 in a practice match saves a replay,
which `sparring-bench replay --verify` re-simulates bit for bit; `sparring --replay FILE`
draws it (both boxers in the picture); re-entering at a tick continues it as a practice
match from that frame and score, and that match's own replay verifies too; a broken
replay is refused with exit code 2 and a message naming the file.
Usage: client_replay_xvfb_test.py SPARRING BENCH"""
import glob
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from screen_tools import VirtualDisplay, boxer_pixels  # noqa: E402

DISPLAY = None  # the script's one VirtualDisplay, set in main()


def run(binary, tmp, *args):
    env = DISPLAY.env(XDG_CONFIG_HOME=os.path.join(tmp, "config"), XDG_DATA_HOME=os.path.join(tmp, "data"))
    cmd = [binary, "--width", "960", "--height", "540", *args]
    return subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=300)


def boxers_drawn(shot):
    """Asserts that the red and the blue boxer both show in the screenshot: their solid
    bodies and their heads, which the ring's ropes, pads and health bars are not."""
    share = boxer_pixels(shot)
    print(f"{os.path.basename(shot)}: red boxer {share['red']:.2%}, blue boxer {share['blue']:.2%}, heads {share['skin']:.2%}")
    # One boxer may stand half behind the other; the ring alone (ropes, posts, bars) gives
    # under 0.1 % of each and no skin.
    assert share["red"] > 0.001 and share["blue"] > 0.001, "both boxers' bodies should be in the picture"
    assert share["red"] + share["blue"] > 0.01, "the boxers' bodies should fill more of the picture"
    assert share["skin"] > 0.003, "the boxers' heads should be in the picture"


def verify(bench, path):
    r = subprocess.run([bench, "replay", "--verify", path], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0 and "verified: all" in r.stdout, (r.returncode, r.stdout, r.stderr)
    return r.stdout


def main():
    binary, bench = sys.argv[1], sys.argv[2]
    global DISPLAY
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as DISPLAY:
        script = os.path.join(tmp, "save.script")
        with open(script, "w") as f:
            f.write("90 key f5\n")
        r = run(binary, tmp, "--practice", "--mute", "--input-script", script, "--frames", "100", "--frame-time", "0.0333", "--no-save")
        assert r.returncode == 0 and "replay saved" in r.stderr, (r.returncode, r.stderr)
        saved = glob.glob(os.path.join(tmp, "data", "sparring", "replays", "saved-*.replay"))
        assert len(saved) == 1, saved
        print(verify(bench, saved[0]).strip())

        shot = os.path.join(tmp, "replay.png")
        r = run(binary, tmp, "--replay", saved[0], "--frames", "30", "--frame-time", "0.0333", "--screenshot", shot, "--no-save")
        assert r.returncode == 0, (r.returncode, r.stderr)
        boxers_drawn(shot)

        # Re-enter at tick 20 and save again: the new replay opens at that frame.
        os.rename(saved[0], os.path.join(tmp, "first.replay"))
        shot = os.path.join(tmp, "reentered.png")
        r = run(binary, tmp, "--replay", os.path.join(tmp, "first.replay"), "--reenter-at", "20", "--input-script", script,
                "--frames", "100", "--frame-time", "0.0333", "--screenshot", shot, "--no-save")
        assert r.returncode == 0 and "re-entering the replay at tick 20" in r.stderr and "replay saved" in r.stderr, r.stderr
        boxers_drawn(shot)
        again = glob.glob(os.path.join(tmp, "data", "sparring", "replays", "saved-*.replay"))
        assert len(again) == 1, again
        checked = verify(bench, again[0])
        print(checked.strip())
        # It opens at the sought tick with that tick's score: 20 ticks into round 1 of 60 s.
        first = verify(bench, os.path.join(tmp, "first.replay"))
        assert "opens in round 1 with 60.000 s left" in first, first
        assert "opens in round 1 with 59.333 s left" in checked, checked

        broken = os.path.join(tmp, "broken.replay")
        with open(os.path.join(tmp, "first.replay"), "rb") as f:
            data = f.read()
        with open(broken, "wb") as f:
            f.write(data[: len(data) - 100])
        r = run(binary, tmp, "--replay", broken, "--frames", "2", "--no-save")
        assert r.returncode == 2 and "broken.replay" in r.stderr and "truncated" in r.stderr, (r.returncode, r.stderr)
        print("broken:", r.stderr.strip())
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
