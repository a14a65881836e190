#!/usr/bin/env python3
"""Host mode as a person would use it: under Xvfb the client hosts a match (a listen
server), a headless AI bot joins it over UDP, and a scripted drag punches. Asserts from
the client's report that the match is running with the bot as blue, that the punch
reached the controller, and from the screenshot that the scene is drawn.
Usage: client_host_xvfb_test.py SPARRING SPARRING_BOT INPUT_SCRIPT"""
import json
import os
import subprocess
import sys
import tempfile

from screen_tools import VirtualDisplay, colour_counts, decode_png_rgb, free_udp_port


def main():
    client, bot_binary, script = sys.argv[1], sys.argv[2], sys.argv[3]
    port = free_udp_port()
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as display:
        shot, report = os.path.join(tmp, "shot.png"), os.path.join(tmp, "report.json")
        env = display.env(XDG_CONFIG_HOME=tmp)
        host = subprocess.Popen([client, "--host", "--port", str(port),
                                 "--ready", "--mute", "--name", "human", "--speed", "1.0", "--input-script", script,
                                 "--frames", "260", "--screenshot", shot, "--report", report, "--no-save"],
                                env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        # The bot retries its connect until the host listens (ENet resends the CONNECT).
        bot = subprocess.Popen([bot_binary, "--connect", f"127.0.0.1:{port}", "--name", "robo",
                                "--evaluations", "8"], env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            out, err = host.communicate(timeout=600)
        finally:
            bot.kill()
            bot_out, bot_err = bot.communicate()
        if host.returncode != 0:
            print("FAIL: the client exited with", host.returncode, err)
            return 1
        state = json.load(open(report))
        print("report:", {k: v for k, v in state.items() if k != "commands_received"})
        print("bot:", bot_err.strip().splitlines()[:3])
        # Running, or already won by knock-out (the bot's punches can end it within the script).
        ran = state.get("net_status") == "playing" or state.get("net_match_over")
        assert ran, "the hosted match is not running: " + str(state.get("net_status"))
        assert state["net_slot"] == 0, "the host should be red"
        assert state["net_tick"] >= 60, "the hosted match did not advance"
        assert "punch" in state["commands_received"], "the drag onto the opponent did not reach the controller"
        assert any("joined" in line and "as blue" in line for line in bot_err.splitlines()), "the bot did not join as blue"
        width, height, rows = decode_png_rgb(shot)
        counts = colour_counts(rows)
        assert len(counts) >= 50 and max(counts.values()) / sum(counts.values()) < 0.8, "the scene was not drawn"
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
