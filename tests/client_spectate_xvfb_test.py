#!/usr/bin/env python3
"""Spectating as a person would: a dedicated server plays two AI bots, the client's
start menu lists it among the servers on the network, and the client joins with
--spectate (the menu's Watch button) under Xvfb. Asserts from the client's
report that it sat as a spectator and followed the match's ticks, and from the
screenshot that both boxers are drawn by the same renderer.
Usage: client_spectate_xvfb_test.py SPARRING SERVER BOT"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from client_replay_xvfb_test import boxers_drawn  # noqa: E402
from screen_tools import VirtualDisplay, free_udp_port  # noqa: E402


def main():
    client, server, bot = sys.argv[1:4]
    port = free_udp_port()
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as display:
        env = display.env(XDG_CONFIG_HOME=tmp)
        srv = subprocess.Popen([server, "--port", str(port), "--bind", "127.0.0.1", "--matches", "1", "--round-seconds", "20",
                                "--rounds", "1", "--quiet", "--name", "spectate ring"], stderr=subprocess.PIPE, text=True, env=env)
        shot, report = os.path.join(tmp, "watch.png"), os.path.join(tmp, "report.json")
        bots = []
        try:
            # The start menu lists the server (a status query on the port) with Join and Watch.
            # Before the bots join: a match that ended (a knock-out) would stop the server.
            menu = os.path.join(tmp, "menu.json")
            r = subprocess.run([client, "--width", "960", "--height", "540", "--port", str(port), "--frames", "120",
                                "--report", menu, "--no-save", "--mute"], env=env, capture_output=True, text=True, timeout=300)
            assert r.returncode == 0, (r.returncode, r.stderr)
            listed = json.load(open(menu))["lan_servers"]
            print("menu lists:", listed)
            assert any(s["name"] == "spectate ring" and s["address"].endswith(f":{port}") for s in listed), listed
            bots = [subprocess.Popen([bot, "--connect", f"127.0.0.1:{port}", "--name", f"bot{i}", "--evaluations", "4",
                                      "--seed", str(i + 1)], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
                    for i in range(2)]
            # The script holds the client's frame clock until 45 ticks of the match are
            # played: the picture and the report follow the match, not the wall clock.
            watch = os.path.join(tmp, "watch.script")
            with open(watch, "w") as f:
                f.write("0 wait tick 45\n")
            r = subprocess.run([client, "--width", "960", "--height", "540", "--input-script", watch,
                                "--join", f"127.0.0.1:{port}", "--spectate", "--mute", "--frames", "30", "--screenshot", shot,
                                "--report", report, "--no-save"], env=env, capture_output=True, text=True, timeout=300)
        finally:
            for b in bots:
                b.kill()
            srv.kill()
            srv.communicate()
        assert r.returncode == 0, (r.returncode, r.stderr)
        state = json.load(open(report))
        print("report:", {k: v for k, v in state.items() if k.startswith("net_")})
        assert state["net_slot"] == -1, "the client should sit as a spectator"
        assert state["net_tick"] >= 30, "the watched match did not advance"
        boxers_drawn(shot)
        r = subprocess.run([client, "--spectate", "--no-save"], capture_output=True, text=True, env=env, timeout=60)
        assert r.returncode == 2 and "--join" in r.stderr, (r.returncode, r.stderr)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
