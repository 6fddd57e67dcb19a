// The kernels compiled with -mavx2 (CMakeLists.txt; no -mfma and -ffp-contract=off, so the
// lanes round exactly as at the baseline). Only called when the CPU reports AVX2.
#include <cmath>
#include <cstring>
#include <type_traits>
#if defined(__AVX2__)
#include <immintrin.h>  // codes_as_floats and LaneMask only
#endif

#include "snnctrl/network_kernels.hpp"

namespace snnctrl {
namespace kernels {
namespace avx2 {
constexpr const char* kLevelName = "avx2";
constexpr int kVectorBytes = 32;
#include "network_kernels_body.inc"
}  // namespace avx2
}  // namespace kernels
}  // namespace snnctrl
