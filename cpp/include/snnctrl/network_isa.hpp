// Which instruction-set level the network kernels use. Chosen once: SNNCTRL_ISA if set
// (an unknown or unsupported level is an InvalidArgument naming SNNCTRL_ISA), else the
// best level the CPU reports. Every level gives bit-identical results (network_kernels.hpp).
#pragma once
#include <string>
#include <vector>

namespace snnctrl {

// The level networks constructed from now on use ("avx2", "sse2"; "generic" off x86-64).
std::string isa_level();
// The levels this CPU can run, baseline first.
std::vector<std::string> isa_levels();
// Switches the level for networks constructed from now on (tests compare levels with it).
void set_isa_level(const std::string& level);

}  // namespace snnctrl
