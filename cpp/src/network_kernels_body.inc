// The fused passes of network_kernels.hpp, written once with GCC/Clang vector types and
// included by each network_kernels_<level>.cpp inside its own namespace, so the compiler
// lowers the same lane-wise operations to that level's instructions. It includes nothing:
// no inline function shared with other files may be compiled here with wider instructions.

// Vectors of the level's native width (kVectorBytes, set by the including file): a
// block of kLanes neurons is kParts of them. Wider-than-native vector types would be
// split by the compiler, badly.
template <class S>
struct Lanes;
template <>
struct Lanes<double> {
  typedef double V __attribute__((vector_size(kVectorBytes)));
  typedef std::int64_t I __attribute__((vector_size(kVectorBytes)));
  typedef std::int64_t Index;
};
template <>
struct Lanes<float> {
  typedef float V __attribute__((vector_size(kVectorBytes)));
  typedef std::int32_t I __attribute__((vector_size(kVectorBytes)));
  typedef std::int32_t Index;
};
template <class S>
constexpr int kWidth = kVectorBytes / sizeof(S);  // lanes of one vector
template <class S>
constexpr int kParts = kLanes / kWidth<S>;        // vectors per block

template <class L, class P>
inline L load(const P* p) {
  L v;
  __builtin_memcpy(&v, p, sizeof v);
  return v;
}
template <class L, class P>
inline void store(P* p, const L& v) {
  __builtin_memcpy(p, &v, sizeof v);
}

// gain x over the double lanes matching one vector of S (the rate and noise terms),
// rounded to S; and x *= gain in place (the rate decay).
inline Lanes<double>::V scaled_f64(const double* x, double gain, Lanes<double>::V) {
  return load<Lanes<double>::V>(x) * gain;
}
inline Lanes<float>::V scaled_f64(const double* x, double gain, Lanes<float>::V) {
  Lanes<float>::V out;
  for (int l = 0; l < kWidth<float>; ++l) out[l] = static_cast<float>(x[l] * gain);
  return out;
}
template <class S>
inline void scale_f64(double* x, double gain) {
  for (int l = 0; l < kWidth<S>; ++l) x[l] = x[l] * gain;
}

// Per lane the first index of the largest margin > 0 seen so far (strict >, neurons in
// increasing order), reduced at the end to the smallest index of the largest margin.
template <class S>
struct ArgMax {
  typedef typename Lanes<S>::V V;
  typedef typename Lanes<S>::I I;
  V best = V{};
  I index = I{} - 1;
  const I iota = make_iota();
  static I make_iota() {
    I v = I{};
    for (int l = 0; l < kWidth<S>; ++l) v[l] = l;
    return v;
  }
  void add(V margin, long first) {
    const I idx = iota + static_cast<typename Lanes<S>::Index>(first);
    const auto gt = margin > best;
    best = gt ? margin : best;
    index = gt ? idx : index;
  }
  // Lane-wise union with the arg-max of other neurons (either order of indices).
  void merge(const ArgMax& o) {
    const auto take = (o.best > best) | ((o.best == best) & (o.index < index));
    best = take ? o.best : best;
    index = take ? o.index : index;
  }
  long result() const {
    S v = 0;
    long at = -1;
    for (int l = 0; l < kWidth<S>; ++l) {
      if (best[l] > v) {
        v = best[l];
        at = index[l];
      } else if (best[l] == v && v > 0 && index[l] < at) {
        at = index[l];
      }
    }
    return at;
  }
};

// One block of kLanes neurons starting at neuron `first`.
template <class S>
struct Block {
  const S* panel;  // the first block's weights
  S* V;
  const S* T;
  double* r;
  const double* noise;
  long first;
};

// At most 8 vectors accumulate at once (16 registers: accumulators, a load, w_j), so a
// block of kParts vectors is done in chunks of kChunk parts.
template <class S>
constexpr int kChunk = kParts<S> < 8 ? kParts<S> : 8;

// c[p] = sum_j G_j w_j over parts p0 .. p0 + kChunk of the block, from 0 in row order
// (Eigen's GEMV order). The kChunk sums are independent add chains.
template <class S>
inline void weighted_rows(const S* panel, int m, const S* w, int p0, typename Lanes<S>::V (&c)[kChunk<S>]) {
  typedef typename Lanes<S>::V V;
  for (int p = 0; p < kChunk<S>; ++p) c[p] = V{};
  for (int j = 0; j < m; ++j) {
    const S wj = w[j];
    for (int p = 0; p < kChunk<S>; ++p) c[p] = c[p] + load<V>(panel + j * kLanes + (p0 + p) * kWidth<S>) * wj;
  }
}

