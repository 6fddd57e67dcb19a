// A plain-text form of Scenario (one "key value..." line per field, doubles printed
// with 17 digits so that they round-trip exactly). The Python face writes it into an
// FMU's resources/, the FMU reads it at instantiation. No dependency beyond the STL.
#pragma once
#include <string>

#include "snnctrl/scenario.hpp"

namespace snnctrl {

std::string scenario_to_text(const Scenario& s);
// Throws InvalidArgument naming the key on a malformed or unknown line.
Scenario scenario_from_text(const std::string& text);

}  // namespace snnctrl
