#!/usr/bin/env python3
"""A hosted match's replay, as a server operator uses it: `sparring-server --config` with
the repository's sample config (deploy/sparring-server.conf, its replay folder moved,
its password file set) refuses a bot without the password, answers `--status`, and
with two `sparring-bot`s that know the password on loopback writes one replay per match, `sparring-bench replay
--verify FILE` re-simulates it bit for bit, and a truncated, corrupted or foreign file
is refused with exit code 1 and a message naming the problem.
Usage: server_replay_test.py SERVER BOT BENCH"""
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from screen_tools import free_udp_port  # noqa: E402


def main():
    server, bot, bench = sys.argv[1:4]
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=0")
    with tempfile.TemporaryDirectory() as tmp:
        replays = os.path.join(tmp, "replays")
        port = free_udp_port()
        sample = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "deploy", "sparring-server.conf")
        config = os.path.join(tmp, "server.conf")
        password = os.path.join(tmp, "password")
        with open(password, "w") as f:
            f.write("a long random string\n")
        with open(sample) as f, open(config, "w") as out:
            text = f.read()
            assert "/var/lib/sparring/replays" in text and '# password-file = "/etc/sparring/password"' in text
            text = text.replace("/var/lib/sparring/replays", replays)
            out.write(text.replace('# password-file = "/etc/sparring/password"', f'password-file = "{password}"'))
        bad = os.path.join(tmp, "bad.conf")
        with open(bad, "w") as f:
            f.write("prot = 1234\n")
        r = subprocess.run([server, "--config", bad], capture_output=True, text=True, env=env, timeout=30)
        assert r.returncode != 0 and "prot" in r.stdout + r.stderr, (r.returncode, r.stdout, r.stderr)
        srv = subprocess.Popen([server, "--config", config, "--port", str(port), "--bind", "127.0.0.1", "--matches", "1",
                                "--round-seconds", "5", "--rounds", "1"], stderr=subprocess.PIPE, text=True, env=env)
        # Without the password a bot is refused, saying why.
        r = subprocess.run([bot, "--connect", f"127.0.0.1:{port}", "--name", "intruder", "--connect-timeout", "10"],
                           capture_output=True, text=True, env=env, timeout=60)
        assert r.returncode != 0 and "needs a password" in r.stdout + r.stderr, (r.returncode, r.stdout, r.stderr)
        print("no password:", (r.stdout + r.stderr).strip().splitlines()[-1])
        bots = [subprocess.Popen([bot, "--connect", f"127.0.0.1:{port}", "--name", f"bot{i}", "--evaluations", "4",
                                  "--seed", str(i + 1), "--password-file", password],
                                 stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
                for i in range(2)]
        try:
            # What scripts and the LAN list see: the server's status, without joining.
            r = subprocess.run([server, "--status", f"127.0.0.1:{port}"], capture_output=True, text=True, env=env, timeout=30)
            assert r.returncode == 0 and "A public Sparring ring" in r.stdout, (r.returncode, r.stdout, r.stderr)
            print("status:", r.stdout.strip())
            _, log = srv.communicate(timeout=300)
        finally:
            for b in bots:
                b.wait(timeout=60)
        assert srv.returncode == 0, f"server exited with {srv.returncode}: {log}"
        files = sorted(os.listdir(replays))
        assert len(files) == 1 and files[0].endswith(".replay"), files
        assert "replay of match 1" in log, log
        replay = os.path.join(replays, files[0])
        r = subprocess.run([bench, "replay", "--verify", replay], capture_output=True, text=True, env=env, timeout=300)
        assert r.returncode == 0 and "verified: all" in r.stdout and "quantized" in r.stdout, (r.returncode, r.stdout, r.stderr)
        print(r.stdout.strip())
        data = open(replay, "rb").read()
        cases = [("truncated", data[: len(data) // 2], "truncated or corrupted at tick"),
                 ("flipped", data[:-40] + bytes([data[-40] ^ 1]) + data[-39:], "corrupted"),
                 ("foreign", b"not a replay at all", "not a Sparring replay")]
        for name, content, expected in cases:
            path = os.path.join(tmp, name + ".replay")
            open(path, "wb").write(content)
            r = subprocess.run([bench, "replay", "--verify", path], capture_output=True, text=True, env=env, timeout=60)
            assert r.returncode == 1 and expected in r.stderr and path in r.stderr, (name, r.returncode, r.stderr)
            print(f"{name}: {r.stderr.strip()}")
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
