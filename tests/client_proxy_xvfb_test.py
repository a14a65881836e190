#!/usr/bin/env python3
"""Playing over the internet as a person would, on one machine: a dedicated server, an AI
bot that joins it directly, and the client that joins through `sparring-bench proxy
--link wan` (100 +- 20 ms each way, 1 % loss) under Xvfb and drags a hand about. Asserts
from the client's report that the link is as slow as the profile says, that the client
compared what it drew of the opponent with the server's state of the same ticks, and
that the drawn opponent stays near where the server has it; and from the screenshot
that both boxers are drawn.
Usage: client_proxy_xvfb_test.py SPARRING SERVER BOT BENCH"""
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from client_replay_xvfb_test import boxers_drawn  # noqa: E402
from screen_tools import VirtualDisplay, free_udp_port  # noqa: E402

SCRIPT = """# Wait for the countdown, then drag the left hand about (the boxer reaches), release,
# drag the right hand, and hold until 200 ticks of the match are played.
0 wait tick 1
20 down left 0.45 0.45
40 move 0.42 0.38
60 move 0.47 0.36
80 move 0.44 0.47
100 up left
120 down right 0.55 0.45
140 move 0.57 0.38
160 move 0.53 0.42
180 up right
200 wait tick 200
"""


def main():
    client, server, bot, bench = sys.argv[1:5]
    port, relay = free_udp_port(), free_udp_port()
    with tempfile.TemporaryDirectory() as tmp, VirtualDisplay() as display:
        env = display.env(XDG_CONFIG_HOME=tmp)
        # Health no punch can take: a knock-out before tick 200 (the bot's punches took the
        # client's boxer out in 164 ticks one run in six) would end the match under the script.
        rules = os.path.join(tmp, "rules.json")
        with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "assets", "rules", "match.json")) as f:
            spec = json.load(f)
        spec["match"]["health"] = 1e6
        with open(rules, "w") as f:
            json.dump(spec, f)
        srv = subprocess.Popen([server, "--port", str(port), "--bind", "127.0.0.1", "--matches", "2", "--round-seconds", "30",
                                "--rounds", "1", "--rules", rules, "--quiet"], stderr=subprocess.PIPE, text=True, env=env)
        proxy = subprocess.Popen([bench, "proxy", "--link", "wan", "--listen", str(relay), "--to", f"127.0.0.1:{port}",
                                  "--report-every", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        opponent = subprocess.Popen([bot, "--connect", f"127.0.0.1:{port}", "--name", "robo", "--evaluations", "8", "--seed", "2",
                                     "--rules", rules],
                                    stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
        script, shot, report = (os.path.join(tmp, n) for n in ("wan.script", "wan.png", "report.json"))
        with open(script, "w") as f:
            f.write(SCRIPT)
        try:
            r = subprocess.run([client, "--width", "960", "--height", "540", "--join", f"127.0.0.1:{relay}", "--ready", "--rules", rules,
                                "--name", "human", "--mute", "--no-shadows", "--input-script", script, "--frames", "260",
                                "--screenshot", shot, "--report", report, "--no-save"],
                               env=env, capture_output=True, text=True, timeout=600)
        finally:
            for p in (opponent, proxy, srv):
                p.terminate()
            for p in (opponent, proxy, srv):
                try:
                    p.communicate(timeout=20)
                except subprocess.TimeoutExpired:
                    p.kill()
        assert r.returncode == 0, (r.returncode, r.stderr)
        state = json.load(open(report))
        print("report:", {k: v for k, v in state.items() if k.startswith("net_")})
        assert state["net_status"] == "playing" or state["net_match_over"], state["net_status"]
        assert state["net_round_trip_ms"] >= 150, "the proxy did not delay the link"
        assert state["net_seen_samples"] >= 100, "too few drawn ticks were compared with the server's"
        # Through wan the drawn opponent was 316 mm off with the bot's commitment off, and
        # 150-200 mm with it on (a bot beside the server, this client across wan, both on
        # two cores; docs/netcode.md): well under the quarter metre.
        assert 0 <= state["net_seen_error_mm"] < 260, state["net_seen_error_mm"]
        boxers_drawn(shot)
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
