// The lane type of a batched closed loop (docs/design.md, "The lane type"): one
// kernel of the loop for eight scenarios, written once over a lane type of LANES
// doubles, in GCC's vector extensions, std::experimental::simd (GCC 12's
// libstdc++) and Eigen's fixed-size arrays. The kernel is case 3's observer rates
// and sliding-mode terms of the six channels (SPEC §3, §5.1): subtractions,
// products, sign, |e|^(1/2). Built three times (bench/CMakeLists.txt): LANES = 2
// for SSE2, 4 for AVX2, 8 for AVX-512F; each run does eight scenarios' work. The
// label is an FNV-1a digest of the outputs' bits in scenario order: equal labels,
// equal bits, across the three builds too.
//   build/quadsim_bench_lanes_avx2 --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <experimental/simd>
#include <string>

#ifndef LANES
#define LANES 2
#endif

namespace {

namespace stdx = std::experimental;
constexpr int kLanes = LANES;
constexpr int kScenarios = 8;

using VectorExtension = double __attribute__((vector_size(8 * kLanes)));
using Bits = std::int64_t __attribute__((vector_size(8 * kLanes)));
using StandardSimd = stdx::fixed_size_simd<double, kLanes>;
using EigenArray = Eigen::Array<double, kLanes, 1>;

// sqrt, |x| and sign(x) with sign(0) = 0, in each type's own terms.
VectorExtension vector_sqrt(VectorExtension x) {
  VectorExtension r;
  for (int k = 0; k < kLanes; ++k) r[k] = std::sqrt(x[k]);
  return r;
}
VectorExtension vector_abs(VectorExtension x) {
  return reinterpret_cast<VectorExtension>(reinterpret_cast<Bits>(x) & (Bits{} + INT64_MAX));
}
VectorExtension vector_sign(VectorExtension x) {
  const Bits one = reinterpret_cast<Bits>(VectorExtension{} + 1.0);
  const Bits sign = reinterpret_cast<Bits>(x) & (Bits{} + INT64_MIN);
  return reinterpret_cast<VectorExtension>((one | sign) & (x != 0.0));
}
StandardSimd vector_sqrt(StandardSimd x) { return stdx::sqrt(x); }
StandardSimd vector_abs(StandardSimd x) { return stdx::abs(x); }
StandardSimd vector_sign(StandardSimd x) {
  StandardSimd s = 1.0;
  stdx::where(x < 0.0, s) = -1.0;
  stdx::where(x == 0.0, s) = 0.0;
  return s;
}
EigenArray vector_sqrt(const EigenArray& x) { return x.sqrt(); }
EigenArray vector_abs(const EigenArray& x) { return x.abs(); }
EigenArray vector_sign(const EigenArray& x) {
  return (x == 0.0).select(EigenArray::Zero(),
                           (x < 0.0).select(EigenArray::Constant(-1.0), EigenArray::Constant(1.0)));
}

struct Gains {
  double lambda[6], alpha[6], inverse_tau, c[6], k1[6], k2[6], w;
};

/// The inputs by channel: y, q_hat, v_hat, d_hat, f, r, dr, ddr, v_bar.
template <class V>
using Inputs = std::array<std::array<V, 6>, 9>;

template <class V>
[[gnu::noinline]] void kernel(const Gains& g, const Inputs<V>& in, std::array<V, 24>& out) {
  const auto& [y, q_hat, v_hat, d_hat, f, r, dr, ddr, v_bar] = in;
  for (int i = 0; i < 6; ++i) {
    const V e = y[i] - q_hat[i];
    const V s = vector_sign(e);
    const V injection = g.alpha[i] * s;
    out[i] = v_hat[i] + g.lambda[i] * vector_sqrt(vector_abs(e)) * s;
    out[6 + i] = f[i] + injection;
    out[12 + i] = (injection - d_hat[i]) * g.inverse_tau;
    const V e1 = y[i] - r[i];
    const V e2 = v_bar[i] - dr[i];
    const V surface = e2 + g.c[i] * e1;
    out[18 + i] = ddr[i] - g.c[i] * e2 - g.k1[i] * vector_sign(surface) - g.k2[i] * surface -
                  g.w * d_hat[i];
  }
}

template <class V>
void bm_lanes(benchmark::State& state) {
  Gains g{};
  for (int i = 0; i < 6; ++i) {
    g.lambda[i] = 2.0;
    g.alpha[i] = 3.0;
    g.c[i] = 1.5;
    g.k1[i] = 0.7;
    g.k2[i] = 1.2;
  }
  g.inverse_tau = 10.0;
  g.w = 1.0;
  std::array<Inputs<V>, kScenarios / kLanes> in;
  std::array<std::array<V, 24>, kScenarios / kLanes> out;
  for (std::size_t b = 0; b < in.size(); ++b) {
    for (int a = 0; a < 9; ++a) {
      for (int i = 0; i < 6; ++i) {
        double values[kLanes];
        for (int k = 0; k < kLanes; ++k) {
          values[k] = std::sin(0.37 * (a * 6 + i) + 0.11 * (static_cast<int>(b) * kLanes + k));
        }
        std::memcpy(static_cast<void*>(&in[b][a][i]), values, sizeof values);
      }
    }
  }
  for (auto _ : state) {
    for (std::size_t b = 0; b < in.size(); ++b) kernel<V>(g, in[b], out[b]);
    benchmark::DoNotOptimize(out);
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kScenarios);
  // In scenario order, so that the builds' digests compare.
  std::uint64_t digest = 14695981039346656037ULL;
  for (int scenario = 0; scenario < kScenarios; ++scenario) {
    for (const V& value : out[static_cast<std::size_t>(scenario / kLanes)]) {
      const double lane = value[scenario % kLanes];
      unsigned char byte[sizeof lane];
      std::memcpy(byte, &lane, sizeof lane);
      for (const unsigned char b : byte) digest = (digest ^ b) * 1099511628211ULL;
    }
  }
  state.SetLabel(std::to_string(digest));
}

}  // namespace

BENCHMARK(bm_lanes<VectorExtension>)->Name("BM_LaneTypeVectorExtension");
BENCHMARK(bm_lanes<StandardSimd>)->Name("BM_LaneTypeStdExperimentalSimd");
BENCHMARK(bm_lanes<EigenArray>)->Name("BM_LaneTypeEigenArray");
BENCHMARK_MAIN();
