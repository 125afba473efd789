// Monte Carlo statistics of a sweep: Student's t against published
// quantiles, the sample statistics, the aggregate table and the paired
// comparison on constructed tables whose answers are computed by hand, the
// files they are written to, and `quadsim collect --statistics` of single runs.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>
#include <unistd.h>

#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/statistics.hpp"
#include "quadsim/sweep/summary.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// Student's t

TEST(StudentT, QuantilesMatchThePublishedTables) {
  // t_{0.975, df} as the usual tables print them (9 decimals); the roots of the
  // regularized incomplete beta at 40 digits round to the same.
  const std::vector<std::pair<double, double>> table = {
      {1, 12.706204736}, {2, 4.302652730}, {7, 2.364624252}, {19, 2.093024054},
      {1000, 1.962339081}};
  for (const auto& [df, expected] : table) {
    EXPECT_NEAR(student_t_quantile(0.975, df), expected, 5e-10) << "df " << df;
  }
  // Large df tends to the normal quantile z_{0.975}, with Cornish-Fisher's
  // t - z = (z³ + z)/(4 df) + (5z⁵ + 16z³ + 3z)/(96 df²) + O(df⁻³).
  const double z = 1.959963984540054;
  EXPECT_NEAR(student_t_quantile(0.975, 1e8), z, 3e-8);
  const double df = 1e4;
  const double expansion =
      (z * z * z + z) / (4 * df) + (5 * std::pow(z, 5) + 16 * z * z * z + 3 * z) / (96 * df * df);
  EXPECT_NEAR(student_t_quantile(0.975, df) - z, expansion, 1e-11);
}

TEST(StudentT, QuantilesInClosedFormAndSymmetric) {
  for (const double p : {0.01, 0.2, 0.5, 0.9, 0.975, 0.999}) {
    // df = 1 is the Cauchy distribution: t = tan(π (p - 1/2)).
    EXPECT_NEAR(student_t_quantile(p, 1.0), std::tan(M_PI * (p - 0.5)),
                1e-12 * (1.0 + std::abs(std::tan(M_PI * (p - 0.5)))))
        << p;
    // df = 2: t = (2p - 1) / sqrt(2 p (1 - p)).
    EXPECT_NEAR(student_t_quantile(p, 2.0), (2 * p - 1) / std::sqrt(2 * p * (1 - p)), 1e-13) << p;
  }
  // Symmetric, at p whose complement 1 - p is exact.
  for (const double p : {1.0 / 64, 0.125, 0.25, 0.5}) {
    for (const double df : {1.0, 3.0, 7.5, 40.0}) {
      const double t = student_t_quantile(p, df);
      EXPECT_NEAR(student_t_quantile(1.0 - p, df), -t, 1e-14 * std::abs(t)) << p << " " << df;
    }
  }
  EXPECT_TRUE(std::isnan(student_t_quantile(1.0, 3.0)));
  EXPECT_TRUE(std::isnan(student_t_quantile(0.0, 3.0)));
  EXPECT_TRUE(std::isnan(student_t_quantile(0.5, 0.0)));
}

// ---------------------------------------------------------------------------
// Sample statistics

TEST(SampleStatistics, FourValuesByHand) {
  // 1, 2, 3, 4: mean 2.5, squares 2.25 + 0.25 + 0.25 + 2.25 = 5, s² = 5/3.
  const SampleStatistics s = describe_sample({3.0, 1.0, 4.0, 2.0}, 6);
  EXPECT_EQ(s.runs, 6u);
  EXPECT_EQ(s.n, 4u);
  EXPECT_EQ(s.excluded(), 2u);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.sd, std::sqrt(5.0 / 3.0));
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
  const double half_width = 3.18244630528371 * std::sqrt(5.0 / 3.0) / 2.0;  // t_{0.975, 3}
  EXPECT_NEAR(s.ci_low, 2.5 - half_width, 1e-12);
  EXPECT_NEAR(s.ci_high, 2.5 + half_width, 1e-12);
}

