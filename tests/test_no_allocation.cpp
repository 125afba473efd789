// The step loop allocates nothing (docs/performance.md): a run's heap allocations are its
// set-up only, so their count does not depend on the number of steps.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "quadsim/core/simulation.hpp"

namespace {

std::atomic<long long> g_allocations{0};

}  // namespace

// Counting replacements of the global allocation functions for this test binary.
void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace quadsim {
namespace {

/// Receives every sample and keeps a checksum, allocating nothing.
struct ChecksumRecorder final : Recorder {
  double checksum = 0.0;
  void record(const Sample& sample) override { checksum += sample.state[0] + sample.control[0]; }
};

Scenario case3_like(double duration) {
  Scenario s;
  s.name = "alloc";
  s.simulation.duration = duration;
  s.reference[0].sines = {{0.1, 0.4, 0.0}};
  s.reference[3].sines = {{1.0, 1.0, 0.0}};
  s.reference[5].slope = 0.5;
  const double omegas[] = {0.6, 0.7, 0.8, 0.9, 1.0, 1.1};
  for (std::size_t i = 0; i < kChannels; ++i) s.disturbance[i].sines = {{1.3, omegas[i], 0.0}};
  return s;
}

long long allocations_of_run(const Scenario& scenario, Switching switching, IntegratorKind kind,
                             bool record) {
  Scenario s = scenario;
  s.controller.switching = switching;
  s.simulation.integrator = kind;
  ChecksumRecorder recorder;
  RunOptions options;
  options.every = 1;
  options.record = record;
  const long long before = g_allocations.load();
  const RunResult result = simulate(s, options, &recorder);
  const long long count = g_allocations.load() - before;
  EXPECT_EQ(result.status, RunStatus::completed);
  return count;
}

TEST(NoAllocation, StepLoopAllocatesNothing) {
  // GIVEN the same scenario at 100 steps and at 20000 steps
  const Scenario short_run = case3_like(0.01);
  const Scenario long_run = case3_like(2.0);
  for (Switching switching : {Switching::sign, Switching::tanh, Switching::sat}) {
    for (IntegratorKind kind : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (bool record : {true, false}) {
        // WHEN both run THEN they allocate equally often: only during set-up
        const long long few = allocations_of_run(short_run, switching, kind, record);
        const long long many = allocations_of_run(long_run, switching, kind, record);
        EXPECT_EQ(few, many) << "switching " << static_cast<int>(switching) << ", integrator "
                             << static_cast<int>(kind) << ", record " << record;
        EXPECT_LT(many, 64) << "set-up should take a handful of allocations";
      }
    }
  }
}

TEST(NoAllocation, StepsGustsAndSpectraAllocateNothingInTheLoop) {
  // GIVEN case 3 with steps, gusts and spectrum terms (SPEC §12.2) in references and
  // disturbances, over 100 and over 20000 steps (many blocks of 78 steps)
  const auto with_terms = [](double duration) {
    Scenario s = case3_like(duration);
    SpectrumTerm flat;
    flat.band = {0.0, 40.0};
    flat.components = 100;
    flat.level = 0.01;
    for (Signal& d : s.disturbance) d.spectra.assign(1, flat);
    s.reference[4].spectra.assign(1, flat);
    s.reference[4].steps.assign(1, StepTerm{0.005, 0.1});
    s.disturbance[2].gusts.assign(1, GustTerm{0.002, 0.5, 0.3});
    realise_spectra(s);
    return s;
  };
  const Scenario short_run = with_terms(0.01), long_run = with_terms(2.0);
  for (bool record : {true, false}) {
    // WHEN both run THEN they allocate equally often: only during set-up
    EXPECT_EQ(allocations_of_run(short_run, Switching::sign, IntegratorKind::rk4, record),
              allocations_of_run(long_run, Switching::sign, IntegratorKind::rk4, record))
        << "record " << record;
  }
}

TEST(NoAllocation, EveryBeyondThePaperModeAllocatesNothingInItsLoop) {
  // GIVEN the sensor, attitude, rotor (with and without lag), sampled, ESO and
  // mismatch pieces, alone and all at once (SPEC §12.3, §13)
  const auto modes = [](Scenario s, int mode) {
    if (mode == 0 || mode == 6) s.sensors.noise = filled(0.001);
    if (mode == 1 || mode == 6) {
      s.vehicle.horizontal = HorizontalMode::attitude;
      s.reference[0] = {};
    }
    if (mode == 2 || mode == 3 || mode == 6) s.actuators.model = ActuatorModel::rotors;
    if (mode == 3) s.actuators.time_constant = 0.0;
    if (mode == 4 || mode == 6) s.controller.sample_time = 1e-3;
    if (mode == 5 || mode == 6) {
      s.observer.kind = ObserverKind::eso;
      s.controller.model.mass = 1.6;
    }
    return s;
  };
  for (int mode = 0; mode <= 6; ++mode) {
    const Scenario short_run = modes(case3_like(0.01), mode);
    const Scenario long_run = modes(case3_like(2.0), mode);
    for (bool record : {true, false}) {
      // WHEN both run THEN they allocate equally often: only during set-up
      const long long few = allocations_of_run(short_run, Switching::tanh, IntegratorKind::rk4, record);
      const long long many = allocations_of_run(long_run, Switching::tanh, IntegratorKind::rk4, record);
      EXPECT_EQ(few, many) << "mode " << mode << ", record " << record;
    }
  }
}

TEST(NoAllocation, CountingAllocatorSeesAllocations) {
  // The counter is live: a vector growing to 1000 elements allocates.
  const long long before = g_allocations.load();
  std::vector<int> growing;
  for (int i = 0; i < 1000; ++i) growing.push_back(i);
  EXPECT_GT(g_allocations.load() - before, 1);
}

}  // namespace
}  // namespace quadsim
