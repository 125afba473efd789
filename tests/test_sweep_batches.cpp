// Batches: the runs of a sweep (and of run_scenarios, which `quadsim tune`
// uses) that share a batch_key run in lockstep, and nothing a sweep or a tune
// writes depends on the lanes: --lanes 1 (every run through simulate()) and
// wider batches give the same rows and run files, with and without
// trajectories, with a lane that diverges, with odd counts and after --resume.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "quadsim/core/batch.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/runner.hpp"
#include "quadsim/sweep/summary.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using test::Outcome;
using test::read_file;
using test::run_quadsim;
using test::ScratchFolder;

const fs::path kSource = QUADSIM_SOURCE_DIR;
// 2 switching laws x (continuous, sampled) x 11 gains: a batch key per switching
// law and sample time, runs 0-10, 11-21, 22-32 and 33-43.
const fs::path kBatches = kSource / "tests" / "sweeps" / "batches.yaml";
constexpr std::size_t kKeys = 4;
constexpr std::size_t kKeyedRuns = 11;  // per key

/// Bits, not values: a NaN metric equals itself, -0 differs from 0.
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

std::size_t widest_lanes() { return lanes_of(widest_lane_path()); }

std::size_t batches_of(std::size_t runs, std::size_t lanes) { return (runs + lanes - 1) / lanes; }

// ---------------------------------------------------------------------------
// Grouping and lane counts

TEST(SweepBatches, RunsOfOneKindFillBatchesInRunOrder) {
  // 11 runs of one kind in 8 lanes: 8 + 3.
  const std::vector<std::size_t> eleven(11, 0);
  EXPECT_EQ(batch_runs(eleven, 8), (std::vector<std::vector<std::size_t>>{
                                       {0, 1, 2, 3, 4, 5, 6, 7}, {8, 9, 10}}));
  // Two kinds interleaved and runs alone: each kind in run order, the jobs in
  // the order of their first run.
  const std::vector<std::size_t> mixed = {0, 1, 0, kRunsAlone, 1, 0, 0, 1};
  EXPECT_EQ(batch_runs(mixed, 2), (std::vector<std::vector<std::size_t>>{
                                      {0, 2}, {1, 4}, {3}, {5, 6}, {7}}));
  EXPECT_EQ(batch_runs(mixed, 4),
            (std::vector<std::vector<std::size_t>>{{0, 2, 5, 6}, {1, 4, 7}, {3}}));
  // One lane: every run is a job of its own.
  EXPECT_EQ(batch_runs(mixed, 1).size(), mixed.size());
  EXPECT_TRUE(batch_runs({}, 8).empty());
}

TEST(SweepBatches, LaneCountsAreThoseTheCpuRuns) {
  EXPECT_EQ(lane_path_for(0), widest_lane_path());
  EXPECT_EQ(lane_path_for(1), LanePath::scalar);
  EXPECT_EQ(lane_path_for(2), LanePath::sse2);
  for (const LanePath path : available_lane_paths()) {
    EXPECT_EQ(lane_path_for(static_cast<unsigned>(lanes_of(path))), path) << name_of(path);
  }
  for (const unsigned bad : {3u, 5u, 16u}) {
    try {
      static_cast<void>(lane_path_for(bad));
      ADD_FAILURE() << bad << " lanes accepted";
    } catch (const std::invalid_argument& error) {
      EXPECT_NE(std::string(error.what()).find(fmt::format("{} lanes: this CPU runs 1, 2", bad)),
                std::string::npos)
          << error.what();
      EXPECT_NE(std::string(error.what()).find(std::string(name_of(widest_lane_path()))),
                std::string::npos)
          << error.what();
    }
  }
}

// ---------------------------------------------------------------------------
// run_scenarios

std::vector<Scenario> mixed_scenarios() {
  const std::string case3 = read_file(kSource / "configs" / "case3.yaml");
  const std::string case2 = read_file(kSource / "configs" / "case2.yaml");
  std::vector<Scenario> scenarios;
  for (const char* switching : {"sign", "tanh"}) {
    for (const char* sample_time : {"0", "0.01"}) {
      for (int i = 0; i < 11; ++i) {
        scenarios.push_back(io::load_scenario_string(
            case3, "case3",
            std::vector<io::Override>{{"simulation.duration", "0.2"},
             {"controller.switching", switching},
             {"controller.sample_time", sample_time},
             {"controller.k1", fmt::format("{}", 0.5 + 0.25 * i)}}));
      }
    }
  }
  // A continuous batch and a sampled one in which the lane of the 50 rad/s²
  // offset diverges (SPEC §5.3).
  for (const char* sample_time : {"0", "0.01"}) {
    for (const char* offset : {"0.0", "50.0", "0.5"}) {
      scenarios.push_back(io::load_scenario_string(
          case2, "case2",
          std::vector<io::Override>{{"simulation.duration", "0.5"},
                                    {"controller.compensation", "false"},
                                    {"controller.sample_time", sample_time},
                                    {"disturbance.all.offset", offset}}));
    }
  }
  return scenarios;
}