TEST(SampleStatistics, TooFewOrUndefinedValuesAreNan) {
  const SampleStatistics one = describe_sample({7.0}, 1);
  EXPECT_DOUBLE_EQ(one.mean, 7.0);
  EXPECT_DOUBLE_EQ(one.min, 7.0);
  EXPECT_TRUE(std::isnan(one.sd));
  EXPECT_TRUE(std::isnan(one.ci_low) && std::isnan(one.ci_high));

  const SampleStatistics none = describe_sample({}, 3);
  EXPECT_EQ(none.n, 0u);
  EXPECT_EQ(none.excluded(), 3u);
  EXPECT_TRUE(std::isnan(none.mean) && std::isnan(none.max));

  const SampleStatistics undefined = describe_sample({1.0, std::nan(""), 2.0}, 3);
  EXPECT_EQ(undefined.n, 3u);
  EXPECT_TRUE(std::isnan(undefined.mean) && std::isnan(undefined.sd) && std::isnan(undefined.min));

  const SampleStatistics constant = describe_sample({0.5, 0.5, 0.5}, 3);
  EXPECT_EQ(constant.sd, 0.0);
  EXPECT_EQ(constant.ci_low, 0.5);
  EXPECT_EQ(constant.ci_high, 0.5);
}

// ---------------------------------------------------------------------------
// Constructed tables

/// A row whose metric m is `value * (m + 1)`; no metrics for status error.
SummaryRow row(std::size_t run, std::vector<std::string> values, std::string_view status,
               double value) {
  SummaryRow result{run, "000000000000", std::string(status), std::move(values), {}};
  if (status != kStatusError) {
    for (std::size_t m = 0; m < metric_columns().size(); ++m) {
      result.metrics.push_back(value * static_cast<double>(m + 1));
    }
  }
  return result;
}

TEST(AggregateStatistics, GroupsByEveryKeyButSeed) {
  // k1 x seed; k1 = 1: values 1, 2, 6 (mean 3, s² = (4 + 1 + 9)/2 = 7); k1 = 2:
  // 10, diverged, error (n = 1, two excluded).
  SummaryTable summary;
  summary.parameters = {"controller.k1", "seed"};
  summary.rows = {
      row(0, {"1", "1"}, kStatusCompleted, 1.0), row(1, {"1", "2"}, kStatusCompleted, 2.0),
      row(2, {"1", "3"}, kStatusCompleted, 6.0), row(3, {"2", "1"}, kStatusCompleted, 10.0),
      row(4, {"2", "2"}, kStatusDiverged, 99.0), row(5, {"2", "3"}, kStatusError, 0.0)};
  const StatisticsTable table = aggregate_statistics(summary);
  ASSERT_EQ(table.keys, std::vector<std::string>{"controller.k1"});
  ASSERT_EQ(table.groups.size(), 2u);
  EXPECT_EQ(table.groups[0].values, std::vector<std::string>{"1"});
  EXPECT_EQ(table.groups[1].values, std::vector<std::string>{"2"});
  ASSERT_EQ(table.groups[0].metrics.size(), metric_columns().size());

  const SampleStatistics& first = table.groups[0].metrics[0];
  EXPECT_EQ(first.n, 3u);
  EXPECT_EQ(first.excluded(), 0u);
  EXPECT_DOUBLE_EQ(first.mean, 3.0);
  EXPECT_DOUBLE_EQ(first.sd, std::sqrt(7.0));
  EXPECT_NEAR(first.ci_high - first.mean, 4.30265272975 * std::sqrt(7.0 / 3.0), 1e-10);
  // Metric 2 is three times metric 0 in every row.
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[2].mean, 9.0);
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[2].sd, 3.0 * std::sqrt(7.0));

  const SampleStatistics& second = table.groups[1].metrics[0];
  EXPECT_EQ(second.runs, 3u);
  EXPECT_EQ(second.n, 1u);
  EXPECT_EQ(second.excluded(), 2u);
  EXPECT_DOUBLE_EQ(second.mean, 10.0);
  EXPECT_TRUE(std::isnan(second.sd));
}

