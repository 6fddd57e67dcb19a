// Run-time choice of the kernel level (network_isa.hpp).
#include <cstdlib>

#include "snnctrl/network_isa.hpp"
#include "snnctrl/network_kernels.hpp"
#include "snnctrl/rng.hpp"
#include "snnctrl/types.hpp"

namespace snnctrl {
namespace kernels {
namespace baseline {
extern const KernelSet kKernels;
}
#if defined(__x86_64__) || defined(_M_X64)
namespace avx2 {
extern const KernelSet kKernels;
}
#endif

namespace {

bool cpu_has_avx2() {
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

std::vector<const KernelSet*> supported() {
  std::vector<const KernelSet*> out = {&baseline::kKernels};
#if defined(__x86_64__) || defined(_M_X64)
  if (cpu_has_avx2()) out.push_back(&avx2::kKernels);
#endif
  return out;
}

const KernelSet* by_name(const std::string& level, const char* parameter) {
  std::string names;
  for (const KernelSet* k : supported()) {
    if (level == k->name) return k;
    names += (names.empty() ? "" : ", ") + std::string(k->name);
  }
  throw InvalidArgument(parameter, "unknown or unsupported instruction-set level '" + level +
                                       "' (this CPU: " + names + ")");
}

const KernelSet*& current() {
  static const KernelSet* level = [] {
    const char* env = std::getenv("SNNCTRL_ISA");
    return env && *env ? by_name(env, "SNNCTRL_ISA") : supported().back();
  }();
  return level;
}

}  // namespace

const KernelSet& active_kernels() { return *current(); }

}  // namespace kernels

std::string isa_level() { return kernels::current()->name; }

std::vector<std::string> isa_levels() {
  std::vector<std::string> out;
  for (const kernels::KernelSet* k : kernels::supported()) out.push_back(k->name);
  return out;
}

void set_isa_level(const std::string& level) {
  kernels::current() = kernels::by_name(level, "level");
  // The normal generator's kernels follow (rng.hpp): one switch forces a level everywhere.
  set_normal_kernel_level(level == "sse2" ? SimdLevel::Scalar : SimdLevel::Avx2);
}

}  // namespace snnctrl
