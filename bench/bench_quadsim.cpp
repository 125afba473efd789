// Micro-benchmarks of the pieces of a run (docs/performance.md). Run from the build:
//   build/quadsim_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
// Whole-process timings are scripts/bench.sh's job.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

#include <complex>
#include <filesystem>
#include <string>
#include <vector>

#include <unsupported/Eigen/FFT>

#include "quadsim/core/arcsine.hpp"
#include "quadsim/core/closed_loop.hpp"
#include "quadsim/core/controller.hpp"
#include "quadsim/core/elementary.hpp"
#include "quadsim/core/exponential.hpp"
#include "quadsim/core/exogenous.hpp"
#include "quadsim/core/integrator.hpp"
#include "quadsim/core/metrics.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/core/sincos.hpp"
#include "quadsim/core/spectrum_terms.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace {

using namespace quadsim;

Scenario load_case(int number) {
  return io::load_scenario_file(std::string(QUADSIM_SOURCE_DIR) + "/configs/case" +
                                std::to_string(number) + ".yaml");
}

/// The closed loop of case 3 at t = 1 s, a little away from the reference.
struct LoopAtOneSecond {
  Scenario scenario = load_case(3);
  ClosedLoop loop{scenario};
  ExogenousSource signals{scenario};
  SensorModel sensor{scenario.sensors, scenario.seed};
  Exogenous exo;
  AugmentedState x = initial();
  AugmentedState initial() {
    signals.at_step(exo);
    return loop.initial_state<AugmentedLayout>(exo, sensor);
  }
  LoopAtOneSecond() {
    signals.seek(10000);
    signals.at_step(exo);
    x[AugmentedLayout::plant + position_index(3)] = 0.8;
    x[AugmentedLayout::plant + velocity_index(3)] = 0.5;
    x[AugmentedLayout::plant + position_index(0)] = 0.03;
  }
};

void BM_RightHandSide(benchmark::State& state) {
  LoopAtOneSecond fixture;
  AugmentedState dx;
  LoopOutputs outputs;
  for (auto _ : state) {
    benchmark::DoNotOptimize(fixture.loop.derivative<AugmentedLayout>(fixture.exo, fixture.sensor, fixture.x, dx, outputs));
    benchmark::DoNotOptimize(dx.data());
  }
}
BENCHMARK(BM_RightHandSide);

void BM_Rk4Step(benchmark::State& state) {
  // One step as simulate() takes it: the signals at the new stage times, the
  // first stage, and the three others.
  LoopAtOneSecond fixture;
  const double dt = fixture.scenario.simulation.dt;
  AugmentedState k1;
  LoopOutputs outputs;
  Rk4Workspace<AugmentedState> workspace;
  Exogenous exo_mid, exo_end;
  for (auto _ : state) {
    AugmentedState x = fixture.x;
    fixture.loop.derivative<AugmentedLayout>(fixture.exo, fixture.sensor, x, k1, outputs);
    fixture.signals.at_midpoint(exo_mid);
    fixture.signals.advance();
    fixture.signals.at_step(exo_end);
    const auto rhs = [&](StagePoint point, const AugmentedState& s, AugmentedState& dx) {
      return fixture.loop.derivative<AugmentedLayout>(point == StagePoint::mid ? exo_mid : exo_end,
                                                      fixture.sensor, s, dx,
                                                      outputs) == ControlFailure::none;
    };
    benchmark::DoNotOptimize(rk4_step(rhs, x, k1, dt, workspace));
    benchmark::DoNotOptimize(x.data());
  }
}
BENCHMARK(BM_Rk4Step);

/// The signals of one RK4 step (t_k + dt/2, then t_{k+1}) with a 256-component flat
/// spectrum on each of the six disturbance channels (configs/beyond/spectrum_bench.yaml):
/// the spectrum block's cost per step, resynchronisations included.
void BM_SpectrumSignalsStep(benchmark::State& state) {
  const Scenario scenario = io::load_scenario_file(std::string(QUADSIM_SOURCE_DIR) +
                                                   "/configs/beyond/spectrum_bench.yaml");
  ExogenousSource signals(scenario);
  Exogenous exo_mid, exo_end;
  for (auto _ : state) {
    signals.at_midpoint(exo_mid);
    signals.advance();
    signals.at_step(exo_end);
    benchmark::DoNotOptimize(exo_mid.disturbance[0] + exo_end.disturbance[5]);
  }
  state.counters["sines"] = 1536;
}
BENCHMARK(BM_SpectrumSignalsStep);