TEST(AggregateStatistics, OnlySeedsIsOneGroupWithoutKeyColumns) {
  SummaryTable summary;
  summary.parameters = {"seed"};
  for (std::size_t s = 0; s < 5; ++s) {
    summary.rows.push_back(
        row(s, {std::to_string(s + 1)}, kStatusCompleted, static_cast<double>(s)));
  }
  const StatisticsTable table = aggregate_statistics(summary);
  EXPECT_TRUE(table.keys.empty());
  ASSERT_EQ(table.groups.size(), 1u);
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[0].mean, 2.0);
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[0].sd, std::sqrt(2.5));
  const std::string csv = statistics_csv(table);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "metric,runs,n,excluded,mean,sd,min,max,ci_low,ci_high");
  EXPECT_NE(csv.find("\ntracking.phi.ISE,5,5,0,2,1.5811388300841898,0,4,"), std::string::npos)
      << csv.substr(0, 300);
}

/// switching (sign, tanh) x seed 1..4 x amplitude (0.5, 1): metric 0 of sign is
/// 10 * seed, of tanh 10 * seed + d(seed) with d = 1, 2, 3 and seed 4 diverged
/// under tanh at amplitude 0.5.
SummaryTable switching_table() {
  SummaryTable summary;
  summary.parameters = {"controller.switching", "seed", "disturbance.all.sines.0.amplitude"};
  std::size_t run = 0;
  for (const char* switching : {"sign", "tanh"}) {
    for (int seed = 1; seed <= 4; ++seed) {
      for (const char* amplitude : {"0.5", "1"}) {
        const bool tanh = std::string(switching) == "tanh";
        const bool diverged = tanh && seed == 4 && std::string(amplitude) == "0.5";
        const double value = 10.0 * seed + (tanh ? seed : 0);
        summary.rows.push_back(row(run++, {switching, std::to_string(seed), amplitude},
                                   diverged ? kStatusDiverged : kStatusCompleted, value));
      }
    }
  }
  return summary;
}

TEST(PairedComparison, MeanDifferencePerSeedAgainstTheFirstValue) {
  const PairedTable table = paired_comparison(switching_table(), "controller.switching");
  EXPECT_EQ(table.key, "controller.switching");
  EXPECT_EQ(table.baseline, "sign");
  ASSERT_EQ(table.keys, std::vector<std::string>{"disturbance.all.sines.0.amplitude"});
  ASSERT_EQ(table.groups.size(), 2u);
  EXPECT_EQ(table.groups[0].values, std::vector<std::string>{"0.5"});
  EXPECT_EQ(table.groups[0].value, "tanh");

  // Amplitude 0.5: differences 1, 2, 3 (seed 4 diverged): mean 2, sd 1.
  const SampleStatistics& half = table.groups[0].metrics[0];
  EXPECT_EQ(half.runs, 4u);
  EXPECT_EQ(half.n, 3u);
  EXPECT_EQ(half.excluded(), 1u);
  EXPECT_DOUBLE_EQ(half.mean, 2.0);
  EXPECT_DOUBLE_EQ(half.sd, 1.0);
  EXPECT_NEAR(half.ci_low, 2.0 - 4.30265272975 / std::sqrt(3.0), 1e-10);
  EXPECT_NEAR(half.ci_high, 2.0 + 4.30265272975 / std::sqrt(3.0), 1e-10);
  EXPECT_DOUBLE_EQ(half.min, 1.0);
  EXPECT_DOUBLE_EQ(half.max, 3.0);
  // Metric 1 is twice metric 0 in every run, and so is its difference.
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[1].mean, 4.0);

  // Amplitude 1: differences 1, 2, 3, 4: mean 2.5, s² = 5/3.
  const SampleStatistics& one = table.groups[1].metrics[0];
  EXPECT_EQ(one.n, 4u);
  EXPECT_DOUBLE_EQ(one.mean, 2.5);
  EXPECT_DOUBLE_EQ(one.sd, std::sqrt(5.0 / 3.0));

  const std::string csv = paired_csv(table);
  EXPECT_EQ(csv.substr(0, csv.find('\n')),
            "disturbance.all.sines.0.amplitude,controller.switching,baseline,metric,runs,n,"
            "excluded,mean,sd,min,max,ci_low,ci_high");
  EXPECT_NE(csv.find("\n0.5,tanh,sign,tracking.phi.ISE,4,3,1,2,1,1,3,"), std::string::npos);
}

