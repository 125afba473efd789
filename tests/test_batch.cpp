// Batches (quadsim/core/batch.hpp): lane k of simulate_batch() gives what
// simulate() gives for scenario k, bit for bit (status, detail, steps, end time,
// every metric and every recorded sample), on each lane path this CPU runs: the
// paper's four cases, configs/beyond/, random gains and seeds, sensor noise,
// sampled control, partly filled batches, diverging lanes beside completing ones
// and stop requests.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <random>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <thread>
#include <utility>
#include <vector>

#include "quadsim/core/batch.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/core/spectrum.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim {
namespace {

namespace fs = std::filesystem;

enum : std::size_t { kPhi = 0, kTheta, kPsi, kX, kY, kZ };

// --- Bitwise comparison --------------------------------------------------------

/// What differs between a lane and its single run, field by field; doubles by
/// their bit pattern, so that -0.0 differs from 0.0 and NaNs compare by payload.
class Differences {
 public:
  void value(std::string_view name, double batch, double single) {
    if (std::bit_cast<std::uint64_t>(batch) != std::bit_cast<std::uint64_t>(single)) {
      add(std::string(name) + ": batch " + hex(batch) + ", single " + hex(single));
    }
  }
  void values(std::string_view name, std::span<const double> batch,
              std::span<const double> single) {
    for (std::size_t i = 0; i < batch.size(); ++i) {
      value(std::string(name) + "[" + std::to_string(i) + "]", batch[i], single[i]);
    }
  }
  void integer(std::string_view name, long long batch, long long single) {
    if (batch != single) {
      add(std::string(name) + ": batch " + std::to_string(batch) + ", single " +
          std::to_string(single));
    }
  }
  void text(std::string_view name, const std::string& batch, const std::string& single) {
    if (batch != single) {
      add(std::string(name) + ": batch \"" + batch + "\", single \"" + single + "\"");
    }
  }

  [[nodiscard]] bool empty() const { return count_ == 0; }
  [[nodiscard]] std::size_t count() const { return count_; }
  /// The first few differences and how many there are.
  [[nodiscard]] std::string summary() const {
    std::string out = std::to_string(count_) + " differences:";
    for (const std::string& line : shown_) out += "\n  " + line;
    if (count_ > shown_.size()) out += "\n  ...";
    return out;
  }

 private:
  static std::string hex(double value) {
    char text[64];
    std::snprintf(text, sizeof text, "%a (%.17g)", value, value);
    return text;
  }
  void add(std::string line) {
    if (shown_.size() < 12) shown_.push_back(std::move(line));
    ++count_;
  }
  std::vector<std::string> shown_;
  std::size_t count_ = 0;
};

/// Every double member of a metrics struct, by name; the size checks below fail
/// when a member is added without being listed here.
template <class Metrics>
using MetricFields = std::vector<std::pair<std::string_view, double Metrics::*>>;

const MetricFields<TrackingMetrics> kTrackingFields = {
    {"ISE", &TrackingMetrics::ISE},         {"IAE", &TrackingMetrics::IAE},
    {"ITAE", &TrackingMetrics::ITAE},       {"RMSE", &TrackingMetrics::RMSE},
    {"max_abs", &TrackingMetrics::max_abs}, {"final_abs", &TrackingMetrics::final_abs}};
const MetricFields<DisturbanceMetrics> kDisturbanceFields = {
    {"FIT", &DisturbanceMetrics::FIT},
    {"RMSE", &DisturbanceMetrics::RMSE},
    {"FIT_lumped", &DisturbanceMetrics::FIT_lumped},
    {"RMSE_lumped", &DisturbanceMetrics::RMSE_lumped}};
const MetricFields<ControlMetrics> kControlFields = {
    {"total_variation", &ControlMetrics::total_variation},
    {"energy", &ControlMetrics::energy},
    {"max_abs", &ControlMetrics::max_abs}};
const MetricFields<ActuatorMetrics> kActuatorFields = {
    {"saturated_time", &ActuatorMetrics::saturated_time},
    {"max_speed", &ActuatorMetrics::max_speed},
    {"mean_speed", &ActuatorMetrics::mean_speed}};
static_assert(sizeof(TrackingMetrics) == 6 * sizeof(double));
static_assert(sizeof(DisturbanceMetrics) == 4 * sizeof(double));
static_assert(sizeof(ControlMetrics) == 3 * sizeof(double));
static_assert(sizeof(ActuatorMetrics) == 3 * sizeof(double));
// tracking, disturbance, control, has_actuators (padded to a double), actuators.
static_assert(sizeof(MetricTables) ==
              sizeof(MetricTables::tracking) + sizeof(MetricTables::disturbance) +
                  sizeof(MetricTables::control) + sizeof(double) + sizeof(MetricTables::actuators));

template <class Metrics, std::size_t N>
void compare_table(Differences& d, std::string_view table, const std::array<Metrics, N>& batch,
                   const std::array<Metrics, N>& single, const MetricFields<Metrics>& fields,
                   std::span<const std::string_view> row_names) {
  for (std::size_t row = 0; row < N; ++row) {
    for (const auto& [name, member] : fields) {
      d.value(std::string(table) + "." + std::string(row_names[row]) + "." + std::string(name),
              batch[row].*member, single[row].*member);
    }
  }
}

constexpr std::array<std::string_view, 4> kRotorNames = {"w1", "w2", "w3", "w4"};

void compare_metrics(Differences& d, const MetricTables& batch, const MetricTables& single) {
  compare_table(d, "tracking", batch.tracking, single.tracking, kTrackingFields, kChannelNames);
  compare_table(d, "disturbance", batch.disturbance, single.disturbance, kDisturbanceFields,
                kChannelNames);
  compare_table(d, "control", batch.control, single.control, kControlFields, kInputNames);
  d.integer("has_actuators", batch.has_actuators, single.has_actuators);
  compare_table(d, "actuators", batch.actuators, single.actuators, kActuatorFields, kRotorNames);
}

// Every member of Sample, so that memcmp of two samples is a bitwise comparison
// of all their fields (no padding) and a new member fails here until it is listed.
static_assert(sizeof(Sample) ==
              sizeof(Sample::step) + sizeof(Sample::time) + sizeof(Sample::state) +
                  sizeof(Sample::reference) + sizeof(Sample::estimate) +
                  sizeof(Sample::disturbance) + sizeof(Sample::disturbance_estimate) +
                  sizeof(Sample::control) + sizeof(Sample::sliding_surface) +
                  sizeof(Sample::lumped_disturbance) + sizeof(Sample::measurement) +
                  sizeof(Sample::rotor_speed) + sizeof(Sample::applied_control));

void compare_sample(Differences& d, const std::string& at, const Sample& batch,
                    const Sample& single) {
  if (std::memcmp(&batch, &single, sizeof(Sample)) == 0) return;
  d.integer(at + ".step", batch.step, single.step);
  d.value(at + ".time", batch.time, single.time);
  const auto field = [&](std::string_view name, std::span<const double> b,
                         std::span<const double> s) {
    d.values(at + "." + std::string(name), b, s);
  };
  field("state", batch.state, single.state);
  field("reference", batch.reference, single.reference);
  field("estimate", batch.estimate, single.estimate);
  field("disturbance", batch.disturbance, single.disturbance);
  field("disturbance_estimate", batch.disturbance_estimate, single.disturbance_estimate);
  field("control", batch.control, single.control);
  field("sliding_surface", batch.sliding_surface, single.sliding_surface);
  field("lumped_disturbance", batch.lumped_disturbance, single.lumped_disturbance);
  field("measurement", batch.measurement, single.measurement);
  field("rotor_speed", batch.rotor_speed, single.rotor_speed);
  field("applied_control", batch.applied_control, single.applied_control);
}

/// Keeps every sample it is handed.
struct KeepAll final : Recorder {
  std::vector<Sample> samples;
  void record(const Sample& sample) override { samples.push_back(sample); }
};

struct Outcome {
  RunResult result;
  std::vector<Sample> samples;
};

Differences differences(const Outcome& batch, const Outcome& single) {
  Differences d;
  d.integer("status", static_cast<long long>(batch.result.status),
            static_cast<long long>(single.result.status));
  d.text("status_detail", batch.result.status_detail, single.result.status_detail);
  d.integer("steps_completed", batch.result.steps_completed, single.result.steps_completed);
  d.value("end_time", batch.result.end_time, single.result.end_time);
  compare_metrics(d, batch.result.metrics, single.result.metrics);
  d.integer("recorded samples", static_cast<long long>(batch.samples.size()),
            static_cast<long long>(single.samples.size()));
  for (std::size_t k = 0; k < std::min(batch.samples.size(), single.samples.size()); ++k) {
    compare_sample(d, "sample " + std::to_string(k), batch.samples[k], single.samples[k]);
  }
  return d;
}

// --- Running a batch beside its single runs ------------------------------------

/// Which lanes get a recorder: all, none (an empty span), or every other one
/// (the rest null).
enum class Recording { every_lane, none, alternate_lanes };

bool records(Recording recording, std::size_t lane) {
  return recording == Recording::every_lane ||
         (recording == Recording::alternate_lanes && lane % 2 == 0);
}

/// Runs `scenarios` as one batch on `path` and each alone with the same options,
/// expects lane k to equal single run k bit for bit, and returns the single runs.
/// `before_each_run` (if any) is called before the batch and before each single run.
std::vector<Outcome> expect_lanes_equal_single_runs(std::span<const Scenario> scenarios,
                                                    LanePath path, const RunOptions& options,
                                                    Recording recording = Recording::every_lane,
                                                    void (*before_each_run)() = nullptr) {
  std::vector<KeepAll> lane_recorders(scenarios.size());
  std::vector<Recorder*> recorders;
  if (recording != Recording::none) {
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      recorders.push_back(records(recording, k) ? &lane_recorders[k] : nullptr);
    }
  }
  if (before_each_run != nullptr) before_each_run();
  const std::vector<RunResult> batch = simulate_batch(scenarios, options, recorders, path);
  EXPECT_EQ(batch.size(), scenarios.size());

