// Parameter sweeps: expansion of grid, zip and random into runs, the
// Monte Carlo draws, hashes, strict errors, shards, and `quadsim sweep` /
// `quadsim collect` end to end (-j independence, resume, divergence,
// interruption, merging shards, summary.h5).
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "quadsim/core/simulation.hpp"
#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/collect.hpp"
#include "quadsim/sweep/manifest.hpp"
#include "quadsim/sweep/manifest_header.hpp"
#include "quadsim/sweep/plan.hpp"
#include "quadsim/sweep/runner.hpp"
#include "quadsim/sweep/statistics.hpp"
#include "quadsim/sweep/summary.hpp"
#include "quadsim/sweep/sweep_file.hpp"
#include "sweep_properties.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;

const fs::path kSource = QUADSIM_SOURCE_DIR;

/// A sweep file's text read against configs/ (so `base: case2.yaml` resolves).
SweepPlan plan_of(const std::string& yaml) {
  return SweepPlan(parse_sweep(yaml, "sweep.yaml", kSource / "configs"));
}

/// The message of the io::ScenarioError that parsing `yaml` throws.
std::string parse_error(const std::string& yaml) {
  try {
    parse_sweep(yaml, "sweep.yaml", kSource / "configs");
  } catch (const io::ScenarioError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no error for:\n" << yaml;
  return {};
}

std::vector<std::string> values_of(const SweepPlan& plan, std::size_t run) {
  return plan.point(run).values;
}

// ---------------------------------------------------------------------------
// Expansion

TEST(SweepPlan, GridIsACartesianProductWithTheFirstAxisSlowest) {
  const SweepPlan plan = plan_of(
      "base: case2.yaml\n"
      "grid:\n"
      "  controller.k1: [0.25, 0.5]\n"
      "  controller.compensation: [true, false, true]\n");
  ASSERT_EQ(plan.size(), 6u);
  EXPECT_EQ(plan.parameters(),
            (std::vector<std::string>{"controller.k1", "controller.compensation"}));
  EXPECT_EQ(values_of(plan, 0), (std::vector<std::string>{"0.25", "true"}));
  EXPECT_EQ(values_of(plan, 1), (std::vector<std::string>{"0.25", "false"}));
  EXPECT_EQ(values_of(plan, 3), (std::vector<std::string>{"0.5", "true"}));
  EXPECT_EQ(values_of(plan, 5), (std::vector<std::string>{"0.5", "true"}));
  EXPECT_THROW((void)plan.point(6), std::out_of_range);
}

TEST(SweepPlan, ValuesKeepTheirYamlForm) {
  const SweepPlan plan = plan_of(
      "base: case2.yaml\n"
      "grid:\n"
      "  controller.k1: [[1, 1, 1, 2, 2, 2], {default: 1.5, z: 3}]\n"
      "  description: ['quoted, with a comma']\n");
  EXPECT_EQ(values_of(plan, 0),
            (std::vector<std::string>{"[1, 1, 1, 2, 2, 2]", "'quoted, with a comma'"}));
  EXPECT_EQ(values_of(plan, 1)[0], "{default: 1.5, z: 3}");
}

TEST(SweepPlan, LinspaceAndLogspaceHitBothEndpointsExactly) {
  EXPECT_EQ(linspace(0.5, 3.0, 6), (std::vector<double>{0.5, 1.0, 1.5, 2.0, 2.5, 3.0}));
  EXPECT_EQ(linspace(0.1, 0.7, 7).back(), 0.7);
  EXPECT_EQ(linspace(2.0, 5.0, 1), (std::vector<double>{2.0}));
  // logspace takes endpoint values (like numpy.geomspace), not exponents.
  const std::vector<double> log = logspace(0.01, 1.0, 5);
  ASSERT_EQ(log.size(), 5u);
  EXPECT_EQ(log.front(), 0.01);
  EXPECT_EQ(log.back(), 1.0);
  EXPECT_NEAR(log[2], 0.1, 1e-15);
  for (std::size_t i = 1; i < log.size(); ++i)
    EXPECT_NEAR(log[i] / log[i - 1], std::sqrt(10.0), 1e-12);

  const SweepPlan plan = plan_of(
      "base: case2.yaml\n"
      "grid:\n"
      "  observer.filter_tau: {logspace: [0.01, 0.1, 3]}\n"
      "  disturbance.all.sines.0.amplitude: {linspace: [0.5, 3.0, 6]}\n");
  ASSERT_EQ(plan.size(), 18u);
  EXPECT_EQ(values_of(plan, 0), (std::vector<std::string>{"0.01", "0.5"}));
  EXPECT_EQ(values_of(plan, 17), (std::vector<std::string>{"0.1", "3"}));
}

TEST(SweepPlan, ZipAxesVaryTogetherInsideTheGrid) {
  const SweepPlan plan = plan_of(
      "base: case2.yaml\n"
      "grid: {controller.compensation: [true, false]}\n"
      "zip:\n"
      "  controller.k2: [1, 2, 3]\n"
      "  observer.alpha: [8, 16, 24]\n");
  ASSERT_EQ(plan.size(), 6u);
  for (std::size_t run = 0; run < plan.size(); ++run) {
    const std::vector<std::string> values = values_of(plan, run);
    EXPECT_EQ(values[0], run < 3 ? "true" : "false");
    EXPECT_EQ(std::stoi(values[2]), 8 * std::stoi(values[1])) << "run " << run;
  }
}

TEST(SweepPlan, RandomSamplesAreSeededDeterministicAndInRange) {
  const std::string yaml =
      "base: case2.yaml\n"
      "grid: {controller.compensation: [true, false]}\n"
      "random:\n"
      "  samples: 50\n"
      "  seed: 7\n"
      "  params:\n"
      "    observer.filter_tau: {loguniform: [0.01, 0.1]}\n"
      "    controller.k2: {uniform: [0.5, 2.0]}\n";
  const SweepPlan plan = plan_of(yaml);
  const SweepPlan again = plan_of(yaml);
  ASSERT_EQ(plan.size(), 100u);  // grid x samples
  std::set<std::string> distinct;
  for (std::size_t run = 0; run < plan.size(); ++run) {
    const RunPoint point = plan.point(run);
    EXPECT_EQ(point.values, again.point(run).values) << "run " << run;
    ASSERT_TRUE(point.sample.has_value());
    EXPECT_EQ(*point.sample, run % 50);
    EXPECT_EQ(point.seed, sample_seed(7, run % 50));
    const double tau = std::stod(point.values[1]);
    const double k2 = std::stod(point.values[2]);
    EXPECT_GE(tau, 0.01);
    EXPECT_LT(tau, 0.1);
    EXPECT_GE(k2, 0.5);
    EXPECT_LT(k2, 2.0);
    distinct.insert(point.values[1]);
    // Common random numbers: sample s draws the same at every grid point.
    if (run >= 50) {
      EXPECT_EQ(point.values[1], plan.point(run - 50).values[1]);
    }
  }
  EXPECT_EQ(distinct.size(), 50u);
  const std::string other_seed = std::string(yaml).replace(yaml.find("seed: 7"), 7, "seed: 8");
  EXPECT_NE(plan_of(other_seed).point(0).values, plan.point(0).values);
}

TEST(SweepPlan, RandomDrawsArePlatformStable) {
  // std::mt19937_64 is fully specified (its 10000th output is in the standard);
  // splitmix64 and the 53-bit conversion are ours, so the draws are the same bits
  // everywhere. These values pin them.
  std::mt19937_64 standard;
  standard.discard(9999);
  EXPECT_EQ(standard(), 9981545732273789042ULL);
  EXPECT_EQ(unit_interval(0), 0.0);
  EXPECT_EQ(unit_interval(~0ULL), 1.0 - 0x1.0p-53);
  EXPECT_EQ(sample_seed(0, 0), 0xe220a8397b1dcdafULL);  // splitmix64's first output for seed 0
  std::mt19937_64 generator(sample_seed(42, 0));
  const double u = unit_interval(generator());
  EXPECT_EQ(plan_of("base: case2.yaml\n"
                    "random: {samples: 1, seed: 42, params: {controller.k2: {uniform: [0, 1]}}}\n")
                .point(0)
                .values[0],
            fmt::format("{}", u));
}

TEST(SweepPlan, ShardsPartitionEveryRunExactlyOnce) {
  const SweepPlan plan = plan_of(
      "base: case2.yaml\n"
      "grid: {controller.k1: [1, 2, 3, 4, 5, 6, 7], controller.k2: [1, 2, 3]}\n");
  for (std::size_t count = 1; count <= 5; ++count) {
    std::vector<int> owners(plan.size(), 0);
    for (std::size_t index = 0; index < count; ++index) {
      const Shard shard = parse_shard(fmt::format("{}/{}", index, count));
      for (std::size_t run = 0; run < plan.size(); ++run)
        owners[run] += shard.contains(run) ? 1 : 0;
    }
    for (std::size_t run = 0; run < plan.size(); ++run) EXPECT_EQ(owners[run], 1) << run;
  }
  for (const char* bad : {"", "3", "1/1", "4/3", "-1/3", "a/b", "0/0", "1/2/3"}) {
    EXPECT_THROW(parse_shard(bad), io::ScenarioError) << bad;
  }
}

TEST(SweepPlan, FingerprintFollowsTheRunList) {
  const std::string yaml = "base: case2.yaml\ngrid: {controller.k1: [1, 2]}\n";
  EXPECT_EQ(plan_of(yaml).fingerprint(), plan_of("# a comment\n" + yaml).fingerprint());
  EXPECT_NE(plan_of(yaml).fingerprint(),
            plan_of("base: case2.yaml\ngrid: {controller.k1: [1, 3]}\n").fingerprint());
  EXPECT_NE(plan_of(yaml).fingerprint(), plan_of(yaml + "set: {controller.k2: 2}\n").fingerprint());
}

// ---------------------------------------------------------------------------
// Hashes

TEST(SweepHash, Fnv1aMatchesItsReferenceVectors) {
  EXPECT_EQ(fnv1a64(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fnv1a64("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fnv1a64("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(short_hash(0x0123456789abcdefULL), "0123456789ab");
}

TEST(SweepHash, ScenarioHashIgnoresOutputAndFollowsWhatIsComputed) {
  const fs::path case2 = kSource / "configs" / "case2.yaml";
  const Scenario scenario = io::load_scenario_file(case2);
  EXPECT_EQ(scenario_hash(scenario), scenario_hash(io::load_scenario_file(case2)));
  const std::vector<io::Override> output = {
      {"output.file", "elsewhere.h5"}, {"output.trajectory", "false"}, {"output.every", "3"}};
  EXPECT_EQ(scenario_hash(io::load_scenario_file(case2, output)), scenario_hash(scenario));
  const std::vector<io::Override> gain = {{"controller.k1", "1.0000000000000002"}};
  EXPECT_NE(scenario_hash(io::load_scenario_file(case2, gain)), scenario_hash(scenario));
}

// ---------------------------------------------------------------------------
// Strict errors, with the file, line and column

TEST(SweepFile, ErrorsNameTheLineAndColumn) {
  const auto expect = [](const std::string& yaml, const std::string& wanted) {
    const std::string message = parse_error(yaml);
    EXPECT_NE(message.find(wanted), std::string::npos) << message;
  };
  expect("base: case2.yaml\ngird: {controller.k1: [1]}\n",
         "sweep.yaml:2:1: gird: unknown key (did you mean 'grid'?)");
  expect("grid: {controller.k1: [1]}\n", "base: required key is missing");
  expect("base: nowhere.yaml\n", "sweep.yaml:1:7: base: scenario file 'nowhere.yaml' not found");
  expect("base: case2.yaml\ngrid:\n  controller.k1: {linspace: [0, 1, 0]}\n",
         "sweep.yaml:3:36: grid.controller.k1.linspace: 0 is out of range");
  expect("base: case2.yaml\ngrid:\n  controller.k1: {linspce: [0, 1, 3]}\n",
         "sweep.yaml:3:19: grid.controller.k1.linspce: unknown key (did you mean 'linspace'?)");
  expect("base: case2.yaml\ngrid:\n  observer.filter_tau: {logspace: [-2, -1, 3]}\n",
         "logspace takes the endpoint values, not exponents");
  expect("base: case2.yaml\ngrid:\n  controller.k1: 0.5\n",
         "sweep.yaml:3:18: grid.controller.k1: expected a list of values");
  expect("base: case2.yaml\ngrid:\n  controller.k1: []\n", "the list of values is empty");
  expect("base: case2.yaml\nset: {controller.k1: 2}\ngrid:\n  controller.k1: [1, 2]\n",
         "sweep.yaml:4:3: grid.controller.k1: also given at sweep.yaml:2:7");
  expect("base: case2.yaml\ngrid: {output.file: [a.h5]}\n", "output.file is set by the sweep");
  expect("base: case2.yaml\nzip: {controller.k1: [1, 2], controller.k2: [1, 2, 3]}\n",
         "sweep.yaml:2:30: zip.controller.k2: has 3 values but zip.controller.k1 has 2");
  expect("base: case2.yaml\nrandom: {samples: 2, params: {controller.k1: {normal: [0, 1]}}}\n",
         "random.params.controller.k1.normal: unknown key (expected one of: uniform, loguniform)");
  expect("base: case2.yaml\nrandom: {samples: 2, params: {controller.k1: {loguniform: [0, 1]}}}\n",
         "must be > 0 for loguniform");
  expect("base: case2.yaml\nrandom: {samples: 3}\n", "random.params names no parameter");
  expect("base: case2.yaml\ngrid: {controller.k1: [1, 2}\n", "sweep.yaml:2:");
  expect("base: case2.yaml\nbase: case3.yaml\n", "sweep.yaml:2:1: base: duplicate key");
}

TEST(SweepFile, ABadValueIsFoundBeforeAnythingIsWritten) {
  const fs::path dir = fs::temp_directory_path() /
                      ("quadsim_sweep_bad_value_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "bad.yaml") << "base: " << (kSource / "configs" / "case2.yaml").string()
                                  << "\ngrid:\n  controller.k1: [1.0, abc]\n";
  SweepOptions options;
  options.sweep_file = dir / "bad.yaml";
  options.output_dir = dir / "out";
  try {
    run_sweep(options, nullptr);
    ADD_FAILURE() << "no error";
  } catch (const io::ScenarioError& error) {
    const std::string message = error.what();
    // The sweep file's place of the value, the run and its values, then the loader.
    EXPECT_EQ(message.rfind((dir / "bad.yaml").string() + ":3:24: run 1 (controller.k1=abc): ", 0),
              0u)
        << message;
    EXPECT_NE(message.find("controller.k1"), std::string::npos) << message;
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

TEST(SweepFile, TheRobustnessSweepReallyVariesTheAmplitude) {
  // configs/case3.yaml names each disturbance channel, where `disturbance.all`
  // would change nothing; the robustness sweep is based on case 2 for that.
  const SweepPlan plan(load_sweep_file(kSource / "configs/sweeps/robustness_k1_amplitude.yaml"));
  ASSERT_EQ(plan.size(), 72u);
  const std::string base_text = [] {
    std::ifstream in(kSource / "configs" / "case2.yaml");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  MetricTables metrics[2];
  for (int i = 0; i < 2; ++i) {
    const RunPoint point = plan.point(static_cast<std::size_t>(2 * i));  // amplitude 0.5, then 1.0
    std::vector<io::Override> overrides = plan.overrides(point);
    overrides.push_back({"simulation.duration", "0.5"});
    const Scenario scenario = io::load_scenario_string(base_text, "case2.yaml", overrides);
    for (const Signal& disturbance : scenario.disturbance) {
      ASSERT_EQ(disturbance.sines.size(), 1u);
      EXPECT_EQ(disturbance.sines[0].amplitude, i == 0 ? 0.5 : 1.0);
    }
    RunOptions options;
    options.record = false;
    metrics[i] = simulate(scenario, options, nullptr).metrics;
  }
  for (std::size_t channel = 0; channel < kChannels; ++channel) {
    EXPECT_NE(metrics[0].tracking[channel].ISE, metrics[1].tracking[channel].ISE) << channel;
    EXPECT_NE(metrics[0].disturbance[channel].RMSE, metrics[1].disturbance[channel].RMSE);
  }
}

// ---------------------------------------------------------------------------
// Seeds and statistics

TEST(SweepFile, SeedsIsTheGridAxisSeedFastestOfTheGrid) {
  const SweepPlan plan = plan_of(
      "base: case2.yaml\nseeds: 3\ngrid: {controller.k1: [1, 2]}\nzip: {controller.k2: [1, 2]}\n");
  EXPECT_EQ(plan.parameters(),
            (std::vector<std::string>{"controller.k1", "seed", "controller.k2"}));
  ASSERT_EQ(plan.size(), 2u * 3u * 2u);
  EXPECT_EQ(values_of(plan, 0), (std::vector<std::string>{"1", "1", "1"}));
  EXPECT_EQ(values_of(plan, 1), (std::vector<std::string>{"1", "1", "2"}));
  EXPECT_EQ(values_of(plan, 2), (std::vector<std::string>{"1", "2", "1"}));
  EXPECT_EQ(values_of(plan, 11), (std::vector<std::string>{"2", "3", "2"}));
  // `seeds: N` is the same plan as the axis written out.
  EXPECT_EQ(plan_of("base: case2.yaml\nseeds: 2\n").fingerprint(),
            plan_of("base: case2.yaml\ngrid: {seed: [1, 2]}\n").fingerprint());
}

TEST(SweepFile, SeedIsAnOrdinarySweepKey) {
  // Through the normal overrides: the scenario's seed (SPEC §12.1), and its hash.
  const std::string base_text = [] {
    std::ifstream in(kSource / "configs" / "case2.yaml");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }();
  const auto seeds_of = [&](const SweepPlan& plan) {
    std::vector<std::uint64_t> seeds;
    std::set<std::uint64_t> hashes;
    for (std::size_t run = 0; run < plan.size(); ++run) {
      const Scenario scenario =
          io::load_scenario_string(base_text, "case2.yaml", plan.overrides(plan.point(run)));
      seeds.push_back(scenario.seed);
      hashes.insert(scenario_hash(scenario));
    }
    EXPECT_EQ(hashes.size(), plan.size());  // a seed is part of what is computed
    return seeds;
  };
  EXPECT_EQ(seeds_of(plan_of("base: case2.yaml\nseeds: 3\n")),
            (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(seeds_of(plan_of("base: case2.yaml\ngrid: {seed: [7, 18446744073709551615]}\n")),
            (std::vector<std::uint64_t>{7, 18446744073709551615ULL}));
  EXPECT_EQ(seeds_of(plan_of("base: case2.yaml\nzip: {seed: [4, 5], controller.k1: [1, 2]}\n")),
            (std::vector<std::uint64_t>{4, 5}));
  EXPECT_EQ(seeds_of(plan_of("base: case2.yaml\nset: {seed: 9}\ngrid: {controller.k1: [1, 2]}\n")),
            (std::vector<std::uint64_t>{9, 9}));
}

TEST(SweepFile, SeedsAndStatisticsErrorsNameTheLineAndColumn) {
  const auto expect = [](const std::string& yaml, const std::string& wanted) {
    const std::string message = parse_error(yaml);
    EXPECT_NE(message.find(wanted), std::string::npos) << message;
  };
  expect("base: case2.yaml\nseeds: 0\n", "sweep.yaml:2:8: seeds: 0 is out of range [1, 10000000]");
  expect("base: case2.yaml\nseeds: [1, 2]\n", "sweep.yaml:2:8: seeds: expected a whole number");
  expect("base: case2.yaml\nseeds: 2.5\n", "seeds: expected a whole number, got '2.5'");
  expect("base: case2.yaml\ngrid: {seed: [1, 2]}\nseeds: 4\n",
         "sweep.yaml:3:1: seeds: seed is also given at sweep.yaml:2:8");
  expect("base: case2.yaml\nseeds: 4\nset: {seed: 3}\n",
         "sweep.yaml:3:7: set.seed: also given at sweep.yaml:2:1");
  expect("base: case2.yaml\nset: {seed: 3}\nseeds: 4\n",
         "sweep.yaml:3:1: seeds: seed is also given at sweep.yaml:2:7");
  expect("base: case2.yaml\nseed: 4\n",
         "sweep.yaml:2:1: seed: unknown key (did you mean 'seeds'?)");
  expect("base: case2.yaml\nseeds: 2\nstatistics: {pared: controller.k1}\n",
         "sweep.yaml:3:14: statistics.pared: unknown key (did you mean 'paired'?)");
  expect("base: case2.yaml\nseeds: 2\nstatistics: {paired: controller.k1}\n",
         "sweep.yaml:3:22: statistics.paired: 'controller.k1' is not swept (grid keys: none)");
  expect("base: case2.yaml\nseeds: 2\ngrid: {controller.k1: [1, 2]}\nstatistics: {paired: seed}\n",
         "sweep.yaml:4:22: statistics.paired: seed is what pairs the runs");
  expect(
      "base: case2.yaml\nseeds: 2\nzip: {controller.k1: [1, 2], controller.k2: [1, 2]}\n"
      "statistics: {paired: controller.k1}\n",
      "'controller.k1' is not a grid axis");
  expect(
      "base: case2.yaml\nseeds: 2\ngrid: {controller.k1: [1]}\nstatistics: {paired: "
      "controller.k1}\n",
      "sweep.yaml:4:22: statistics.paired: 'controller.k1' takes a single value");
  expect("base: case2.yaml\nstatistics: {paired: [a]}\n",
         "statistics.paired: expected a swept key such as controller.switching, got a list");
}

TEST(SweepFile, TheMonteCarloConfigIsTauTimesNoiseTimesTwentySeeds) {
  const SweepSpec spec = load_sweep_file(kSource / "configs/sweeps/monte_carlo_tau_noise.yaml");
  const SweepPlan plan(spec);
  ASSERT_EQ(plan.parameters().back(), "seed");
  EXPECT_EQ(spec.grid.back().values.size(), 20u);
  EXPECT_EQ(plan.parameters().front(), "observer.filter_tau");
  EXPECT_EQ(plan.parameters()[1], "sensors.noise");
  EXPECT_TRUE(wants_statistics(spec));
}

// ---------------------------------------------------------------------------
// The aggregate table

TEST(SweepSummary, CsvReadsBackToTheSameText) {
  SummaryTable table;
  table.parameters = {"controller.k1", "description"};
  std::vector<double> metrics(metric_columns().size(), 0.1);
  metrics[1] = std::numeric_limits<double>::quiet_NaN();
  table.rows.push_back(
      {0, "0123456789ab", "completed", {"[1, 1, 1, 2, 2, 2]", "say \"hi\""}, metrics});
  table.rows.push_back({1, "ba9876543210", "error", {"2", "plain"}, {}});
  const std::string text = summary_csv(table);
  EXPECT_NE(text.find(",\"[1, 1, 1, 2, 2, 2]\",\"say \"\"hi\"\"\","), std::string::npos) << text;
  EXPECT_NE(text.find("\n1,ba9876543210,error,2,plain,,,"), std::string::npos);
  const std::string header = text.substr(0, text.find('\n') + 1);
  EXPECT_EQ(header.rfind("run,hash,status,controller.k1,description,tracking.phi.ISE,"
                         "tracking.phi.IAE,tracking.phi.ITAE,tracking.phi.RMSE,",
                         0),
            0u)
      << header;
  EXPECT_NE(header.find(",disturbance.x.FIT,disturbance.x.RMSE,"), std::string::npos);
  EXPECT_TRUE(header.ends_with(",control.uy.energy,control.uy.max_abs\n")) << header;
  EXPECT_EQ(metric_columns().size(), 78u);
  EXPECT_EQ(metric_columns().back(), "control.uy.max_abs");
  EXPECT_EQ(summary_csv(parse_summary_csv(text, "t.csv", table.parameters)), text);
  EXPECT_THROW(parse_summary_csv(text, "t.csv", {"controller.k2", "description"}),
               io::ResultFileError);
}

TEST(SweepSummary, RunsAreDescribedAsRanges) {
  EXPECT_EQ(describe_runs({}), "");
  EXPECT_EQ(describe_runs({3, 4, 5, 6, 7, 12, 40, 41}), "3-7, 12, 40-41");
}

// ---------------------------------------------------------------------------
// `quadsim sweep` and `quadsim collect` end to end

struct Outcome {
  int exit_code = -1;
  std::string err;
};

std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// Flips the lowest bit of the first byte of `text` in the file at `path` (a
/// result's checksummed header then fails its check).
void flip_bit_in(const fs::path& path, const std::string& text) {
  std::string contents = slurp(path);
  const std::size_t offset = contents.find(text);
  ASSERT_NE(offset, std::string::npos) << text << " not in " << path;
  contents[offset] = static_cast<char>(contents[offset] ^ 1);
  std::ofstream(path, std::ios::binary | std::ios::trunc) << contents;
}

class SweepCli : public ::testing::Test {
 protected:
  void SetUp() override {
    // The pid too: other checkouts on the machine run the same tests at once.
    work_ = fs::temp_directory_path() /
            (std::string("quadsim_sweep_") + std::to_string(::getpid()) + "_" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(work_);
    fs::create_directories(work_);
  }
  void TearDown() override { fs::remove_all(work_); }

  /// `quadsim ARGS` from the source tree, stdout to out.txt, stderr returned.
  Outcome quadsim(const std::string& args) const {
    const std::string command =
        fmt::format("cd '{}' && '{}' {} >'{}' 2>'{}' </dev/null", kSource.string(), QUADSIM_BINARY,
                    args, (work_ / "out.txt").string(), (work_ / "err.txt").string());
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(work_ / "err.txt")};
  }

  /// `quadsim ARGS` in the background, sent SIGINT 0.2 s after `manifest` appears
  /// (the sweep has installed its handlers and started its runs by then).
  Outcome interrupted_quadsim(const std::string& args, const fs::path& manifest) const {
    std::ofstream(work_ / "interrupt.sh") << fmt::format(
        "cd '{}'\n"
        "'{}' {} >'{}' 2>'{}' </dev/null &\n"
        "pid=$!\n"
        "for i in $(seq 1000); do [ -f '{}' ] && break; sleep 0.01; done\n"
        "sleep 0.2\n"
        "kill -INT $pid\n"
        "wait $pid\n",
        kSource.string(), QUADSIM_BINARY, args, (work_ / "out.txt").string(),
        (work_ / "err.txt").string(), manifest.string());
    const int status = std::system(fmt::format("bash '{}'", at("interrupt.sh")).c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(work_ / "err.txt")};
  }

  [[nodiscard]] std::string at(const std::string& name) const { return (work_ / name).string(); }

  /// Files of a sweep folder whose names mark a write in progress.
  [[nodiscard]] std::size_t temporary_files() const {
    std::size_t count = 0;
    for (const auto& entry : fs::recursive_directory_iterator(work_)) {
      count += entry.path().filename().string().find(".tmp-") != std::string::npos ? 1 : 0;
    }
    return count;
  }

  fs::path work_;
};

TEST_F(SweepCli, ResultsAreTheSameWhateverTheNumberOfJobs) {
  const Outcome one = quadsim("sweep tests/sweeps/small.yaml -j 1 -o " + at("j1"));
  const Outcome two = quadsim("sweep tests/sweeps/small.yaml -j 2 -o " + at("j2"));
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string summary = slurp(work_ / "j1" / "summary.csv");
  EXPECT_EQ(std::count(summary.begin(), summary.end(), '\n'), 1 + 12);
  EXPECT_EQ(summary, slurp(work_ / "j2" / "summary.csv"));
  EXPECT_EQ(slurp(work_ / "j1" / "manifest.yaml"), slurp(work_ / "j2" / "manifest.yaml"));
  EXPECT_EQ(slurp(work_ / "j1" / "summary.h5").size(), slurp(work_ / "j2" / "summary.h5").size());
  EXPECT_EQ(std::distance(fs::directory_iterator(work_ / "j2" / "runs"), fs::directory_iterator()),
            12);
  EXPECT_NE(two.err.find("12 completed, 0 diverged, 0 errors"), std::string::npos) << two.err;
  EXPECT_NE(two.err.find("quadsim: sweep: 12/12 runs (100%)"), std::string::npos) << two.err;
}

TEST_F(SweepCli, EachRunFileHoldsItsResolvedScenarioAndIsNamedByRunAndHash) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/small.yaml --metrics-only -o " + at("s")).exit_code, 0);
  const std::string summary = slurp(work_ / "s" / "summary.csv");
  const std::string row = summary.substr(summary.find("\n5,") + 1);
  const std::string hash = row.substr(2, 12);
  const fs::path file = work_ / "s" / "runs" / ("000005-" + hash + ".h5");
  ASSERT_TRUE(fs::exists(file)) << summary;
  const io::StoredResult stored = io::read_result(file);
  const Scenario scenario = io::load_scenario_string(stored.scenario_yaml, "stored");
  EXPECT_EQ(short_hash(scenario_hash(scenario)), hash);
  EXPECT_EQ(scenario.controller.k1[0], 0.5);  // run 5 = (k1 0.5, amplitude 3.0, zip row 1)
  EXPECT_EQ(scenario.controller.k2[0], 2.0);
  EXPECT_EQ(scenario.disturbance[3].sines[0].amplitude, 3.0);
  EXPECT_FALSE(scenario.output.trajectory);
  EXPECT_NE(row.find("5," + hash + ",completed,0.5,3,2.0,12.0,"), std::string::npos) << row;
}

TEST_F(SweepCli, ResumeKeepsFinishedRunsAndRedoesMissingOrBrokenOnes) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/small.yaml -o " + at("s")).exit_code, 0);
  const std::string first = slurp(work_ / "s" / "summary.csv");
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(work_ / "s" / "runs"))
    files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  fs::remove(files[3]);             // missing
  fs::resize_file(files[7], 1000);  // truncated: a failed write
  flip_bit_in(files[9], "quadsim-result");  // corrupt: a failing disk
  fs::remove(work_ / "s" / "summary.csv");

  const Outcome resumed = quadsim("sweep tests/sweeps/small.yaml --resume -o " + at("s"));
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("12 completed, 0 diverged, 0 errors, 9 kept from before"),
            std::string::npos)
      << resumed.err;
  EXPECT_NE(resumed.err.find("quadsim: sweep --resume: run 9: cannot read results file '" +
                             files[9].string() + "': incorrect metadata checksum"),
            std::string::npos)
      << resumed.err;
  EXPECT_NE(resumed.err.find("; ran it again"), std::string::npos) << resumed.err;
  EXPECT_EQ(slurp(work_ / "s" / "summary.csv"), first);
  EXPECT_EQ(io::read_result(files[7]).status, "completed");
  EXPECT_EQ(io::read_result(files[9]).status, "completed");

  // Without --resume everything runs again, to the same table.
  const Outcome again = quadsim("sweep tests/sweeps/small.yaml -o " + at("s"));
  EXPECT_NE(again.err.find("0 kept from before"), std::string::npos) << again.err;
  EXPECT_EQ(slurp(work_ / "s" / "summary.csv"), first);
}

TEST_F(SweepCli, AFolderOfAnotherSweepIsRefused) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/small.yaml -o " + at("s")).exit_code, 0);
  const Outcome other = quadsim("sweep tests/sweeps/random.yaml --resume -o " + at("s"));
  EXPECT_EQ(other.exit_code, 2);
  EXPECT_NE(other.err.find("holds another sweep"), std::string::npos) << other.err;
  const Outcome shard = quadsim("sweep tests/sweeps/small.yaml --shard 1/2 -o " + at("s"));
  EXPECT_EQ(shard.exit_code, 2);
}

TEST_F(SweepCli, ADivergedRunIsARowAndTheSweepGoesOn) {
  const Outcome o = quadsim("sweep tests/sweeps/diverging.yaml --metrics-only -o " + at("d"));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.err.find("2 completed, 1 diverged, 0 errors"), std::string::npos) << o.err;
  const std::string summary = slurp(work_ / "d" / "summary.csv");
  EXPECT_NE(summary.find(",completed,0.0,"), std::string::npos) << summary;
  EXPECT_NE(summary.find(",diverged,50.0,"), std::string::npos) << summary;
  EXPECT_NE(summary.find(",completed,0.5,"), std::string::npos) << summary;
}

TEST_F(SweepCli, ShardsCollectIntoTheTableOfTheWholeSweep) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/random.yaml -o " + at("all")).exit_code, 0);
  for (int k = 0; k < 3; ++k) {
    const Outcome shard = quadsim(fmt::format("sweep tests/sweeps/random.yaml --shard {}/3 -o {}",
                                              k, at(fmt::format("shard-{}", k))));
    ASSERT_EQ(shard.exit_code, 0) << shard.err;
    EXPECT_NE(shard.err.find(fmt::format("2 runs (shard {}/3 of 6 runs)", k)), std::string::npos)
        << shard.err;
  }
  const Outcome merged = quadsim(fmt::format("collect {} {} {} -o {}", at("shard-2"), at("shard-0"),
                                             at("shard-1"), at("merged.csv")));
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_EQ(slurp(work_ / "merged.csv"), slurp(work_ / "all" / "summary.csv"));
  EXPECT_NE(merged.err.find("6 of 6 runs"), std::string::npos) << merged.err;

  // A missing shard: the table has the rest, the runs are named, exit 5 (SPEC §8).
  const Outcome partial =
      quadsim(fmt::format("collect {} {} -o {}", at("shard-0"), at("shard-2"), at("part.csv")));
  EXPECT_EQ(partial.exit_code, 5);
  EXPECT_NE(partial.err.find("missing 2 of 6 runs: 1, 4"), std::string::npos) << partial.err;
  const std::string part = slurp(work_ / "part.csv");
  EXPECT_EQ(std::count(part.begin(), part.end(), '\n'), 1 + 4);

  // A shard that has not finished yet says so.
  fs::remove(work_ / "shard-1" / "summary.csv");
  const Outcome unfinished =
      quadsim(fmt::format("collect {} {} {}", at("shard-0"), at("shard-1"), at("shard-2")));
  EXPECT_EQ(unfinished.exit_code, 5);
  EXPECT_NE(unfinished.err.find("no summary.csv"), std::string::npos) << unfinished.err;

  // Folders of two different sweeps do not merge.
  ASSERT_EQ(quadsim("sweep tests/sweeps/small.yaml -o " + at("small")).exit_code, 0);
  const Outcome mixed = quadsim(fmt::format("collect {} {}", at("all"), at("small")));
  EXPECT_EQ(mixed.exit_code, 2);
  EXPECT_NE(mixed.err.find("holds another sweep"), std::string::npos) << mixed.err;
}

TEST_F(SweepCli, CollectTabulatesResultFilesOfSingleRuns) {
  // What a shell loop of `quadsim run` leaves: one file per run.
  fs::create_directories(work_ / "loop");
  for (const char* k1 : {"0.5", "2.0"}) {
    for (const char* amplitude : {"0.5", "1.5"}) {
      const Outcome run = quadsim(fmt::format(
          "configs/case2.yaml --quiet --no-trajectory --set simulation.duration=0.2 --set "
          "controller.k1={} --set disturbance.all.sines.0.amplitude={} -o {}",
          k1, amplitude, at(fmt::format("loop/k1_{}_a_{}.h5", k1, amplitude))));
      ASSERT_EQ(run.exit_code, 0) << run.err;
    }
  }
  const Outcome o = quadsim("collect " + at("loop") + " -o " + at("loop.csv"));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const std::string table = slurp(work_ / "loop.csv");
  // Columns in the scenario's key order; the six channels' amplitudes are one.
  EXPECT_EQ(table.rfind("run,hash,status,disturbance.all.sines.0.amplitude,controller.k1,"
                        "tracking.phi.ISE,",
                        0),
            0u)
      << table;
  EXPECT_NE(table.find("\n0,"), std::string::npos);
  EXPECT_NE(table.find("\n3,"), std::string::npos);
  EXPECT_NE(table.find(",completed,1.5,2,"), std::string::npos) << table;  // k1_2.0_a_1.5, last
  EXPECT_EQ(std::count(table.begin(), table.end(), '\n'), 1 + 4);

  // A corrupt file is a missing run, named with the reason; exit 5.
  const fs::path corrupt = work_ / "loop" / "k1_0.5_a_1.5.h5";
  flip_bit_in(corrupt, "quadsim-result");
  const Outcome partial = quadsim("collect " + at("loop") + " -o " + at("partial.csv"));
  EXPECT_EQ(partial.exit_code, 5) << partial.err;
  EXPECT_NE(partial.err.find("run 1 is missing: cannot read results file '" + corrupt.string() +
                             "': incorrect metadata checksum"),
            std::string::npos)
      << partial.err;
  EXPECT_NE(partial.err.find("missing 1 of 4 runs: 1"), std::string::npos) << partial.err;
  const std::string rest = slurp(work_ / "partial.csv");
  EXPECT_EQ(std::count(rest.begin(), rest.end(), '\n'), 1 + 3);
  EXPECT_EQ(rest.find("\n1,"), std::string::npos) << rest;
}

TEST_F(SweepCli, InterruptStopsCleanlyAndResumeFinishes) {
  // With trajectories each run streams into its file; metrics-only runs hand
  // their results to the file thread. Both must stop cleanly.
  for (const std::string mode : {"", " --metrics-only"}) {
    SCOPED_TRACE(mode.empty() ? "with trajectories" : "metrics only");
    fs::remove_all(work_ / "s");
    // GIVEN runs long enough to be cut off, WHEN SIGINT arrives mid-sweep
    const Outcome stopped = interrupted_quadsim(
        "sweep tests/sweeps/slow.yaml -j 1 -o " + at("s") + mode, work_ / "s" / "manifest.yaml");
    // THEN exit 130 through the sweep's own handler, no summary, no file half-written
    ASSERT_EQ(stopped.exit_code, 130) << stopped.err;
    EXPECT_NE(stopped.err.find("quadsim: interrupted: "), std::string::npos) << stopped.err;
    EXPECT_FALSE(fs::exists(work_ / "s" / "summary.csv"));
    EXPECT_TRUE(fs::exists(work_ / "s" / "manifest.yaml"));
    EXPECT_EQ(temporary_files(), 0u);
    std::size_t kept = 0;
    for (const auto& entry : fs::directory_iterator(work_ / "s" / "runs")) {
      EXPECT_EQ(io::read_result(entry.path()).status, "completed") << entry.path();
      ++kept;
    }
    EXPECT_LT(kept, 4u);
    // AND --resume runs only the rest
    const Outcome resumed =
        quadsim("sweep tests/sweeps/slow.yaml -j 2 --resume -o " + at("s") + mode);
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_NE(resumed.err.find(fmt::format("{} kept from before", kept)), std::string::npos)
        << resumed.err;
    EXPECT_TRUE(fs::exists(work_ / "s" / "summary.csv"));
  }
}

TEST_F(SweepCli, ARunThatCannotWriteIsAnErrorRowAndExitFour) {
  for (const std::string mode : {"", " --metrics-only"}) {
    SCOPED_TRACE(mode.empty() ? "with trajectories" : "metrics only");
    fs::remove_all(work_ / "d");
    ASSERT_EQ(quadsim("sweep tests/sweeps/diverging.yaml -o " + at("d") + mode).exit_code, 0);
    // GIVEN a folder where run 1's result must go (root ignores permissions)
    fs::path blocked;
    for (const auto& entry : fs::directory_iterator(work_ / "d" / "runs")) {
      if (entry.path().filename().string().starts_with("000001-")) blocked = entry.path();
    }
    ASSERT_FALSE(blocked.empty());
    fs::remove(blocked);
    fs::create_directories(blocked / "in the way");
    // WHEN the sweep runs again, THEN that run is a row with status error, the
    // others are done, and the exit code says an I/O error (SPEC §8)
    const Outcome o = quadsim("sweep tests/sweeps/diverging.yaml --resume -o " + at("d") + mode);
    EXPECT_EQ(o.exit_code, 4) << o.err;
    EXPECT_NE(o.err.find("quadsim: error: run 1: "), std::string::npos) << o.err;
    EXPECT_NE(o.err.find("2 completed, 0 diverged, 1 errors, 2 kept from before"),
              std::string::npos)
        << o.err;
    const std::string summary = slurp(work_ / "d" / "summary.csv");
    EXPECT_NE(summary.find(",error,50.0,,,"), std::string::npos) << summary;
    const Outcome collected = quadsim("collect " + at("d"));
    EXPECT_EQ(collected.exit_code, 5);
    EXPECT_NE(collected.err.find("1 runs have status error (no result): 1"), std::string::npos)
        << collected.err;
  }
}

TEST_F(SweepCli, SummaryH5IsACompoundTableForH5py) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/diverging.yaml --metrics-only -o " + at("d")).exit_code, 0);
  const std::string h5 = slurp(work_ / "d" / "summary.h5");
  ASSERT_GE(h5.size(), 8u);
  EXPECT_EQ(h5.substr(0, 8), std::string("\x89HDF\r\n\x1a\n", 8));
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "no python3 with h5py to read summary.h5 back";
  }
  std::ofstream(work_ / "read.py")
      << "import h5py, sys, math\n"
         "with h5py.File(sys.argv[1]) as f:\n"
         "    t = f['summary'][:]\n"
         "    assert f.attrs['format'] == 'quadsim-sweep-summary', f.attrs['format']\n"
         "    names = t.dtype.names\n"
         "    assert names[:4] == ('run', 'hash', 'status', 'disturbance.all.offset'), names\n"
         "    assert len(names) == 4 + 78 and names[-1] == 'control.uy.max_abs'\n"
         "    assert list(t['run']) == [0, 1, 2]\n"
         "    assert [s.decode() for s in t['status']] == ['completed', 'diverged', 'completed']\n"
         "    assert list(t['disturbance.all.offset']) == [0.0, 50.0, 0.5]\n"
         "    assert t['tracking.phi.ISE'][0] > 0 and math.isfinite(t['tracking.phi.ISE'][1])\n"
         "print('ok')\n";
  EXPECT_EQ(
      std::system(
          fmt::format("/usr/bin/python3 '{}' '{}'", at("read.py"), at("d/summary.h5")).c_str()),
      0);
}

TEST_F(SweepCli, SeedsGiveStatisticsAndShardsCollectToTheSame) {
  const Outcome whole = quadsim("sweep tests/sweeps/monte_carlo.yaml -o " + at("all"));
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  EXPECT_NE(whole.err.find("statistics.csv, " + at("all") + "/statistics.h5, " + at("all") +
                           "/paired.csv, " + at("all") + "/paired.h5"),
            std::string::npos)
      << whole.err;
  const SummaryTable summary =
      parse_summary_csv(slurp(work_ / "all" / "summary.csv"), "summary.csv",
                        {"controller.compensation", "disturbance.all.offset", "seed"});
  ASSERT_EQ(summary.rows.size(), 12u);

  // statistics.csv: a row per (compensation, offset) and metric; the seeds change
  // nothing yet (no random input), so the mean is each seed's value, sd 0.
  const std::string statistics = slurp(work_ / "all" / "statistics.csv");
  EXPECT_EQ(statistics.substr(0, statistics.find('\n')),
            "controller.compensation,disturbance.all.offset,metric,runs,n,excluded,mean,sd,min,"
            "max,ci_low,ci_high");
  EXPECT_EQ(static_cast<std::size_t>(std::count(statistics.begin(), statistics.end(), '\n')),
            1 + 4 * metric_columns().size());
  const SummaryRow& first = summary.rows[0];  // true, 0.5, seed 1
  ASSERT_EQ(first.status, "completed");
  EXPECT_NE(statistics.find(fmt::format("\ntrue,0.5,tracking.phi.ISE,3,3,0,{0},0,{0},{0},{0},{0}\n",
                                        io::csv_number(first.metrics[0]))),
            std::string::npos)
      << statistics.substr(0, 400);
  // The 50 rad/s² offset diverges at every seed (with compensation too): none in n.
  ASSERT_EQ(summary.rows[9].status, "diverged");  // false, 50, seed 1
  EXPECT_NE(statistics.find("\nfalse,50.0,tracking.phi.ISE,3,0,3,nan,nan,nan,nan,nan,nan\n"),
            std::string::npos);

  // paired.csv: (false - true) per seed, over the seeds where both completed.
  const std::string paired = slurp(work_ / "all" / "paired.csv");
  EXPECT_EQ(paired.substr(0, paired.find('\n')),
            "disturbance.all.offset,controller.compensation,baseline,metric,runs,n,excluded,mean,"
            "sd,min,max,ci_low,ci_high");
  const double difference = summary.rows[6].metrics[0] - first.metrics[0];  // false,0.5 - true,0.5
  EXPECT_NE(
      paired.find(fmt::format("\n0.5,false,true,tracking.phi.ISE,3,3,0,{0},0,{0},{0},{0},{0}\n",
                              io::csv_number(difference))),
      std::string::npos)
      << paired.substr(0, 400);
  EXPECT_NE(paired.find("\n50.0,false,true,tracking.phi.ISE,3,0,3,nan,"), std::string::npos);

  // Shards write no statistics of their slice; collect writes those of the whole.
  std::string shards;
  for (int k = 0; k < 3; ++k) {
    const std::string dir = at(fmt::format("shard-{}", k));
    ASSERT_EQ(quadsim(fmt::format("sweep tests/sweeps/monte_carlo.yaml --shard {}/3 -o {}", k, dir))
                  .exit_code,
              0);
    EXPECT_FALSE(fs::exists(fs::path(dir) / "statistics.csv"));
    shards += " " + dir;
  }
  const Outcome collected =
      quadsim(fmt::format("collect{} -o {} --statistics {} --paired controller.compensation "
                          "--paired-output {}",
                          shards, at("merged.csv"), at("statistics.csv"), at("paired.h5")));
  ASSERT_EQ(collected.exit_code, 0) << collected.err;
  EXPECT_EQ(slurp(work_ / "statistics.csv"), statistics);
  EXPECT_NE(collected.err.find("paired comparison along controller.compensation (baseline true)"),
            std::string::npos)
      << collected.err;
  EXPECT_EQ(slurp(work_ / "paired.h5").size(), slurp(work_ / "all" / "paired.h5").size());
  ASSERT_EQ(quadsim(fmt::format("collect{} --paired controller.compensation --paired-output {} "
                                "--statistics {}",
                                shards, at("paired.csv"), at("statistics.h5")))
                .exit_code,
            0);
  EXPECT_EQ(slurp(work_ / "paired.csv"), paired);
  EXPECT_EQ(slurp(work_ / "statistics.h5").size(), slurp(work_ / "all" / "statistics.h5").size());

  // A key that is not swept is a usage error, before anything is written.
  const Outcome bad =
      quadsim(fmt::format("collect{} -o {} --paired controller.k1 --paired-output {}", shards,
                          at("never.csv"), at("never_paired.csv")));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("controller.k1: not a swept key (swept: controller.compensation, "
                         "disturbance.all.offset, seed)"),
            std::string::npos)
      << bad.err;
  EXPECT_FALSE(fs::exists(work_ / "never.csv"));
  EXPECT_EQ(quadsim(fmt::format("collect{} --paired controller.compensation", shards)).exit_code,
            2);
}