template <class S>
inline void step_block(const Block<S>& b, int m, const StepPass<S>& a, ArgMax<S>& am) {
  typedef typename Lanes<S>::V V;
  for (int p0 = 0; p0 < kParts<S>; p0 += kChunk<S>) {
    V c[kChunk<S>];
    weighted_rows(b.panel, m, a.w, p0, c);
    for (int p = 0; p < kChunk<S>; ++p) {
      const long o = static_cast<long>(p0 + p) * kWidth<S>;
      V v = load<V>(b.V + o) * a.decay;
      v = v + c[p];
      if (a.use_rate_gain) v = v + scaled_f64(b.r + o, a.rate_gain, v);
      if (b.noise) v = v + scaled_f64(b.noise + o, a.noise_gain, v);
      const V t = load<V>(b.T + o);  // loads before the stores: no 4 KiB aliasing stalls
      store(b.V + o, v);
      scale_f64<S>(b.r + o, a.rate_decay);
      am.add(v - t, b.first + o);
    }
  }
}

template <class S>
inline void spike_block(const Block<S>& b, int m, const SpikePass<S>& a, ArgMax<S>& am) {
  typedef typename Lanes<S>::V V;
  for (int p0 = 0; p0 < kParts<S>; p0 += kChunk<S>) {
    V c[kChunk<S>];
    weighted_rows(b.panel, m, a.g, p0, c);
    for (int p = 0; p < kChunk<S>; ++p) {
      const long o = static_cast<long>(p0 + p) * kWidth<S>;
      const V v = load<V>(b.V + o) - c[p];
      const V t = load<V>(b.T + o);  // before the store: no 4 KiB aliasing stall
      store(b.V + o, v);
      am.add(v - t, b.first + o);
    }
  }
}

// Drives a per-block operation over the panel: the full blocks as kSegments
// interleaved runs of consecutive blocks (kSegments sequential streams in flight: one
// stream alone leaves the memory bandwidth unused at large N; each segment keeps its own
// arg-max, merged at the end), then the partial block through padded copies (weights 0,
// T = +inf), so every neuron goes through the same lane code.
constexpr long kSegments = 4;

template <class S, class Op>
long over_panel(const Panel<S>& p, S* V, const S* T, double* r, const double* noise, const Op& op) {
  const long full = p.N / kLanes, stride = static_cast<long>(p.m) * kLanes;
  auto at = [&](long b) {
    const long k = b * kLanes;
    return Block<S>{p.data + b * stride, V + k, T + k, r ? r + k : nullptr, noise ? noise + k : nullptr, k};
  };
  ArgMax<S> am[kSegments];
  const long per = full / kSegments;
  for (long b = 0; b < per; ++b)
    for (long g = 0; g < kSegments; ++g) op.run(at(g * per + b), am[g]);
  ArgMax<S>& last = am[kSegments - 1];
  for (long b = kSegments * per; b < full; ++b) op.run(at(b), last);
  const long k = full * kLanes, rest = p.N - k;
  if (rest > 0) {
    S Vt[kLanes] = {}, Tt[kLanes];
    double rt[kLanes] = {}, nt[kLanes] = {};
    for (int l = 0; l < kLanes; ++l) Tt[l] = __builtin_inf();
    for (long l = 0; l < rest; ++l) {
      Vt[l] = V[k + l];
      Tt[l] = T[k + l];
      if (r) rt[l] = r[k + l];
      if (noise) nt[l] = noise[k + l];
    }
    op.run(Block<S>{p.data + full * stride, Vt, Tt, r ? rt : nullptr, noise ? nt : nullptr, k}, last);
    for (long l = 0; l < rest; ++l) {
      V[k + l] = Vt[l];
      if (r) r[k + l] = rt[l];
    }
  }
  for (long g = 1; g < kSegments; ++g) am[0].merge(am[g]);
  return am[0].result();
}

template <class S>
struct StepOp {
  const StepPass<S>& a;
  int m;
  void run(const Block<S>& b, ArgMax<S>& am) const { step_block(b, m, a, am); }
};

template <class S>
struct SpikeOp {
  const SpikePass<S>& a;
  int m;
  void run(const Block<S>& b, ArgMax<S>& am) const { spike_block(b, m, a, am); }
};

template <class S>
long step_pass(const Panel<S>& p, const StepPass<S>& a) {
  return over_panel(p, a.V, a.T, a.r, a.noise, StepOp<S>{a, p.m});
}

template <class S>
long spike_pass(const Panel<S>& p, const SpikePass<S>& a) {
  return over_panel(p, a.V, a.T, nullptr, nullptr, SpikeOp<S>{a, p.m});
}

extern const KernelSet kKernels;  // external linkage: network_kernels.cpp picks it
const KernelSet kKernels = {kLevelName, &step_pass<double>, &spike_pass<double>, &step_pass<float>,
                            &spike_pass<float>};
