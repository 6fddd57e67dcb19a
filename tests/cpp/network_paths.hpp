// The switches that choose a network's impulse-mode path when it is built, for tests that
// run the same scenario on several paths.
#pragma once
#include "snnctrl/network.hpp"

namespace snnctrl {
namespace test_paths {

struct Path {
  long column_major_min, gram_max, deferred_min;
};
constexpr long kNever = 1L << 40;

// Sets a path for the lifetime of the object (networks read the switches when built).
struct UsePath {
  explicit UsePath(const Path& p) {
    set_column_major_min_neurons(p.column_major_min);
    set_gram_max_neurons(p.gram_max);
    set_deferred_min_neurons(p.deferred_min);
  }
  ~UsePath() {
    set_column_major_min_neurons(saved_.column_major_min);
    set_gram_max_neurons(saved_.gram_max);
    set_deferred_min_neurons(saved_.deferred_min);
  }
  UsePath(const UsePath&) = delete;
  UsePath& operator=(const UsePath&) = delete;
  Path saved_{column_major_min_neurons(), gram_max_neurons(), deferred_min_neurons()};
};

}  // namespace test_paths
}  // namespace snnctrl
