# C++ benchmark driver (-DSNNCTRL_BUILD_BENCHMARKS=ON): times the closed loop of a
# scenario given in the core's text form, without Python. bench_network.py uses it
# when it is built (see benchmarks/README.md).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE snnctrl_core)
# What a 16-byte offset of the hot arrays costs the impulse passes (docs/notes/performance.md,
# "Cache-line alignment").
add_executable(bench_alignment bench_alignment.cpp)
target_link_libraries(bench_alignment PRIVATE snnctrl_core)