/// A spectrum term's block (spectrum_terms.hpp): the convolution of a chirped
/// input with the transformed kernel, a forward FFT, a pointwise product and an
/// inverse FFT of length L (2048 for dryden_helix's 1024 components), by the
/// project's radix-2 FFT as a single run calls it, and by Eigen's FFT module
/// (unsupported/Eigen/FFT, its default kissfft back end) on the same numbers:
/// what writing the FFT here, once over the lane type, is measured against.
/// The kernel has modulus 1, divided by L for the project's (a single run's
/// kernel is too; Eigen's inverse divides by L itself): so the convolution is
/// unitary, and its output has its input's size.
struct ConvolutionInput {
  explicit ConvolutionInput(std::size_t length)
      : re(length), im(length), kernel_re(length), kernel_im(length), kernel(length) {
    for (std::size_t m = 0; m < length; ++m) {
      re[m] = m < length / 2 ? std::cos(0.001 * static_cast<double>(m * m)) : 0.0;
      im[m] = m < length / 2 ? std::sin(0.001 * static_cast<double>(m * m)) : 0.0;
      kernel[m] = std::polar(1.0, -0.0005 * static_cast<double>(m * m));
      kernel_re[m] = kernel[m].real() / static_cast<double>(length);
      kernel_im[m] = kernel[m].imag() / static_cast<double>(length);
    }
    spectrum_kernel::extend_twiddles(length, twiddle_re, twiddle_im);
  }
  std::vector<double> re, im, kernel_re, kernel_im, twiddle_re, twiddle_im;
  std::vector<std::complex<double>> kernel;
};

void BM_ConvolutionProjectFft(benchmark::State& state) {
  const auto length = static_cast<std::size_t>(state.range(0));
  const ConvolutionInput input(length);
  // In place, as a single run convolves: each iteration convolves the previous
  // one's output. The convolution being unitary, the values keep the input's
  // size (no overflow, no subnormals: a million iterations kept its 2-norm
  // within 5e-12 of the input's), so the loop times the convolution alone,
  // with neither a copy of the input nor PauseTiming's own cost.
  std::vector<double> re = input.re, im = input.im;
  for (auto _ : state) {
    spectrum_kernel::convolve_one(re.data(), im.data(), length, input.kernel_re.data(),
                                  input.kernel_im.data(), input.twiddle_re.data(),
                                  input.twiddle_im.data());
    benchmark::DoNotOptimize(re.data());
    benchmark::DoNotOptimize(im.data());
  }
}
BENCHMARK(BM_ConvolutionProjectFft)->Arg(2048);

void BM_ConvolutionEigenFft(benchmark::State& state) {
  const auto length = static_cast<std::size_t>(state.range(0));
  const ConvolutionInput input(length);
  std::vector<std::complex<double>> in(length), spectrum(length), out(length);
  for (std::size_t m = 0; m < length; ++m) in[m] = {input.re[m], input.im[m]};
  Eigen::FFT<double> fft;
  for (auto _ : state) {
    fft.fwd(spectrum, in);
    for (std::size_t m = 0; m < length; ++m) spectrum[m] *= input.kernel[m];
    fft.inv(out, spectrum);
    benchmark::DoNotOptimize(out.data());
  }
}
BENCHMARK(BM_ConvolutionEigenFft)->Arg(2048);

void BM_FullRun(benchmark::State& state) {
  const Scenario scenario = load_case(static_cast<int>(state.range(0)));
  RunOptions options;
  options.record = false;
  for (auto _ : state) {
    benchmark::DoNotOptimize(simulate(scenario, options, nullptr).metrics.tracking[0].ISE);
  }
  state.counters["steps/s"] = benchmark::Counter(
      static_cast<double>(scenario.steps()), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_FullRun)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);

/// Case 3 stored every 10th step into a recorder that only copies the row: the
/// simulation's own cost of producing a trajectory, without the HDF5 writer.
void BM_FullRunRecording(benchmark::State& state) {
  struct CopyingRecorder final : Recorder {
    std::array<double, io::kTrajectoryRowValues> row{};
    void record(const Sample& sample) override { std::memcpy(row.data(), &sample.time, sizeof(row)); }
  };
  const Scenario scenario = load_case(3);
  RunOptions options;
  options.every = 10;
  CopyingRecorder recorder;
  for (auto _ : state) {
    benchmark::DoNotOptimize(simulate(scenario, options, &recorder).metrics.tracking[0].ISE);
    benchmark::DoNotOptimize(recorder.row[0]);
  }
}
BENCHMARK(BM_FullRunRecording)->Unit(benchmark::kMillisecond);