TEST(PairedComparison, EveryOtherValueAgainstTheBaseline) {
  // k1 = 2 (baseline, first in run order), 1, 4 at seeds 1, 2: metric = k1 * seed.
  SummaryTable summary;
  summary.parameters = {"controller.k1", "seed"};
  std::size_t run = 0;
  for (const double k1 : {2.0, 1.0, 4.0}) {
    for (int seed = 1; seed <= 2; ++seed) {
      summary.rows.push_back(
          row(run++, {fmt::format("{}", k1), std::to_string(seed)}, kStatusCompleted, k1 * seed));
    }
  }
  const PairedTable table = paired_comparison(summary, "controller.k1");
  EXPECT_EQ(table.baseline, "2");
  EXPECT_TRUE(table.keys.empty());
  ASSERT_EQ(table.groups.size(), 2u);
  EXPECT_EQ(table.groups[0].value, "1");
  EXPECT_DOUBLE_EQ(table.groups[0].metrics[0].mean, -1.5);  // (1-2)*1, (1-2)*2
  EXPECT_EQ(table.groups[1].value, "4");
  EXPECT_DOUBLE_EQ(table.groups[1].metrics[0].mean, 3.0);  // 2, 4
  EXPECT_DOUBLE_EQ(table.groups[1].metrics[0].sd, std::sqrt(2.0));
}

std::string paired_error(const SummaryTable& summary, const std::string& key) {
  try {
    paired_comparison(summary, key);
  } catch (const io::ScenarioError& error) {
    return error.what();
  }
  ADD_FAILURE() << "no error for --paired " << key;
  return {};
}

TEST(PairedComparison, RefusesWhatCannotBePaired) {
  const SummaryTable summary = switching_table();
  EXPECT_NE(paired_error(summary, "seed").find("seed is what pairs the runs"), std::string::npos);
  EXPECT_NE(paired_error(summary, "controller.k1")
                .find("not a swept key (swept: "
                      "controller.switching, seed, "),
            std::string::npos);

  SummaryTable single = summary;
  for (SummaryRow& r : single.rows) r.values[0] = "sign";
  EXPECT_NE(paired_error(single, "disturbance.all.sines.0.amplitude").find("runs 0 and 8"),
            std::string::npos);
  EXPECT_NE(paired_error(single, "controller.switching").find("a single value of it (sign)"),
            std::string::npos);

  // Zipped with another key: the baseline never shares the other keys' values.
  SummaryTable zipped = summary;
  for (SummaryRow& r : zipped.rows) r.values.push_back(r.values[0] == "sign" ? "1" : "2");
  zipped.parameters.emplace_back("controller.k1");
  EXPECT_NE(paired_error(zipped, "controller.switching").find("as in a zip"), std::string::npos);
}

