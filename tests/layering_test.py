"""The layering check passes on this tree and fails, naming the file, on a planted
include of a layer above (engine/ including game/) and on GL in headless code."""
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
CHECK = ROOT / "scripts" / "check_layers.py"
FOLDERS = ["engine", "controllers", "net", "cli", "game", "lab", "bench", "python", "tests"]


def run(root):
    return subprocess.run([sys.executable, str(CHECK), "--root", str(root)], capture_output=True, text=True)


def copy_tree(to):
    for folder in FOLDERS:
        if (ROOT / folder).is_dir():
            shutil.copytree(ROOT / folder, to / folder, ignore=shutil.ignore_patterns("*.png", "*.bin", "data"))


def plant(root, path, line):
    file = root / path
    file.write_text(line + "\n" + file.read_text())


def main():
    clean = run(ROOT)
    assert clean.returncode == 0, "this tree breaks its layering:\n" + clean.stdout + clean.stderr
    cases = [
        ("engine/world.cpp", '#include "game/match_core.h"', "engine/world.cpp:1: engine/ includes game/match_core.h"),
        ("controllers/learning/trainer.cpp", '#include "controllers/envs/env_registry.h"',
         "controllers/learning/ includes controllers/envs/env_registry.h"),
        ("net/server_connections.cpp", '#include "controllers/cmaes.h"', "net/ includes controllers/cmaes.h"),
        ("game/match_core.cpp", "#include <GL/gl.h>", "game/match_core.cpp:1: includes <GL/gl.h>"),
        ("game/client/client_session.cpp", '#include "game/client/renderer.h"', "which draws"),
        ("engine/world.cpp", '#include "lab/train.h"', "engine/ includes lab/train.h"),
    ]
    for path, line, expected in cases:
        with tempfile.TemporaryDirectory() as tmp:
            root = pathlib.Path(tmp)
            copy_tree(root)
            assert run(root).returncode == 0, "the copy alone must pass"
            plant(root, path, line)
            r = run(root)
            assert r.returncode == 1, f"{line} in {path} was not caught"
            assert expected in r.stdout, f"expected '{expected}' in:\n{r.stdout}"
            print(f"caught: {r.stdout.strip()}")
    print("layering: the tree passes; planted bad includes fail")


if __name__ == "__main__":
    main()