  std::vector<Outcome> singles;
  for (std::size_t k = 0; k < scenarios.size(); ++k) {
    KeepAll recorder;
    if (before_each_run != nullptr) before_each_run();
    Outcome single{simulate(scenarios[k], options, records(recording, k) ? &recorder : nullptr),
                   {}};
    single.samples = std::move(recorder.samples);
    if (k < batch.size()) {
      const Differences d =
          differences(Outcome{batch[k], std::move(lane_recorders[k].samples)}, single);
      EXPECT_TRUE(d.empty()) << "lane " << k << " of " << scenarios.size() << " on "
                             << name_of(path) << ", scenario " << scenarios[k].name
                             << " (single run: "
                             << (single.result.status_detail.empty() ? "completed"
                                                                     : single.result.status_detail)
                             << "): " << d.summary();
    }
    singles.push_back(std::move(single));
  }
  return singles;
}

/// The same for any number of scenarios of one batch_key: in batches of the
/// path's lane count, in order. Returns the single runs in the scenarios' order.
std::vector<Outcome> expect_batches_equal_single_runs(const std::vector<Scenario>& scenarios,
                                                      LanePath path, const RunOptions& options,
                                                      Recording recording = Recording::every_lane,
                                                      void (*before_each_run)() = nullptr) {
  std::vector<Outcome> singles;
  const std::size_t lanes = lanes_of(path);
  for (std::size_t first = 0; first < scenarios.size(); first += lanes) {
    const std::size_t count = std::min(lanes, scenarios.size() - first);
    std::vector<Outcome> part = expect_lanes_equal_single_runs(
        std::span(scenarios).subspan(first, count), path, options, recording, before_each_run);
    for (Outcome& run : part) singles.push_back(std::move(run));
  }
  return singles;
}

/// Groups scenarios by batch_key (each group in the order given) and runs each group.
void expect_groups_equal_single_runs(const std::vector<Scenario>& scenarios, LanePath path,
                                     const RunOptions& options) {
  std::map<std::string, std::vector<Scenario>> groups;
  for (const Scenario& scenario : scenarios) {
    const std::string key = batch_key(scenario);
    ASSERT_FALSE(key.empty()) << scenario.name << " cannot share a batch";
    groups[key].push_back(scenario);
  }
  for (const auto& [key, group] : groups) expect_batches_equal_single_runs(group, path, options);
}

// --- Scenarios -----------------------------------------------------------------

constexpr double kDuration = 1.0;  // [s]: 10,000 steps at the paper's dt

/// A config file shortened to kDuration, with more KEY=VALUE overrides.
Scenario load(const fs::path& file, const std::vector<std::string>& overrides = {}) {
  std::vector<io::Override> parsed = {
      io::parse_override("simulation.duration=" + std::to_string(kDuration))};
  for (const std::string& text : overrides) parsed.push_back(io::parse_override(text));
  return io::load_scenario_file(file, parsed);
}

/// The steps' times and the gusts' starts and lengths of a `from`-second
/// scenario scaled into its first kDuration seconds, so that they happen in the
/// shortened run.
void fit_events_into_run(Scenario& s, double from) {
  const double scale = kDuration / from;
  for (auto* signals : {&s.reference, &s.disturbance}) {
    for (Signal& signal : *signals) {
      for (StepTerm& step : signal.steps) step.time *= scale;
      for (GustTerm& gust : signal.gusts) {
        gust.start *= scale;
        gust.length *= scale;
      }
    }
  }
}

/// configs/<name>.yaml, shortened.
Scenario config(const std::string& name, const std::vector<std::string>& overrides = {}) {
  return load(fs::path(QUADSIM_SOURCE_DIR) / "configs" / (name + ".yaml"), overrides);
}

/// `base` with every number drawn anew around its value and the structure kept
/// (so the batch_key is the same): gains, boundary layer, observer, vehicle,
/// initial state, signal terms, sensor levels and the seed (its spectra realised
/// again). Zeros stay zero, so a sensor or quantizer stays off where it was.
Scenario perturbed(const Scenario& base, std::mt19937_64& rng, int index) {
  std::uniform_real_distribution<double> wide(0.5, 2.0), narrow(0.8, 1.25), shift(-0.05, 0.05);
  Scenario s = base;
  s.name = base.name + "-" + std::to_string(index);
  s.seed = rng();
  for (std::size_t i = 0; i < kChannels; ++i) {
    s.controller.lambda[i] *= wide(rng);
    s.controller.k1[i] *= wide(rng);
    s.controller.k2[i] *= wide(rng);
    s.observer.lambda[i] *= wide(rng);
    s.observer.alpha[i] *= wide(rng);
    s.observer.bandwidth[i] *= wide(rng);
    s.sensors.noise[i] *= wide(rng);
    s.sensors.bias[i] *= narrow(rng);
    s.sensors.quantization[i] *= narrow(rng);
  }
  s.controller.boundary_layer *= wide(rng);
  s.controller.max_tilt *= narrow(rng);
  s.controller.command_filter_omega *= narrow(rng);
  s.observer.filter_tau *= narrow(rng);
  s.vehicle.mass *= narrow(rng);
  for (double& inertia : s.vehicle.inertia) inertia *= narrow(rng);
  s.vehicle.arm_length *= narrow(rng);
  s.vehicle.gravity *= narrow(rng);
  // The controller's own model (SPEC §13.4): only what it sets, so that it stays
  // a mismatch or none.
  ControllerModelConfig& model = s.controller.model;
  if (model.mass) *model.mass *= narrow(rng);
  if (model.inertia) {
    for (double& inertia : *model.inertia) inertia *= narrow(rng);
  }
  if (model.arm_length) *model.arm_length *= narrow(rng);
  if (model.gravity) *model.gravity *= narrow(rng);
  // The rotors' numbers (SPEC §13.2); a lag stays a lag, none stays none.
  s.actuators.thrust_coefficient *= narrow(rng);
  s.actuators.drag_coefficient *= narrow(rng);
  s.actuators.min_speed *= narrow(rng);
  s.actuators.max_speed *= narrow(rng);
  s.actuators.time_constant *= narrow(rng);
  for (double& x : s.initial_state) x += shift(rng);
  for (auto* signals : {&s.reference, &s.disturbance}) {
    for (Signal& signal : *signals) {
      // In attitude mode the law sets the phi and theta references (SPEC §5.4).
      const bool tilt = &signal == &s.reference[kPhi] || &signal == &s.reference[kTheta];
      if (s.attitude_mode() && tilt) continue;
      signal.offset += shift(rng);
      signal.slope *= narrow(rng);
      for (SineTerm& sine : signal.sines) {
        sine.amplitude *= narrow(rng);
        sine.omega *= narrow(rng);
        sine.phase += shift(rng);
      }
      for (StepTerm& step : signal.steps) {
        step.time *= narrow(rng);
        step.value *= narrow(rng);
      }
      for (GustTerm& gust : signal.gusts) {
        gust.start *= narrow(rng);
        gust.length *= narrow(rng);
        gust.amplitude *= narrow(rng);
      }
      for (SpectrumTerm& spectrum : signal.spectra) spectrum.gain *= narrow(rng);
    }
  }
  realise_spectra(s);
  validate(s);
  return s;
}

