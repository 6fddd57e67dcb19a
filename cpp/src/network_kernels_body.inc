// The fused passes of network_kernels.hpp, written once with GCC/Clang vector types and
// included by each network_kernels_<level>.cpp inside its own namespace, so the compiler
// lowers the same lane-wise operations to that level's instructions. It includes nothing:
// no inline function shared with other files may be compiled here with wider instructions.

typedef double F64Lanes __attribute__((vector_size(kLanes * sizeof(double))));
typedef float F32Lanes __attribute__((vector_size(kLanes * sizeof(float))));
typedef std::int64_t I64Lanes __attribute__((vector_size(kLanes * sizeof(std::int64_t))));
typedef std::int32_t I32Lanes __attribute__((vector_size(kLanes * sizeof(std::int32_t))));

template <class S>
struct Lanes;
template <>
struct Lanes<double> {
  typedef F64Lanes V;
  typedef I64Lanes I;
  typedef std::int64_t Index;
  static V from_f64(F64Lanes x) { return x; }
};
template <>
struct Lanes<float> {
  typedef F32Lanes V;
  typedef I32Lanes I;
  typedef std::int32_t Index;
  static V from_f64(F64Lanes x) { return __builtin_convertvector(x, F32Lanes); }
};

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

// Per lane the first index of the largest margin > 0 seen so far (strict >, blocks in
// increasing index order), reduced at the end to the smallest index of the largest margin.
template <class S>
struct ArgMax {
  typedef typename Lanes<S>::V V;
  typedef typename Lanes<S>::I I;
  V best = V{};
  I index = I{} - 1;
  void add(V margin, long first) {
    const I iota = {0, 1, 2, 3, 4, 5, 6, 7};
    const I idx = iota + static_cast<typename Lanes<S>::Index>(first);
    const auto gt = margin > best;
    best = gt ? margin : best;
    index = gt ? idx : index;
  }
  long result() const {
    S v = 0;
    long at = -1;
    for (int l = 0; l < kLanes; ++l) {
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

// Neuron-major views of NB consecutive blocks starting at neuron `first`.
template <class S>
struct Blocks {
  const S* panel;  // the first block's weights
  S* V;
  const S* T;
  double* r;
  const double* noise;
  long first;
};

// c[q] = sum_j G_j w_j over block q, from 0 in row order (Eigen's GEMV order).
template <int NB, class S>
inline void weighted_rows(const S* panel, int m, const S* w, typename Lanes<S>::V (&c)[NB]) {
  for (int q = 0; q < NB; ++q) c[q] = typename Lanes<S>::V{};
  for (int j = 0; j < m; ++j)
    for (int q = 0; q < NB; ++q)
      c[q] = c[q] + load<typename Lanes<S>::V>(panel + (static_cast<long>(q) * m + j) * kLanes) * w[j];
}

template <int NB, class S>
inline void step_blocks(const Blocks<S>& b, int m, const StepPass<S>& a, ArgMax<S>& am) {
  typedef typename Lanes<S>::V V;
  V c[NB];
  weighted_rows<NB>(b.panel, m, a.w, c);
  for (int q = 0; q < NB; ++q) {
    const long o = static_cast<long>(q) * kLanes;
    V v = load<V>(b.V + o) * a.decay;
    v = v + c[q];
    const F64Lanes r = load<F64Lanes>(b.r + o);
    if (a.use_rate_gain) v = v + Lanes<S>::from_f64(r * a.rate_gain);
    if (b.noise) v = v + Lanes<S>::from_f64(load<F64Lanes>(b.noise + o) * a.noise_gain);
    store(b.V + o, v);
    store(b.r + o, r * a.rate_decay);
    am.add(v - load<V>(b.T + o), b.first + o);
  }
}

template <int NB, class S>
inline void spike_blocks(const Blocks<S>& b, int m, const SpikePass<S>& a, ArgMax<S>& am) {
  typedef typename Lanes<S>::V V;
  V c[NB];
  weighted_rows<NB>(b.panel, m, a.g, c);
  for (int q = 0; q < NB; ++q) {
    const long o = static_cast<long>(q) * kLanes;
    const V v = load<V>(b.V + o) - c[q];
    store(b.V + o, v);
    am.add(v - load<V>(b.T + o), b.first + o);
  }
}

// Drives a per-block operation over the panel: pairs of blocks (two independent add
// chains), then a last full block, then the partial block through padded copies
// (weights 0, T = +inf), so every neuron goes through the same lane code.
template <class S, class Op>
long over_panel(const Panel<S>& p, S* V, const S* T, double* r, const double* noise, const Op& op) {
  ArgMax<S> am;
  const long full = p.N / kLanes, stride = static_cast<long>(p.m) * kLanes;
  auto at = [&](long b) {
    const long k = b * kLanes;
    return Blocks<S>{p.data + b * stride, V + k, T + k, r ? r + k : nullptr, noise ? noise + k : nullptr, k};
  };
  long b = 0;
  for (; b + 2 <= full; b += 2) op.template run<2>(at(b), am);
  for (; b < full; ++b) op.template run<1>(at(b), am);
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
    op.template run<1>(Blocks<S>{p.data + full * stride, Vt, Tt, r ? rt : nullptr, noise ? nt : nullptr, k}, am);
    for (long l = 0; l < rest; ++l) {
      V[k + l] = Vt[l];
      if (r) r[k + l] = rt[l];
    }
  }
  return am.result();
}

template <class S>
struct StepOp {
  const StepPass<S>& a;
  int m;
  template <int NB>
  void run(const Blocks<S>& b, ArgMax<S>& am) const { step_blocks<NB>(b, m, a, am); }
};

template <class S>
struct SpikeOp {
  const SpikePass<S>& a;
  int m;
  template <int NB>
  void run(const Blocks<S>& b, ArgMax<S>& am) const { spike_blocks<NB>(b, m, a, am); }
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
