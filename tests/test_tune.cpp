// `quadsim tune` (SPEC §14): the tuning file, the ranking, and the command end
// to end on short runs of case 3: CMA-ES finds an optimum that a grid brackets,
// NSGA-II's front is non-dominated and reruns bit for bit, -j does not change
// the table, an interrupted tune resumes to the uninterrupted table, an
// all-infeasible tune exits 3, and the bad tuning files of tests/bad_tunes/ are
// refused with their messages.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/runner.hpp"
#include "quadsim/sweep/summary.hpp"
#include "quadsim/sweep/sweep_file.hpp"
#include "quadsim/tune/tune.hpp"
#include "tune_properties.hpp"

namespace quadsim::test {
namespace {

const fs::path kSource = fs::path(QUADSIM_SOURCE_DIR);
const fs::path kCase3 = kSource / "configs" / "case3.yaml";
const fs::path kBadTunes = kSource / "tests" / "bad_tunes";

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

/// A CSV file as a header and rows of cells (no quoting in these tables).
struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  [[nodiscard]] std::size_t column(const std::string& name) const {
    const auto it = std::find(header.begin(), header.end(), name);
    EXPECT_NE(it, header.end()) << name;
    return static_cast<std::size_t>(it - header.begin());
  }
};

Table read_table(const fs::path& path) {
  Table table;
  std::istringstream in(read_file(path));
  std::string line;
  while (std::getline(in, line)) {
    if (table.header.empty()) {
      table.header = split(line, ',');
    } else if (!line.empty()) {
      table.rows.push_back(split(line, ','));
    }
  }
  return table;
}

/// metric -> value text, from `quadsim run --format csv` output.
std::map<std::string, std::string> csv_metrics(const std::string& csv) {
  std::map<std::string, std::string> metrics;
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line, ',');
    if (cells.size() == 4) metrics[cells[0] + "." + cells[1] + "." + cells[2]] = cells[3];
  }
  return metrics;
}

/// A tuning file over case 3 in `folder`.
fs::path write_tune(const ScratchFolder& folder, const std::string& name, const std::string& body) {
  const fs::path path = folder / name;
  write_file(path, "base: " + kCase3.string() + "\n" + body);
  return path;
}

// ---------------------------------------------------------------------------
// The tuning file and the ranking

TEST(TuneFile, ReadsEveryKeyAndFillsTheDefaults) {
  const tune::TuneSpec spec = tune::parse_tune(
      "base: configs/case3.yaml\n"
      "set: {simulation.duration: 2}\n"
      "parameters:\n"
      "  controller.k1: [0.1, 4.0]\n"
      "  controller.boundary_layer: {bounds: [1.0e-3, 1.0], scale: log}\n"
      "seeds: 8\n"
      "objective: tracking.z.ISE\n"
      "constraints: [\"control.U1.max_abs <= 20\", \"disturbance.z.FIT >= 90\"]\n",
      "t.yaml", kSource);
  EXPECT_EQ(spec.base, kCase3);
  ASSERT_EQ(spec.parameters.size(), 2U);
  EXPECT_EQ(spec.parameters[1].scale, tune::Scale::log);
  EXPECT_EQ(spec.parameters[0].location, "t.yaml:4:3");
  EXPECT_EQ(spec.seeds, 8U);
  EXPECT_EQ(spec.algorithm.name, "cmaes");
  EXPECT_EQ(spec.algorithm.population, 16U);
  EXPECT_EQ(spec.algorithm.generations, 30U);
  EXPECT_EQ(spec.algorithm.seed, 1U);
  EXPECT_EQ(spec.direction, tune::Direction::minimize);
  EXPECT_EQ(spec.aggregate, tune::Aggregate::mean);
  ASSERT_EQ(spec.constraints.size(), 2U);
  EXPECT_TRUE(spec.constraints[0].at_most);
  EXPECT_FALSE(spec.constraints[1].at_most);
  EXPECT_EQ(spec.constraints[1].bound, 90.0);
  EXPECT_EQ(spec.recorded_metrics(),
            (std::vector<std::string>{"tracking.z.ISE", "control.U1.max_abs", "disturbance.z.FIT"}));
  const tune::TuneSpec front = tune::parse_tune(
      "base: configs/case3.yaml\nparameters: {controller.k1: [0.1, 4]}\n"
      "objectives: [tracking.x.ISE, control.ux.total_variation]\n",
      "f.yaml", kSource);
  EXPECT_EQ(front.algorithm.name, "nsga2");
}

