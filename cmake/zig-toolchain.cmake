# Portable Linux binaries: zig's clang (PyPI package ziglang) compiling against glibc 2.28's
# symbol set and linking zig's libc++/libc++abi/libunwind statically, so the extension and
# the FMU libraries need nothing newer than glibc 2.28 (manylinux_2_28) and no libstdc++.
#   CMAKE_ARGS="-DCMAKE_TOOLCHAIN_FILE=$PWD/cmake/zig-toolchain.cmake" pip wheel .
# Environment (read by the wrappers cmake/zig/cc and cmake/zig/c++ at every compile):
#   SNNCTRL_ZIG_PYTHON  a Python with ziglang installed (default python3)
#   SNNCTRL_ZIG_TARGET  the target with its glibc floor (default x86_64-linux-gnu.2.28)
# scripts/build-wheel.sh with SNNCTRL_ZIG=1 sets all of this up.
# Not a cross build (no CMAKE_SYSTEM_NAME): the host runs what is built, FindPython as usual.
set(CMAKE_C_COMPILER "${CMAKE_CURRENT_LIST_DIR}/zig/cc")
set(CMAKE_CXX_COMPILER "${CMAKE_CURRENT_LIST_DIR}/zig/c++")
# pybind11 would add -flto=thin to the extension: zig's linker is not asked to do LTO.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
# The glibc floor, for modelDescription.xml's generationTool (fmu/CMakeLists.txt).
if(DEFINED ENV{SNNCTRL_ZIG_TARGET} AND "$ENV{SNNCTRL_ZIG_TARGET}" MATCHES "gnu\\.([0-9]+\\.[0-9]+)")
  set(SNNCTRL_GLIBC_FLOOR "${CMAKE_MATCH_1}")
else()
  set(SNNCTRL_GLIBC_FLOOR "2.28")
endif()
# fmu/CMakeLists.txt links cmake/zig/dso_fini.c into the FMU libraries (static destructors at dlclose).
set(SNNCTRL_ZIG_TOOLCHAIN ON)
