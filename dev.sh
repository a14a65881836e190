#!/usr/bin/env bash
# Sparring's one entry point: set up (Debian packages), build, run or test.
#   ./dev.sh run [ARGS]   build, then start a practice match in the client (ARGS go to
#                         sparring); without a display, the headless AI-vs-AI match
#   ./dev.sh test         build and run every test, also under ASan+UBSan
#   ./dev.sh setup        only install what is missing
#   ./dev.sh build        only build (Release-like, in build/)
# Builds go through ccache, whose cache lives in ~/.cache/sparring/ccache (CCACHE_DIR
# overrides it; SPARRING_CCACHE=off builds without it).
set -euo pipefail
cd "$(dirname "$0")"

PACKAGES=(cmake ninja-build g++ ccache pkg-config python3 libode-dev libeigen3-dev nlohmann-json3-dev catch2 libcli11-dev libboost-dev libenet-dev libsodium-dev gnuplot-nox
          libglfw3-dev libopenal-dev libimgui-dev libstb-dev libglm-dev libgl-dev libgl1-mesa-dri xvfb xauth
          pybind11-dev python3-dev python3-venv libopenmpi-dev openmpi-bin libegl-dev libegl-mesa0)
# The Python tests' interpreter: a virtual environment of Debian's Python with the
# packages of python/requirements-test.txt (reinstalled when that file changes).
VENV=.venv
PYTHON=${PYTHON:-/usr/bin/python3}
JOBS=${JOBS:-$(nproc)}

# Each stage's wall time, printed when the script ends (also when a stage fails).
STAGES=()
stage() {  # stage NAME COMMAND...
  local name=$1 start=$SECONDS
  shift
  "$@"
  STAGES+=("$(printf '  %-26s %5d s' "$name" $((SECONDS - start)))")
}
print_stages() {
  ((${#STAGES[@]})) || return 0
  echo "dev.sh: stage times"
  printf '%s\n' "${STAGES[@]}"
  printf '  %-26s %5d s\n' "total" "$SECONDS"
}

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

# The compiler cache. Paths under this clone are hashed relative to it (BASEDIR,
# NOHASHDIR), and file times are not trusted (a fresh clone has new ones), so a clone
# in another folder hits what an earlier clone built. pch_defines and time_macros let
# the precompiled headers be cached and used from the cache. Depend mode takes the
# headers from the compiler's -MD output: a miss costs no extra preprocessor run.
LAUNCHER=()
compiler_cache() {
  if [ "${SPARRING_CCACHE:-on}" = off ] || ! command -v ccache >/dev/null; then
    LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=)
    return 0
  fi
  export CCACHE_DIR=${CCACHE_DIR:-${XDG_CACHE_HOME:-$HOME/.cache}/sparring/ccache}
  export CCACHE_BASEDIR=$PWD CCACHE_NOHASHDIR=true CCACHE_DEPEND=true
  export CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime
  export CCACHE_MAXSIZE=${CCACHE_MAXSIZE:-6G}
  LAUNCHER=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
}

# How many of the last build's compilations came from the cache, in one line.
cache_report() {  # cache_report DIR
  [ "${LAUNCHER[0]}" = -DCMAKE_CXX_COMPILER_LAUNCHER=ccache ] || return 0
  ccache --print-stats | awk -v dir="$1" '
    $1 == "direct_cache_hit" || $1 == "preprocessed_cache_hit" { hits += $2 }
    $1 == "cache_miss" { misses += $2 }
    END { total = hits + misses
          if (total) printf "dev.sh: %s: compiler cache %d hits, %d misses (%d %%)\n", dir, hits, misses, 100 * hits / total
          else printf "dev.sh: %s: up to date (nothing compiled)\n", dir }'
}

build() {  # build DIR [cmake args...]
  local dir=$1; shift
  cmake -S . -B "$dir" -G Ninja -DPython3_EXECUTABLE="$PWD/$VENV/bin/python" "${LAUNCHER[@]}" "$@" >/dev/null
  if [ "${LAUNCHER[0]}" = -DCMAKE_CXX_COMPILER_LAUNCHER=ccache ]; then ccache --zero-stats >/dev/null; fi
  cmake --build "$dir" -j "$JOBS"
  cache_report "$dir"
}

suite() {  # suite DIR: every CTest case of the build, then the ten slowest
  local dir=$1 rc=0
  mkdir -p "$dir/Testing"
  (cd "$dir" && ctest --output-on-failure -j "$JOBS" --timeout 900) | tee "$dir/Testing/ctest-output.log" || rc=$?
  echo "dev.sh: $dir: the ten slowest tests"
  perl -ne 'print "$2\t$1\n" if /^\s*\d+\/\d+ Test\s+#\d+: (.*?)\s*\.*\s*(?:\*\*\*)?(?:Passed|Failed|Timeout|Exception|Not Run|Skipped|Exit).*?([\d.]+) sec$/' \
    "$dir/Testing/ctest-output.log" | sort -rn | head -10 | awk -F '\t' '{ printf "  %7.1f s  %s\n", $1, $2 }'
  return $rc
}

case "${1:-}" in
  setup) stage setup setup ;;
  build)
    stage setup setup
    compiler_cache
    stage "build (release)" build build -DCMAKE_BUILD_TYPE=RelWithDebInfo
    ;;
  run)
    shift
    setup
    compiler_cache
    build build -DCMAKE_BUILD_TYPE=RelWithDebInfo
    if [ -n "${DISPLAY:-}${WAYLAND_DISPLAY:-}" ]; then exec ./build/bin/sparring --practice "$@"; fi
    echo "dev.sh: no display, so the headless AI-vs-AI match runs instead (the client needs a desktop or xvfb-run)"
    exec ./build/bin/sparring-bot --local --rounds 1 --round-seconds 30 --threads 2
    ;;
  test)
    trap print_stages EXIT
    stage setup setup
    compiler_cache
    stage "build (release)" build build -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPARRING_STRICT_TESTS=ON
    stage "tests (release)" suite build
    echo "dev.sh: again with AddressSanitizer + UndefinedBehaviorSanitizer"
    stage "build (sanitizers)" build build-sanitize -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSPARRING_SANITIZE=ON
    stage "tests (sanitizers)" suite build-sanitize
    ;;
  *)
    sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
    exit 2
    ;;
esac
