#!/usr/bin/env bash
# Builds the distributions into dist/: the sdist, a wheel built from that sdist with the
# system compiler, and that wheel repaired by auditwheel to this machine's manylinux tag
# (manylinux_2_36 on Debian 12). The wheels to publish, manylinux_2_28 for CPython 3.9-3.13:
# scripts/build-wheels-all.sh.
#   bash scripts/build-wheel.sh            # uses python3 (pip, build, auditwheel, patchelf are installed into a tools venv)
# Environment: PYTHON (default python3), DIST (default dist), CMAKE_ARGS passed to the build.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
DIST=${DIST:-dist}
TOOLS=${TOOLS_VENV:-build/tools-venv}

if [ ! -x "$TOOLS/bin/python" ]; then
  "$PY" -m venv "$TOOLS"
fi
"$TOOLS/bin/python" -m pip install -q --disable-pip-version-check build auditwheel patchelf 2>&1 | grep -v "^WARNING: Location" || true

rm -rf "$DIST" && mkdir -p "$DIST/raw"
echo "== sdist"
"$TOOLS/bin/python" -m build --sdist --outdir "$DIST" . >/dev/null
sdist=$(ls "$DIST"/snnctrl-*.tar.gz)
echo "$sdist"
echo "== wheel from the sdist"
"$TOOLS/bin/python" -m pip wheel -q --disable-pip-version-check --no-deps -w "$DIST/raw" "$sdist" 2>&1 | grep -v "^WARNING: Location" || true
raw=$(ls "$DIST"/raw/snnctrl-*.whl)
echo "$raw"
export PATH="$(cd "$TOOLS/bin" && pwd):$PATH"   # auditwheel runs patchelf from PATH
echo "== auditwheel repair"
"$TOOLS/bin/auditwheel" repair -w "$DIST" "$raw" 2>&1 | tail -n 3
# To a file first: auditwheel dies of a broken pipe when a reader such as head stops early.
"$TOOLS/bin/auditwheel" show "$(ls "$DIST"/snnctrl-*manylinux*.whl)" > "$DIST/auditwheel-show.txt"
head -n 3 "$DIST/auditwheel-show.txt"
