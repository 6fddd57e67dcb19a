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
  // As double vectors: a loop over the lanes stayed scalar (4 loads, multiplies and stores).
  typedef Lanes<double>::V D;
  for (int l = 0; l < kWidth<S>; l += kWidth<double>) store(x + l, load<D>(x + l) * gain);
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
  void add(V margin, long first) { add_at(margin, iota + static_cast<typename Lanes<S>::Index>(first)); }
  // The same with the lanes' indices given (a loop that carries them in a vector).
  void add_at(V margin, I idx) {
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

// The step's terms after the decoder sum c, per lane, as step_block and deferred_block do
// them: V = V decay; V = V + c; [+ rate term]; [+ noise term]. The pass's scalars are kept
// as locals: read through the pass, they were loaded again after every store to V (which,
// for the compiler, might alias them).
template <class S>
struct StepTerms {
  typedef typename Lanes<S>::V V;
  S decay;
  double rate_gain, noise_gain, rate_decay;
  bool use_rate_gain;
  explicit StepTerms(const StepPass<S>& a)
      : decay(a.decay), rate_gain(a.rate_gain), noise_gain(a.noise_gain), rate_decay(a.rate_decay),
        use_rate_gain(a.use_rate_gain) {}
  V apply(V v, V c, const Block<S>& b, long o) const {
    v = v * decay;
    v = v + c;
    if (use_rate_gain) v = v + scaled_f64(b.r + o, rate_gain, v);
    if (b.noise) v = v + scaled_f64(b.noise + o, noise_gain, v);
    return v;
  }
};

template <class S>
inline void step_block(const Block<S>& b, int m, const StepPass<S>& a, ArgMax<S>& am) {
  typedef typename Lanes<S>::V V;
  const StepTerms<S> terms(a);
  for (int p0 = 0; p0 < kParts<S>; p0 += kChunk<S>) {
    V c[kChunk<S>];
    weighted_rows(b.panel, m, a.w, p0, c);
    for (int p = 0; p < kChunk<S>; ++p) {
      const long o = static_cast<long>(p0 + p) * kWidth<S>;
      const V v = terms.apply(load<V>(b.V + o), c[p], b, o);
      const V t = load<V>(b.T + o);  // loads before the stores: no 4 KiB aliasing stalls
      store(b.V + o, v);
      scale_f64<S>(b.r + o, terms.rate_decay);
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

// Drives a per-block operation over the panel: the full blocks as kStreams (default
// kSegments) interleaved runs of consecutive blocks (sequential streams in flight: one
// stream alone leaves the memory bandwidth unused at large N; each segment keeps its own
// arg-max, merged at the end), then the partial block through padded copies (weights 0,
// T = +inf), so every neuron goes through the same lane code.
constexpr long kSegments = 4;

template <class S, class Op, long kStreams = kSegments>
long over_panel(const Panel<S>& p, S* V, const S* T, double* r, const double* noise, const Op& op) {
  const long full = p.N / kLanes, stride = static_cast<long>(p.m) * kLanes;
  auto at = [&](long b) {
    const long k = b * kLanes;
    return Block<S>{p.data + b * stride, V + k, T + k, r ? r + k : nullptr, noise ? noise + k : nullptr, k};
  };
  ArgMax<S> am[kStreams];
  const long per = full / kStreams;
  for (long b = 0; b < per; ++b)
    for (long g = 0; g < kStreams; ++g) op.run(at(g * per + b), am[g]);
  ArgMax<S>& last = am[kStreams - 1];
  for (long b = kStreams * per; b < full; ++b) op.run(at(b), last);
  const long k = full * kLanes, rest = p.N - k;
  if (rest > 0) {
    // Block copies (memcpy: this runs every pass, and N = 350 has 30 neurons here).
    S Vt[kLanes], Tt[kLanes];
    double rt[kLanes], nt[kLanes];
    const std::size_t bytes = static_cast<std::size_t>(rest) * sizeof(S), bytes_d = static_cast<std::size_t>(rest) * sizeof(double);
    std::memcpy(Vt, V + k, bytes);
    std::memcpy(Tt, T + k, bytes);
    for (long l = rest; l < kLanes; ++l) Vt[l] = 0, Tt[l] = __builtin_inf(), rt[l] = 0, nt[l] = 0;
    if (r) std::memcpy(rt, r + k, bytes_d);
    if (noise) std::memcpy(nt, noise + k, bytes_d);
    op.run(Block<S>{p.data + full * stride, Vt, Tt, r ? rt : nullptr, noise ? nt : nullptr, k}, last);
    std::memcpy(V + k, Vt, bytes);
    if (r) std::memcpy(r + k, rt, bytes_d);
  }
  for (long g = 1; g < kStreams; ++g) am[0].merge(am[g]);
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

void gram_column(const Panel<double>& p, const double* g, double* out) {
  typedef Lanes<double>::V V;
  constexpr int W = kWidth<double>;
  const long stride = static_cast<long>(p.m) * kLanes;
  for (long k = 0; k < p.N; k += kLanes) {  // the partial block's panel is padded with zeros
    const double* block = p.data + (k / kLanes) * stride;
    for (int p0 = 0; p0 < kParts<double>; p0 += kChunk<double>) {
      V c[kChunk<double>];
      weighted_rows(block, p.m, g, p0, c);
      for (int q = 0; q < kChunk<double>; ++q) {
        const long o = k + static_cast<long>(p0 + q) * W;
        if (o + W <= p.N) {
          store(out + o, c[q]);
        } else {
          for (int l = 0; o + l < p.N; ++l) out[o + l] = c[q][l];
        }
      }
    }
  }
}

long spike_gram(const GramSpikePass& a) {
  typedef Lanes<double>::V V;
  typedef Lanes<double>::I I;
  constexpr long W = kWidth<double>;
  // kGramChains arg-max accumulators over consecutive vectors, merged at the end (the
  // per-lane first index of the largest margin, then the smallest index of the largest:
  // the same neuron as one accumulator). One accumulator is a compare-and-blend chain
  // through every vector; four run side by side (2.1x at N = 350, docs/notes/performance.md).
  constexpr long kGramChains = 4;
  double* Vp = a.V;  // locals: through `a` they were reloaded after every store to V
  const double *Tp = a.T, *col = a.col;
  const long N = a.N;
  ArgMax<double> am[kGramChains];
  I index = ArgMax<double>::make_iota();
  const I next = I{} + static_cast<Lanes<double>::Index>(W);
  auto vector_at = [&](long o, ArgMax<double>& chain) {  // the W neurons from o
    const V v = load<V>(Vp + o) - load<V>(col + o);
    const V t = load<V>(Tp + o);
    store(Vp + o, v);
    chain.add_at(v - t, index);
    index += next;
  };
  long i = 0;
  for (; i + kGramChains * W <= N; i += kGramChains * W)
    for (long c = 0; c < kGramChains; ++c) vector_at(i + c * W, am[c]);
  for (; i + W <= N; i += W) vector_at(i, am[0]);
  for (long c = 1; c < kGramChains; ++c) am[0].merge(am[c]);
  // The lanes' result, then the last N mod W neurons (higher indices: a tie keeps the lanes').
  long best = am[0].result();
  double best_margin = best >= 0 ? Vp[best] - Tp[best] : 0.0;
  for (; i < N; ++i) {
    Vp[i] = Vp[i] - col[i];
    const double margin = Vp[i] - Tp[i];
    if (margin > best_margin) best_margin = margin, best = i;
  }
  return best;
}

// A prefetch of the line `bytes` past p. The address is formed as an integer: the blocks
// ahead may lie past the end of the array (the last blocks, the partial block's copy),
// where pointer arithmetic would be undefined; a prefetch of any address is harmless.
template <int kWrite>
inline void prefetch_ahead(const void* p, long bytes) {
  __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<std::uintptr_t>(p) + static_cast<std::uintptr_t>(bytes)),
                     kWrite);
}

// The deferred pass (network_kernels.hpp): per chunk of parts, the pending spikes in order
// (the spiker's reset, then its column's sum, exactly the eager spike pass's operations),
// then the step's terms; margins also stored as floats in the block's bound head.
template <class S>
struct DeferredStats {
  typedef typename Lanes<S>::V V;
  typedef typename Lanes<S>::I I;
  V abs_max = V{};
  I nan = I{};
  void add(V v) {
    const V a = v < 0 ? -v : v;
    abs_max = a > abs_max ? a : abs_max;  // NaN: not counted here, but in `nan`
    nan |= v != v;
  }
};

template <class S, bool kStep>
inline void deferred_block(const Block<S>& b, int m, const DeferredPass<S>& a, const StepTerms<S>& terms,
                           ArgMax<S>& am, DeferredStats<S>& st) {
  typedef typename Lanes<S>::V V;
  typedef typename Lanes<S>::I I;
  typedef typename Lanes<S>::Index Index;
  constexpr int W = kWidth<S>, C = kChunk<S>;
  float* margins = reinterpret_cast<float*>(a.bound + (b.first / kLanes) * bound_block_bytes(m));
  {
    // The pending spikes' arithmetic between the loads keeps the out-of-order window from
    // reaching the next blocks; ask for every stream kAhead blocks ahead (at N = 10^6, a
    // kernel microbenchmark: 0.85 x the time with 6 pending spikes, docs/notes/performance.md).
    // Bytes of one block's V (or T), and of its r (or noise), always doubles.
    constexpr long kAhead = 3, kBlockBytes = kLanes * static_cast<long>(sizeof(S)), kRateBytes = kLanes * 8;
    for (long i = 0; i < kBlockBytes * m; i += 64) prefetch_ahead<0>(b.panel, kAhead * kBlockBytes * m + i);
    for (long i = kAhead * kBlockBytes; i < (kAhead + 1) * kBlockBytes; i += 64) {
      prefetch_ahead<1>(b.V, i);
      prefetch_ahead<0>(b.T, i);
    }
    if (kStep)
      for (long i = kAhead * kRateBytes; i < (kAhead + 1) * kRateBytes; i += 64) {
        prefetch_ahead<1>(b.r, i);
        prefetch_ahead<0>(b.noise, i);
      }
  }
  const V reset = V{} + a.reset;
  const I iota = ArgMax<S>::make_iota();
  for (int p0 = 0; p0 < kParts<S>; p0 += C) {
    V v[C];
    for (int p = 0; p < C; ++p) v[p] = load<V>(b.V + (p0 + p) * W);
    for (int t = 0; t < a.p; ++t) {
      V c[C];
      weighted_rows(b.panel, m, a.pending + static_cast<long>(t) * m, p0, c);
      const I spiker = I{} + static_cast<Index>(a.pending_neuron[t] - b.first - static_cast<long>(p0) * W);
      for (int p = 0; p < C; ++p) {
        const V r = (iota + static_cast<Index>(p * W)) == spiker ? reset : V{};
        v[p] = (v[p] - r) - c[p];
      }
    }
    V c[C];
    if (kStep) weighted_rows(b.panel, m, a.step.w, p0, c);
    for (int p = 0; p < C; ++p) {
      const long o = static_cast<long>(p0 + p) * W;
      const V x = kStep ? terms.apply(v[p], c[p], b, o) : v[p];
      const V t = load<V>(b.T + o);
      store(b.V + o, x);
      if (kStep) scale_f64<S>(b.r + o, terms.rate_decay);
      const V margin = x - t;
      am.add(margin, b.first + o);
      for (int l = 0; l < W; ++l) margins[o + l] = static_cast<float>(margin[l]);
      st.add(x);
    }
  }
}

template <class S, bool kStep>
struct DeferredOp {
  const DeferredPass<S>& a;
  int m;
  StepTerms<S> terms;
  DeferredStats<S>* st;
  void run(const Block<S>& b, ArgMax<S>& am) const { deferred_block<S, kStep>(b, m, a, terms, am, *st); }
};

template <class S, bool kStep>
long deferred_pass_of(const Panel<S>& p, const DeferredPass<S>& a) {
  DeferredStats<S> st;
  const StepPass<S>& s = a.step;
  // One stream, not kSegments: with the pending spikes' arithmetic between the loads,
  // four interleaved streams ran 1.15-1.2x slower at N = 10^6 (docs/notes/performance.md).
  const long best = over_panel<S, DeferredOp<S, kStep>, 1>(p, s.V, s.T, kStep ? s.r : nullptr, kStep ? s.noise : nullptr,
                                                           DeferredOp<S, kStep>{a, p.m, StepTerms<S>(s), &st});
  double mx = 0;
  bool nan = false;
  for (int l = 0; l < kWidth<S>; ++l) {
    mx = st.abs_max[l] > mx ? st.abs_max[l] : mx;
    nan = nan || st.nan[l] != 0;
  }
  *a.abs_max = mx;
  *a.any_nan = nan;
  return best;
}

template <class S>
long deferred_pass(const Panel<S>& p, const DeferredPass<S>& a) {
  return a.with_step ? deferred_pass_of<S, true>(p, a) : deferred_pass_of<S, false>(p, a);
}

// kWidth<float> int8 codes as floats. GCC splits the generic conversion of a 4- or 8-byte
// vector into scalar conversions, so AVX2 gets its two instructions by name.
inline Lanes<float>::V codes_as_floats(const std::int8_t* q) {
#if defined(__AVX2__)
  return reinterpret_cast<Lanes<float>::V>(
      _mm256_cvtepi32_ps(_mm256_cvtepi8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(q)))));
#else
  Lanes<float>::V out;
  for (int l = 0; l < kWidth<float>; ++l) out[l] = q[l];
  return out;
#endif
}

// bound_search (network_kernels.hpp), in float lanes; the lists kept short by tau.
bool bound_search(BoundSearch& a) {
  typedef Lanes<float>::V F;
  constexpr int W = kWidth<float>, P = kLanes / W;
  const long blocks = (a.N + kLanes - 1) / kLanes, bytes = bound_block_bytes(a.m);
  const float scale_slack = a.scale_slack, rel = a.rel_slack, abs_slack = a.abs_slack;
  const float* s = a.s;
  const int m = a.m;
  float tau = 0;
  long count = 0;
  bool full = false;
  auto run = [&](long blk) {
    const unsigned char* base = a.bound + blk * bytes;
    // This segment's block two ahead (a microbenchmark at N = 10^6: 0.7 x the time).
    for (long i = 0; i < bytes; i += 64) prefetch_ahead<0>(base, 2 * bytes + i);
    const float* M = reinterpret_cast<const float*>(base);
    const float* scale = M + kLanes;
    const std::int8_t* q = reinterpret_cast<const std::int8_t*>(base + kBoundHead);
    F d[P];
    for (int p = 0; p < P; ++p) d[p] = F{};
    for (int j = 0; j < m; ++j) {
      const float sj = s[j];
      for (int p = 0; p < P; ++p) d[p] = d[p] + codes_as_floats(q + j * kLanes + p * W) * sj;
    }
    F U[P], hi = F{} - __builtin_inff(), lo = hi;
    for (int p = 0; p < P; ++p) {
      const F mk = load<F>(M + p * W), sk = load<F>(scale + p * W);
      const F ak = sk * d[p], diff = mk - ak;
      const F slack = sk * scale_slack + rel * ((mk < 0 ? -mk : mk) + (ak < 0 ? -ak : ak)) + abs_slack;
      U[p] = diff + slack;
      const F L = diff - slack;
      hi = U[p] > hi ? U[p] : hi;
      lo = L > lo ? L : lo;
    }
    float h = hi[0], l = lo[0];
    for (int k = 1; k < W; ++k) h = hi[k] > h ? hi[k] : h, l = lo[k] > l ? lo[k] : l;
    if (h > 0 && h >= tau) {
      for (int p = 0; p < P; ++p)
        for (int k = 0; k < W; ++k) {
          const float u = U[p][k];
          if (!(u > 0 && u >= tau)) continue;
          if (count == a.cap) {  // keep those still at or above tau
            long kept = 0;
            for (long i = 0; i < count; ++i)
              if (a.upper[i] >= tau) a.listed[kept] = a.listed[i], a.upper[kept++] = a.upper[i];
            count = kept;
            if (count == a.cap) {
              full = true;
              return;
            }
          }
          a.listed[count] = blk * kLanes + p * W + k;
          a.upper[count++] = u;
        }
    }
    if (l > tau) tau = l;
  };
  // kSegments interleaved runs of blocks, as over_panel (one stream leaves bandwidth unused).
  // The two loops stay separate: one helper for both, with over_panel's work in a lambda,
  // cost the N = 350 run 2.4 % more instructions (callgrind).
  const long per = blocks / kSegments;
  for (long b = 0; b < per && !full; ++b)
    for (long g = 0; g < kSegments && !full; ++g) run(g * per + b);
  for (long b = kSegments * per; b < blocks && !full; ++b) run(b);
  a.count = count;
  return !full;
}

// The paper-code RK4 passes (network_kernels.hpp) on a neuron group of type T: one
// vector of kWidth<double> neurons or, for the last N mod kWidth, one double. The same
// source for both, so a lane does exactly what the scalar tail does.
template <bool kNoisy, bool kSpiked, class T>
inline T paper_voltage(const PaperVoltagePass& a, T v, T c, T s, T xi1, T xi2, T xi3, T xi4, T gts) {
  const double neg_lam = -a.lam;
  if (kSpiked) c = (c - gts) - a.reset_self * s;
  auto f = [&](T x, T noise) {
    T out = neg_lam * x + c;
    if (kNoisy) out = out + a.sigma * noise;
    return a.h * out;
  };
  const T k1 = f(v, xi1);
  const T k2 = f(v + 0.5 * k1, xi2);
  const T k3 = f(v + 0.5 * k2, xi3);
  const T k4 = f(v + k3, xi4);
  return v + (((k1 + 2.0 * k2) + 2.0 * k3) + k4) / 6.0;
}

template <class T>
inline T load_or_zero(const double* p, long i) {
  return p ? load<T>(p + i) : T{};
}
template <>
inline double load_or_zero<double>(const double* p, long i) {
  return p ? p[i] : 0.0;
}

// kNoisy: the four stage draws; kOneDraw: the noise-free stages plus one draw.
template <bool kNoisy, bool kSpiked, bool kOneDraw = false>
void paper_voltages_of(const PaperVoltagePass& a) {
  typedef Lanes<double>::V V;
  constexpr long W = kWidth<double>;
  const long N = a.N;
  const double* xi[4] = {};
  if (kNoisy)
    for (int st = 0; st < 4; ++st) xi[st] = a.xi + st * N;
  auto group = [&](auto zero, long i) {
    typedef decltype(zero) T;
    const T v = load_or_zero<T>(a.V, i);
    T out = paper_voltage<kNoisy, kSpiked, T>(
        a, v, load_or_zero<T>(a.drive, i), load_or_zero<T>(kSpiked ? a.s : nullptr, i), load_or_zero<T>(xi[0], i),
        load_or_zero<T>(xi[1], i), load_or_zero<T>(xi[2], i), load_or_zero<T>(xi[3], i),
        load_or_zero<T>(kSpiked ? a.gts : nullptr, i));
    if (kOneDraw) out = out + a.one_draw_gain * load_or_zero<T>(a.xi, i);
    if constexpr (sizeof(T) == sizeof(double))
      a.V[i] = out;
    else
      store(a.V + i, out);
  };
  long i = 0;
  for (; i + W <= N; i += W) group(V{}, i);
  for (; i < N; ++i) group(0.0, i);
}

void paper_voltages(const PaperVoltagePass& a) {
  const bool noisy = a.xi != nullptr, spiked = a.gts != nullptr;
  if (noisy && a.one_draw) {
    if (spiked)
      paper_voltages_of<false, true, true>(a);
    else
      paper_voltages_of<false, false, true>(a);
  } else if (noisy && spiked)
    paper_voltages_of<true, true>(a);
  else if (noisy)
    paper_voltages_of<true, false>(a);
  else if (spiked)
    paper_voltages_of<false, true>(a);
  else
    paper_voltages_of<false, false>(a);
}

// h and -lam passed by value: the loops below keep them (and their arrays) in registers,
// where reading them through the pass would reload them after every store.
// kU independent groups (vectors, or one double) stage by stage, so that their RK4
// chains, each about 70 cycles of dependent latency with its division, run side by side
// instead of one after another in the out-of-order window. Every lane sees the same
// operations in the same order as a single group. (The voltage pass, written the same
// way, timed no faster: its loads already give the window independent work.)
template <int kU, class T>
inline void paper_rates(double h, double neg_lam, const T* r, const T* s, T* out) {
  T q1[kU], q2[kU], q3[kU], q4[kU];
  for (int u = 0; u < kU; ++u) q1[u] = h * (neg_lam * r[u] + s[u]);
  for (int u = 0; u < kU; ++u) q2[u] = h * (neg_lam * (r[u] + 0.5 * q1[u]) + s[u]);
  for (int u = 0; u < kU; ++u) q3[u] = h * (neg_lam * (r[u] + 0.5 * q2[u]) + s[u]);
  for (int u = 0; u < kU; ++u) q4[u] = h * (neg_lam * (r[u] + q3[u]) + s[u]);
  for (int u = 0; u < kU; ++u) out[u] = r[u] + (((q1[u] + 2.0 * q2[u]) + 2.0 * q3[u]) + q4[u]) / 6.0;
}

// The lanes of a comparison result as bits (lane l at bit l): one movemask where the
// level has it, else lane by lane.
template <int kBytes>
struct LaneMask {
  template <class I>
  static int of(I fire) {
    int mask = 0;
    for (int l = 0; l < kBytes / 8; ++l) mask |= static_cast<int>(fire[l] & 1) << l;
    return mask;
  }
};
#if defined(__AVX2__)
template <>
struct LaneMask<32> {
  template <class I>
  static int of(I fire) { return _mm256_movemask_pd(reinterpret_cast<__m256d>(fire)); }
};
#endif
#if defined(__SSE2__)
template <>
struct LaneMask<16> {
  template <class I>
  static int of(I fire) { return _mm_movemask_pd(reinterpret_cast<__m128d>(fire)); }
};
#endif

// Lane numbers of the set bits of a kWidth<double>-bit mask, in increasing order (the
// rest 0): a vector's spikes are listed by writing all kWidth entries and advancing the
// count by the number of set bits, with no branch on the mask.
struct SpikeLanes {
  int lane[1 << kWidth<double>][kWidth<double>] = {};
  int count[1 << kWidth<double>] = {};
  constexpr SpikeLanes() {
    for (int mask = 0; mask < (1 << kWidth<double>); ++mask)
      for (int l = 0; l < kWidth<double>; ++l)
        if (mask >> l & 1) lane[mask][count[mask]++] = l;
  }
};
constexpr SpikeLanes kSpikeLanes{};

// One pass, vector by vector: the threshold check, s, the rates, and the spikes listed
// from the vector's mask without a branch (in the published rule's large networks about
// 40 % of the neurons fire a step, at random, so a branch per neuron mispredicts often).
// Silenced neurons carry a NaN threshold (network.cpp), so no flags are read: the
// vector work has no scalar loads, and the out-of-order core overlaps the RK4 chains of
// several vectors (the chain's division bounds it).
long paper_fire_rates(const PaperRatePass& a) {
  typedef Lanes<double>::V V;
  typedef Lanes<double>::I I;
  constexpr long W = kWidth<double>;
  constexpr int kU = 4;  // vectors side by side (paper_rates)
  const double h = a.h, neg_lam = -a.lam;
  const double *Vp = a.V, *Tp = a.T;
  double *rp = a.r, *sp = a.s;
  int* spikes = a.spikes;
  const long N = a.N;
  long count = 0, i = 0;
  auto vectors = [&](auto group) {  // group = integral_constant: this many vectors from i
    constexpr int U = decltype(group)::value;
    V r[U], s[U], out[U];
    for (int u = 0; u < U; ++u) {
      const long o = i + u * W;
      const I fire = load<V>(Vp + o) >= load<V>(Tp + o);  // a NaN (V, or a silenced T) never fires
      s[u] = fire ? V{} + 1.0 : V{};
      r[u] = load<V>(rp + o);
      const int mask = LaneMask<kVectorBytes>::of(fire);
      for (int l = 0; l < W; ++l) spikes[count + l] = static_cast<int>(o) + kSpikeLanes.lane[mask][l];  // count <= o
      count += kSpikeLanes.count[mask];
    }
    paper_rates<U>(h, neg_lam, r, s, out);
    for (int u = 0; u < U; ++u) {
      store(sp + i + u * W, s[u]);
      store(rp + i + u * W, out[u]);
    }
    i += U * W;
  };
  while (i + kU * W <= N) vectors(std::integral_constant<int, kU>{});
  while (i + W <= N) vectors(std::integral_constant<int, 1>{});
  for (; i < N; ++i) {
    const bool fire = Vp[i] >= Tp[i];
    const double s = fire ? 1.0 : 0.0;
    sp[i] = s;
    paper_rates<1>(h, neg_lam, rp + i, &s, rp + i);
    spikes[count] = static_cast<int>(i);
    count += fire;
  }
  return count;
}

// kParts vectors of rows from row i, over kBlocks consecutive column blocks of len
// columns from j0. Each block's sum runs from 0 in ascending column order and is added to
// out after the previous block's, as in Eigen's product; the blocks and row vectors are
// independent chains, interleaved here so that the adds' latencies overlap.
template <int kParts, int kBlocks>
inline void gemv_rows(const ColumnMajorProduct& a, long i, long j0, long len) {
  typedef Lanes<double>::V V;
  constexpr long W = kWidth<double>;
  V c[kBlocks][kParts];
  for (int k = 0; k < kBlocks; ++k)
    for (int p = 0; p < kParts; ++p) c[k][p] = V{};
  for (long t = 0; t < len; ++t) {
    for (int k = 0; k < kBlocks; ++k) {
      const long j = j0 + k * len + t;
      const double b = a.x[j];
      const double* col = a.A + j * a.rows + i;
      for (int p = 0; p < kParts; ++p) c[k][p] = c[k][p] + load<V>(col + p * W) * b;
    }
  }
  for (int k = 0; k < kBlocks; ++k)
    for (int p = 0; p < kParts; ++p) store(a.out + i + p * W, load<V>(a.out + i + p * W) + c[k][p] * a.alpha);
}

// Every row over kBlocks blocks of len columns from j0: eight vectors at a time, then the
// remaining one to seven, then scalar rows.
template <int kBlocks>
void gemv_blocks(const ColumnMajorProduct& a, long j0, long len) {
  constexpr long W = kWidth<double>;
  long i = 0;
  constexpr int kParts = 8 / kBlocks;  // eight accumulators in all
  for (; i + 8 * W <= a.rows; i += 8 * W)
    for (int h = 0; h < kBlocks; ++h) gemv_rows<kParts, kBlocks>(a, i + h * kParts * W, j0, len);
  switch ((a.rows - i) / W) {
    case 7: gemv_rows<4, kBlocks>(a, i, j0, len), gemv_rows<3, kBlocks>(a, i + 4 * W, j0, len); break;
    case 6: gemv_rows<3, kBlocks>(a, i, j0, len), gemv_rows<3, kBlocks>(a, i + 3 * W, j0, len); break;
    case 5: gemv_rows<3, kBlocks>(a, i, j0, len), gemv_rows<2, kBlocks>(a, i + 3 * W, j0, len); break;
    case 4: gemv_rows<4, kBlocks>(a, i, j0, len); break;
    case 3: gemv_rows<3, kBlocks>(a, i, j0, len); break;
    case 2: gemv_rows<2, kBlocks>(a, i, j0, len); break;
    case 1: gemv_rows<1, kBlocks>(a, i, j0, len); break;
    default: break;
  }
  i += ((a.rows - i) / W) * W;
  for (; i < a.rows; ++i) {
    for (int k = 0; k < kBlocks; ++k) {
      double c = 0;
      for (long j = j0 + k * len; j < j0 + (k + 1) * len; ++j) c = c + a.A[j * a.rows + i] * a.x[j];
      a.out[i] = a.out[i] + c * a.alpha;
    }
  }
}

void gemv_add(const ColumnMajorProduct& a) {
  if (a.cols <= 0) return;  // nothing to add (and a block of 0 columns would not advance)
  const long per_block = a.cols < 128 ? a.cols : (a.rows * static_cast<long>(sizeof(double)) < 32000 ? 16 : 4);
  long j0 = 0;
  // Two full blocks at a time while there are two (Eigen's block order is kept: a row's
  // first block is added before its second), then the last, possibly shorter, block.
  for (; j0 + 2 * per_block <= a.cols; j0 += 2 * per_block) gemv_blocks<2>(a, j0, per_block);
  for (; j0 < a.cols; j0 += per_block) gemv_blocks<1>(a, j0, per_block < a.cols - j0 ? per_block : a.cols - j0);
}

// kVectors vectors of neurons from neuron i (T: a vector, or double for one neuron); each
// lane does the scalar order of TransposedProduct, the vectors side by side so that their
// add chains overlap.
template <int kVectors, class T>
inline void transposed_rows(const TransposedProduct& a, long i) {
  constexpr long W = sizeof(T) / sizeof(double);
  const long pairs_end = a.m - a.m % 2;
  T even[kVectors], odd[kVectors];
  for (int v = 0; v < kVectors; ++v) even[v] = odd[v] = T{};
  for (long j = 0; j < pairs_end; j += 2) {
    const double* g0 = a.Gt + j * a.N + i;
    const double* g1 = g0 + a.N;
    const double x0 = a.x[j], x1 = a.x[j + 1];
    for (int v = 0; v < kVectors; ++v) {
      even[v] = load_or_zero<T>(g0, v * W) * x0 + even[v];
      odd[v] = load_or_zero<T>(g1, v * W) * x1 + odd[v];
    }
  }
  for (int v = 0; v < kVectors; ++v) {
    T c = even[v] + odd[v];
    if (pairs_end < a.m) c = c + load_or_zero<T>(a.Gt + pairs_end * a.N + i, v * W) * a.x[pairs_end];
    c = 0.0 + c;
    if constexpr (sizeof(T) == sizeof(double))
      a.out[i + v] = c;
    else
      store(a.out + i + v * W, c);
  }
}

void transposed_gemv(const TransposedProduct& a) {
  typedef Lanes<double>::V V;
  constexpr long W = kWidth<double>;
  long i = 0;
  for (; i + 4 * W <= a.N; i += 4 * W) transposed_rows<4, V>(a, i);
  for (; i + W <= a.N; i += W) transposed_rows<1, V>(a, i);
  for (; i < a.N; ++i) transposed_rows<1, double>(a, i);
}

// Index of the first non-finite value, or -1. Checked every step, so the common all-finite
// case is one branch-free pass over the bits, which the compiler vectorises at this level's
// width (SSE2 has no 64-bit compare, hence the arithmetic): an exponent field e plus one unit
// of it carries into the sign bit exactly when e is all ones (inf or NaN); the index is
// searched for only when that pass found one.
template <class Bits, class S>
long first_non_finite(const S* v, long n) {
  static_assert(sizeof(Bits) == sizeof(S), "bit pattern of the same width");
  constexpr int kMantissa = sizeof(S) == 8 ? 52 : 23;
  constexpr Bits kExponent = (sizeof(S) == 8 ? Bits(0x7FF) : Bits(0xFF)) << kMantissa;
  constexpr Bits kSign = Bits(1) << (8 * sizeof(S) - 1);
  Bits any = 0;
  for (long i = 0; i < n; ++i) {
    Bits b;
    std::memcpy(&b, v + i, sizeof b);
    any |= static_cast<Bits>((b & kExponent) + (Bits(1) << kMantissa));
  }
  any &= kSign;
  if (!any) return -1;
  for (long i = 0; i < n; ++i)
    if (!std::isfinite(v[i])) return i;
  return -1;
}

extern const KernelSet kKernels;  // external linkage: network_kernels.cpp picks it
const KernelSet kKernels = {kLevelName, &paper_voltages, &paper_fire_rates, &gemv_add, &transposed_gemv, &step_pass<double>, &spike_pass<double>, &step_pass<float>,
                            &spike_pass<float>, &gram_column, &spike_gram, &deferred_pass<double>,
                            &deferred_pass<float>, &bound_search,
                            &first_non_finite<std::uint64_t, double>,
                            &first_non_finite<std::uint32_t, float>};
