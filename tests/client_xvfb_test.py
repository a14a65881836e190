#!/usr/bin/env python3
"""The client as a person would use it: under Xvfb, a scripted drag that punches.
Asserts from the match report that the punch command reached the controller, and
from the screenshot that the scene is drawn (not a blank or single-colour image).
Usage: client_xvfb_test.py SPARRING_BINARY INPUT_SCRIPT"""
import json
import os
import shutil
import struct
import subprocess
import sys
import tempfile
import zlib


def decode_png_rgb(path):
    """Decodes an 8-bit RGB PNG (what the client writes) into rows of bytes."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width, height = 8, b"", 0, 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour == 2, "expected 8-bit RGB"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride, rows, prev = zlib.decompress(idat), width * 3, [], bytearray(width * 3)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - 3] if x >= 3 else 0
            b, c = prev[x], prev[x - 3] if x >= 3 else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return width, height, rows


def main():
    binary, script = sys.argv[1], sys.argv[2]
    if not shutil.which("xvfb-run"):
        print("FAIL: xvfb-run is not installed (apt-get install xvfb xauth)")
        return 1
    with tempfile.TemporaryDirectory() as tmp:
        shot, report = os.path.join(tmp, "shot.png"), os.path.join(tmp, "report.json")
        env = dict(os.environ, XDG_CONFIG_HOME=tmp, ASAN_OPTIONS="detect_leaks=0")
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x720x24", binary, "--input-script", script, "--frames", "140",
               "--frame-time", "0.0333333", "--speed", "1.0", "--width", "1280", "--height", "720",
               "--screenshot", shot, "--report", report, "--no-save"]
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
        width, height, rows = decode_png_rgb(shot)
        assert (width, height) == (1280, 720), (width, height)
        counts = {}
        for row in rows[::4]:
            for x in range(0, len(row), 12):
                counts[row[x:x + 3]] = counts.get(row[x:x + 3], 0) + 1
        total = sum(counts.values())
        top = max(counts.values()) / total
        print(f"screenshot: {len(counts)} distinct colours, most common covers {top:.0%}")
        assert len(counts) >= 50, "the screenshot is nearly uniform: the scene was not drawn"
        assert top < 0.8, "one colour fills the screenshot: the scene was not drawn"
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