/// `count` scenarios: `base` first, then perturbed copies.
std::vector<Scenario> variants(const Scenario& base, std::size_t count, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<Scenario> out = {base};
  for (std::size_t k = 1; k < count; ++k) out.push_back(perturbed(base, rng, static_cast<int>(k)));
  return out;
}

void expect_one_key(const std::vector<Scenario>& scenarios) {
  for (const Scenario& s : scenarios) {
    ASSERT_EQ(batch_key(s), batch_key(scenarios.front())) << s.name;
    ASSERT_FALSE(batch_key(s).empty()) << s.name;
  }
}

RunOptions every(int n) {
  RunOptions options;
  options.every = n;
  return options;
}

// --- The test fixture: one instance per lane path ------------------------------

class Lanes : public ::testing::TestWithParam<LanePath> {
 protected:
  void SetUp() override {
    const std::vector<LanePath> paths = available_lane_paths();
    if (std::find(paths.begin(), paths.end(), GetParam()) == paths.end()) {
      GTEST_SKIP() << "this CPU does not run the " << name_of(GetParam()) << " path";
    }
  }
  [[nodiscard]] LanePath path() const { return GetParam(); }
  [[nodiscard]] std::size_t lanes() const { return lanes_of(GetParam()); }
};

INSTANTIATE_TEST_SUITE_P(Paths, Lanes,
                         ::testing::Values(LanePath::scalar, LanePath::sse2, LanePath::avx2,
                                           LanePath::avx512),
                         [](const ::testing::TestParamInfo<LanePath>& path_info) {
                           return std::string(name_of(path_info.param));
                         });

TEST_P(Lanes, PaperCasesEqualTheirSingleRunsEverySample) {
  // GIVEN the paper's four cases (cases 1 to 3 share a batch, case 4's tanh does not)
  std::vector<Scenario> cases;
  for (int n = 1; n <= 4; ++n) cases.push_back(config("case" + std::to_string(n)));
  // WHEN they run in batches, every sample recorded, THEN each lane is its single run
  expect_groups_equal_single_runs(cases, path(), every(1));
}

TEST_P(Lanes, PaperCasesWithNewNumbersFillTheLanesOverTheirWholeDuration) {
  // GIVEN the four cases as shipped (15 s), cases 1 to 3 in one batch (sign) and
  // case 4 in another (tanh), the lanes left filled with new numbers
  std::vector<Scenario> cases;
  for (int n = 1; n <= 4; ++n) {
    cases.push_back(config("case" + std::to_string(n), {"simulation.duration=15"}));
  }
  std::vector<Scenario> sign_batch(cases.begin(), cases.begin() + 3);
  std::mt19937_64 rng(100);
  while (sign_batch.size() < lanes()) {
    sign_batch.push_back(perturbed(cases[2], rng, static_cast<int>(sign_batch.size())));
  }
  const std::vector<Scenario> tanh_batch = variants(cases[3], lanes(), 101);
  expect_one_key(sign_batch);
  expect_one_key(tanh_batch);
  // WHEN they run, a sample every 97 steps and the last THEN each lane is its single run
  expect_batches_equal_single_runs(sign_batch, path(), every(97));
  expect_batches_equal_single_runs(tanh_batch, path(), every(97));
}

TEST_P(Lanes, BeyondConfigsEqualTheirSingleRuns) {
  // Every configs/beyond/ file, with its own seed and numbers in each lane.
  std::vector<fs::path> files;
  for (const auto& entry :
       fs::directory_iterator(fs::path(QUADSIM_SOURCE_DIR) / "configs/beyond")) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  ASSERT_FALSE(files.empty());
  std::set<std::string> batched;
  std::uint64_t seed = 200;
  for (const fs::path& file : files) {
    SCOPED_TRACE(file.filename().string());
    const double shipped_duration = io::load_scenario_file(file).simulation.duration;
    Scenario shipped = load(file);
    fit_events_into_run(shipped, shipped_duration);
    batched.insert(file.stem().string());
    // Lane 0 as shipped; the others with the loader's realisation of another
    // seed, every other one with new numbers too.
    std::vector<Scenario> batch = {shipped};
    std::mt19937_64 rng(++seed);
    for (std::size_t k = 1; k < lanes(); ++k) {
      batch.push_back(load(file, {"seed=" + std::to_string(k + 1)}));
      fit_events_into_run(batch.back(), shipped_duration);
      if (k % 2 == 0) batch.back() = perturbed(batch.back(), rng, static_cast<int>(k));
    }
    expect_one_key(batch);
    expect_lanes_equal_single_runs(batch, path(), every(10));
  }
  // The paper's structure with spectra, steps and gusts, and with a sensor.
  // The ESO, a mismatched model and rotors, continuous; sampled control, alone
  // and with every piece at once.
  for (const char* name : {"dryden_helix", "gusts_and_steps", "sensor_noise", "spectrum_bench",
                           "sto_vs_eso", "mass_mismatch", "rotors_saturation", "sampled_control",
                           "everything"}) {
    EXPECT_TRUE(batched.contains(name)) << name << " should run in lanes";
  }
}

TEST_P(Lanes, LanesThatShareTheirSinesEqualTheirSingleRuns) {
  // GIVEN the four cases and every configs/beyond/ file, each lane with its own
  // numbers and seed but the same signals (a grid over gains: the batch packs
  // the sines, and RK4's stages read them once for all lanes, attitude mode's
  // too), under RK4 and Euler
  std::vector<fs::path> files;
  for (int n = 1; n <= 4; ++n) {
    files.push_back(fs::path(QUADSIM_SOURCE_DIR) / "configs" / fmt::format("case{}.yaml", n));
  }
  for (const auto& entry :
       fs::directory_iterator(fs::path(QUADSIM_SOURCE_DIR) / "configs/beyond")) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path());
  }
  std::sort(files.begin() + 4, files.end());
  std::uint64_t seed = 250;
  for (const fs::path& file : files) {
    for (const char* integrator : {"rk4", "euler"}) {
      SCOPED_TRACE(file.filename().string() + " " + integrator);
      const std::string integrator_override = std::string("simulation.integrator=") + integrator;
      const double shipped_duration = io::load_scenario_file(file).simulation.duration;
      Scenario shipped = load(file, {integrator_override});
      fit_events_into_run(shipped, shipped_duration);
      std::vector<Scenario> batch = {shipped};
      std::mt19937_64 rng(++seed);
      for (std::size_t k = 1; k < lanes(); ++k) {
        Scenario lane = perturbed(shipped, rng, static_cast<int>(k));
        lane.reference = shipped.reference;
        lane.disturbance = shipped.disturbance;
        realise_spectra(lane);
        validate(lane);
        batch.push_back(std::move(lane));
      }
      expect_one_key(batch);
      // WHEN they run in one batch THEN each lane is its single run
      expect_lanes_equal_single_runs(batch, path(), every(10));
    }
  }
}

TEST_P(Lanes, DifferentSignalsCompensationAndObserverStartsShareABatch) {
  // GIVEN every config that runs in lanes (sines, a spectrum of 1024 or 256
  // components, steps, gusts, with or without compensation) and case 3 with the
  // observer started at zero, grouped by their batch_key
  std::vector<Scenario> all;
  for (int n = 1; n <= 4; ++n) all.push_back(config("case" + std::to_string(n)));
  for (const char* name : {"dryden_helix", "gusts_and_steps", "spectrum_bench", "sensor_noise"}) {
    const fs::path file =
        fs::path(QUADSIM_SOURCE_DIR) / "configs/beyond" / (std::string(name) + ".yaml");
    all.push_back(load(file));
    fit_events_into_run(all.back(), io::load_scenario_file(file).simulation.duration);
  }
  all.push_back(config("case3", {"observer.initial=zero", "name=case3_zero_start"}));
  // WHEN each group runs in batches THEN each lane is its single run
  expect_groups_equal_single_runs(all, path(), every(10));
}

TEST_P(Lanes, TwoBatchesOnTwoThreadsEqualTheirSingleRuns) {
  // As `sweep -j 2` runs them: nothing of one batch may leak into the other.
  const std::vector<Scenario> first = variants(config("case3"), lanes(), 150);
  const std::vector<Scenario> second = variants(config("case3"), lanes(), 151);
  std::vector<RunResult> first_results, second_results;
  std::thread other([&] { first_results = simulate_batch(first, every(10), {}, path()); });
  second_results = simulate_batch(second, every(10), {}, path());
  other.join();
  for (const auto* scenarios : {&first, &second}) {
    const std::vector<RunResult>& results = scenarios == &first ? first_results : second_results;
    ASSERT_EQ(results.size(), scenarios->size());
    for (std::size_t k = 0; k < results.size(); ++k) {
      const Differences d = differences(Outcome{results[k], {}},
                                        Outcome{simulate((*scenarios)[k], every(10), nullptr), {}});
      EXPECT_TRUE(d.empty()) << "lane " << k << ": " << d.summary();
    }
  }
}

