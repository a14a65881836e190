#!/usr/bin/env python3
"""Chaos for a hosted match: what a server and its players live through on a real host.

Each scenario runs the real binaries over loopback (a server, two AI bots with short
rounds) and checks what a person would:

  kill        kill -9 the server mid-match: both players are told, and a server
              restarted on the port takes them again and plays the match to a result
  stop        SIGSTOP the server for 10 s mid-match, then SIGCONT: the match goes on
              or ends with a clear reason, and each bot gets its result
  full-disk   the replay folder on a full filesystem (a 64 KiB tmpfs): the server logs
              why each replay was not kept and goes on, both matches end with results
  dead-client kill -9 one bot mid-match: its seat frees after the grace (the other
              wins by forfeit), and a newcomer takes the seat and plays

  scripts/chaos.py                       # all four, binaries from build/bin
  scripts/chaos.py --scenario kill stop --bin build-sanitize/bin

full-disk needs to mount a tmpfs (root); without that it is skipped with a note.
Exit status 0 when every scenario that ran held.
"""
import argparse
import json
import pathlib
import signal
import subprocess
import sys
import tempfile
import time

from soak import ROOT, SANITIZER, free_udp_port  # scripts/ is on the path when run as a script


class Run:
    """The processes of one scenario, their logs in a folder, all stopped at the end."""

    def __init__(self, bins, folder):
        self.bins, self.folder, self.procs = bins, pathlib.Path(folder), []
        # Health no punch takes: a knock-out before the chaos would end the match under it.
        spec = json.loads((ROOT / "assets" / "rules" / "match.json").read_text())
        spec["match"]["health"] = 1e6
        self.rules = self.folder / "rules.json"
        self.rules.write_text(json.dumps(spec))

    def start(self, name, binary, args):
        log = open(self.folder / f"{name}.log", "w")
        p = subprocess.Popen([str(self.bins / binary)] + args, stdout=log, stderr=subprocess.STDOUT)
        p.log_path, p.label = self.folder / f"{name}.log", name
        self.procs.append(p)
        return p

    def server(self, name, port, *extra, grace=20, round_seconds=12):
        return self.start(name, "sparring-server", ["--port", str(port), "--bind", "127.0.0.1", "--rounds", "1",
                                                    "--round-seconds", str(round_seconds), "--reconnect-grace", str(grace),
                                                    "--rules", str(self.rules), *extra])

    def bot(self, name, port, *extra):
        return self.start(name, "sparring-bot", ["--connect", f"127.0.0.1:{port}", "--name", name, "--evaluations", "6",
                                                 "--connect-timeout", "30", "--rules", str(self.rules), *extra])

    @staticmethod
    def text(p):
        return p.log_path.read_text(errors="replace")

    def wait_for(self, p, needle, seconds):
        until = time.time() + seconds
        while time.time() < until:
            if needle in self.text(p):
                return True
            time.sleep(0.1)
        return False

    def stop_all(self):
        for p in self.procs:
            if p.poll() is None:
                try:
                    p.send_signal(signal.SIGCONT)
                    p.terminate()
                    p.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    p.kill()
                    p.wait()


class Check:
    def __init__(self, name):
        self.name, self.problems = name, []

    def that(self, ok, what):
        print(f"  {'ok ' if ok else 'BAD'} {what}")
        if not ok:
            self.problems.append(what)


def exited(p, seconds):
    try:
        return p.wait(timeout=seconds)
    except subprocess.TimeoutExpired:
        return None


def scenario_kill(run, check):
    port = free_udp_port()
    first = run.server("server-1", port)
    red, blue = run.bot("red", port), run.bot("blue", port, "--seed", "2")
    check.that(run.wait_for(first, "match 1 starts", 30), "the match starts")
    time.sleep(3)
    first.kill()
    first.wait()
    check.that(all(run.wait_for(b, "nothing from the server", 10) for b in (red, blue)),
               "both players are told the server went silent")
    time.sleep(1)
    second = run.server("server-2", port, "--matches", "1")
    check.that(run.wait_for(second, "match 1 starts", 30), "the restarted server takes both players again")
    check.that(exited(second, 60) == 0, "it plays the match to its end and exits 0")
    check.that(exited(red, 20) == 0 and exited(blue, 20) == 0, "both bots get the result and exit 0")
    check.that(" over after " in run.text(red) and " over after " in run.text(blue), "the bots log the result")


