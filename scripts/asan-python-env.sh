# Sourced by sanitize.sh and fuzz.sh: the environment that loads sanitized FMU libraries
# into an uninstrumented Python. libasan must come first; libstdc++ is preloaded too, or
# ASan's __cxa_throw interceptor finds no real __cxa_throw (Python does not link libstdc++)
# and the first C++ exception thrown by the extension aborts in a CHECK.
# Leak detection is off for Python: CPython keeps memory until exit by design.
asan_python_env() {  # usage: asan_python_env BUILD_DIR command...
  local dir=$1; shift
  SNNCTRL_FMU_BINARIES="$dir/fmu_binaries" \
  LD_PRELOAD="$(readlink -f "$(g++ -print-file-name=libasan.so)"):$(readlink -f "$(g++ -print-file-name=libstdc++.so)")" \
  ASAN_OPTIONS=detect_leaks=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 "$@"
}

asan_fmu_tests() {  # usage: asan_fmu_tests BUILD_DIR PYTHON: tests/fmu against the sanitized libraries
  # Not the check that the binaries need only the C runtime: these need the sanitizer's.
  asan_python_env "$1" "$2" -m pytest -q -p no:cacheprovider tests/fmu -k "not needs_only_the_c_runtime"
}