TEST_P(Lanes, RandomGainsAndSeedsUnderEverySwitchingIntegratorAndFeedback) {
  std::uint64_t seed = 300;
  for (Switching switching : {Switching::sign, Switching::tanh, Switching::sat}) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (Feedback feedback : {Feedback::observer, Feedback::true_state}) {
        Scenario base = config("case3");
        base.controller.switching = switching;
        base.simulation.integrator = integrator;
        base.controller.feedback = feedback;
        SCOPED_TRACE(batch_key(base));
        const std::vector<Scenario> batch = variants(base, lanes(), ++seed);
        expect_one_key(batch);
        expect_lanes_equal_single_runs(batch, path(), every(10));
      }
    }
  }
}

TEST_P(Lanes, SensorNoiseDrawsItsOwnStreamInEachLane) {
  // GIVEN the sensor scenario with a seed of its own per lane, quantized (as
  // shipped) or not (then every third lane with its bias alone, no noise), with
  // the observer or the true state fed back
  for (bool quantized : {true, false}) {
    for (const char* feedback : {"observer", "true_state"}) {
      std::vector<Scenario> batch;
      std::mt19937_64 rng(400);
      for (std::size_t k = 0; k < lanes(); ++k) {
        std::vector<std::string> overrides = {"seed=" + std::to_string(k + 1),
                                              std::string("controller.feedback=") + feedback};
        if (!quantized) overrides.emplace_back("sensors.quantization=0");
        if (!quantized && k % 3 == 2) overrides.emplace_back("sensors.noise=0");
        batch.push_back(
            load(fs::path(QUADSIM_SOURCE_DIR) / "configs/beyond/sensor_noise.yaml", overrides));
        if (k % 2 == 1) batch.back() = perturbed(batch.back(), rng, static_cast<int>(k));
      }
      expect_one_key(batch);
      // WHEN they run THEN every lane's measurements are its single run's
      const std::vector<Outcome> singles = expect_lanes_equal_single_runs(batch, path(), every(3));
      if (singles.size() > 1) {  // and the lanes' draws are not one stream
        EXPECT_NE(singles[0].samples.at(1).measurement, singles[1].samples.at(1).measurement);
      }
    }
  }
}

/// The structures beyond the paper's pieces that run in lanes: the ESO, a
/// controller's model of its own (SPEC §13.4, §13.5), or both.
struct GeneralStructure {
  ObserverKind observer;
  bool mismatch;
};
constexpr GeneralStructure kGeneralStructures[] = {
    {ObserverKind::eso, false}, {ObserverKind::sto, true}, {ObserverKind::eso, true}};

/// `s` with the observer and model of `structure`: the model 20 % heavier and
/// with 10 % less inertia than the vehicle (heavier, so that the thrust of the
/// diverging lane thrust_decays still falls below its bound within the run).
void apply(const GeneralStructure& structure, Scenario& s) {
  s.observer.kind = structure.observer;
  if (structure.mismatch) {
    s.controller.model.mass = 1.2 * s.vehicle.mass;
    std::array<double, 3> inertia = s.vehicle.inertia;
    for (double& value : inertia) value *= 0.9;
    s.controller.model.inertia = inertia;
  }
  validate(s);
}

/// A sampled controller's Ts (SPEC §13.3): sampled_control.yaml's, 10 steps.
constexpr double kSampleTime = 1e-3;  // [s]

/// Expects the recorded samples k dt of a sampled run (every 7th step) to hold
/// one input from sample to sample: the same within one, another in the next.
void expect_held_between_samples(const std::vector<Sample>& samples) {
  ASSERT_GE(samples.size(), 3U);
  ASSERT_EQ(samples[1].step, 7);  // steps 0 and 7: sample 0; step 14: sample 1
  EXPECT_EQ(samples[0].control, samples[1].control);
  EXPECT_EQ(samples[0].estimate, samples[1].estimate);
  EXPECT_NE(samples[1].control, samples[2].control);
}

TEST_P(Lanes, EsoAndMismatchedModelsWithRandomNumbersUnderEveryIntegratorFeedbackSensorAndSampling) {
  std::uint64_t seed = 450;
  for (const GeneralStructure& structure : kGeneralStructures) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (Feedback feedback : {Feedback::observer, Feedback::true_state}) {
        for (bool sensor : {false, true}) {
          for (double sample_time : {0.0, kSampleTime}) {
            // GIVEN case 3 with the ESO, a mismatched model or both, continuous or
            // sampled, each lane with its own gains, bandwidths, filter tau,
            // vehicle, model and seed
            Scenario base = config("case3");
            base.simulation.integrator = integrator;
            base.controller.feedback = feedback;
            base.controller.sample_time = sample_time;
            if (sensor) base.sensors.noise = filled(1e-3);
            apply(structure, base);
            SCOPED_TRACE(batch_key(base));
            const std::vector<Scenario> batch = variants(base, lanes(), ++seed);
            expect_one_key(batch);
            // WHEN they run THEN every lane is its single run, delta's metrics and
            // records too (and a sampled run's held inputs, estimates and
            // measurements)
            const std::vector<Outcome> singles =
                expect_lanes_equal_single_runs(batch, path(), every(7));
            ASSERT_FALSE(singles.empty());
            EXPECT_EQ(singles[0].result.status, RunStatus::completed)
                << singles[0].result.status_detail;
            if (structure.mismatch) {  // delta is not d (SPEC §13.7)
              const Sample& sample = singles[0].samples.at(1);
              EXPECT_NE(sample.lumped_disturbance, sample.disturbance);
            }
            if (sample_time > 0.0) expect_held_between_samples(singles[0].samples);
            if (sensor && singles.size() > 1) {  // each lane draws its own streams
              EXPECT_NE(singles[0].samples.at(2).measurement,
                        singles[1].samples.at(2).measurement);
            }
          }
        }
      }
    }
  }
}

TEST_P(Lanes, RotorsWithAndWithoutALagWithTheirOwnNumbersInEachLane) {
  // GIVEN case 3 on rotors (SPEC §13.2), each lane with its own geometry,
  // coefficients, speed limits (max_speed low enough in some lanes to clamp),
  // lag and gains, with the STO or the ESO and a mismatched model or none
  std::uint64_t seed = 470;
  for (bool lag : {true, false}) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (const GeneralStructure& structure :
           {GeneralStructure{ObserverKind::sto, false}, kGeneralStructures[2]}) {
        Scenario base = config("case3");
        base.simulation.integrator = integrator;
        base.actuators.model = ActuatorModel::rotors;
        base.actuators.time_constant = lag ? 0.02 : 0.0;
        apply(structure, base);
        std::vector<Scenario> batch = variants(base, lanes(), ++seed);
        for (std::size_t k = 0; k < batch.size(); ++k) {
          if (k % 2 == 1) batch[k].actuators.geometry = RotorGeometry::x;
          if (k % 3 == 2) batch[k].actuators.max_speed = 600.0;  // hover needs about 590
          validate(batch[k]);
        }
        expect_one_key(batch);
        SCOPED_TRACE(batch_key(base));
        // WHEN they run THEN every lane is its single run, the actuator table too
        const std::vector<Outcome> singles =
            expect_lanes_equal_single_runs(batch, path(), every(7));
        ASSERT_FALSE(singles.empty());
        EXPECT_TRUE(singles[0].result.metrics.has_actuators);
        EXPECT_EQ(singles[0].result.status, RunStatus::completed)
            << singles[0].result.status_detail;
        if (singles.size() > 2) {  // and the limit clamps in lane 2
          double saturated = 0.0;
          for (const ActuatorMetrics& rotor : singles[2].result.metrics.actuators) {
            saturated += rotor.saturated_time;
          }
          EXPECT_GT(saturated, 0.0);
        }
      }
    }
  }
}

/// configs/beyond/<name>.yaml, shortened, its events fitted into the run.
Scenario beyond(const std::string& name, const std::vector<std::string>& overrides = {}) {
  const fs::path file = fs::path(QUADSIM_SOURCE_DIR) / "configs/beyond" / (name + ".yaml");
  Scenario s = load(file, overrides);
  fit_events_into_run(s, io::load_scenario_file(file).simulation.duration);
  return s;
}

