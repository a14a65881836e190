#!/usr/bin/env python3
"""The client as a person would use it: under Xvfb, a scripted drag that punches.
Asserts from the match report that the punch command reached the controller, and
from the screenshot that the scene is drawn (not a blank or single-colour image).
Usage: client_xvfb_test.py SPARRING_BINARY INPUT_SCRIPT"""
import array
import json
import os
import struct
import subprocess
import sys
import tempfile

from screen_tools import VirtualDisplay, colour_counts, decode_png_rgb


def wav_peak(path):
    """The loudest sample of a WAV file of 16-bit or float samples, as a share of full scale."""
    data, pos, bits, pcm = open(path, "rb").read(), 12, 0, b""
    while pos + 8 <= len(data):
        kind, size = struct.unpack("<4sI", data[pos:pos + 8])
        if kind == b"fmt ":
            bits = struct.unpack("<H", data[pos + 22:pos + 24])[0]
        elif kind == b"data":
            pcm = data[pos + 8:pos + 8 + size]
        pos += 8 + size + (size & 1)
    if bits == 16:
        return max((abs(v) for v in array.array("h", pcm[:len(pcm) // 2 * 2])), default=0) / 32768
    return max((abs(v) for v in array.array("f", pcm[:len(pcm) // 4 * 4])), default=0.0)


def main():
    binary, script = sys.argv[1], sys.argv[2]
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as display:
        shot, report = os.path.join(tmp, "shot.png"), os.path.join(tmp, "report.json")
        # OpenAL Soft's wave backend writes what the game plays to a file: the sound is checked too.
        wav = os.path.join(tmp, "sound.wav")
        with open(os.path.join(tmp, "alsoft.conf"), "w") as f:
            f.write(f"[general]\ndrivers = wave\n[wave]\nfile = {wav}\n")
        env = display.env(XDG_CONFIG_HOME=tmp, ALSOFT_CONF=os.path.join(tmp, "alsoft.conf"))
        cmd = [binary, "--input-script", script, "--frames", "140",
               "--frame-time", "0.0333333", "--speed", "1.0", "--width", "1280", "--height", "720",
               "--screenshot", shot, "--report", report, "--no-save", "--hit-screenshot", os.path.join(tmp, "hit.png")]
        run = subprocess.run(cmd, env=env, capture_output=True, text=True, timeout=600)
        if run.returncode != 0:
            print("FAIL: the client exited with", run.returncode, run.stderr)
            return 1
        state = json.load(open(report))
        print("report:", {k: v for k, v in state.items() if k != "commands_received"})
        assert "punch" in state["commands_received"], "the drag onto the opponent did not reach the controller as a punch"
        assert "move" in state["commands_received"], "the drag in front of the boxer did not move the hand"
        assert "guard" in state["commands_received"], "the G key did not guard"
        assert state["ticks"] >= 100, "the match did not advance"
        # Every landed punch starts its flash, sparks and shake (several in one frame start once).
        landed = state["red_punches_landed"] + state["blue_punches_landed"]
        hits = state["hit_frames"]
        print(f"punches landed {landed}, hit effects started at frames {hits}")
        # The script's punches land (6 of them in a typical run, the first near frame 56).
        assert landed >= 1 and hits, f"no punch landed ({landed}): the punch script no longer reaches the opponent"
        assert len(hits) <= landed, (landed, hits)
        assert hits[0] + 3 < 140, f"the first hit came too late to see its flash: frame {hits[0]}"
        # frames 0..139; 3 frames into the first hit its flash glows orange-gold, drawn over bodies
        _, _, hit_rows = decode_png_rgb(os.path.join(tmp, "hit.png"))
        hot = sum(1 for row in hit_rows for x in range(0, len(row), 3)
                  if row[x] > 235 and row[x + 1] > 150 and row[x + 2] < 0.6 * row[x])
        print(f"hit.png: {hot} pixels of the flash")
        assert hot > 20, "the first landed punch's flash is not in the picture"
        assert state["sound"] == "on", state["sound"]
        peak = wav_peak(wav)
        print(f"sound: peak {peak:.2f} of full scale (the round bell, and a thump per punch)")
        assert peak > 0.05, "the game played no sound"
        width, height, rows = decode_png_rgb(shot)
        assert (width, height) == (1280, 720), (width, height)
        counts = colour_counts(rows)
        total = sum(counts.values())
        top = max(counts.values()) / total
        print(f"screenshot: {len(counts)} distinct colours, most common covers {top:.0%}")
        assert len(counts) >= 50, "the screenshot is nearly uniform: the scene was not drawn"
        assert top < 0.8, "one colour fills the screenshot: the scene was not drawn"
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