void BM_MetricsAccumulate(benchmark::State& state) {
  MetricsAccumulator metrics(1e-4);
  const PerChannel e = {0.01, -0.02, 0.003, 0.1, -0.2, 0.05};
  const PerChannel d = {1.3, 1.2, 1.1, 1.0, 0.9, 0.8};
  const PerChannel d_hat = {1.29, 1.21, 1.12, 0.98, 0.91, 0.79};
  const Inputs u = {13.7, 0.01, -0.01, 0.02, 0.1, -0.1};
  double t = 0.0;
  for (auto _ : state) {
    metrics.add(t, e, d, d_hat, u);
    t += 1e-4;
  }
  benchmark::DoNotOptimize(metrics.finish());
}
BENCHMARK(BM_MetricsAccumulate);

// The elementary functions of the loop (docs/design.md, "Elementary functions"):
// the project's sin_cos, arcsine, exponential and fast_tanh against SLEEF's deterministic
// functions with the same guarantee (a value independent of the lane), per pair of
// values, on the arguments attitude mode and the tanh law meet.
/// 1024 pairs of angles and tilt sines, |x| < 0.5.
std::array<simd::Double2, 1024> small_pairs() {
  std::array<simd::Double2, 1024> out;
  for (std::size_t k = 0; k < out.size(); ++k) {
    const double t = static_cast<double>(k);
    out[k] = simd::Double2{0.45 * std::sin(0.01 * t), 0.45 * std::cos(0.013 * t)};
  }
  return out;
}

template <class F>
void run_pairs(benchmark::State& state, F f) {
  const auto x = small_pairs();
  for (auto _ : state) {
    simd::Double2 sum{};
    for (const simd::Double2& pair : x) sum += f(pair);
    benchmark::DoNotOptimize(sum);
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * x.size()));
}

void BM_PairSinCosProject(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) {
    const SinCos2 r = sin_cos(x);
    return r.sin + r.cos;
  });
}
BENCHMARK(BM_PairSinCosProject);
void BM_PairSinCosSleef(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) {
    const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2(x);
    return simd::Double2(r.x) + simd::Double2(r.y);
  });
}
BENCHMARK(BM_PairSinCosSleef);
void BM_PairArcsineProject(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return arcsine(x); });
}
BENCHMARK(BM_PairArcsineProject);
void BM_PairArcsineSleef(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return simd::Double2(Sleef_cinz_asind2_u10sse2(x)); });
}
BENCHMARK(BM_PairArcsineSleef);
void BM_PairExpProject(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return exponential(x); });
}
BENCHMARK(BM_PairExpProject);
void BM_PairExpSleef(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return simd::Double2(Sleef_cinz_expd2_u10sse2(x)); });
}
BENCHMARK(BM_PairExpSleef);
void BM_PairTanhProject(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return fast_tanh(x); });
}
BENCHMARK(BM_PairTanhProject);
void BM_PairTanhSleef(benchmark::State& state) {
  run_pairs(state, [](simd::Double2 x) { return simd::Double2(Sleef_cinz_tanhd2_u10sse2(x)); });
}
BENCHMARK(BM_PairTanhSleef);

void BM_Hdf5RowWriting(benchmark::State& state) {
  // 15001 rows: case 3 at the default output.every = 10, written and renamed.
  const Scenario scenario = load_case(3);
  const std::string yaml = io::to_yaml(scenario);
  const auto path = std::filesystem::temp_directory_path() / "quadsim_bench_rows.h5";
  Sample sample;
  RunResult result;
  for (auto _ : state) {
    io::ResultWriter writer(path, scenario, yaml, true);
    for (long long k = 0; k <= 15000; ++k) {
      sample.step = k * 10;
      sample.time = static_cast<double>(k) * 1e-3;
      for (std::size_t i = 0; i < kPlantStates; ++i) sample.state[i] = std::sin(sample.time + static_cast<double>(i));
      writer.record(sample);
    }
    writer.finish(result);
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(state.iterations() * 15001);
}
BENCHMARK(BM_Hdf5RowWriting)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