TEST(SweepBatches, RunScenariosGivesTheSameBitsAtEveryLaneCount) {
  const std::vector<Scenario> scenarios = mixed_scenarios();
  const std::vector<ScenarioRun> alone = run_scenarios(scenarios, {2, 1, nullptr});
  ASSERT_EQ(alone.size(), scenarios.size());
  for (const std::size_t diverging : {45, 48}) {
    EXPECT_EQ(alone[diverging].status, RunStatus::diverged) << "run " << diverging;
    EXPECT_EQ(alone[diverging - 1].status, RunStatus::completed) << "run " << diverging - 1;
  }
  for (const LanePath path : available_lane_paths()) {
    for (const unsigned jobs : {1u, 2u}) {
      SCOPED_TRACE(fmt::format("{} lanes, -j {}", lanes_of(path), jobs));
      const std::vector<ScenarioRun> batched =
          run_scenarios(scenarios, {jobs, static_cast<unsigned>(lanes_of(path)), nullptr});
      ASSERT_EQ(batched.size(), alone.size());
      for (std::size_t i = 0; i < alone.size(); ++i) {
        EXPECT_EQ(batched[i].status, alone[i].status) << "run " << i;
        EXPECT_EQ(batched[i].status_detail, alone[i].status_detail) << "run " << i;
        EXPECT_TRUE(same_bits(metric_values(batched[i].metrics), metric_values(alone[i].metrics)))
            << "run " << i;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// `quadsim sweep` and `quadsim tune` end to end

/// The /trajectory datasets of a result without sensors or rotors (SPEC §9).
const char* const kTrajectoryDatasets[] = {
    "time",    "state",           "reference",          "estimate", "disturbance",
    "disturbance_estimate", "control", "sliding_surface", "lumped_disturbance"};

bool have_h5diff() { return std::system("command -v h5diff >/dev/null 2>&1") == 0; }

class SweepBatchesCli : public ::testing::Test {
 protected:
  /// `quadsim sweep SWEEP -o s ARGS...`, its folder then renamed to `name`: each
  /// run file stores its own path (output.file), so sweeps to compare are all
  /// written as `s`.
  Outcome sweep(const fs::path& file, const std::string& name,
                const std::vector<std::string>& args) const {
    std::vector<std::string> words = {"sweep", file.string(), "-o", "s"};
    words.insert(words.end(), args.begin(), args.end());
    const Outcome outcome = run_quadsim(folder_.path(), words);
    if (outcome.exit_code == 0) fs::rename(folder_ / "s", folder_ / name);
    return outcome;
  }

  [[nodiscard]] std::vector<fs::path> run_files(const std::string& name) const {
    std::vector<fs::path> files;
    for (const fs::directory_entry& entry : fs::directory_iterator(folder_ / name / "runs")) {
      files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    return files;
  }

  /// Two sweep folders that must hold the same results: the table and the
  /// manifest byte for byte, and every run file with the same attributes,
  /// metrics and (`trajectories`) trajectory, bit for bit; h5diff where it is
  /// installed (hdf5-tools), which compares every object of the files.
  void expect_same_results(const std::string& a, const std::string& b, bool trajectories) const {
    SCOPED_TRACE(a + " against " + b);
    const std::string summary = read_file(folder_ / a / "summary.csv");
    EXPECT_FALSE(summary.empty());
    EXPECT_EQ(summary, read_file(folder_ / b / "summary.csv"));
    EXPECT_EQ(read_file(folder_ / a / "manifest.yaml"), read_file(folder_ / b / "manifest.yaml"));
    const std::vector<fs::path> files = run_files(a);
    std::vector<std::string> names_a, names_b;
    for (const fs::path& file : files) names_a.push_back(file.filename().string());
    for (const fs::path& file : run_files(b)) names_b.push_back(file.filename().string());
    ASSERT_EQ(names_a, names_b);
    const bool h5diff = have_h5diff();
    for (const fs::path& file : files) {
      const fs::path other = folder_ / b / "runs" / file.filename();
      SCOPED_TRACE(file.filename().string());
      const io::StoredResult x = io::read_result(file);
      const io::StoredResult y = io::read_result(other);
      EXPECT_EQ(x.scenario_yaml, y.scenario_yaml);
      EXPECT_EQ(x.status, y.status);
      EXPECT_EQ(x.status_detail, y.status_detail);
      EXPECT_EQ(x.steps, y.steps);
      EXPECT_TRUE(same_bits(metric_values(x.metrics), metric_values(y.metrics)));
      if (trajectories) {
        for (const char* dataset : kTrajectoryDatasets) {
          EXPECT_TRUE(same_bits(io::read_trajectory_dataset(file, dataset).values,
                                io::read_trajectory_dataset(other, dataset).values))
              << dataset;
        }
      }
      if (h5diff) {
        EXPECT_EQ(std::system(fmt::format("h5diff -q '{}' '{}'", file.string(), other.string())
                                  .c_str()),
                  0);
      }
    }
  }

  ScratchFolder folder_;
};

TEST_F(SweepBatchesCli, LanesChangeNoRowAndNoFile) {
  const std::size_t widest = widest_lanes();
  for (const bool metrics_only : {false, true}) {
    SCOPED_TRACE(metrics_only ? "metrics only" : "with trajectories");
    const std::string suffix = metrics_only ? "-m" : "-t";
    std::vector<std::string> mode;
    if (metrics_only) mode.emplace_back("--metrics-only");
    const auto with = [&](std::vector<std::string> args) {
      args.insert(args.end(), mode.begin(), mode.end());
      return args;
    };
    const Outcome one = sweep(kBatches, "one" + suffix, with({"--lanes", "1", "-j", "2"}));
    ASSERT_EQ(one.exit_code, 0) << one.err;
    EXPECT_NE(one.err.find("-j 2, no batches, 44 runs alone): 44 completed"), std::string::npos)
        << one.err;
    // The default: the widest batches this CPU runs, 11 runs per key.
    const Outcome wide = sweep(kBatches, "wide" + suffix, with({"-j", "2"}));
    ASSERT_EQ(wide.exit_code, 0) << wide.err;
    EXPECT_NE(wide.err.find(fmt::format("{} batches of up to {} lanes on {})",
                                        kKeys * batches_of(kKeyedRuns, widest), widest,
                                        name_of(widest_lane_path()))),
              std::string::npos)
        << wide.err;
    EXPECT_NE(wide.err.find("44 runs (100%)"), std::string::npos) << wide.err;
    // Two lanes, every x86-64 CPU: 6 batches per key (the last of one run).
    const Outcome two = sweep(kBatches, "two" + suffix, with({"--lanes", "2", "-j", "1"}));
    ASSERT_EQ(two.exit_code, 0) << two.err;
    EXPECT_NE(two.err.find("-j 1, 24 batches of up to 2 lanes on sse2)"), std::string::npos)
        << two.err;
    expect_same_results("one" + suffix, "wide" + suffix, !metrics_only);
    expect_same_results("one" + suffix, "two" + suffix, !metrics_only);
  }
}

TEST_F(SweepBatchesCli, ALaneThatDivergesIsItsRunsRow) {
  // diverging.yaml: three runs of one key, the second diverges.
  const fs::path diverging = kSource / "tests" / "sweeps" / "diverging.yaml";
  const Outcome one = sweep(diverging, "one", {"--lanes", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const Outcome wide = sweep(diverging, "wide", {});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  EXPECT_NE(wide.err.find(fmt::format("{} batches of up to {} lanes",
                                      batches_of(3, widest_lanes()), widest_lanes())),
            std::string::npos)
      << wide.err;
  EXPECT_NE(wide.err.find("2 completed, 1 diverged, 0 errors"), std::string::npos) << wide.err;
  expect_same_results("one", "wide", true);
}

TEST_F(SweepBatchesCli, ResumeBatchesOnlyTheRunsItRuns) {
  const std::size_t widest = widest_lanes();
  const Outcome first = sweep(kBatches, "full", {"--metrics-only"});
  ASSERT_EQ(first.exit_code, 0) << first.err;
  fs::copy(folder_ / "full", folder_ / "s", fs::copy_options::recursive);
  // A partial sweep: runs 0, 4 and 9 (sign, continuous), 12 (sign, sampled) and
  // 30 (tanh, continuous) are missing: a batch of 3 and two of 1.
  const std::vector<fs::path> files = run_files("s");
  ASSERT_EQ(files.size(), 44u);
  for (const std::size_t run : {0, 4, 9, 12, 30}) fs::remove(files[run]);
  fs::remove(folder_ / "s" / "summary.csv");
  fs::copy(folder_ / "s", folder_ / "partial", fs::copy_options::recursive);

  const Outcome resumed = run_quadsim(folder_.path(),
                                      {"sweep", kBatches.string(), "-o", "s", "--metrics-only",
                                       "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(fmt::format("{} batches of up to {} lanes on {}): 44 completed, 0 "
                                         "diverged, 0 errors, 39 kept from before",
                                         batches_of(3, widest) + 2, widest,
                                         name_of(widest_lane_path()))),
            std::string::npos)
      << resumed.err;
  fs::rename(folder_ / "s", folder_ / "resumed");
  expect_same_results("full", "resumed", false);

  // The lanes are no part of the manifest: a folder begun with batches resumes
  // without them.
  fs::rename(folder_ / "partial", folder_ / "s");
  const Outcome alone = run_quadsim(folder_.path(), {"sweep", kBatches.string(), "-o", "s",
                                                     "--metrics-only", "--resume", "--lanes", "1"});
  ASSERT_EQ(alone.exit_code, 0) << alone.err;
  EXPECT_NE(alone.err.find("no batches, 5 runs alone): 44 completed, 0 diverged, 0 errors, 39 "
                           "kept from before"),
            std::string::npos)
      << alone.err;
  fs::rename(folder_ / "s", folder_ / "alone");
  expect_same_results("full", "alone", false);
}

TEST_F(SweepBatchesCli, LaneCountsTheCpuDoesNotRunAreUsageErrors) {
  for (const char* lanes : {"3", "16", "0"}) {
    SCOPED_TRACE(lanes);
    const Outcome o = run_quadsim(folder_.path(),
                                  {"sweep", kBatches.string(), "-o", "s", "--lanes", lanes});
    EXPECT_EQ(o.exit_code, 2) << o.err;
    EXPECT_NE(o.err.find("--lanes"), std::string::npos) << o.err;
    EXPECT_FALSE(fs::exists(folder_ / "s"));
    const Outcome tune = run_quadsim(
        folder_.path(), {"tune", (kSource / "configs" / "tune" / "bench_case3.yaml").string(),
                         "-o", "t", "--lanes", lanes});
    EXPECT_EQ(tune.exit_code, 2) << tune.err;
    EXPECT_NE(tune.err.find("--lanes"), std::string::npos) << tune.err;
    EXPECT_FALSE(fs::exists(folder_ / "t"));
  }
  const Outcome wide = run_quadsim(folder_.path(),
                                   {"sweep", kBatches.string(), "-o", "s", "--lanes", "16"});
  EXPECT_NE(wide.err.find("16 lanes: this CPU runs 1, 2"), std::string::npos) << wide.err;
}

TEST_F(SweepBatchesCli, ATuneWritesTheSameTablesAtEveryLaneCount) {
  test::write_file(folder_ / "gains.yaml",
                   fmt::format("base: {}\n"
                               "set: {{simulation.duration: 0.2}}\n"
                               "parameters:\n"
                               "  controller.k1: {{bounds: [0.1, 5.0], scale: log}}\n"
                               "  controller.k2: {{bounds: [0.1, 10.0], scale: log}}\n"
                               "objective: tracking.z.ISE\n"
                               "algorithm: {{name: cmaes, population: 8, generations: 2, seed: 1}}\n",
                               (kSource / "configs" / "case3.yaml").string()));
  for (const char* lanes : {"1", "2"}) {
    const Outcome o = run_quadsim(folder_.path(),
                                  {"tune", "gains.yaml", "-o", lanes, "-q", "--lanes", lanes});
    ASSERT_EQ(o.exit_code, 0) << o.err;
  }
  const Outcome wide = run_quadsim(folder_.path(), {"tune", "gains.yaml", "-o", "wide", "-q"});
  ASSERT_EQ(wide.exit_code, 0) << wide.err;
  const std::string evaluations = read_file(folder_ / "1" / "evaluations.csv");
  EXPECT_EQ(std::count(evaluations.begin(), evaluations.end(), '\n'), 1 + 8 * 3);
  for (const char* other : {"2", "wide"}) {
    EXPECT_EQ(read_file(folder_ / other / "evaluations.csv"), evaluations) << other;
    EXPECT_EQ(read_file(folder_ / other / "best.csv"), read_file(folder_ / "1" / "best.csv"))
        << other;
  }
}

}  // namespace
}  // namespace quadsim::sweep
