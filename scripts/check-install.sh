#!/usr/bin/env bash
# The three ways a new user installs snnctrl, each in a fresh venv, with the system
# Eigen hidden from CMake (a machine without libeigen3-dev):
#   1. the README's first command, exactly as written, in a fresh clone;
#   2. the sdist (scripts/build-wheel.sh builds a wheel from it), then run + export-fmu + fmpy validate;
#   3. the portable wheels (scripts/build-wheels-all.sh: manylinux_2_28, CPython 3.9 and 3.13; the
#      variable SNNCTRL_WHEEL_PYTHONS picks others), binary only (no compiler, no Eigen needed),
#      run + export-fmu + fmpy validate and simulate.
# Called by scripts/test.sh, which then installs the wheel of check 2 for the test suites
# (one build serves both); prints the wall time of each. Work folder: build/install-check.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$(pwd)
PY=${PYTHON:-python3}
WORK=${CHECK_INSTALL_DIR:-build/install-check}
rm -rf "$WORK" && mkdir -p "$WORK" && WORK=$(cd "$WORK" && pwd)
# Hide the system Eigen (and anything else under /usr) from every find_package of the builds.
export CMAKE_ARGS="-DCMAKE_IGNORE_PREFIX_PATH=/usr;/usr/local ${CMAKE_ARGS:-}"
quiet_pip() { grep -v "^WARNING: Location" || true; }
fresh_venv() { rm -rf "$1" && "$PY" -m venv "$1"; }
elapsed() { echo "$(( $(date +%s) - $1 )) s"; }

readme_first_command() {
  # The first fenced command line of the README, up to its comment.
  awk '/^```bash/{f=1;next} f&&/^```/{exit} f{print; exit}' "$ROOT/README.md" | sed 's/[[:space:]]*#.*$//'
}

echo "== install check 1: the README's first command in a fresh clone and venv (no system Eigen)"
t0=$(date +%s)
rm -rf "$WORK/clone" && git clone -q "$ROOT" "$WORK/clone"
fresh_venv "$WORK/venv-readme"
cmd=$(readme_first_command)
echo "\$ $cmd"
( cd "$WORK/clone" && PATH="$WORK/venv-readme/bin:$PATH" && export PATH && eval "$cmd" ) > "$WORK/readme.log" 2>&1 \
  || { tail -n 40 "$WORK/readme.log"; echo "install check 1 FAILED"; exit 1; }
grep -q "Averaged |x|" "$WORK/readme.log" || { cat "$WORK/readme.log"; echo "no table printed"; exit 1; }
grep -h "^Eigen3_DIR" "$WORK"/clone/build/*/CMakeCache.txt | grep -q "cmeel.prefix" \
  || { grep -h "^Eigen3_DIR" "$WORK"/clone/build/*/CMakeCache.txt; echo "Eigen did not come from cmeel-eigen"; exit 1; }
sed -n '/Averaged |x|/,/spikes %/p' "$WORK/readme.log"
echo "install check 1 passed in $(elapsed "$t0") (Eigen: $(grep -h '^Eigen3_DIR' "$WORK"/clone/build/*/CMakeCache.txt))"

echo "== building the sdist, a wheel from it, and the repaired wheel"
t0=$(date +%s)
( cd "$WORK/clone" && DIST="$WORK/dist" TOOLS_VENV="$WORK/tools" PYTHON="$PY" bash scripts/build-wheel.sh ) > "$WORK/wheel.log" 2>&1 \
  || { tail -n 40 "$WORK/wheel.log"; echo "building the distributions FAILED"; exit 1; }
grep -m 3 -E "consistent with|manylinux" "$WORK/wheel.log" || true
echo "distributions built in $(elapsed "$t0")"

smoke() {  # $1 = venv: run a preset and export + validate an FMU, outside any source tree
  local d; d=$(mktemp -d "$WORK/smoke.XXXX")
  ( cd "$d" && "$1/bin/snnctrl" run workbench --out out --quiet | tail -n 4 \
    && "$1/bin/snnctrl" export-fmu workbench -o c.fmu && "$1/bin/fmpy" validate c.fmu \
    && "$1/bin/snnctrl" run zoo:mass_chain12 --methods lqg --out zoo --quiet --no-figures | tail -n 1 )  # package data
}

echo "== install check 2: from the sdist (the wheel pip built from it) into a fresh venv"
t0=$(date +%s)
fresh_venv "$WORK/venv-sdist"
tar -tzf "$WORK"/dist/snnctrl-*.tar.gz | grep -E "fmu/third_party/fmi/LICENSE.txt|presets/workbench.toml|cmake/snnctrl_eigen.cmake|README.md|plants/cartpole.toml" | sed 's/^/  sdist has /'
"$WORK/venv-sdist/bin/python" -m pip install -q --disable-pip-version-check "$WORK"/dist/raw/snnctrl-*.whl fmpy 2>&1 | quiet_pip
smoke "$WORK/venv-sdist"
echo "install check 2 passed in $(elapsed "$t0")"

# The wheels to publish: scripts/build-wheels-all.sh (zig's clang for glibc 2.28, ccache
# between the versions), the oldest and newest CPython; the whole matrix: that script alone.
pythons=${SNNCTRL_WHEEL_PYTHONS:-3.9 3.13}
echo "== install check 3: the portable wheels (manylinux_2_28, CPython $pythons), binary packages only, no compiler on PATH"
t0=$(date +%s)
( cd "$WORK/clone" && OUT="$WORK/wheels" PYTHONS="$pythons" bash scripts/build-wheels-all.sh ) > "$WORK/portable.log" 2>&1 \
  || { tail -n 60 "$WORK/portable.log"; echo "install check 3 FAILED (log: $WORK/portable.log)"; exit 1; }
grep -E "consistent with|needs GLIBC|fmpy:|smoke-tested" "$WORK/portable.log" | sed 's/^ *//' || true
echo "install check 3 passed in $(elapsed "$t0")"