TEST_P(Lanes, AttitudeModeWithItsOwnFilterAndTiltLimitInEachLaneWithAndWithoutRotors) {
  // GIVEN the helix in attitude mode (SPEC §13.1), each lane with its own filter
  // omega_f, tilt limit (every third lane's low enough to clamp), gains and seed,
  // on ideal actuators, rotors without a lag or with one, under both integrators
  // and feedbacks; with Euler, the ESO and a mismatched model too
  constexpr double kLowTilt = 0.05;  // [rad]: the helix asks for about 0.1
  std::uint64_t seed = 480;
  for (const char* rotors : {"none", "ideal", "lagged"}) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (Feedback feedback : {Feedback::observer, Feedback::true_state}) {
        Scenario base = beyond("helix_attitude");
        base.simulation.integrator = integrator;
        base.controller.feedback = feedback;
        if (std::string_view(rotors) != "none") {
          base.actuators.model = ActuatorModel::rotors;
          base.actuators.time_constant = std::string_view(rotors) == "lagged" ? 0.02 : 0.0;
        }
        if (feedback == Feedback::true_state) base.sensors.noise = filled(1e-4);
        if (integrator == IntegratorKind::euler) apply(kGeneralStructures[2], base);
        std::vector<Scenario> batch = variants(base, lanes(), ++seed);
        for (std::size_t k = 2; k < batch.size(); k += 3) batch[k].controller.max_tilt = kLowTilt;
        expect_one_key(batch);
        SCOPED_TRACE(batch_key(base));
        // WHEN they run THEN every lane is its single run, its filtered references too
        const std::vector<Outcome> singles =
            expect_lanes_equal_single_runs(batch, path(), every(7));
        ASSERT_FALSE(singles.empty());
        EXPECT_EQ(singles[0].result.status, RunStatus::completed)
            << singles[0].result.status_detail;
        if (singles.size() > 2) {  // and lane 2's tilt limit holds its phi reference
          double largest = 0.0;
          for (const Sample& sample : singles[2].samples) {
            largest = std::max(largest, std::abs(sample.reference[0]));
          }
          EXPECT_LE(largest, kLowTilt * (1 + 1e-12));
          EXPECT_GE(largest, 0.9 * kLowTilt);
        }
      }
    }
  }
}

TEST_P(Lanes, SampledControlInAttitudeModeWithAndWithoutRotors) {
  // GIVEN the helix in attitude mode sampled at 2 ms, each lane with its own
  // filter omega_f (its own ZOH decay), tilt limit, rotors and gains, on ideal
  // actuators, rotors without a lag or with one, under both integrators
  std::uint64_t seed = 1100;
  for (const char* rotors : {"none", "ideal", "lagged"}) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      Scenario base = beyond("helix_attitude", {"controller.sample_time=2e-3"});
      base.simulation.integrator = integrator;
      if (std::string_view(rotors) != "none") {
        base.actuators.model = ActuatorModel::rotors;
        base.actuators.time_constant = std::string_view(rotors) == "lagged" ? 0.02 : 0.0;
      }
      if (integrator == IntegratorKind::euler) apply(kGeneralStructures[2], base);
      std::vector<Scenario> batch = variants(base, lanes(), ++seed);
      for (std::size_t k = 0; k < batch.size(); ++k) {
        if (k % 2 == 1) batch[k].actuators.geometry = RotorGeometry::x;
        validate(batch[k]);
      }
      expect_one_key(batch);
      SCOPED_TRACE(batch_key(base));
      // WHEN they run THEN every lane is its single run, its filtered references too
      const std::vector<Outcome> singles = expect_lanes_equal_single_runs(batch, path(), every(7));
      ASSERT_FALSE(singles.empty());
      EXPECT_EQ(singles[0].result.status, RunStatus::completed)
          << singles[0].result.status_detail;
      EXPECT_EQ(singles[0].result.metrics.has_actuators, std::string_view(rotors) != "none");
    }
  }
}

TEST_P(Lanes, PartlyFilledBatchesAndLanesWithoutRecorders) {
  // Case 3, continuous and sampled (sampled_control.yaml).
  for (const Scenario& base : {config("case3"), beyond("sampled_control")}) {
    SCOPED_TRACE(base.name);
    const std::vector<Scenario> all = variants(base, lanes(), 500);
    // 1, 3 and all but one scenarios in the path's lanes (3 in 8: five lanes idle).
    std::set<std::size_t> counts = {1, lanes()};
    if (lanes() >= 3) counts.insert(3);
    if (lanes() >= 2) counts.insert(lanes() - 1);
    for (std::size_t count : counts) {
      SCOPED_TRACE(std::to_string(count) + " scenarios");
      expect_lanes_equal_single_runs(std::span(all).first(count), path(), every(10));
    }
    // No recorders at all; a recorder on every other lane; recorders but record = false.
    expect_lanes_equal_single_runs(all, path(), every(10), Recording::none);
    expect_lanes_equal_single_runs(all, path(), every(10), Recording::alternate_lanes);
    RunOptions metrics_only;
    metrics_only.record = false;
    const std::vector<Outcome> singles = expect_lanes_equal_single_runs(all, path(), metrics_only);
    for (const Outcome& run : singles) EXPECT_TRUE(run.samples.empty());
  }
}

// --- Spectra -------------------------------------------------------------------

/// A flat spectrum (SPEC §12.2) of `components` components on [0, band] rad/s.
SpectrumTerm flat_spectrum(int components, double band, double rms) {
  SpectrumTerm term;
  term.shape = SpectrumShape::flat;
  term.band = {0.0, band};
  term.components = components;
  term.flat_by_rms = true;
  term.rms = rms;
  return term;
}

/// dryden_helix (a 1024-component spectrum on each of disturbances x, y, z)
/// with more: 37 components on reference z (its rate and acceleration too),
/// 13 and 100 on disturbance psi (two transforms, blocks of 26 and 78 steps),
/// and a step and a gust on disturbance x after them.
Scenario spectra_everywhere() {
  Scenario s = beyond("dryden_helix");
  s.reference[kZ].spectra.push_back(flat_spectrum(37, 5.0, 0.01));
  s.disturbance[kPsi].spectra = {flat_spectrum(13, 30.0, 0.2), flat_spectrum(100, 60.0, 0.3)};
  s.disturbance[kX].steps.push_back({0.3, 0.5});
  s.disturbance[kX].gusts.push_back({0.5, 0.2, 0.4});
  realise_spectra(s);
  validate(s);
  return s;
}

TEST_P(Lanes, SpectraTurnInLanesEachLaneWithItsOwnRealisation) {
  // GIVEN spectra on references and disturbances, each lane with a seed of its
  // own (so its own amplitudes, phases and frequencies), every other lane with
  // new gains and spectrum gains too; the run's 10,000 steps pass many blocks
  // of each term (512 steps for 1024 components, 46 for 37)
  const Scenario base = spectra_everywhere();
  std::vector<Scenario> batch;
  std::mt19937_64 rng(700);
  for (std::size_t k = 0; k < lanes(); ++k) {
    Scenario s = base;
    s.name = base.name + "-seed-" + std::to_string(k);
    s.seed = base.seed + 10 * k;
    realise_spectra(s);
    batch.push_back(k % 2 == 1 ? perturbed(s, rng, static_cast<int>(k)) : s);
  }
  expect_one_key(batch);
  // WHEN they run in one batch, and in 3 of its lanes, THEN each lane is its single run
  expect_lanes_equal_single_runs(batch, path(), every(10));
  if (lanes() >= 3) expect_lanes_equal_single_runs(std::span(batch).first(3), path(), every(10));
  // AND WHEN every other lane's sines are other terms (an extra sine on reference
  // x: each lane's source turns its own sines, the spectra still turn in lanes)
  // THEN each lane is its single run
  std::vector<Scenario> other_sines = batch;
  for (std::size_t k = 1; k < other_sines.size(); k += 2) {
    other_sines[k].reference[kX].sines.push_back({0.1, 3.0, 0.2});
  }
  expect_one_key(other_sines);
  expect_lanes_equal_single_runs(other_sines, path(), every(10));
}

TEST(BatchKey, HoldsEachSignalsSpectrumComponentCountsButNotTheirValues) {
  const Scenario s = spectra_everywhere();
  // Another seed or gain: the same structure.
  Scenario other_seed = s;
  other_seed.seed = s.seed + 1;
  other_seed.disturbance[kX].spectra[0].gain *= 2.0;
  realise_spectra(other_seed);
  EXPECT_EQ(batch_key(other_seed), batch_key(s));
  // Another count, the same counts on another signal, or one term split in two:
  // another structure, which no batch takes together.
  Scenario more = s;
  more.disturbance[kX].spectra[0].components = 1000;
  Scenario moved = s;
  moved.disturbance[kTheta].spectra = moved.disturbance[kY].spectra;
  moved.disturbance[kY].spectra.clear();
  Scenario split = s;
  split.disturbance[kPsi].spectra = {flat_spectrum(113, 60.0, 0.3)};
  for (Scenario* other : {&more, &moved, &split}) {
    realise_spectra(*other);
    EXPECT_NE(batch_key(*other), batch_key(s));
    const std::vector<Scenario> pair = {s, *other};
    EXPECT_THROW((void)simulate_batch(pair, RunOptions{}, {}, LanePath::sse2),
                 std::invalid_argument);
  }
}

