#!/usr/bin/env bash
# Sparring's one entry point: set up (Debian packages), build, run or test.
#   ./dev.sh run [ARGS]   build, then start a practice match in the client (ARGS go to
#                         sparring); without a display, the headless AI-vs-AI match
#   ./dev.sh test         build and run every test, also under ASan+UBSan
#   ./dev.sh setup        only install what is missing
#   ./dev.sh build        only build (Release-like, in build/)
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(cmake ninja-build g++ pkg-config python3 libode-dev libeigen3-dev nlohmann-json3-dev catch2 libcli11-dev libboost-dev libenet-dev libsodium-dev gnuplot-nox
          libglfw3-dev libopenal-dev libimgui-dev libstb-dev libglm-dev libgl-dev libgl1-mesa-dri xvfb xauth
          pybind11-dev python3-dev python3-venv libopenmpi-dev openmpi-bin libegl-dev libegl-mesa0)
# The Python tests' interpreter: a virtual environment of Debian's Python with the
# packages of python/requirements-test.txt (reinstalled when that file changes).
VENV=.venv
PYTHON=${PYTHON:-/usr/bin/python3}
JOBS=${JOBS:-$(nproc)}

setup() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "dev.sh: installing ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -ne 0 ] && sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
  if [ ! -x "$VENV/bin/python" ]; then
    echo "dev.sh: making the Python environment $VENV"
    "$PYTHON" -m venv "$VENV"
  fi
  if ! cmp -s python/requirements-test.txt "$VENV/requirements-test.txt"; then
    echo "dev.sh: installing python/requirements-test.txt into $VENV"
    "$VENV/bin/pip" install -q --disable-pip-version-check -r python/requirements-test.txt
    cp python/requirements-test.txt "$VENV/requirements-test.txt"
  fi
}

build() {  # build DIR [cmake args...]
  local dir=$1; shift
  cmake -S . -B "$dir" -G Ninja -DPython3_EXECUTABLE="$PWD/$VENV/bin/python" "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS"
}

case "${1:-}" in
  setup) setup ;;
  build) setup; build build -DCMAKE_BUILD_TYPE=RelWithDebInfo ;;
  run)
    shift
    setup
    build build -DCMAKE_BUILD_TYPE=RelWithDebInfo
    if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then exec ./build/game/sparring --practice "$@"; fi
    echo "dev.sh: no display, so the headless AI-vs-AI match runs instead (the client needs a desktop or xvfb-run)"
    exec ./build/game/sparring-bot --local --rounds 1 --round-seconds 30 --threads 2
    ;;
  test)
    setup
    build build -DCMAKE_BUILD_TYPE=RelWithDebInfo
    (cd build && ctest --output-on-failure -j "$JOBS")
    echo "dev.sh: again with AddressSanitizer + UndefinedBehaviorSanitizer"
    build build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPARRING_SANITIZE=ON
    (cd build-sanitize && ctest --output-on-failure -j "$JOBS")
    ;;
  *)
    sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
