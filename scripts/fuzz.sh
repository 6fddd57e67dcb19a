#!/usr/bin/env bash
# The fuzz stage: mutated and crafted FMU states (every FMU kind, every field), mutated
# scenario dicts and texts (and extreme P0 and stiff plants), tampered cache files, output
# writes that fail; fixed seed, time budget per test file.
#   bash scripts/fuzz.sh                       CI: seed 11, 20 s per file
#   SNNCTRL_FUZZ_SECONDS=600 SNNCTRL_FUZZ_SEED=7 bash scripts/fuzz.sh     longer, on demand
# With a sanitizer build (scripts/sanitize.sh, build/asan) the FMU states are fuzzed
# against its FMU libraries, libasan preloaded into python (detect_leaks=0 there).
set -euo pipefail
cd "$(dirname "$0")/.."
start=$(date +%s)
PY=${PYTHON:-python3}
export SNNCTRL_FUZZ_SEED=${SNNCTRL_FUZZ_SEED:-11} SNNCTRL_FUZZ_SECONDS=${SNNCTRL_FUZZ_SECONDS:-20}
source scripts/asan-python-env.sh
asan_dir=${SNNCTRL_ASAN_DIR:-build/asan}
[ -d "$asan_dir" ] && asan_dir=$(cd "$asan_dir" && pwd)  # absolute: the fuzzers change folders
echo "== fuzz: seed $SNNCTRL_FUZZ_SEED, $SNNCTRL_FUZZ_SECONDS s per file"

"$PY" -m pytest -q -s -p no:cacheprovider tests/fuzz/test_fuzz_scenarios.py tests/fuzz/test_fuzz_cache.py tests/fuzz/test_fuzz_extreme.py tests/fuzz/test_fuzz_outputs.py

if [ -e "$asan_dir/fmu_binaries/fmi2/snnctrl_plant.so" ] && [ -e "$asan_dir/fmu_binaries/fmi2/snnctrl_controller.so" ]; then  # a finished sanitizer build
  echo "== fuzz: FMU states against the sanitized FMU libraries ($asan_dir)"
  asan_python_env "$asan_dir" "$PY" -m pytest -q -s -p no:cacheprovider tests/fuzz/test_fuzz_fmu_state.py
else
  echo "== fuzz: FMU states (release FMU libraries; run scripts/sanitize.sh first for ASan)"
  "$PY" -m pytest -q -s -p no:cacheprovider tests/fuzz/test_fuzz_fmu_state.py
fi
echo "== fuzz stage passed in $(( $(date +%s) - start )) s"