// --- Divergence ----------------------------------------------------------------

/// A lane that diverges, and the parts of the single run's status_detail that say how.
struct Diverging {
  Scenario scenario;
  std::vector<std::string> detail;
};

/// No control at all: lambda = k1 = k2 = 0, no compensation.
void without_control(Scenario& s) {
  s.controller.lambda = s.controller.k1 = s.controller.k2 = filled(0.0);
  s.controller.compensation = false;
}

/// Case 3 made to diverge in each way simulate() reports (SPEC §5.3), with the
/// message each gives under `integrator` and `feedback` (found by running them).
std::vector<Diverging> diverging_lanes(IntegratorKind integrator, Feedback feedback) {
  const bool rk4 = integrator == IntegratorKind::rk4;
  Scenario base = config("case3");
  base.simulation.integrator = integrator;
  base.controller.feedback = feedback;
  std::vector<Diverging> out;
  {  // phi = 25 t^2 passes pi/2 near t = 0.25 s; RK4 meets it in a stage first.
    Scenario s = base;
    s.name = "phi_offset_50";
    without_control(s);
    s.disturbance[kPhi].offset = 50.0;
    out.push_back({s,
                   {rk4 ? "(step 2505, within the RK4 step that follows): cos(phi) cos(theta) = "
                        : "(step 2506): cos(phi) cos(theta) = "}});
  }
  {  // dx = 1e7 t reaches 1e6 at step 1000.
    Scenario s = base;
    s.name = "x_offset_1e7";
    without_control(s);
    s.disturbance[kX].offset = 1e7;
    out.push_back({s, {"(step 1000): |state component dx| = 1e+06 exceeds 1e+06"}});
  }
  {  // lambda k2 e1 = 1e600 on y overflows: the state is NaN (RK4: y) or inf (Euler: dy).
    Scenario s = base;
    s.name = "y_gains_1e300";
    s.controller.lambda[kY] = s.controller.k2[kY] = 1e300;
    out.push_back({s,
                   {rk4 ? "(step 1): state component y = " : "(step 1): state component dy = inf",
                    " is not finite"}});
  }
  {  // Without gravity, signals or control but lambda_z: U1 = m lambda_z dz decays
     // from dz(0) = -1 below 1e-9 N; with the observer, v_hat(0) = 0 makes it 0 at once.
    Scenario s = base;
    s.name = "thrust_decays";
    without_control(s);
    for (Signal& signal : s.reference) signal = Signal{};
    for (Signal& signal : s.disturbance) signal = Signal{};
    s.vehicle.gravity = 0.0;
    s.controller.lambda[kZ] = 30.0;
    s.initial_state[velocity_index(kZ)] = -1.0;
    const char* detail = feedback == Feedback::observer ? "(step 0): |U1| = 0 < 1e-09"
                         : rk4 ? "(step 8153, within the RK4 step that follows): |U1| = "
                               : "(step 8142): |U1| = ";
    out.push_back({s, {detail}});
  }
  {  // phi(0) = pi/2: singular before the first step.
    Scenario s = base;
    s.name = "phi_starts_at_pi_2";
    s.initial_state[position_index(kPhi)] = 1.5707963267948966;
    out.push_back(
        {s, {"diverged at t = 0 s (step 0): cos(phi) cos(theta) = 6.12323e-17 <= 1e-06"}});
  }
  for (Diverging& lane : out) validate(lane.scenario);
  return out;
}

/// Completing lanes (even positions) beside diverging ones (odd), run in batches
/// against their single runs, a sample every 997 steps (so that the last good one
/// is off the stride and recorded on its own). Checks that the single runs
/// complete and diverge in turn, each diverging one's last good sample recorded,
/// and that its message holds the parts details[k / 2] (when given).
void expect_diverging_in_turn(const std::vector<Scenario>& good,
                              const std::vector<Scenario>& diverging, LanePath path,
                              const std::vector<std::vector<std::string>>& details = {}) {
  std::vector<Scenario> scenarios;
  for (std::size_t k = 0; k < diverging.size(); ++k) {
    scenarios.push_back(good[k]);
    scenarios.push_back(diverging[k]);
  }
  expect_one_key(scenarios);
  SCOPED_TRACE(batch_key(scenarios.front()));
  // WHEN they run THEN every lane is its single run
  const std::vector<Outcome> singles =
      expect_batches_equal_single_runs(scenarios, path, every(997));
  // and the single runs diverge as intended, the last good sample recorded.
  ASSERT_EQ(singles.size(), scenarios.size());
  for (std::size_t k = 0; k < singles.size(); ++k) {
    const RunResult& r = singles[k].result;
    if (k % 2 == 0) {
      EXPECT_EQ(r.status, RunStatus::completed) << scenarios[k].name << ": " << r.status_detail;
      continue;
    }
    EXPECT_EQ(r.status, RunStatus::diverged) << scenarios[k].name;
    if (r.steps_completed > 0) {
      ASSERT_FALSE(singles[k].samples.empty());
      EXPECT_EQ(singles[k].samples.back().step, r.steps_completed) << r.status_detail;
    }
    if (details.empty()) continue;
    for (const std::string& part : details[k / 2]) {
      EXPECT_NE(r.status_detail.find(part), std::string::npos)
          << "expected \"" << part << "\" in \"" << r.status_detail << "\"";
    }
  }
}

TEST_P(Lanes, DivergingLanesStopWhereTheirSingleRunsStopAndTheOthersGoOn) {
  // GIVEN completing and diverging lanes in turn: the paper's pieces (with the
  // messages found for them), then the ESO, a mismatched model and both
  std::vector<std::optional<GeneralStructure>> structures = {std::nullopt};
  for (const GeneralStructure& structure : kGeneralStructures) structures.emplace_back(structure);
  std::uint64_t seed = 600;
  for (const std::optional<GeneralStructure>& structure : structures) {
    for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
      for (Feedback feedback : {Feedback::observer, Feedback::true_state}) {
        Scenario completing = config("case3");
        completing.simulation.integrator = integrator;
        completing.controller.feedback = feedback;
        std::vector<Scenario> diverging;
        std::vector<std::vector<std::string>> details;
        for (Diverging& lane : diverging_lanes(integrator, feedback)) {
          if (structure) apply(*structure, lane.scenario);
          diverging.push_back(lane.scenario);
          details.push_back(lane.detail);
        }
        if (structure) {
          apply(*structure, completing);
          details.clear();
        }
        expect_diverging_in_turn(variants(completing, diverging.size(), ++seed), diverging,
                                 path(), details);
      }
    }
  }
}

TEST_P(Lanes, DivergingLanesOfThePapersMethodStopWhereTheirSingleRunsStop) {
  // GIVEN the paper's method in every lane (the sign law, observer feedback and
  // compensation: a batch's right-hand side of its own), completing lanes beside
  // lanes that diverge: an overflow in the law, a vanished thrust, a singular
  // start, and a singular attitude within an RK4 step
  std::uint64_t seed = 650;
  for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
    Scenario completing = config("case3");
    completing.simulation.integrator = integrator;
    ASSERT_EQ(completing.controller.switching, Switching::sign);
    ASSERT_EQ(completing.controller.feedback, Feedback::observer);
    std::vector<Scenario> diverging;
    std::vector<std::vector<std::string>> details;
    for (Diverging& lane : diverging_lanes(integrator, Feedback::observer)) {
      if (lane.scenario.name == "thrust_decays") lane.scenario.controller.compensation = true;
      if (lane.scenario.name == "phi_offset_50") {  // compensated: its own step
        lane.scenario.controller.compensation = true;
        lane.detail = {integrator == IntegratorKind::rk4
                           ? "(step 2640, within the RK4 step that follows): cos(phi) cos(theta) = "
                           : "(step 2641): cos(phi) cos(theta) = "};
      }
      if (!lane.scenario.controller.compensation) continue;
      diverging.push_back(lane.scenario);
      details.push_back(lane.detail);
    }
    ASSERT_EQ(diverging.size(), 4U);
    std::vector<Scenario> good = variants(completing, diverging.size(), ++seed);
    for (const Scenario& s : good) ASSERT_TRUE(s.controller.compensation) << s.name;
    // WHEN they run THEN every lane is its single run
    expect_diverging_in_turn(good, diverging, path(), details);
  }
}