TEST(StatisticsFiles, CsvAndCompoundDatasetsBesideEachOther) {
  const fs::path dir = fs::temp_directory_path() /
                      ("quadsim_statistics_files_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const SummaryTable summary = switching_table();
  write_statistics(dir / "statistics.csv", aggregate_statistics(summary));
  write_statistics(dir / "statistics.h5", aggregate_statistics(summary));
  write_paired(dir / "paired.h5", paired_comparison(summary, "controller.switching"));
  std::ifstream csv(dir / "statistics.csv");
  const std::string text((std::istreambuf_iterator<char>(csv)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, statistics_csv(aggregate_statistics(summary)));
  // Groups: (sign, 0.5), (sign, 1), (tanh, 0.5), (tanh, 1), one line per metric.
  EXPECT_EQ(static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')),
            1 + 4 * metric_columns().size());
  for (const char* name : {"statistics.h5", "paired.h5"}) {
    std::ifstream h5(dir / name, std::ios::binary);
    std::string signature(8, '\0');
    h5.read(signature.data(), 8);
    EXPECT_EQ(signature, std::string("\x89HDF\r\n\x1a\n", 8)) << name;
  }
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") == 0) {
    std::ofstream(dir / "read.py")
        << "import h5py, sys, math\n"
           "with h5py.File(sys.argv[1] + '/statistics.h5') as f:\n"
           "    assert f.attrs['format'] == 'quadsim-sweep-statistics'\n"
           "    t = f['statistics'][:]\n"
           "    names = t.dtype.names\n"
           "    assert names == ('controller.switching', 'disturbance.all.sines.0.amplitude',\n"
           "                     'metric', 'runs', 'n', 'excluded', 'mean', 'sd', 'min', 'max',\n"
           "                     'ci_low', 'ci_high'), names\n"
           "    first = t[0]\n"
           "    assert first['controller.switching'] == b'sign', first\n"
           "    assert first['disturbance.all.sines.0.amplitude'] == 0.5, first\n"
           "    assert first['metric'] == b'tracking.phi.ISE' and first['n'] == 4, first\n"
           "    assert first['mean'] == 25.0, first\n"
           "with h5py.File(sys.argv[1] + '/paired.h5') as f:\n"
           "    assert f.attrs['format'] == 'quadsim-sweep-paired'\n"
           "    t = f['paired'][:]\n"
           "    assert t[0]['baseline'] == b'sign' and t[0]['controller.switching'] == b'tanh'\n"
           "    assert t[0]['n'] == 3 and t[0]['excluded'] == 1 and t[0]['mean'] == 2.0\n"
           "print('ok')\n";
    EXPECT_EQ(std::system(fmt::format("/usr/bin/python3 '{}' '{}'", (dir / "read.py").string(),
                                      dir.string())
                              .c_str()),
              0);
  }
  fs::remove_all(dir);
}

TEST(StatisticsFiles, CollectOfSingleRunsGroupsBySeedColumn) {
  // A shell loop of `quadsim run` over seed x k1: collect finds both columns and
  // the statistics group by k1 alone.
  const fs::path dir = fs::temp_directory_path() /
                      ("quadsim_statistics_loop_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir / "runs");
  for (const char* seed : {"1", "2"}) {
    for (const char* k1 : {"0.5", "2"}) {
      const std::string command = fmt::format(
          "cd '{}' && '{}' configs/case2.yaml --quiet --no-trajectory --set "
          "simulation.duration=0.1 --set seed={} --set controller.k1={} -o '{}' >/dev/null",
          QUADSIM_SOURCE_DIR, QUADSIM_BINARY, seed, k1,
          (dir / "runs" / fmt::format("s{}_k{}.h5", seed, k1)).string());
      ASSERT_EQ(std::system(command.c_str()), 0) << command;
    }
  }
  const std::string collect = fmt::format(
      "'{}' collect '{}' -o '{}' --statistics '{}' 2>/dev/null", QUADSIM_BINARY,
      (dir / "runs").string(), (dir / "summary.csv").string(), (dir / "statistics.csv").string());
  ASSERT_EQ(std::system(collect.c_str()), 0);
  std::ifstream in(dir / "statistics.csv");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "controller.k1,metric,runs,n,excluded,mean,sd,min,max,ci_low,ci_high");
  EXPECT_EQ(text.find("\n0.5,tracking.phi.ISE,2,2,0,"), text.find('\n')) << text.substr(0, 300);
  EXPECT_NE(text.find("\n2,tracking.phi.ISE,2,2,0,"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace quadsim::sweep
