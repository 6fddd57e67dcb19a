// The ziggurat's wedge test decided by bounds (normal_kernels.hpp: wedge_bound_decides)
// against the exp-based test it short-cuts: wherever the bounds decide, they must decide
// as the computed exp test does, or the stream of normals would change.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "../../cpp/src/normal_kernels.hpp"

namespace snnctrl {
namespace {

using detail::WedgeBound;

bool exp_test_accepts(double a, double b, double w) {
  const double f_here = std::exp(a), f_next = std::exp(b);
  return f_next + w * (f_here - f_next) < 1.0;
}

// Every layer, points across its wedge, w uniform and w packed around the critical value
// where F = 1 (there the bounds must give up rather than guess).
TEST(ZigguratWedge, BoundsDecideAsTheExpTestDoes) {
  const detail::ZigguratTables& z = detail::ziggurat();
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  long decided = 0, total = 0, near_decided = 0, near_total = 0;
  for (int layer = 1; layer < detail::ZigguratTables::kLayers; ++layer) {
    for (int k = 0; k < 400; ++k) {
      // |u| in [ratio, 1): the draws that miss the box; either sign
      const double mag = z.ratio[layer] + (1.0 - z.ratio[layer]) * unit(gen);
      const double u = (k % 2 ? -1.0 : 1.0) * mag, x = u * z.x[layer];
      const double a = -0.5 * (z.x[layer] * z.x[layer] - x * x);
      const double b = -0.5 * (z.x[layer + 1] * z.x[layer + 1] - x * x);
      const double f_here = std::exp(a), f_next = std::exp(b);
      const double w_star = (f_next - 1.0) / (f_next - f_here);  // F(w_star) = 1
      for (int j = 0; j < 8; ++j) {
        const bool near = j >= 4;
        double w = unit(gen);
        if (near) w = std::nextafter(w_star, j % 2 ? 2.0 : -1.0) + (j - 5.5) * 1e-13;
        if (!(w > 0.0 && w < 1.0)) continue;
        const WedgeBound d = detail::wedge_bound_decides(a, b, w);
        (near ? near_total : total) += 1;
        if (d == WedgeBound::Undecided) continue;
        (near ? near_decided : decided) += 1;
        ASSERT_EQ(d == WedgeBound::Accept, exp_test_accepts(a, b, w))
            << "layer " << layer << " u " << u << " w " << w << " (w* " << w_star << ")";
      }
    }
  }
  // The point of the bounds: most draws never reach exp; next to w* none may be decided.
  EXPECT_GT(decided, 0.9 * total) << decided << " of " << total;
  EXPECT_EQ(near_decided, 0) << near_decided << " of " << near_total << " next to w*";
}

// The cases the bounds leave to exp: large exponents (the lowest layers, near the tail).
TEST(ZigguratWedge, LargeExponentsAreLeftToExp) {
  EXPECT_EQ(detail::wedge_bound_decides(-0.6, 0.1, 0.5), WedgeBound::Undecided);
  EXPECT_EQ(detail::wedge_bound_decides(-0.1, 0.5, 0.5), WedgeBound::Undecided);
  EXPECT_EQ(detail::wedge_bound_decides(std::nan(""), 0.1, 0.5), WedgeBound::Undecided);
  // and clear cases are decided: F - 1 about -0.05 (accept) and +0.05 (reject)
  EXPECT_EQ(detail::wedge_bound_decides(-0.1, 0.0, 0.5), WedgeBound::Accept);
  EXPECT_EQ(detail::wedge_bound_decides(0.0, 0.1, 0.5), WedgeBound::Reject);
}

}  // namespace
}  // namespace snnctrl