TEST_P(Lanes, DivergingLanesThatShareTheirSignalsStopWhereTheirSingleRunsStop) {
  // GIVEN case 3's signals in every lane (a grid over gains: the batch packs the
  // sines, and RK4's stages read them once for all lanes), completing lanes
  // with their own numbers beside lanes that diverge at step 1 (an overflow in
  // the law) and at step 0 (a singular start), which change gains or the
  // initial state only
  std::uint64_t seed = 675;
  for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
    Scenario completing = config("case3");
    completing.simulation.integrator = integrator;
    std::vector<Scenario> diverging;
    std::vector<std::vector<std::string>> details;
    for (Diverging& lane : diverging_lanes(integrator, Feedback::observer)) {
      if (lane.scenario.name != "y_gains_1e300" && lane.scenario.name != "phi_starts_at_pi_2") {
        continue;
      }
      diverging.push_back(lane.scenario);
      details.push_back(lane.detail);
    }
    ASSERT_EQ(diverging.size(), 2U);
    std::vector<Scenario> good = variants(completing, diverging.size(), ++seed);
    for (Scenario& s : good) {
      s.reference = completing.reference;
      s.disturbance = completing.disturbance;
      validate(s);
    }
    // WHEN they run THEN every lane is its single run
    expect_diverging_in_turn(good, diverging, path(), details);
  }
}

TEST_P(Lanes, DivergingLanesInAttitudeModeStopWhereTheirSingleRunsStop) {
  std::uint64_t seed = 680;
  for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
    for (const char* rotors : {"none", "lagged"}) {
      // GIVEN the helix in attitude mode, completing lanes beside lanes that
      // diverge: the state bound, an overflow in the law, a singular start
      Scenario base = beyond("helix_attitude");
      base.simulation.integrator = integrator;
      if (std::string_view(rotors) == "lagged") base.actuators.model = ActuatorModel::rotors;
      std::vector<Scenario> diverging(3, base);
      diverging[0].disturbance[kX].offset = 1e7;
      diverging[1].controller.lambda[kY] = diverging[1].controller.k2[kY] = 1e300;
      diverging[2].initial_state[position_index(kPhi)] = 1.5707963267948966;
      for (Scenario& s : diverging) validate(s);
      expect_diverging_in_turn(variants(base, diverging.size(), ++seed), diverging, path());
    }
  }
}

TEST_P(Lanes, DivergingSampledLanesStopWhereTheirSingleRunsStop) {
  // GIVEN sampled control (1 ms), completing lanes beside lanes that diverge in
  // each way of SPEC §5.3: at a sample (a singular attitude, a vanished thrust,
  // at step 0 or later) or in the state between samples (the bound, an overflow)
  std::uint64_t seed = 1300;
  for (IntegratorKind integrator : {IntegratorKind::rk4, IntegratorKind::euler}) {
    for (Feedback feedback : {Feedback::observer, Feedback::true_state}) {
      for (const std::optional<GeneralStructure>& structure :
           {std::optional<GeneralStructure>{}, std::optional(kGeneralStructures[2])}) {
        Scenario completing = config("case3");
        completing.simulation.integrator = integrator;
        completing.controller.feedback = feedback;
        completing.controller.sample_time = kSampleTime;
        if (structure) apply(*structure, completing);
        validate(completing);
        std::vector<Scenario> diverging;
        for (Diverging& lane : diverging_lanes(integrator, feedback)) {
          lane.scenario.controller.sample_time = kSampleTime;
          if (structure) apply(*structure, lane.scenario);
          validate(lane.scenario);
          diverging.push_back(lane.scenario);
        }
        // WHEN they run THEN every lane is its single run, diverged there
        expect_diverging_in_turn(variants(completing, diverging.size(), ++seed), diverging,
                                 path());
      }
    }
  }
}

TEST(SampledDivergence, TheReplayedLastGoodSampleHoldsWhatItsStepHeld) {
  // GIVEN sampled control (1 ms) whose law fails at a sample (phi = 25 t^2: a
  // singular attitude) or whose state leaves the bound between samples (dx =
  // 1e7 t), recorded every 997th step, so that the last good step is recorded
  // again on its own, and recorded at every step
  std::vector<Diverging> lanes = diverging_lanes(IntegratorKind::rk4, Feedback::observer);
  lanes.resize(2);
  for (Diverging& lane : lanes) {
    SCOPED_TRACE(lane.scenario.name);
    lane.scenario.controller.sample_time = kSampleTime;
    validate(lane.scenario);
    KeepAll strided, all;
    const RunResult result = simulate(lane.scenario, every(997), &strided);
    (void)simulate(lane.scenario, every(1), &all);
    ASSERT_EQ(result.status, RunStatus::diverged);
    ASSERT_NE(result.steps_completed % 997, 0) << result.status_detail;
    ASSERT_EQ(strided.samples.back().step, result.steps_completed);
    // THEN it holds what that step held when recorded on the stride: the input,
    // the observer values that computed it, the measurement and sliding
    // variables of its sample (SPEC §13.3), and the state; the signals are
    // evaluated again at t_k (ExogenousSource::seek), so not compared.
    const Sample& replayed = strided.samples.back();
    const Sample& recorded = all.samples.at(static_cast<std::size_t>(replayed.step));
    ASSERT_EQ(recorded.step, replayed.step);
    EXPECT_EQ(replayed.state, recorded.state);
    EXPECT_EQ(replayed.control, recorded.control);
    EXPECT_EQ(replayed.estimate, recorded.estimate);
    EXPECT_EQ(replayed.disturbance_estimate, recorded.disturbance_estimate);
    EXPECT_EQ(replayed.sliding_surface, recorded.sliding_surface);
    EXPECT_EQ(replayed.measurement, recorded.measurement);
  }
}

// --- Stop requests (SIGINT) ----------------------------------------------------

int polls = 0;
int stop_at_poll = 0;  // the poll (1 = the first, at step 0) that asks to stop
void reset_polls() { polls = 0; }
bool stop_requested() { return ++polls >= stop_at_poll; }

TEST_P(Lanes, AStopRequestInterruptsEveryRunningLaneAtTheSamePollAsItsSingleRun) {
  // GIVEN completing lanes and lanes that diverge in the loop's passes 999
  // (x_offset_1e7), 2505 (phi_offset_50) and 8153 (thrust_decays)
  const std::vector<Diverging> diverging =
      diverging_lanes(IntegratorKind::rk4, Feedback::true_state);
  Scenario completing = config("case3");
  completing.controller.feedback = Feedback::true_state;
  std::vector<Scenario> scenarios = variants(completing, 3, 700);
  scenarios.insert(scenarios.begin() + 1, diverging[0].scenario);
  scenarios.insert(scenarios.begin() + 3, diverging[1].scenario);
  scenarios.push_back(diverging[3].scenario);
  expect_one_key(scenarios);
  RunOptions options = every(10);
  options.should_stop = stop_requested;
  // WHEN the stop comes at the first, second or third poll (steps 0, 4096, 8192)
  for (int poll : {1, 2, 3}) {
    SCOPED_TRACE("stop at poll " + std::to_string(poll));
    stop_at_poll = poll;
    const std::vector<Outcome> singles = expect_batches_equal_single_runs(
        scenarios, path(), options, Recording::every_lane, reset_polls);
    // THEN each lane is its single run: interrupted there, or diverged before.
    const long long stop_step = 4096LL * (poll - 1);
    const std::vector<long long> diverges_in = {-1, 2505, -1, 999, -1, 8153};
    ASSERT_EQ(singles.size(), diverges_in.size());
    for (std::size_t k = 0; k < singles.size(); ++k) {
      const RunResult& r = singles[k].result;
      if (diverges_in[k] >= 0 && diverges_in[k] < stop_step) {
        EXPECT_EQ(r.status, RunStatus::diverged) << scenarios[k].name << ": " << r.status_detail;
      } else {
        EXPECT_EQ(r.status_detail, fmt::format("interrupted at t = {:.6g} s (step {})",
                                               static_cast<double>(stop_step) * 1e-4, stop_step))
            << scenarios[k].name;
      }
    }
  }
}

// --- Refusals ------------------------------------------------------------------