TEST_F(SweepCli, APlainGridWritesNoStatistics) {
  ASSERT_EQ(quadsim("sweep tests/sweeps/diverging.yaml --metrics-only -o " + at("d")).exit_code, 0);
  EXPECT_TRUE(fs::exists(work_ / "d" / "summary.csv"));
  EXPECT_FALSE(fs::exists(work_ / "d" / "statistics.csv"));
  EXPECT_FALSE(fs::exists(work_ / "d" / "paired.csv"));
}

TEST_F(SweepCli, UsageErrorsExitTwoAndWriteNothing) {
  EXPECT_EQ(quadsim("sweep tests/sweeps/small.yaml --shard 3/3 -o " + at("s")).exit_code, 2);
  EXPECT_EQ(quadsim("sweep tests/sweeps/nowhere.yaml -o " + at("s")).exit_code, 2);
  EXPECT_FALSE(fs::exists(work_ / "s"));
  EXPECT_EQ(quadsim("collect " + at("nothing")).exit_code, 4);
}

// The sweep fuzzer's saved inputs (fuzz/regressions_sweep/, scripts/fuzz.sh)
// keep the reader's properties in every build.
TEST(SweepFuzzRegressions, KeepTheSweepReadersProperties) {
  const fs::path folder = kSource / "fuzz" / "regressions_sweep";
  std::size_t inputs = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_EQ(fuzz::broken_sweep_property(slurp(entry.path()), kSource / "configs"), std::nullopt);
    ++inputs;
  }
  EXPECT_GE(inputs, 2U);
}