def scenario_stop(run, check):
    port = free_udp_port()
    srv = run.server("server", port, "--matches", "1")
    red, blue = run.bot("red", port), run.bot("blue", port, "--seed", "2")
    check.that(run.wait_for(srv, "match 1 starts", 30), "the match starts")
    time.sleep(3)
    srv.send_signal(signal.SIGSTOP)
    time.sleep(10)
    srv.send_signal(signal.SIGCONT)
    check.that(exited(srv, 90) == 0, "the server ends the match and exits 0")
    log = run.text(srv)
    check.that("match 1 over after" in log, "the match ends with a result: " +
               next((l for l in log.splitlines() if "over after" in l), "(none)"))
    check.that(exited(red, 20) == 0 and exited(blue, 20) == 0, "both bots get the result and exit 0")


def mount_tmpfs(path, size):
    path.mkdir(parents=True, exist_ok=True)
    r = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size}", "tmpfs", str(path)], capture_output=True, text=True)
    return r.returncode == 0


def scenario_full_disk(run, check):
    replays = run.folder / "replays"
    if not mount_tmpfs(replays, "64k"):
        print("  skipped: cannot mount a tmpfs here (needs root)")
        return
    try:
        (replays / "filler").write_bytes(b"\0" * 60 * 1024)  # what is left holds no replay
        port = free_udp_port()
        srv = run.server("server", port, "--matches", "2", "--replays", str(replays))
        red, blue = run.bot("red", port, "--matches", "2"), run.bot("blue", port, "--matches", "2", "--seed", "2")
        check.that(exited(srv, 150) == 0, "the server plays both matches and exits 0")
        log = run.text(srv)
        check.that(log.count(" over after ") == 2, "both matches end with a result")
        refused = [l for l in log.splitlines() if "replay" in l and ("not" in l or "cannot" in l or "space" in l)]
        check.that(len(refused) >= 1, "it says why a replay was not kept: " + (refused[0] if refused else "(nothing)"))
        check.that(exited(red, 20) == 0 and exited(blue, 20) == 0, "both bots get both results and exit 0")
    finally:
        run.stop_all()
        subprocess.run(["umount", "-l", str(replays)], capture_output=True)


def scenario_dead_client(run, check):
    port = free_udp_port()
    # The round outlasts the server noticing the silence (ENet's timeout) and the grace.
    srv = run.server("server", port, "--matches", "2", grace=2, round_seconds=20)
    red, blue = run.bot("red", port), run.bot("blue", port, "--seed", "2", "--matches", "2")
    check.that(run.wait_for(srv, "match 1 starts", 30), "the match starts")
    time.sleep(3)
    red.kill()
    red.wait()
    check.that(run.wait_for(srv, "forfeits", 20), "the dead player's seat frees after the grace (a forfeit)")
    check.that("blue" in next((l for l in run.text(srv).splitlines() if "match 1 over" in l), ""), "blue wins match 1")
    newcomer = run.bot("newcomer", port, "--seed", "3")
    check.that(run.wait_for(srv, "match 2 starts", 30), "a newcomer takes the seat and match 2 starts")
    check.that(exited(srv, 60) == 0, "the server ends match 2 and exits 0")
    check.that(exited(newcomer, 20) == 0 and exited(blue, 20) == 0, "the newcomer and blue get their results")


SCENARIOS = {"kill": scenario_kill, "stop": scenario_stop, "full-disk": scenario_full_disk, "dead-client": scenario_dead_client}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scenario", nargs="+", choices=list(SCENARIOS), default=list(SCENARIOS))
    ap.add_argument("--bin", default=str(ROOT / "build" / "bin"), help="folder with sparring-server and sparring-bot")
    ap.add_argument("--keep-logs", help="write each scenario's logs under this folder (default: a temporary one)")
    args = ap.parse_args()
    bins = pathlib.Path(args.bin)
    for b in ("sparring-server", "sparring-bot"):
        if not (bins / b).exists():
            sys.exit(f"chaos: no {b} in {bins} (build first, or give --bin)")
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        base = pathlib.Path(args.keep_logs or tmp)
        for name in args.scenario:
            folder = base / name
            folder.mkdir(parents=True, exist_ok=True)
            print(f"{name}:", flush=True)
            run, check = Run(bins, folder), Check(name)
            started = time.time()
            try:
                SCENARIOS[name](run, check)
            finally:
                run.stop_all()
            for p in sorted(folder.glob("*.log")):
                if SANITIZER.search(p.read_text(errors="replace")):
                    check.that(False, f"no sanitizer report ({p.name} has one)")
            print(f"  ({time.time() - started:.0f} s)", flush=True)
            if check.problems:
                failed.append(name)
                for p in sorted(folder.glob("*.log")):
                    print(f"  --- {p.name} (last lines)")
                    for line in p.read_text(errors="replace").splitlines()[-12:]:
                        print("    " + line)
    print("chaos: " + ("all held" if not failed else "FAILED: " + ", ".join(failed)))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
