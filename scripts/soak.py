#!/usr/bin/env python3
"""An hour's soak of the server as the internet would treat it (not CI).

A server built with ASan+UBSan (./dev.sh test builds build-sanitize), two bots playing
match after match through a UDP proxy with the `stress` link (100 +- 20 ms, 25 % loss,
25 % duplicates), a spectator joining and leaving, and from other local sockets a
flood of status queries, junk datagrams and bad Hellos (bots of other content). Every
minute it prints the matches completed, the results the bots received, the sanitizer
reports and the server's RSS; at the end the first and last minute's RSS.

  scripts/soak.py --minutes 60                 # build-sanitize's server, build's bots
  scripts/soak.py --minutes 2 --server build/bin/sparring-server   # a quick check

Exit status 0 when every match's result reached both bots, no sanitizer spoke, and
the server's RSS in the last minute is within --rss-growth of the second minute's.
"""
import argparse
import json
import multiprocessing
import os
import pathlib
import random
import re
import select
import shutil
import signal
import socket
import struct
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parent.parent
SANITIZER = re.compile(r"ERROR: AddressSanitizer|ERROR: LeakSanitizer|runtime error:|UndefinedBehaviorSanitizer")


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class StressProxy(multiprocessing.Process):
    """Clients talk to `port`; each gets its own upstream socket to the server. Every
    datagram, both ways, is dropped with `loss`, duplicated with `dup`, and delivered
    after latency +- jitter (seeded)."""

    def __init__(self, server_port, latency=0.1, jitter=0.02, loss=0.25, dup=0.25, seed=1):
        super().__init__(daemon=True)  # a process of its own: the soak's loop never delays it
        self.server = ("127.0.0.1", server_port)
        self.listen = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.listen.bind(("127.0.0.1", 0))
        self.port = self.listen.getsockname()[1]
        self.latency, self.jitter, self.loss, self.dup = latency, jitter, loss, dup
        self.rng = random.Random(seed)
        self.routes = {}   # client address -> upstream socket
        self.clients = {}  # upstream socket -> client address
        self.queue = []    # (due, socket, address, bytes)
    def enqueue(self, sock, to, data, now):
        if self.rng.random() < self.loss:
            return
        for _ in range(2 if self.rng.random() < self.dup else 1):
            self.queue.append((now + self.latency + self.rng.uniform(-self.jitter, self.jitter), sock, to, data))

    def run(self):
        while True:
            socks = [self.listen] + list(self.clients)
            ready, _, _ = select.select(socks, [], [], 0.002)
            now = time.monotonic()
            for s in ready:
                try:
                    data, addr = s.recvfrom(65536)
                except OSError:
                    continue
                if s is self.listen:
                    up = self.routes.get(addr)
                    if up is None:
                        up = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
                        up.bind(("127.0.0.1", 0))
                        self.routes[addr], self.clients[up] = up, addr
                    self.enqueue(up, self.server, data, now)
                else:
                    self.enqueue(self.listen, self.clients[s], data, now)
            due = [q for q in self.queue if q[0] <= now]
            self.queue = [q for q in self.queue if q[0] > now]
            for _, s, to, data in due:
                try:
                    s.sendto(data, to)
                except OSError:
                    pass


def status_query(nonce):
    return (b"SPRG-QRY" + struct.pack("<HI", 1, nonce)).ljust(200, b"\0")