/// The manifest with its runs as yaml-cpp's emitter writes them in the
/// manifest's top-level map: the text manifest_yaml must give. The keys before
/// `runs` are manifest_yaml's own (through the emitter either way).
std::string emitted_manifest(const Manifest& manifest) {
  Manifest without_runs = manifest;
  without_runs.runs.clear();
  std::string text = manifest_yaml(without_runs);
  const std::string no_runs = "runs:\n  []\n";
  EXPECT_TRUE(text.ends_with(no_runs));
  text.resize(text.size() - no_runs.size());
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "runs" << YAML::Value << YAML::BeginSeq;
  for (const ManifestRun& run : manifest.runs) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "run" << YAML::Value << run.run;
    out << YAML::Key << "hash" << YAML::Value << run.hash;
    out << YAML::Key << "file" << YAML::Value << run.file;
    out << YAML::Key << "values" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (std::size_t i = 0; i < run.values.size(); ++i) {
      out << YAML::Key << manifest.parameters.at(i) << YAML::Value;
      const std::string& value = run.values[i];
      if (io::is_plain_number(value)) {
        out << value;
        continue;
      }
      YAML::Node node;
      try {
        node = YAML::Load(value);
      } catch (const YAML::Exception&) {
        out << value;
        continue;
      }
      if (node.IsScalar()) {
        out << node.Scalar();
      } else {
        out << YAML::Flow << node;
      }
    }
    out << YAML::EndMap;
    if (run.sample) {
      out << YAML::Key << "sample" << YAML::Value << *run.sample;
      out << YAML::Key << "seed" << YAML::Value << run.seed;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return text + out.c_str() + "\n";
}

/// A manifest's keys before its runs, of a shard with metrics only.
Manifest shard_manifest() {
  Manifest manifest;
  manifest.quadsim_version = "0.1.0";
  manifest.sweep_file = "configs/sweeps/a b.yaml";
  manifest.sweep_file_hash = "77d8c896e161";
  manifest.base = "../case3.yaml";
  manifest.plan = "5a99e67b7edf";
  manifest.shard = Shard{1, 3};
  manifest.metrics_only = true;
  return manifest;
}

TEST(ManifestYaml, IsTheTextTheEmitterWritesForEveryKindOfValue) {
  Manifest manifest = shard_manifest();
  EXPECT_EQ(manifest_yaml(manifest), emitted_manifest(manifest));  // no runs
  manifest.parameters = {"controller.k1", "disturbance.all.sines.0.amplitude", "name", "weird key: x",
                         "null", "sensors.noise"};
  // Values as sweep files give them: numbers, negative numbers, words the
  // emitter quotes or leaves, text that needs quotes, lists and maps.
  const std::vector<std::string> values = {
      "0.5",  "-1.25", "1e-3", "4",    "true", "null", "~",       "yes",  "a: b",
      "[1, 2]", "{a: 1}", "x, y", "#c",  "'q'",  "",     "é",       "0x1f", "-",
      "runs/1", ".5",   "- a", "it's", "\"d\"", "a #b", "tab\tx", "long" + std::string(300, 'x')};
  for (std::size_t r = 0; r < values.size(); ++r) {
    ManifestRun run;
    run.run = r;
    run.hash = r % 5 == 4 ? "null" : fmt::format("{:012x}", 0x29ef83a2f9bcULL * (r + 1) % (1ULL << 48));
    run.file = fmt::format("runs/{:06}-{}.h5", r, run.hash);
    for (std::size_t i = 0; i < manifest.parameters.size(); ++i) {
      run.values.push_back(values[(r + i) % values.size()]);
    }
    if (r % 3 == 0) {
      run.sample = r / 3;
      run.seed = 1000 + r;
    }
    manifest.runs.push_back(run);
  }
  manifest.runs_total = manifest.runs.size();
  manifest.random_samples = 9;
  manifest.random_seed = 7;
  EXPECT_EQ(manifest_yaml(manifest), emitted_manifest(manifest));
  manifest.parameters.clear();  // a Monte Carlo without a grid: "values: {}"
  for (ManifestRun& run : manifest.runs) run.values.clear();
  EXPECT_EQ(manifest_yaml(manifest), emitted_manifest(manifest));
}

TEST(ReadManifest, ReadsTheKeysBeforeTheRunsWithoutTheRuns) {
  Manifest manifest = shard_manifest();
  manifest.runs_total = 2;
  manifest.parameters = {"controller.k1"};
  manifest.random_samples = 9;
  manifest.random_seed = 7;
  for (std::size_t r = 0; r < 2; ++r) {
    manifest.runs.push_back({r, "29ef83a2f9bc", fmt::format("runs/{:06}-29ef83a2f9bc.h5", r),
                             {"0.5"}, std::nullopt, 0});
  }
  const fs::path path = fs::temp_directory_path() /
                        fmt::format("quadsim-read-manifest-{}.yaml", ::getpid());
  const auto read_text = [&](const std::string& text) {
    std::ofstream(path, std::ios::binary) << text;
    return read_manifest(path);
  };
  const auto expect_header = [&](const Manifest& read) {
    EXPECT_EQ(read.quadsim_version, manifest.quadsim_version);
    EXPECT_EQ(read.sweep_file, manifest.sweep_file);
    EXPECT_EQ(read.sweep_file_hash, manifest.sweep_file_hash);
    EXPECT_EQ(read.base, manifest.base);
    EXPECT_EQ(read.plan, manifest.plan);
    EXPECT_EQ(read.runs_total, manifest.runs_total);
    EXPECT_EQ(read.shard.text(), manifest.shard.text());
    EXPECT_EQ(read.metrics_only, manifest.metrics_only);
    EXPECT_EQ(read.parameters, manifest.parameters);
    EXPECT_EQ(read.random_samples, manifest.random_samples);
    EXPECT_EQ(read.random_seed, manifest.random_seed);
    EXPECT_TRUE(read.runs.empty());
  };
  const std::string text = manifest_yaml(manifest);
  const std::size_t runs_at = text.find("runs:");
  ASSERT_NE(runs_at, std::string::npos);
  expect_header(read_text(text));
  // The run lines are not parsed.
  expect_header(read_text(text + "  - {run: 2, unclosed\n"));
  // Keys after `runs` (a hand-edited file): the whole file is read.
  expect_header(read_text(text.substr(runs_at) + text.substr(0, runs_at)));
  // A header that is no manifest gets the whole file's message.
  const std::string foreign = "format: other\nruns: []\n";
  try {
    read_text(foreign);
    ADD_FAILURE() << "read a foreign manifest";
  } catch (const io::ResultFileError& error) {
    EXPECT_EQ(std::string(error.what()), path.string() + ": not a quadsim sweep manifest");
  }
  fs::remove(path);
}

// The header the sweep and tuning manifests share: written, read back, and
// refused for another format or a newer version, in the kind's words.
TEST(ManifestHeader, ReadsWhatItWritesAndRefusesOtherFormatsAndNewerVersions) {
  const ManifestKind kind{"quadsim-test-manifest", 3, "test"};
  const auto header_of = [&](const ManifestKind& written) {
    YAML::Emitter out;
    out << YAML::BeginMap;
    emit_manifest_header(out, written, "9.8.7");
    out << YAML::EndMap;
    return YAML::Load(out.c_str());
  };
  const YAML::Node root = header_of(kind);
  EXPECT_EQ(root["format"].as<std::string>(), "quadsim-test-manifest");
  EXPECT_EQ(root["format_version"].as<int>(), 3);
  EXPECT_EQ(read_manifest_header(root, "m.yaml", kind), "9.8.7");
  // An older version is read.
  EXPECT_EQ(read_manifest_header(header_of({kind.format, 2, kind.name}), "m.yaml", kind), "9.8.7");
  const auto refusal = [&](const YAML::Node& node) -> std::string {
    try {
      static_cast<void>(read_manifest_header(node, "m.yaml", kind));
    } catch (const io::ResultFileError& error) {
      return error.what();
    }
    return "read";
  };
  EXPECT_EQ(refusal(header_of({"quadsim-other-manifest", 3, "other"})),
            "m.yaml: not a quadsim test manifest");
  EXPECT_EQ(refusal(YAML::Load("[1, 2]")), "m.yaml: not a quadsim test manifest");
  EXPECT_EQ(refusal(header_of({kind.format, 4, kind.name})),
            "m.yaml: written by a newer quadsim (format_version 4)");
  EXPECT_THROW(static_cast<void>(read_manifest_header(YAML::Load("format: quadsim-test-manifest"),
                                                      "m.yaml", kind)),
               YAML::Exception);
}

}  // namespace
}  // namespace quadsim::sweep
