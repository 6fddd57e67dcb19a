#!/usr/bin/env bash
# The sanitizer stage: the core, the C++ tests and the FMU libraries built with
# AddressSanitizer + UndefinedBehaviorSanitizer (+ float-cast-overflow, which GCC's
# "undefined" leaves out), every finding fatal. Runs the ctest suite, then the FMU tests
# (tests/fmu, driven by fmpy) with the sanitized FMU libraries loaded into Python: the
# interpreter is not instrumented, so libasan is preloaded and leak detection is off for
# that process (CPython keeps memory until exit by design).
# The Python extension is not rebuilt: the installed snnctrl serves the exporter.
#   bash scripts/sanitize.sh            (build dir: build/asan; SNNCTRL_ASAN_DIR overrides)
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
PY=${PYTHON:-python3}
dir=${SNNCTRL_ASAN_DIR:-build/asan}
mkdir -p "$dir" && dir=$(cd "$dir" && pwd)  # absolute: tests run from other folders

libasan=$(g++ -print-file-name=libasan.so)
if [ ! -e "$libasan" ] || [ ! -e "$(g++ -print-file-name=libubsan.so)" ]; then
  SUDO=""
  [ "$(id -u)" = 0 ] || SUDO=sudo
  gcc_major=$(g++ -dumpversion | cut -d. -f1)
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq "libgcc-${gcc_major}-dev" >/dev/null
  libasan=$(g++ -print-file-name=libasan.so)
fi
libasan=$(readlink -f "$libasan")

# -g1: line tables for the reports, without the full debug information that makes Eigen-heavy
# sources slow to compile under ASan. A unity build (6 sources per unit) parses Eigen's
# headers a sixth as often: 654 s of CPU for the whole build on the 2-core machine.
flags="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all -fno-omit-frame-pointer -g1"
gen=()
command -v ninja >/dev/null 2>&1 && gen=(-G Ninja)
echo "== sanitizer build ($dir)"
cmake -S . -B "$dir" "${gen[@]}" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -DNDEBUG" \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_SHARED_LINKER_FLAGS="-fsanitize=address,undefined" \
  -DCMAKE_UNITY_BUILD=ON -DCMAKE_UNITY_BUILD_BATCH_SIZE=6 \
  -DSNNCTRL_BUILD_TESTS=ON -DSNNCTRL_BUILD_FMU=ON -DSNNCTRL_EIGEN_PYTHON="$(command -v "$PY")" >/dev/null
cmake --build "$dir" -j 2
built=$(date +%s)

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
echo "== ctest under ASan+UBSan"
# The export-count checks read the symbol tables, which the sanitizer runtime changes.
ctest --test-dir "$dir" -j 2 --output-on-failure -E 'fmu\.fmi[23]_exports_'

# SNNCTRL_SANITIZE_FMU_TESTS=0 leaves the FMU tests to the caller (scripts/test.sh runs them
# beside pytest); the command is asan_fmu_tests in scripts/asan-python-env.sh.
if [ "${SNNCTRL_SANITIZE_FMU_TESTS:-1}" = 1 ]; then
  echo "== FMU tests under ASan+UBSan (libasan and libstdc++ preloaded into python)"
  source scripts/asan-python-env.sh
  asan_fmu_tests "$dir" "$PY"
fi

echo "== sanitizer stage passed: build $(( built - start )) s, tests $(( $(date +%s) - built )) s"
