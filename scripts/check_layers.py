#!/usr/bin/env python3
"""Checks every #include of the project's C++ against its layering.

Each folder is a layer that may include only the layers listed for it (and itself):
the engine at the bottom; the controllers' libraries, each above the ones it builds
on; the network beside them; the game over both; the lab, the benchmarks and the
Python module on top, the command-line helpers (cli/) under every binary. Only the files that draw may include GL, GLFW, EGL or Dear ImGui,
or include a file that does.

  scripts/check_layers.py            # this checkout; exit 1 and one line per bad include
  scripts/check_layers.py --root DIR # another tree of the same layout
"""
import argparse
import fnmatch
import pathlib
import re
import sys

CONTROLLERS = ["controllers"]
LEARNING = CONTROLLERS + ["controllers/learning"]
METHODS = LEARNING + ["controllers/locomotion", "controllers/llc"]
ENVS = METHODS + ["controllers/envs"]
ALL_CONTROLLERS = ENVS + ["controllers/landscape"]
GAME = ["engine", "net", "cli", "game"] + ALL_CONTROLLERS

# layer -> the layers it may include, besides itself
ALLOWED = {
    "engine": [],
    "controllers": ["engine"],
    "controllers/learning": ["engine"] + CONTROLLERS,
    "controllers/locomotion": ["engine"] + LEARNING,
    "controllers/llc": ["engine"] + LEARNING,
    "controllers/envs": ["engine"] + METHODS,
    "controllers/landscape": ["engine"] + ENVS,
    "net": ["engine"],
    "cli": ["engine"],
    "game": ["engine", "net", "cli"] + ALL_CONTROLLERS,
    "game/client": GAME + ["cli"],
    "game/apps": GAME + ["cli", "game/client"],
    "lab": GAME + ["cli"],
    "bench": GAME + ["cli"],
    "python": GAME + ["game/client"],
    "tests": GAME + ["cli", "game/client", "game/apps", "lab", "bench"],
}

# The files that draw (the client binary and the renderer); nothing else may see GL.
DRAWING = [
    "game/client/renderer.*", "game/client/follow_view.*", "game/client/offscreen.*",
    "game/client/gl.h", "game/client/hud.*", "game/client/*_screen.cpp", "game/client/screens.h",
    "game/client/match_context.*", "game/client/client_app.*", "game/client/window_input.*", "game/client/client_main.cpp",
    "game/client/stb_image_write.cpp", "python/src/render_module.cpp",
]
GL_HEADER = re.compile(r"^(GL/|GLES\d*/|GLFW/|EGL/|KHR/|imgui|backends/imgui|glad/)")
INCLUDE = re.compile(r'^\s*#\s*include\s*([<"])([^">]+)[">]')
SOURCES = ("*.h", "*.hpp", "*.cpp", "*.cc")
SKIP = {"build", ".git", ".venv", "node_modules"}


def layer_of(path):
    """The layer of a repository-relative path: the longest ALLOWED key it lies in."""
    text = path.as_posix()
    best = None
    for layer in ALLOWED:
        if text == layer or text.startswith(layer + "/"):
            if best is None or len(layer) > len(best):
                best = layer
    return best


def draws(path):
    return any(fnmatch.fnmatch(path.as_posix(), pattern) for pattern in DRAWING)


def sources(root):
    for pattern in SOURCES:
        for path in root.rglob(pattern):
            rel = path.relative_to(root)
            if rel.parts and (rel.parts[0] in SKIP or rel.parts[0].startswith("build")):
                continue
            if layer_of(rel) is not None:
                yield rel


def check(root):
    problems = []
    for rel in sorted(set(sources(root))):
        own = layer_of(rel)
        for number, line in enumerate((root / rel).read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            quote, name = m.groups()
            where = f"{rel}:{number}"
            if GL_HEADER.match(name) and not draws(rel):
                problems.append(f"{where}: includes <{name}>, but only the drawing files may use GL, EGL or ImGui")
                continue
            if quote != '"':
                continue
            target = pathlib.Path(name)
            if not (root / target).is_file():
                continue  # a file beside it, or a system header in quotes
            theirs = layer_of(target)
            if theirs is not None and theirs != own and theirs not in ALLOWED[own]:
                problems.append(f"{where}: {own}/ includes {name} from {theirs}/, a layer it may not use")
                continue
            if draws(target) and not draws(rel):
                problems.append(f"{where}: includes {name}, which draws; headless code may not")
    return problems


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--root", type=pathlib.Path, default=pathlib.Path(__file__).resolve().parent.parent)
    args = parser.parse_args()
    if not (args.root / "engine").is_dir():
        print(f"check_layers: {args.root} has no engine/ folder: not a Sparring checkout", file=sys.stderr)
        return 2
    problems = check(args.root)
    for problem in problems:
        print(problem)
    count = sum(1 for _ in sources(args.root))
    print(f"check_layers: {count} files, {len(problems)} bad includes", file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