TEST(TuneFile, MapsTheUnitCubeWithTheBoundsExactAtItsEnds) {
  const tune::Parameter linear{"k", "", 0.1, 4.0, tune::Scale::linear};
  const tune::Parameter log{"k", "", 1e-3, 1.0, tune::Scale::log};
  EXPECT_EQ(linear.value(0.0), 0.1);
  EXPECT_EQ(linear.value(1.0), 4.0);
  EXPECT_DOUBLE_EQ(linear.value(0.5), 2.05);
  EXPECT_EQ(log.value(0.0), 1e-3);
  EXPECT_EQ(log.value(1.0), 1.0);
  EXPECT_NEAR(log.value(0.5), std::sqrt(1e-3), 1e-15);
  EXPECT_NEAR(log.value(1.0 / 3.0), 1e-2, 1e-15);
}

tune::Evaluation evaluation(double objective, std::size_t diverged, std::size_t failed) {
  tune::Evaluation e;
  e.metrics = {objective};
  e.diverged_seeds = diverged;
  e.failed_constraints = failed;
  return e;
}

TEST(TuneRanking, FeasibleFirstThenFewerFailuresThenTheObjective) {
  tune::TuneSpec spec;
  spec.objectives = {"tracking.z.ISE"};
  const std::vector<tune::Evaluation> ordered = {
      evaluation(-5.0, 0, 0), evaluation(0.0, 0, 0),  evaluation(1e-9, 0, 0),
      evaluation(7e8, 0, 0),  evaluation(NAN, 0, 0),  evaluation(-9.0, 1, 0),
      evaluation(3.0, 0, 1),  evaluation(NAN, 1, 0),  evaluation(-1.0, 2, 1)};
  for (std::size_t i = 0; i + 1 < ordered.size(); ++i) {
    EXPECT_TRUE(tune::ranks_before(spec, ordered[i], ordered[i + 1])) << i;
    EXPECT_FALSE(tune::ranks_before(spec, ordered[i + 1], ordered[i])) << i;
    // pagmo sees the same order (3.0 with one failed constraint and -9.0 with
    // one diverged seed tie on failures, so the objective decides).
    EXPECT_LT(tune::fitness(spec, ordered[i]).front(), tune::fitness(spec, ordered[i + 1]).front())
        << i;
  }
  spec.direction = tune::Direction::maximize;
  EXPECT_TRUE(tune::ranks_before(spec, evaluation(2.0, 0, 0), evaluation(1.0, 0, 0)));
  EXPECT_LT(tune::fitness(spec, evaluation(2.0, 0, 0)).front(),
            tune::fitness(spec, evaluation(1.0, 0, 0)).front());
  EXPECT_TRUE(tune::ranks_before(spec, evaluation(1.0, 0, 0), evaluation(2.0, 1, 0)));
}

TEST(TuneRanking, TheFrontHoldsTheFeasibleNonDominatedPointsOnce) {
  std::vector<tune::Evaluation> all;
  const auto add = [&](double a, double b, std::size_t failed, std::string value) {
    tune::Evaluation e;
    e.metrics = {a, b};
    e.failed_constraints = failed;
    e.values = {std::move(value)};
    all.push_back(e);
  };
  add(3, 1, 0, "a");
  add(1, 3, 0, "b");
  add(2, 2, 0, "c");
  add(2.5, 2.5, 0, "dominated by c");
  add(0, 0, 1, "infeasible");
  add(1, 3, 0, "b");  // the same point again
  add(4, 0.5, 0, "d");
  EXPECT_EQ(tune::pareto_front(all), (std::vector<std::size_t>{1, 2, 0, 6}));
}

// ---------------------------------------------------------------------------
// CMA-ES against a grid

