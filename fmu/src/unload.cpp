// Frees this library's own copy of libstdc++'s emergency exception arena when a host
// unloads the FMU. The FMU links libstdc++ statically (it needs nothing beyond the C
// runtime), so every load allocates that arena (72704 bytes with GCC 12) and, without
// this, every dlclose leaks it: a host that reloads an FMU per simulation would grow by
// 71 KB a cycle. LeakSanitizer in the sanitizer build's dlopen harness finds it.
// __gnu_cxx::__freeres is libstdc++'s hook for exactly this (valgrind calls it too).
namespace __gnu_cxx {
void __freeres() noexcept;
}

namespace {
__attribute__((destructor)) void free_runtime_arena_on_unload() { __gnu_cxx::__freeres(); }
}  // namespace
