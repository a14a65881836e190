"""What the client tests share: a virtual X display, a PNG reader for the client's
screenshots, colour counts over them, and a free UDP port for a server.

The display is one Xvfb per test script, started here rather than by xvfb-run: the
tests judge the client's own exit code, and xvfb-run replaces it with its own when
its clean-up fails (exit 5, "problem while cleaning up temporary directory"), which
happened on CI. Xvfb's -displayfd picks a free display number, so scripts run in
parallel without racing for one."""
import os
import select
import shutil
import socket
import struct
import subprocess
import zlib


class VirtualDisplay:
    """An Xvfb server for the length of a `with` block; env() points programs at it."""

    def __init__(self, width=1280, height=720):
        self.size = f"{width}x{height}x24"
        self.server = None
        self.display = None

    def __enter__(self):
        if not shutil.which("Xvfb"):
            raise RuntimeError("Xvfb is not installed (apt-get install xvfb)")
        read_end, write_end = os.pipe()
        self.server = subprocess.Popen(["Xvfb", "-displayfd", str(write_end), "-screen", "0", self.size,
                                        "-nolisten", "tcp", "-noreset"], pass_fds=(write_end,),
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(write_end)
        number = b""
        try:
            while not number.endswith(b"\n"):
                ready, _, _ = select.select([read_end], [], [], 30)
                chunk = os.read(read_end, 16) if ready else b""
                if not chunk:
                    raise RuntimeError("Xvfb did not start (no display number within 30 s)")
                number += chunk
        except BaseException:
            self.__exit__()
            raise
        finally:
            os.close(read_end)
        self.display = ":" + number.decode().strip()
        return self

    def __exit__(self, *exc):
        if self.server and self.server.poll() is None:
            self.server.terminate()
            try:
                self.server.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.server.kill()
                self.server.wait()
        return False

    def env(self, base=None, **extra):
        """The environment for a program on this display (ASan's leak check off: GL
        drivers leak on purpose)."""
        env = dict(os.environ if base is None else base, ASAN_OPTIONS="detect_leaks=0", **extra)
        env["DISPLAY"] = self.display
        env.pop("WAYLAND_DISPLAY", None)
        env.pop("XAUTHORITY", None)
        return env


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


def colour_counts(rows):
    """How often each colour occurs on a sparse grid (every 4th row, every 4th pixel)."""
    counts = {}
    for row in rows[::4]:
        for x in range(0, len(row), 12):
            counts[row[x:x + 3]] = counts.get(row[x:x + 3], 0) + 1
    return counts


def free_udp_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def boxer_pixels(path):
    """Shares of the screenshot that are the red boxer, the blue boxer and their skin.
    A boxer is a solid body: a pixel counts when every pixel of the 9 x 9 square around it
    (sampled every 2nd pixel) has the boxer's colour, which the ring's thin ropes never
    do; the HUD's health bars (top left) are left out. Skin is the boxers' heads and
    nothing else in the ring."""
    width, height, rows = decode_png_rgb(path)
    step, radius = 2, 2  # a 5 x 5 square of samples: 9 x 9 pixels
    xs, ys = range(0, width, step), range(0, height, step)
    hud = lambda x, y: x < 0.32 * width and y < 0.23 * height

    def kind(r, g, b):
        if r > 50 and r > 1.6 * g and r > 1.6 * b:  # by hue, so that the shaded side counts too
            return 1
        if b > 40 and b > 1.8 * r and b > 1.4 * g:
            return 2
        if r > 60 and 0.75 * r < g < 0.9 * r and 0.6 * r < b < 0.78 * r:  # skin, lit or shaded
            return 3
        return 0

    grid = [[kind(*rows[y][3 * x:3 * x + 3]) for x in xs] for y in ys]
    total = len(xs) * len(ys)
    shares = {}
    for label, name in ((1, "red"), (2, "blue")):
        # Erosion in two passes: a sample is solid when its row run, then its column run, is.
        across = [[all(0 <= i + d < len(row) and row[i + d] == label for d in range(-radius, radius + 1))
                   for i in range(len(row))] for row in grid]
        solid = 0
        for j in range(len(grid)):
            for i in range(len(grid[j])):
                if hud(xs[i], ys[j]):
                    continue
                if all(0 <= j + d < len(grid) and across[j + d][i] for d in range(-radius, radius + 1)):
                    solid += 1
        shares[name] = solid / total
    shares["skin"] = sum(v == 3 for row in grid for v in row) / total
    return shares