/// One parameter with an interior optimum: the observer's filter constant
/// against the FIT of the z disturbance (maximised), on 0.5 s of case 3.
constexpr const char* kFitOverTau =
    "set: {simulation.duration: 0.5}\n"
    "parameters:\n"
    "  observer.filter_tau: {bounds: [0.002, 0.2], scale: log}\n"
    "objective: disturbance.z.FIT\n"
    "direction: maximize\n";

TEST(TuneCmaes, FindsTheOptimumThatAFineGridBrackets) {
  const ScratchFolder folder;
  const fs::path file =
      write_tune(folder, "fit.yaml", std::string(kFitOverTau) +
                                         "algorithm: {name: cmaes, population: 8, generations: 12}\n");
  const Outcome tuned = run_quadsim(folder.path(), {"tune", file.string(), "-o", "out", "-q"});
  ASSERT_EQ(tuned.exit_code, 0) << tuned.err;
  const Table best = read_table(folder / "out" / "evaluations.csv");
  const tune::TuneSpec spec = tune::load_tune_file(file);
  // The grid: 81 points evenly spaced in log over the bounds.
  std::vector<double> taus;
  std::vector<Scenario> scenarios;
  const std::string base = read_file(kCase3);
  for (int i = 0; i <= 80; ++i) {
    taus.push_back(spec.parameters[0].value(i / 80.0));
    scenarios.push_back(io::load_scenario_string(
        base, "case3", std::vector<io::Override>{{"simulation.duration", "0.5"},
                                                 {"observer.filter_tau", fmt::format("{:.17g}", taus.back())}}));
  }
  const std::vector<sweep::ScenarioRun> runs = sweep::run_scenarios(scenarios, {});
  std::vector<double> fit;
  for (const sweep::ScenarioRun& run : runs) fit.push_back(run.metrics.disturbance[5].FIT);
  const auto peak = static_cast<std::size_t>(std::max_element(fit.begin(), fit.end()) - fit.begin());
  ASSERT_GT(peak, 0U) << "the optimum must be inside the bounds";
  ASSERT_LT(peak, 80U) << "the optimum must be inside the bounds";
  // CMA-ES's best: the row ranked 1 last.
  double found_tau = 0.0, found_fit = -INFINITY;
  for (const auto& row : best.rows) {
    const double value = std::stod(row[best.column("disturbance.z.FIT")]);
    if (value > found_fit) {
      found_fit = value;
      found_tau = std::stod(row[best.column("observer.filter_tau")]);
    }
  }
  // Within the bracket of the grid's peak, and no worse than the grid's best
  // by more than 1e-6 % of FIT.
  EXPECT_GE(found_tau, taus[peak - 1]);
  EXPECT_LE(found_tau, taus[peak + 1]);
  EXPECT_GE(found_fit, fit[peak] - 1e-6) << "grid peak " << fit[peak] << " at tau " << taus[peak];
  // best.yaml reruns to best.csv's objective bit for bit.
  const Outcome rerun = run_quadsim(folder.path(), {"run", "out/best.yaml", "--format", "csv",
                                                    "--no-trajectory", "-o", "rerun.h5"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_EQ(rerun.out, read_file(folder / "out" / "best.csv"));
  EXPECT_EQ(csv_metrics(rerun.out).at("disturbance.z.FIT"), fmt::format("{:.17g}", found_fit));
}

// ---------------------------------------------------------------------------
// NSGA-II: the front, its reruns, and -j

/// Tracking against chattering over k1 and the boundary layer, tanh switching.
constexpr const char* kFront =
    "set: {simulation.duration: 0.3, controller.switching: tanh}\n"
    "parameters:\n"
    "  controller.k1: [0.2, 3.0]\n"
    "  controller.boundary_layer: {bounds: [0.001, 1.0], scale: log}\n"
    "objectives: [tracking.x.ISE, control.ux.total_variation]\n"
    "algorithm: {name: nsga2, population: 8, generations: 3, seed: 7}\n";

TEST(TuneNsga2, TheFrontIsNonDominatedRerunsBitForBitAndMinusJChangesNothing) {
  const ScratchFolder folder;
  const fs::path file = write_tune(folder, "front.yaml", kFront);
  const Outcome one = run_quadsim(folder.path(), {"tune", file.string(), "-o", "j1", "-j", "1"});
  ASSERT_EQ(one.exit_code, 0) << one.err;
  const Outcome two = run_quadsim(folder.path(), {"tune", file.string(), "-o", "j2", "-j", "2"});
  ASSERT_EQ(two.exit_code, 0) << two.err;
  // One progress line per generation, the initial population's included.
  EXPECT_EQ(std::count(two.err.begin(), two.err.end(), '\n'), 5) << two.err;
  EXPECT_NE(two.err.find("generation 3/3: 32 evaluations"), std::string::npos) << two.err;
  EXPECT_EQ(read_file(folder / "j1" / "evaluations.csv"), read_file(folder / "j2" / "evaluations.csv"));
  EXPECT_EQ(read_file(folder / "j1" / "pareto.csv"), read_file(folder / "j2" / "pareto.csv"));

  const Table evaluations = read_table(folder / "j2" / "evaluations.csv");
  EXPECT_EQ(evaluations.rows.size(), 32U);
  const Table front = read_table(folder / "j2" / "pareto.csv");
  ASSERT_GE(front.rows.size(), 2U);
  const std::size_t ise = front.column("tracking.x.ISE");
  const std::size_t tv = front.column("control.ux.total_variation");
  const auto point = [&](const std::vector<std::string>& row, std::size_t a, std::size_t b) {
    return std::pair{std::stod(row[a]), std::stod(row[b])};
  };
  const auto dominates = [](std::pair<double, double> p, std::pair<double, double> q) {
    return p.first <= q.first && p.second <= q.second && (p.first < q.first || p.second < q.second);
  };
  for (const auto& row : front.rows) {
    for (const auto& other : front.rows) {
      EXPECT_FALSE(dominates(point(other, ise, tv), point(row, ise, tv)));
    }
    // Every feasible evaluation is on the front or dominated by a point of it.
  }
  const std::size_t status = evaluations.column("status");
  const std::size_t eval_ise = evaluations.column("tracking.x.ISE");
  const std::size_t eval_tv = evaluations.column("control.ux.total_variation");
  for (const auto& row : evaluations.rows) {
    if (row[status] != "feasible") continue;
    const auto p = point(row, eval_ise, eval_tv);
    bool covered = false;
    for (const auto& on_front : front.rows) {
      const auto q = point(on_front, ise, tv);
      covered = covered || q == p || dominates(q, p);
    }
    EXPECT_TRUE(covered) << row[0] << "/" << row[1];
  }
  // Sorted by the first objective; each point's file reruns to its row.
  for (std::size_t i = 0; i < front.rows.size(); ++i) {
    const auto& row = front.rows[i];
    if (i > 0) {
      EXPECT_LE(std::stod(front.rows[i - 1][ise]), std::stod(row[ise]));
    }
    const Outcome rerun =
        run_quadsim(folder.path(), {"run", "j2/" + row[front.column("file")], "--format", "csv",
                                    "--no-trajectory", "-o", "rerun.h5"});
    ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
    const auto metrics = csv_metrics(rerun.out);
    EXPECT_EQ(metrics.at("tracking.x.ISE"), row[ise]) << row[1];
    EXPECT_EQ(metrics.at("control.ux.total_variation"), row[tv]) << row[1];
  }
}

// ---------------------------------------------------------------------------
// Seeds, SIGINT and --resume

/// CMA-ES over two gains in Dryden turbulence, three seeds, with a constraint.
constexpr const char* kSeeded =
    "set: {simulation.duration: 1.0}\n"
    "parameters:\n"
    "  controller.k1: [0.2, 3.0]\n"
    "  controller.lambda: [0.5, 3.0]\n"
    "seeds: 3\n"
    "objective: tracking.z.ISE\n"
    "constraints: [\"control.U1.max_abs <= 30\"]\n"
    "algorithm: {name: cmaes, population: 6, generations: 6, seed: 3}\n";

TEST(TuneResume, AnInterruptedTuneResumesToTheUninterruptedTable) {
  const ScratchFolder folder;
  const fs::path file = write_tune(folder, "seeded.yaml", kSeeded);
  const Outcome whole = run_quadsim(folder.path(), {"tune", file.string(), "-o", "whole", "-j", "2"});
  ASSERT_EQ(whole.exit_code, 0) << whole.err;

  QuadsimProcess interrupted(folder.path(), {"tune", file.string(), "-o", "part", "-j", "1"});
  // Once the first generation after the initial population is written.
  ASSERT_TRUE(eventually(
      [&] {
        return read_file(folder / "part" / "manifest.yaml").find("last_generation: 1") !=
               std::string::npos;
      },
      std::chrono::seconds(120)));
  interrupted.send(SIGINT);
  const Outcome stopped = interrupted.wait();
  ASSERT_EQ(stopped.exit_code, 130) << stopped.err;
  EXPECT_NE(stopped.err.find("--resume"), std::string::npos) << stopped.err;
  EXPECT_FALSE(fs::exists(folder / "part" / "best.yaml"));
  const std::size_t kept = read_table(folder / "part" / "evaluations.csv").rows.size();
  EXPECT_EQ(kept % 6, 0U) << "only whole generations are kept";
  EXPECT_LT(kept, 42U);

  const Outcome resumed =
      run_quadsim(folder.path(), {"tune", file.string(), "-o", "part", "-j", "2", "--resume"});
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find(fmt::format("{} replayed", kept)), std::string::npos) << resumed.err;
  EXPECT_EQ(read_file(folder / "part" / "evaluations.csv"),
            read_file(folder / "whole" / "evaluations.csv"));
  EXPECT_EQ(read_file(folder / "part" / "best.yaml"), read_file(folder / "whole" / "best.yaml"));
  EXPECT_EQ(read_file(folder / "part" / "best.csv"), read_file(folder / "whole" / "best.csv"));

  // With seeds, best.csv's aggregate is the mean of its per-seed rows as the
  // sweep's statistics compute it, and each seed's row reruns bit for bit.
  const Table best = read_table(folder / "whole" / "best.csv");
  std::string mean, seed_two;
  for (const auto& row : best.rows) {
    if (row[0] == "mean" && row[1] == "tracking" && row[2] == "z" && row[3] == "ISE") mean = row[4];
    if (row[0] == "2" && row[1] == "tracking" && row[2] == "z" && row[3] == "ISE") seed_two = row[4];
  }
  const Table rows = read_table(folder / "whole" / "evaluations.csv");
  bool found = false;
  for (const auto& row : rows.rows) found = found || row[rows.column("tracking.z.ISE")] == mean;
  EXPECT_TRUE(found) << mean;
  const Outcome rerun = run_quadsim(folder.path(), {"run", "whole/best.yaml", "--set", "seed=2",
                                                    "--format", "csv", "--no-trajectory", "-o", "r.h5"});
  ASSERT_EQ(rerun.exit_code, 0) << rerun.err;
  EXPECT_EQ(csv_metrics(rerun.out).at("tracking.z.ISE"), seed_two);

  // Another tune in the same folder is refused, nothing changed.
  const fs::path other = write_tune(folder, "other.yaml", std::string(kSeeded) + "aggregate: max\n");
  const Snapshot before = snapshot(folder / "part");
  const Outcome refused = run_quadsim(folder.path(), {"tune", other.string(), "-o", "part"});
  EXPECT_EQ(refused.exit_code, 2);
  EXPECT_NE(refused.err.find("holds another tune"), std::string::npos) << refused.err;
  EXPECT_TRUE(snapshot(folder / "part") == before);
}

TEST(TuneInfeasible, NothingFeasibleExitsThreeWithTheTableAndNoBest) {
  const ScratchFolder folder;
  const fs::path file = write_tune(folder, "never.yaml",
                                   "set: {simulation.duration: 0.05}\n"
                                   "parameters: {controller.k1: [0.5, 2.0]}\n"
                                   "objective: tracking.z.ISE\n"
                                   "constraints: [\"control.U1.max_abs <= 1\"]\n"
                                   "algorithm: {population: 5, generations: 1}\n");
  const Outcome outcome = run_quadsim(folder.path(), {"tune", file.string(), "-o", "out", "-q"});
  EXPECT_EQ(outcome.exit_code, 3) << outcome.err;
  EXPECT_NE(outcome.err.find("no candidate was feasible"), std::string::npos) << outcome.err;
  const Table table = read_table(folder / "out" / "evaluations.csv");
  EXPECT_EQ(table.rows.size(), 10U);
  for (const auto& row : table.rows) EXPECT_EQ(row[table.column("status")], "infeasible");
  EXPECT_FALSE(fs::exists(folder / "out" / "best.yaml"));
}

// ---------------------------------------------------------------------------
// The bad tuning files

struct BadTune {
  std::string file;
  int exit_code = -1;
  std::string message;
};

void PrintTo(const BadTune& bad, std::ostream* out) { *out << bad.file; }

std::vector<BadTune> read_expected() {
  std::vector<BadTune> cases;
  std::istringstream table(read_file(kBadTunes / "expected.tsv"));
  std::string line;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> columns = split(line, '\t');
    BadTune bad{columns[0], -1, "malformed row in expected.tsv: " + line};
    if (columns.size() == 3) bad = {columns[0], std::stoi(columns[1]), columns[2]};
    cases.push_back(bad);
  }
  return cases;
}

