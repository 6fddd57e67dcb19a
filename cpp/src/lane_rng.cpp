#include "snnctrl/lane_rng.hpp"

#include <algorithm>

#include "normal_kernels.hpp"

namespace snnctrl {

LaneRng::LaneRng(std::uint64_t seed, Stream stream) : tail_(seed, stream) {
  Rng lane = tail_;
  for (int l = 0; l < 4; ++l) {
    lane.jump();
    const auto s = lane.state();
    for (int k = 0; k < 4; ++k) lanes_[4 * k + l] = s[k];
  }
}

LaneRng::State LaneRng::state() const {
  State s{};
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k < 4; ++k) s[4 * l + k] = lanes_[4 * k + l];
  const auto t = tail_.state();
  std::copy(t.begin(), t.end(), s.begin() + 16);
  return s;
}

void LaneRng::set_state(const State& s) {
  for (int l = 0; l < 4; ++l)
    for (int k = 0; k < 4; ++k) lanes_[4 * k + l] = s[4 * l + k];
  tail_.set_state({s[16], s[17], s[18], s[19]});
}

double LaneRng::slow_path(std::uint64_t word) {
  auto draws = [this] { return tail_.next_u64(); };
  double v;
  if (detail::ziggurat_slow_path(static_cast<int>(word & 0x7F), detail::lane_u(word), detail::ziggurat(), draws, v))
    return v;
  return tail_.normal_ziggurat();  // rejected: a fresh attempt, from the tail generator
}

void LaneRng::fill_normal(double* out, long n) {
  constexpr long kBlock = 256;  // a multiple of 4: only a call's last block has a partial group
  const detail::LaneKernel kernel = detail::lane_kernel();
  std::uint64_t words[kBlock], accept[kBlock / 64];
  for (long done = 0; done < n; done += kBlock) {
    const long len = std::min(kBlock, n - done);
    kernel(lanes_.data(), len, out + done, words, accept);
    for (long w = 0; w * 64 < len; ++w) {
      std::uint64_t missed = ~accept[w];
      if (len - w * 64 < 64) missed &= (std::uint64_t{1} << (len - w * 64)) - 1;
      for (; missed; missed &= missed - 1) {
        const long j = w * 64 + detail::trailing_zeros(missed);
        out[done + j] = slow_path(words[j]);
      }
    }
  }
}

}  // namespace snnctrl