def rss_kib(pid):
    try:
        for line in open(f"/proc/{pid}/status"):
            if line.startswith("VmRSS:"):
                return int(line.split()[1])
    except OSError:
        pass
    return 0


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--minutes", type=float, default=60)
    p.add_argument("--server", default=str(ROOT / "build-sanitize/bin/sparring-server"))
    p.add_argument("--bot", default=str(ROOT / "build/bin/sparring-bot"))
    p.add_argument("--round-seconds", type=float, default=20)
    p.add_argument("--evaluations", type=int, default=8, help="the bots' planning budget per tick")
    p.add_argument("--rss-growth", type=float, default=0.10, help="allowed growth of RSS, second minute to last")
    p.add_argument("--keep", help="keep the logs in this folder")
    a = p.parse_args()
    for exe in (a.server, a.bot):
        if not os.access(exe, os.X_OK):
            sys.exit(f"soak: {exe} is not built (./dev.sh test builds build and build-sanitize)")

    tmp = pathlib.Path(a.keep or tempfile.mkdtemp(prefix="sparring-soak-"))
    tmp.mkdir(parents=True, exist_ok=True)
    # Copies: a rebuild during the hour must not swap the binaries under it.
    for name, exe in (("server", a.server), ("bot", a.bot)):
        shutil.copy2(exe, tmp / f"sparring-{name}")
    a.server, a.bot = str(tmp / "sparring-server"), str(tmp / "sparring-bot")
    # Other content for the bad Hellos: the same assets with a changed rule.
    other = tmp / "other-assets"
    if not other.exists():
        shutil.copytree(ROOT / "assets", other)
        rules = other / "rules" / "match.json"
        doc = json.loads(rules.read_text())
        doc["damage"]["damage_per_momentum"] += 0.5  # other rules: another content hash
        rules.write_text(json.dumps(doc, indent=2))
    # A small quarantine: ASan keeps freed memory up to its size (256 MiB by default),
    # which would read as growth of the server's RSS.
    env = dict(os.environ, ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:quarantine_size_mb=8", UBSAN_OPTIONS="print_stacktrace=1")
    port = free_udp_port()
    server_log = open(tmp / "server.log", "w")
    server = subprocess.Popen([a.server, "--port", str(port), "--bind", "127.0.0.1", "--rounds", "1",
                               "--round-seconds", str(a.round_seconds), "--replays", str(tmp / "replays"),
                               "--replay-keep", "10", "--name", "soak",
                               # Everything comes from 127.0.0.1 here, standing for many hosts: the bots
                               # (through the proxy), the spectator and the bad Hellos.
                               "--max-per-address", "64"], stderr=server_log, env=env)
    time.sleep(1.5)
    proxy = StressProxy(port)
    proxy.start()
    bot_logs = [open(tmp / f"bot{i}.log", "w") for i in range(2)]
    bot_cmd = lambda i: [a.bot, "--connect", f"127.0.0.1:{proxy.port}", "--name", f"soak{i}", "--matches", "100000",
                         "--evaluations", str(a.evaluations), "--seed", str(i + 1), "--connect-timeout", "60"]
    bots = [subprocess.Popen(bot_cmd(i), stdout=bot_logs[i], stderr=subprocess.STDOUT) for i in range(2)]

    flood = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    flood.setblocking(False)
    rng = random.Random(7)
    spectator, spectator_until, next_bad = None, 0, 0
    bad_hellos, queries, junk = 0, 0, 0
    start = time.monotonic()
    rss = []
    failures = []
    next_minute = start + 60
    try:
        while time.monotonic() - start < a.minutes * 60:
            now = time.monotonic()
            for _ in range(5):  # ~250 status queries a second, and junk
                flood.sendto(status_query(rng.getrandbits(32)), ("127.0.0.1", port))
                flood.sendto(bytes(rng.getrandbits(8) for _ in range(rng.randint(1, 300))), ("127.0.0.1", port))
                queries += 1
                junk += 1
            if spectator is None and rng.random() < 0.01:
                spectator = subprocess.Popen([a.bot, "--connect", f"127.0.0.1:{port}", "--spectate", "--name", "watcher",
                                              "--connect-timeout", "10"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                spectator_until = now + rng.uniform(5, 20)
            if spectator is not None and now > spectator_until:
                spectator.terminate()
                spectator.wait()
                spectator = None
            if now > next_bad:  # a bot of other content: refused at its Hello
                subprocess.Popen([a.bot, "--connect", f"127.0.0.1:{port}", "--assets", str(other), "--name", "bad",
                                  "--connect-timeout", "5"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
                bad_hellos += 1
                next_bad = now + 0.5
            if server.poll() is not None:
                failures.append(f"the server exited with {server.returncode}")
                break
            for i, b in enumerate(bots):
                if b.poll() is not None:
                    failures.append(f"bot {i} exited with {b.returncode}")
            if failures:
                break
            if now >= next_minute:
                next_minute += 60
                text = (tmp / "server.log").read_text(errors="replace")
                matches = text.count(" over after ")
                results = [(tmp / f"bot{i}.log").read_text(errors="replace").count(" over after ") for i in range(2)]
                reports = len(SANITIZER.findall(text))
                rss.append(rss_kib(server.pid))
                print(f"minute {len(rss):3d}: {matches} matches, results received {results[0]}/{results[1]}, "
                      f"{reports} sanitizer reports, server RSS {rss[-1] / 1024:.1f} MiB; "
                      f"{queries} status queries, {junk} junk datagrams, {bad_hellos} bad Hellos", flush=True)
            time.sleep(0.02)
    finally:
        for b in bots:
            b.terminate()
        if spectator:
            spectator.terminate()
        server.send_signal(signal.SIGTERM)
        try:
            server.wait(timeout=30)
        except subprocess.TimeoutExpired:
            server.kill()
            failures.append("the server did not stop on SIGTERM")
        proxy.terminate()
    text = (tmp / "server.log").read_text(errors="replace")
    matches = text.count(" over after ")
    results = [(tmp / f"bot{i}.log").read_text(errors="replace").count(" over after ") for i in range(2)]
    reports = SANITIZER.findall(text)
    print(f"soak: {a.minutes:g} min, {matches} matches completed, results received {results[0]} and {results[1]}, "
          f"{len(reports)} sanitizer reports; logs in {tmp}")
    if rss:
        print(f"soak: server RSS first minute {rss[0] / 1024:.1f} MiB, last {rss[-1] / 1024:.1f} MiB")
    if reports:
        failures.append(f"{len(reports)} sanitizer reports (server.log)")
    if min(results) < matches - 1:  # the match under way at the stop may not have ended
        failures.append(f"results missing: {matches} matches, the bots received {results}")
    if len(rss) >= 3 and rss[-1] > rss[1] * (1 + a.rss_growth):
        failures.append(f"RSS grew from {rss[1]} KiB (minute 2) to {rss[-1]} KiB")
    for f in failures:
        print("soak: FAIL:", f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