class BadTunes : public ::testing::TestWithParam<BadTune> {};

TEST_P(BadTunes, AreRefusedInOneLineWritingNothing) {
  const BadTune& bad = GetParam();
  ASSERT_NE(bad.exit_code, -1) << bad.message;
  const ScratchFolder folder;
  const Outcome outcome =
      run_quadsim(folder.path(), {"tune", (kBadTunes / bad.file).string(), "-o", "out"});
  EXPECT_EQ(outcome.exit_code, bad.exit_code) << outcome.err;
  EXPECT_EQ(std::count(outcome.err.begin(), outcome.err.end(), '\n'), 1) << outcome.err;
  EXPECT_TRUE(outcome.err.starts_with("quadsim: error: " + (kBadTunes / bad.file).string()))
      << outcome.err;
  EXPECT_NE(outcome.err.find(bad.message), std::string::npos) << outcome.err;
  EXPECT_TRUE(entry_names(folder.path()).empty()) << "the tune wrote something";
}

std::string case_name(const ::testing::TestParamInfo<BadTune>& info) {
  std::string name = fs::path(info.param.file).stem().string();
  std::replace_if(
      name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); },
      '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadTunes, ::testing::ValuesIn(read_expected()), case_name);

TEST(BadTuneCorpus, EveryFileHasOneRow) {
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(kBadTunes)) {
    if (entry.path().filename() != "expected.tsv") files.push_back(entry.path().filename().string());
  }
  std::vector<std::string> rows;
  for (const BadTune& bad : read_expected()) rows.push_back(bad.file);
  std::sort(files.begin(), files.end());
  std::sort(rows.begin(), rows.end());
  EXPECT_EQ(rows, files);
}

