// The kernels at the compiler's baseline (SSE2 on x86-64): the fallback every CPU runs.
#include <cmath>
#include <cstring>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>  // LaneMask only
#endif

#include "snnctrl/network_kernels.hpp"

namespace snnctrl {
namespace kernels {
namespace baseline {
#if defined(__x86_64__) || defined(_M_X64)
constexpr const char* kLevelName = "sse2";
#else
constexpr const char* kLevelName = "generic";
#endif
constexpr int kVectorBytes = 16;
#include "network_kernels_body.inc"
}  // namespace baseline
}  // namespace kernels
}  // namespace snnctrl
