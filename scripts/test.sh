#!/usr/bin/env bash
# The one test command: installs what the tests need on a fresh machine (Debian
# packages, the package with its test extras), then runs the ctest and pytest suites.
# Safe to run again on the same machine.
set -euo pipefail
cd "$(dirname "$0")/.."

need_apt=0
for pkg in libgtest-dev libeigen3-dev; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need_apt=1
done
if [ "$need_apt" = 1 ]; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq libgtest-dev libeigen3-dev g++ >/dev/null
fi

PY=${PYTHON:-python3}
echo "== installing snnctrl with its test extras"
"$PY" -m pip install -q --disable-pip-version-check ".[test]"

echo "== ctest"
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
cmake -S . -B build/ctest "${gen[@]}" -DCMAKE_BUILD_TYPE=Release -DSNNCTRL_BUILD_TESTS=ON -DSNNCTRL_BUILD_FMU=ON >/dev/null
cmake --build build/ctest -j 2
ctest --test-dir build/ctest --output-on-failure

echo "== pytest"
"$PY" -m pytest -q
