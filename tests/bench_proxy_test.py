#!/usr/bin/env python3
"""`sparring-bench proxy` as a user runs it: a standing UDP proxy between a client and a
server on loopback. An echo server stands behind it; a client sends numbered datagrams
through it. Asserts that datagrams are forwarded both ways, that the losses and
duplicates counted by the proxy match what arrived, and that their rates match the
profile (`bad`: 5 % loss, 10 % duplicates, each direction), and that a bad profile or
address is refused with a clear message.
Usage: bench_proxy_test.py SPARRING_BENCH"""
import json
import os
import socket
import subprocess
import sys
import tempfile
import time

from screen_tools import free_udp_port


def main():
    bench = sys.argv[1]
    bad = subprocess.run([bench, "proxy", "--link", "sometimes", "--to", "127.0.0.1:1"], capture_output=True, text=True)
    assert bad.returncode != 0 and "unknown link profile 'sometimes'" in bad.stderr, bad.stderr
    bad = subprocess.run([bench, "proxy", "--to", "127.0.0.1:99999"], capture_output=True, text=True)
    assert bad.returncode != 0 and "99999" in bad.stderr, bad.stderr

    echo = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    echo.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
    echo.bind(("127.0.0.1", 0))
    echo.setblocking(False)
    listen = free_udp_port()
    sent = 2000
    with tempfile.TemporaryDirectory() as tmp:
        report = os.path.join(tmp, "proxy.json")
        proxy = subprocess.Popen([bench, "proxy", "--link", "bad", "--listen", str(listen), "--to",
                                  f"127.0.0.1:{echo.getsockname()[1]}", "--seconds", "6", "--seed", "3", "--json", report],
                                 stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        time.sleep(0.5)  # the proxy binds its port
        client = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        client.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
        client.setblocking(False)
        echoed, back = 0, {}
        start = time.time()

        def drain():
            nonlocal echoed
            for sock in (echo, client):
                while True:
                    try:
                        data, addr = sock.recvfrom(64)
                    except BlockingIOError:
                        break
                    if sock is echo:
                        echoed += 1
                        echo.sendto(data, addr)
                    else:
                        n = int.from_bytes(data, "big")
                        back[n] = back.get(n, 0) + 1

        for i in range(sent):  # 2000 datagrams over about a second
            client.sendto(i.to_bytes(4, "big"), ("127.0.0.1", listen))
            if i % 20 == 19:
                drain()
                time.sleep(0.01)
        while time.time() - start < 4.5:  # 250 +- 100 ms each way: everything is due well before
            drain()
            time.sleep(0.001)
        out, err = proxy.communicate(timeout=30)
        assert proxy.returncode == 0, err
        counts = json.load(open(report))
    print(out.strip().splitlines()[-1])
    print(f"sent {sent}, reached the echo server {echoed}, came back {sum(back.values())} ({len(back)} distinct)")
    # Every datagram through the proxy is dropped, forwarded once, or forwarded twice.
    through = sent + echoed
    assert counts["forwarded"] == echoed + sum(back.values()), counts
    assert counts["forwarded"] == through - counts["dropped"] + counts["duplicated"], counts
    loss, dup = counts["dropped"] / through, counts["duplicated"] / (through - counts["dropped"])
    print(f"loss {loss:.3f} (profile 0.05), duplicates {dup:.3f} (profile 0.10)")
    assert 0.03 < loss < 0.07, loss
    assert 0.07 < dup < 0.13, dup
    assert any(c == 2 for c in back.values()), "no datagram came back twice"
    assert len(back) < sent, "no datagram was lost"
    print("PASS")
    return 0


if __name__ == "__main__":
    sys.exit(main())