// The shipped tuning files read, and the sweep that checks turbulence_robust's
// gains on fresh seeds is a sweep file.
TEST(TuneConfigs, EveryShippedFileReads) {
  std::size_t tunes = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(kSource / "configs" / "tune")) {
    if (entry.path().stem().string().ends_with("_check")) {
      EXPECT_NO_THROW((void)sweep::load_sweep_file(entry.path())) << entry.path();
      continue;
    }
    EXPECT_NO_THROW((void)tune::load_tune_file(entry.path())) << entry.path();
    ++tunes;
  }
  EXPECT_GE(tunes, 5U);
}

// The tune fuzzer's saved inputs (fuzz/regressions_tune/, scripts/fuzz.sh) keep
// the reader's properties.
TEST(TuneFuzzRegressions, KeepTheReadersProperties) {
  std::size_t inputs = 0;
  for (const fs::directory_entry& entry :
       fs::directory_iterator(kSource / "fuzz" / "regressions_tune")) {
    const std::optional<std::string> broken =
        fuzz::broken_tune_property(read_file(entry.path()), kSource / "configs");
    EXPECT_FALSE(broken) << entry.path().filename() << ": " << *broken;
    ++inputs;
  }
  EXPECT_GE(inputs, 2U);
}

}  // namespace
}  // namespace quadsim::test
