/* Linked into the FMU libraries built by zig (cmake/zig-toolchain.cmake, fmu/CMakeLists.txt).
 * zig's shared libraries have no crtbeginS.o, whose destructor calls __cxa_finalize for the
 * library: the destructors of its static C++ objects (registered with __cxa_atexit) would
 * not run at dlclose but at exit, after the library is unmapped (a crash at exit of a host
 * that unloaded an FMU). This runs them at unload, as crtbeginS.o does for GCC's builds. */
extern void __cxa_finalize(void *dso) __attribute__((weak));
extern void *__dso_handle;
__attribute__((destructor)) static void snnctrl_zig_finalize(void) {
  if (__cxa_finalize) __cxa_finalize(&__dso_handle);
}