TEST_P(Lanes, RefusesEmptyOverfullMixedAndMismatchedBatches) {
  const std::vector<Scenario> same = variants(config("case3"), lanes() + 1, 800);
  std::vector<KeepAll> keep(lanes() + 1);
  std::vector<Recorder*> recorders;
  for (KeepAll& k : keep) recorders.push_back(&k);
  const std::span<Recorder* const> none;
  EXPECT_THROW((void)simulate_batch(std::span<const Scenario>(), RunOptions{}, none, path()),
               std::invalid_argument);
  EXPECT_THROW((void)simulate_batch(same, RunOptions{}, none, path()), std::invalid_argument)
      << lanes() + 1 << " scenarios in " << lanes() << " lanes";
  // One recorder too many for the scenarios, and (with two lanes or more) one too few.
  EXPECT_THROW((void)simulate_batch(std::span(same).first(1), RunOptions{},
                                    std::span(recorders).first(2), path()),
               std::invalid_argument);
  if (lanes() >= 2) {
    EXPECT_THROW((void)simulate_batch(std::span(same).first(2), RunOptions{},
                                      std::span(recorders).first(1), path()),
                 std::invalid_argument);
    // Mixed keys: case 3 beside case 4 (tanh).
    const std::vector<Scenario> mixed = {config("case3"), config("case4")};
    EXPECT_THROW((void)simulate_batch(mixed, RunOptions{}, none, path()), std::invalid_argument);
  }
  for (const KeepAll& k : keep) EXPECT_TRUE(k.samples.empty()) << "a refused batch ran";
}

// --- The comparison itself ----------------------------------------------------

/// Flips the lowest bit of the `word`th 8-byte word of `object`.
template <class T>
void flip_bit(T& object, std::size_t word) {
  std::uint64_t bits = 0;
  auto* bytes = reinterpret_cast<unsigned char*>(&object) + word * sizeof bits;
  std::memcpy(&bits, bytes, sizeof bits);
  bits ^= 1U;
  std::memcpy(bytes, &bits, sizeof bits);
}

TEST(BitComparison, SeesOneFlippedBitInEveryFieldOfTheResultAndOfASample) {
  Outcome a;
  a.result.status = RunStatus::diverged;
  a.result.status_detail = "diverged at t = 1 s (step 10000): why";
  a.result.metrics.tracking[kZ].ISE = 0.5;
  a.samples.resize(3);
  ASSERT_TRUE(differences(a, a).empty());
  // Every word of the metric tables (has_actuators' is its byte and padding) and of a sample.
  for (std::size_t word = 0; word < sizeof(MetricTables) / sizeof(std::uint64_t); ++word) {
    Outcome b = a;
    flip_bit(b.result.metrics, word);
    EXPECT_EQ(differences(b, a).count(), 1U) << "metrics word " << word;
  }
  for (std::size_t word = 0; word < sizeof(Sample) / sizeof(std::uint64_t); ++word) {
    Outcome b = a;
    flip_bit(b.samples[1], word);
    EXPECT_EQ(differences(b, a).count(), 1U) << "sample word " << word;
  }
  // -0 is not 0, a NaN of another sign is another NaN, and the rest of RunResult.
  Outcome b = a;
  b.result.end_time = -0.0;
  EXPECT_EQ(differences(b, a).count(), 1U);
  b = a;
  b.result.metrics.disturbance[kX].FIT = -a.result.metrics.disturbance[kX].FIT;
  EXPECT_EQ(differences(b, a).count(), 1U);
  b = a;
  b.result.status = RunStatus::interrupted;
  EXPECT_EQ(differences(b, a).count(), 1U);
  b = a;
  b.result.status_detail.back() = '?';
  EXPECT_EQ(differences(b, a).count(), 1U);
  b = a;
  b.result.steps_completed = 1;
  EXPECT_EQ(differences(b, a).count(), 1U);
  b = a;
  b.samples.pop_back();
  EXPECT_EQ(differences(b, a).count(), 1U);
}

// --- batch_key and the paths ---------------------------------------------------

TEST(BatchKey, NumbersShareAKeyStructureDoesNot) {
  const Scenario base = config("case3");
  const std::string key = batch_key(base);
  ASSERT_FALSE(key.empty());
  // Numbers: gains, vehicle, signals, seed; one more sine term.
  std::mt19937_64 rng(900);
  EXPECT_EQ(batch_key(perturbed(base, rng, 1)), key);
  Scenario more_terms = base;
  more_terms.disturbance[kZ].sines.push_back({0.2, 3.0, 0.0});
  EXPECT_EQ(batch_key(more_terms), key);

  // Structure: each change gives a key of its own.
  const auto changed = [&](auto&& change) {
    Scenario s = base;
    change(s);
    validate(s);
    return batch_key(s);
  };
  const std::vector<std::pair<std::string, std::string>> others = {
      {"switching tanh", changed([](Scenario& s) { s.controller.switching = Switching::tanh; })},
      {"switching sat", changed([](Scenario& s) { s.controller.switching = Switching::sat; })},
      {"feedback true_state",
       changed([](Scenario& s) { s.controller.feedback = Feedback::true_state; })},
      {"integrator euler",
       changed([](Scenario& s) { s.simulation.integrator = IntegratorKind::euler; })},
      // the same step count at twice the step
      {"dt", changed([](Scenario& s) {
         s.simulation.dt *= 2;
         s.simulation.duration *= 2;
       })},
      {"duration", changed([](Scenario& s) { s.simulation.duration *= 2; })},
      {"output.every", changed([](Scenario& s) { s.output.every = 7; })},
      {"output.trajectory", changed([](Scenario& s) { s.output.trajectory = false; })},
      {"sensor on", changed([](Scenario& s) { s.sensors.noise[kX] = 1e-3; })},
      {"observer eso", changed([](Scenario& s) { s.observer.kind = ObserverKind::eso; })},
      {"rotors with a lag",
       changed([](Scenario& s) { s.actuators.model = ActuatorModel::rotors; })},
      {"rotors without a lag", changed([](Scenario& s) {
         s.actuators.model = ActuatorModel::rotors;
         s.actuators.time_constant = 0.0;
       })},
      {"a model of the controller's own",
       changed([](Scenario& s) { s.controller.model.mass = 1.5; })},
      {"sensor on, quantized", changed([](Scenario& s) {
         s.sensors.noise[kX] = 1e-3;
         s.sensors.quantization[kY] = 1e-3;
       })},
      {"sample time 1 ms", changed([](Scenario& s) { s.controller.sample_time = 1e-3; })},
      {"sample time 2 ms", changed([](Scenario& s) { s.controller.sample_time = 2e-3; })},
      // ten steps again, within the multiple's tolerance: Ts's own bits (SPEC §13.3)
      {"sample time 1 ms and one ulp", changed([](Scenario& s) {
         s.controller.sample_time = std::nextafter(1e-3, 1.0);
       })},
  };
  std::set<std::string> seen = {key};
  for (const auto& [change, other] : others) {
    EXPECT_FALSE(other.empty()) << change;
    EXPECT_TRUE(seen.insert(other).second) << change << " gives a key seen before: " << other;
  }
}

TEST(LanePaths, CountsNamesAndWhatThisCpuRuns) {
  EXPECT_EQ(lanes_of(LanePath::scalar), 1U);
  EXPECT_EQ(lanes_of(LanePath::sse2), 2U);
  EXPECT_EQ(lanes_of(LanePath::avx2), 4U);
  EXPECT_EQ(lanes_of(LanePath::avx512), 8U);
  EXPECT_EQ(name_of(LanePath::scalar), "scalar");
  EXPECT_EQ(name_of(LanePath::sse2), "sse2");
  EXPECT_EQ(name_of(LanePath::avx2), "avx2");
  EXPECT_EQ(name_of(LanePath::avx512), "avx512");

  const std::vector<LanePath> paths = available_lane_paths();
  ASSERT_GE(paths.size(), 2U);
  EXPECT_EQ(paths[0], LanePath::scalar);
  EXPECT_EQ(paths[1], LanePath::sse2);
  const auto has = [&](LanePath p) {
    return std::find(paths.begin(), paths.end(), p) != paths.end();
  };
  EXPECT_EQ(has(LanePath::avx2), __builtin_cpu_supports("avx2") != 0);
  EXPECT_EQ(has(LanePath::avx512), __builtin_cpu_supports("avx512f") != 0);
  for (std::size_t k = 1; k < paths.size(); ++k) {
    EXPECT_LT(lanes_of(paths[k - 1]), lanes_of(paths[k]));
  }

  EXPECT_EQ(widest_lane_path(), paths.back());
  EXPECT_EQ(widest_lane_path(0), paths.back());
  EXPECT_EQ(widest_lane_path(1), LanePath::scalar);
  EXPECT_EQ(widest_lane_path(2), LanePath::sse2);
  EXPECT_EQ(widest_lane_path(3), LanePath::sse2);
  EXPECT_EQ(widest_lane_path(4), has(LanePath::avx2) ? LanePath::avx2 : LanePath::sse2);
  EXPECT_EQ(widest_lane_path(7), has(LanePath::avx2) ? LanePath::avx2 : LanePath::sse2);
}

}  // namespace
}  // namespace quadsim
