// The search (SPEC §14): pagmo2's algorithms over the unit cube, candidates
// evaluated through the sweep runner, the folder written after each generation.
#include <fmt/format.h>

#include <pagmo/algorithm.hpp>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/algorithms/pso_gen.hpp>
#include <pagmo/algorithms/sade.hpp>
#include <pagmo/algorithms/xnes.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <optional>
#include <span>
#include <stdexcept>
#include <system_error>

#include "output.hpp"
#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/plan.hpp"
#include "quadsim/sweep/runner.hpp"
#include "quadsim/sweep/statistics.hpp"
#include "quadsim/sweep/summary.hpp"
#include "quadsim/tune/tune.hpp"

namespace quadsim::tune {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

/// Thrown through pagmo's evolve() when SIGINT asks to stop.
struct Interrupted {};

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::ScenarioError(fmt::format("{}: cannot read the base scenario", path.string()));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The aggregate of one metric over a candidate's seeds, as the sweep's
/// statistics compute it (so a sweep of best.yaml over the seeds agrees bit for bit).
double aggregated(const TuneSpec& spec, const std::vector<double>& sample) {
  const sweep::SampleStatistics statistics = sweep::describe_sample(sample, sample.size());
  return spec.aggregate == Aggregate::max ? statistics.max : statistics.mean;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

class Evaluator {
 public:
  Evaluator(const TuneSpec& spec, std::string base_text, const sweep::ScenarioRunOptions& runner,
            std::vector<Evaluation> replay)
      : spec_(spec),
        base_(std::move(base_text), spec.base.string()),
        runner_(runner),
        replay_(std::move(replay)) {
    const std::vector<std::string>& columns = sweep::metric_columns();
    for (const std::string& metric : spec_.recorded_metrics()) {
      columns_.push_back(static_cast<std::size_t>(
          std::find(columns.begin(), columns.end(), metric) - columns.begin()));
    }
  }

  [[nodiscard]] std::size_t runs_per_candidate() const { return std::max<std::size_t>(1, spec_.seeds); }

  /// The candidate's scenario, with `seed` (1..N) when the tune has seeds.
  /// A value the loader refuses names the parameter in the tuning file.
  [[nodiscard]] Scenario scenario(const std::vector<std::string>& values,
                                  std::optional<std::size_t> seed) const {
    std::vector<io::Override> overrides;
    for (const sweep::Axis& setting : spec_.set) {
      overrides.push_back({setting.key, setting.values.front().text});
    }
    for (std::size_t p = 0; p < values.size(); ++p) {
      overrides.push_back({spec_.parameters[p].key, values[p]});
    }
    if (seed) overrides.push_back({std::string(sweep::kSeedKey), fmt::format("{}", *seed)});
    try {
      return base_.scenario(overrides);
    } catch (const io::ScenarioError& error) {
      const std::string_view message = error.what();
      std::string location = spec_.source_name;
      for (std::size_t i = 0; i < overrides.size(); ++i) {
        if (!message.starts_with(fmt::format("--set {}={}:", overrides[i].key, overrides[i].value))) {
          continue;
        }
        location = i < spec_.set.size() ? spec_.set[i].location
                                        : i < spec_.set.size() + values.size()
                                              ? spec_.parameters[i - spec_.set.size()].location
                                              : spec_.source_name;
      }
      throw io::ScenarioError(fmt::format("{}: {}", location, message));
    }
  }

  /// Before anything is written: every parameter at both bounds resolves.
  void check_bounds() const {
    for (const double u : {0.0, 1.0}) {
      std::vector<std::string> values;
      for (const Parameter& parameter : spec_.parameters) {
        values.push_back(io::g17(parameter.value(u)));
      }
      static_cast<void>(scenario(values, spec_.seeds > 0 ? std::optional<std::size_t>(1)
                                                         : std::nullopt));
    }
  }

  void begin_generation(unsigned generation) {
    generation_ = generation;
    index_ = 0;
  }

  /// Evaluates candidates (points of the unit cube), every seed of each, in one
  /// batch of the runner; returns what pagmo minimises for each.
  std::vector<std::vector<double>> evaluate(std::span<const std::vector<double>> units) {
    if (runner_.should_stop != nullptr && runner_.should_stop()) throw Interrupted{};
    const std::size_t first = evaluations_.size();
    std::vector<Evaluation> batch(units.size());
    std::vector<std::size_t> to_run;
    std::vector<Scenario> scenarios;
    for (std::size_t c = 0; c < units.size(); ++c) {
      Evaluation& evaluation = batch[c];
      evaluation.generation = generation_;
      evaluation.index = index_ + c;
      // Each value as its --set text, 17 significant digits: the scenario it
      // gives, best.yaml and the table's cell are the same double.
      for (std::size_t p = 0; p < spec_.parameters.size(); ++p) {
        evaluation.values.push_back(io::g17(spec_.parameters[p].value(units[c][p])));
      }
      if (first + c < replay_.size()) {
        replay_into(evaluation, replay_[first + c], first + c);
        continue;
      }
      to_run.push_back(c);
      for (std::size_t s = 0; s < runs_per_candidate(); ++s) {
        scenarios.push_back(scenario(evaluation.values, spec_.seeds > 0
                                                            ? std::optional<std::size_t>(s + 1)
                                                            : std::nullopt));
      }
    }
    if (!scenarios.empty()) {
      const std::vector<sweep::ScenarioRun> runs =
          sweep::run_scenarios(scenarios, runner_);
      for (const sweep::ScenarioRun& run : runs) {
        if (run.status == RunStatus::interrupted) throw Interrupted{};
      }
      for (std::size_t k = 0; k < to_run.size(); ++k) {
        aggregate(batch[to_run[k]],
                  std::span(runs).subspan(k * runs_per_candidate(), runs_per_candidate()));
      }
      ran_ += to_run.size();
    }
    std::vector<std::vector<double>> fitnesses;
    for (Evaluation& evaluation : batch) {
      evaluation.failed_constraints = failed_constraints(spec_, evaluation.metrics);
      evaluations_.push_back(std::move(evaluation));
      evaluations_.back().rank = rank_after_run(spec_, evaluations_, evaluations_.size() - 1);
      fitnesses.push_back(fitness(spec_, evaluations_.back()));
    }
    index_ += units.size();
    return fitnesses;
  }

  /// The recorded metrics of runs (one candidate's seeds), aggregated.
  [[nodiscard]] std::vector<double> aggregate_metrics(std::span<const sweep::ScenarioRun> runs) const {
    std::vector<double> metrics;
    std::vector<std::vector<double>> values;
    for (const sweep::ScenarioRun& run : runs) values.push_back(sweep::metric_values(run.metrics));
    for (const std::size_t column : columns_) {
      std::vector<double> sample;
      for (const std::vector<double>& run : values) sample.push_back(run[column]);
      metrics.push_back(aggregated(spec_, sample));
    }
    return metrics;
  }

  [[nodiscard]] const std::vector<Evaluation>& evaluations() const { return evaluations_; }
  [[nodiscard]] std::size_t ran() const { return ran_; }
  [[nodiscard]] std::size_t replayed() const { return replayed_; }
  [[nodiscard]] bool replaying() const { return evaluations_.size() < replay_.size(); }

 private:
  void aggregate(Evaluation& evaluation, std::span<const sweep::ScenarioRun> runs) const {
    evaluation.diverged_seeds = static_cast<std::size_t>(std::count_if(
        runs.begin(), runs.end(),
        [](const sweep::ScenarioRun& run) { return run.status == RunStatus::diverged; }));
    evaluation.metrics = aggregate_metrics(runs);
  }

  /// --resume: the algorithm must ask for the stored candidate again.
  void replay_into(Evaluation& evaluation, const Evaluation& stored, std::size_t number) {
    if (stored.generation != evaluation.generation || stored.index != evaluation.index ||
        stored.values != evaluation.values) {
      throw io::ScenarioError(fmt::format(
          "evaluations.csv row {} (generation {}, index {}) is not the candidate this tune asks "
          "for ({}): the folder holds another tune's evaluations; remove it or choose another -o",
          number + 2, stored.generation, stored.index, fmt::join(evaluation.values, ", ")));
    }
    evaluation.diverged_seeds = stored.diverged_seeds;
    evaluation.metrics = stored.metrics;
    ++replayed_;
  }

  const TuneSpec& spec_;
  io::ScenarioSource base_;  // the base scenario, parsed once
  sweep::ScenarioRunOptions runner_;
  std::vector<Evaluation> replay_;
  std::vector<std::size_t> columns_;  // of recorded_metrics() in metric_columns()
  std::vector<Evaluation> evaluations_;
  unsigned generation_ = 0;
  std::size_t index_ = 0;
  std::size_t ran_ = 0;
  std::size_t replayed_ = 0;
};

/// The tuning problem for pagmo: the unit cube of the parameters.
struct UnitCube {
  Evaluator* evaluator = nullptr;
  std::size_t dimension = 1;
  std::size_t objectives = 1;

  [[nodiscard]] pagmo::vector_double fitness(const pagmo::vector_double& u) const {
    return evaluator->evaluate(std::span(&u, 1)).front();
  }
  [[nodiscard]] std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {pagmo::vector_double(dimension, 0.0), pagmo::vector_double(dimension, 1.0)};
  }
  [[nodiscard]] pagmo::vector_double::size_type get_nobj() const { return objectives; }
  [[nodiscard]] std::string get_name() const { return "quadsim tune"; }
};

/// pagmo's batch fitness evaluation through the sweep runner: a whole
/// generation at once.
struct RunnerBatch {
  pagmo::vector_double operator()(const pagmo::problem& problem,
                                  const pagmo::vector_double& flat) const {
    const UnitCube* cube = problem.extract<UnitCube>();
    std::vector<std::vector<double>> units;
    for (std::size_t i = 0; i < flat.size(); i += cube->dimension) {
      units.emplace_back(flat.begin() + static_cast<std::ptrdiff_t>(i),
                         flat.begin() + static_cast<std::ptrdiff_t>(i + cube->dimension));
    }
    pagmo::vector_double fitnesses;
    for (const std::vector<double>& f : cube->evaluator->evaluate(units)) {
      fitnesses.insert(fitnesses.end(), f.begin(), f.end());
    }
    problem.increment_fevals(units.size());
    return fitnesses;
  }
  [[nodiscard]] std::string get_name() const { return "quadsim sweep runner"; }
};

/// One generation per evolve() call, the algorithm's memory kept between calls.
/// The tolerance stops are off (0): every generation of the budget runs.
pagmo::algorithm make_algorithm(const Algorithm& algorithm) {
  const std::uint32_t seed = algorithm.seed;
  if (algorithm.name == "cmaes") {
    return pagmo::algorithm{pagmo::cmaes(1, -1, -1, -1, -1, 0.5, 0.0, 0.0, true, true, seed)};
  }
  if (algorithm.name == "xnes") {
    return pagmo::algorithm{pagmo::xnes(1, -1, -1, -1, -1, 0.0, 0.0, true, true, seed)};
  }
  if (algorithm.name == "sade") return pagmo::algorithm{pagmo::sade(1, 2, 1, 0.0, 0.0, true, seed)};
  if (algorithm.name == "pso_gen") {
    pagmo::pso_gen pso(1, 0.7298, 2.05, 2.05, 0.5, 5, 2, 4, true, seed);
    pso.set_bfe(pagmo::bfe{RunnerBatch{}});
    return pagmo::algorithm{pso};
  }
  pagmo::nsga2 nsga2(1, 0.95, 10.0, 0.01, 50.0, seed);
  nsga2.set_bfe(pagmo::bfe{RunnerBatch{}});
  return pagmo::algorithm{nsga2};
}

/// Refuses a folder that holds another tune (by its manifest), so that the
/// evaluations of two tunes never mix.
void check_folder(const fs::path& dir, const detail::TuneManifest& manifest) {
  const fs::path path = dir / "manifest.yaml";
  std::error_code error;
  if (!fs::exists(path, error)) return;
  detail::TuneManifest existing;
  try {
    existing = detail::read_manifest(path);
  } catch (const io::ResultFileError& unreadable) {
    throw io::ScenarioError(fmt::format("{} (choose another -o)", unreadable.what()));
  }
  if (existing.tune_hash != manifest.tune_hash || existing.base_hash != manifest.base_hash) {
    throw io::ScenarioError(fmt::format(
        "{} holds another tune ({}, tune {}, base {}; this one is tune {}, base {}): choose "
        "another -o or remove that folder",
        dir.string(), existing.tune_file, existing.tune_hash, existing.base_hash,
        manifest.tune_hash, manifest.base_hash));
  }
}

std::vector<Evaluation> stored_evaluations(const fs::path& dir, const TuneSpec& spec) {
  const fs::path path = dir / "evaluations.csv";
  std::error_code error;
  if (!fs::exists(path, error)) return {};
  std::ifstream in(path, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  return detail::parse_evaluations_csv(text, path.string(), spec);
}

void remove_results(const fs::path& dir) {
  std::error_code ignored;
  for (const char* name : {"best.yaml", "best.csv", "pareto.csv"}) fs::remove(dir / name, ignored);
  fs::remove_all(dir / "pareto", ignored);
}

/// best.csv: the metrics in `--format csv` form; with seeds, a `seed` column
/// first, the aggregate's rows (seed = mean or max) and then each seed's.
std::string best_csv(const TuneSpec& spec, std::span<const sweep::ScenarioRun> runs) {
  if (spec.seeds == 0) return io::format_metrics(runs.front().metrics, io::TableFormat::csv);
  std::vector<std::vector<io::MetricRow>> tables;
  for (const sweep::ScenarioRun& run : runs) tables.push_back(io::metric_rows(run.metrics));
  std::string out = "seed,table,name,metric,value\n";
  const char* aggregate = spec.aggregate == Aggregate::max ? "max" : "mean";
  for (std::size_t r = 0; r < tables.front().size(); ++r) {
    std::vector<double> sample;
    for (const auto& table : tables) sample.push_back(table[r].value);
    const io::MetricRow& row = tables.front()[r];
    out += fmt::format("{},{},{},{},{}\n", aggregate, row.table, row.name, row.metric,
                       io::csv_number(aggregated(spec, sample)));
  }
  for (std::size_t s = 0; s < tables.size(); ++s) {
    for (const io::MetricRow& row : tables[s]) {
      out += fmt::format("{},{},{},{},{}\n", s + 1, row.table, row.name, row.metric,
                         io::csv_number(row.value));
    }
  }
  return out;
}

class TuneFolder {
 public:
  TuneFolder(fs::path dir, const TuneSpec& spec, detail::TuneManifest manifest)
      : dir_(std::move(dir)), spec_(spec), manifest_(std::move(manifest)) {}

  /// After each generation: evaluations.csv, which --resume reads, and the
  /// manifest. evaluations.h5 only with write_h5(), when the tune ends or stops:
  /// creating an HDF5 file costs more than a generation's rows.
  void checkpoint(const std::vector<Evaluation>& evaluations, unsigned last_generation,
                  bool complete) {
    sweep::write_file_atomically(dir_ / "evaluations.csv",
                                 detail::evaluations_csv(spec_, evaluations));
    manifest_.evaluations = evaluations.size();
    manifest_.last_generation = last_generation;
    manifest_.complete = complete;
    sweep::write_file_atomically(dir_ / "manifest.yaml", detail::manifest_yaml(manifest_));
  }

  void write_h5(std::span<const Evaluation> evaluations) const {
    detail::write_evaluations_h5(dir_ / "evaluations.h5", spec_, evaluations);
  }

 private:
  fs::path dir_;
  const TuneSpec& spec_;
  detail::TuneManifest manifest_;
};

GenerationProgress progress_of(const TuneSpec& spec, const Evaluator& evaluator,
                               unsigned generation, double elapsed_s) {
  const std::vector<Evaluation>& evaluations = evaluator.evaluations();
  GenerationProgress progress;
  progress.generation = generation;
  progress.generations = spec.algorithm.generations;
  progress.evaluations = evaluations.size();
  progress.evaluations_total =
      std::size_t{spec.algorithm.population} * (std::size_t{spec.algorithm.generations} + 1);
  progress.feasible = static_cast<std::size_t>(std::count_if(
      evaluations.begin(), evaluations.end(), [](const Evaluation& e) { return e.feasible(); }));
  progress.replayed = evaluator.replayed();
  progress.objective = spec.objectives.front();
  if (spec.objectives.size() == 1) {
    if (const std::optional<std::size_t> best = best_evaluation(spec, evaluations)) {
      progress.best = evaluations[*best].metrics.front();
    }
  } else {
    progress.front = pareto_front(evaluations).size();
  }
  progress.evaluations_per_s =
      elapsed_s > 0.0 ? static_cast<double>(evaluator.ran()) / elapsed_s : 0.0;
  const std::size_t left = progress.evaluations_total - std::min(progress.evaluations_total,
                                                                 progress.evaluations);
  progress.eta_s = progress.evaluations_per_s > 0.0
                       ? static_cast<double>(left) / progress.evaluations_per_s
                       : 0.0;
  return progress;
}

/// best.yaml and best.csv (one objective), rerunning the best candidate, which
/// must give its row's objective bit for bit.
std::vector<std::string> write_best(const fs::path& dir, const TuneSpec& spec,
                                    const Evaluator& evaluator, const Evaluation& best,
                                    unsigned lanes) {
  std::vector<Scenario> scenarios;
  for (std::size_t s = 0; s < evaluator.runs_per_candidate(); ++s) {
    scenarios.push_back(evaluator.scenario(
        best.values, spec.seeds > 0 ? std::optional<std::size_t>(s + 1) : std::nullopt));
  }
  const std::vector<sweep::ScenarioRun> runs = sweep::run_scenarios(scenarios, {0, lanes, nullptr});
  const std::vector<double> metrics = evaluator.aggregate_metrics(runs);
  if (!same_bits(metrics.front(), best.metrics.front())) {
    throw std::runtime_error(fmt::format(
        "the best candidate did not rerun to its row: {} = {} then {}", spec.objectives.front(),
        io::csv_number(best.metrics.front()), io::csv_number(metrics.front())));
  }
  sweep::write_file_atomically(dir / "best.yaml",
                               io::to_yaml(evaluator.scenario(best.values, std::nullopt)));
  sweep::write_file_atomically(dir / "best.csv", best_csv(spec, runs));
  return {"best.yaml", "best.csv"};
}

std::vector<std::string> write_front(const fs::path& dir, const TuneSpec& spec,
                                     const Evaluator& evaluator) {
  const std::vector<Evaluation>& evaluations = evaluator.evaluations();
  const std::vector<std::size_t> front = pareto_front(evaluations);
  std::error_code error;
  fs::create_directories(dir / "pareto", error);
  if (error) {
    throw io::ResultFileError(fmt::format("cannot create '{}': {}", (dir / "pareto").string(),
                                          error.message()));
  }
  const std::size_t width = std::max<std::size_t>(3, fmt::format("{}", front.size()).size());
  std::vector<std::string> files;
  for (std::size_t point = 0; point < front.size(); ++point) {
    files.push_back(fmt::format("pareto/{:0{}}.yaml", point, width));
    sweep::write_file_atomically(
        dir / files.back(),
        io::to_yaml(evaluator.scenario(evaluations[front[point]].values, std::nullopt)));
  }
  sweep::write_file_atomically(dir / "pareto.csv",
                               detail::pareto_csv(spec, evaluations, front, files));
  return {"pareto.csv", fmt::format("pareto/ ({} files)", files.size())};
}

}  // namespace

TuneOutcome run_tune(const TuneOptions& options,
                     const std::function<void(const GenerationProgress&)>& on_generation) {
  const TuneSpec spec = load_tune_file(options.tune_file);
  const std::string base_text = read_text(spec.base);
  TuneOutcome outcome;
  outcome.output_dir = options.output_dir.empty()
                           ? fs::path("results") / ("tune-" + options.tune_file.stem().string())
                           : options.output_dir;
  static_cast<void>(sweep::lane_path_for(options.lanes));  // before anything is written
  const std::size_t batch = std::size_t{spec.algorithm.population} * std::max<std::size_t>(1, spec.seeds);
  outcome.jobs = static_cast<unsigned>(std::clamp<std::size_t>(
      options.jobs == 0 ? sweep::available_cpus() : options.jobs, 1, batch));

  detail::TuneManifest manifest;
  manifest.quadsim_version = QUADSIM_VERSION;
  manifest.tune_file = options.tune_file.string();
  manifest.resolved = resolved_yaml(spec);
  manifest.tune_hash = sweep::short_hash(sweep::fnv1a64(manifest.resolved));
  manifest.base_hash = sweep::short_hash(sweep::fnv1a64(base_text));
  const fs::path& dir = outcome.output_dir;
  check_folder(dir, manifest);
  std::vector<Evaluation> replay = options.resume ? stored_evaluations(dir, spec)
                                                  : std::vector<Evaluation>{};
  Evaluator evaluator(spec, base_text, {outcome.jobs, options.lanes, options.should_stop},
                      std::move(replay));
  evaluator.check_bounds();

  std::error_code error;
  fs::create_directories(dir, error);
  if (error) {
    throw io::ResultFileError(
        fmt::format("cannot create the tuning folder '{}': {}", dir.string(), error.message()));
  }
  remove_results(dir);  // a best or front in the folder always describes a finished tune
  TuneFolder folder(dir, spec, manifest);

  const Clock::time_point start = Clock::now();
  const auto generation_done = [&](unsigned generation) {
    outcome.generations_kept = generation + 1;
    outcome.evaluations = evaluator.evaluations().size();
    // Replayed generations are on disk already.
    if (!evaluator.replaying()) folder.checkpoint(evaluator.evaluations(), generation, false);
    if (on_generation) {
      on_generation(progress_of(spec, evaluator, generation,
                                std::chrono::duration<double>(Clock::now() - start).count()));
    }
  };
  try {
    UnitCube cube{&evaluator, spec.parameters.size(), spec.objectives.size()};
    const pagmo::problem problem{cube};
    evaluator.begin_generation(0);
    pagmo::population population(problem, pagmo::bfe{RunnerBatch{}}, spec.algorithm.population,
                                 spec.algorithm.seed);
    generation_done(0);
    pagmo::algorithm algorithm = make_algorithm(spec.algorithm);
    for (unsigned generation = 1; generation <= spec.algorithm.generations; ++generation) {
      evaluator.begin_generation(generation);
      population = algorithm.evolve(population);
      generation_done(generation);
    }
  } catch (const Interrupted&) {
    outcome.interrupted = true;
  }
  const std::vector<Evaluation>& evaluations = evaluator.evaluations();
  folder.write_h5(std::span(evaluations).first(outcome.evaluations));
  if (outcome.interrupted) return outcome;
  outcome.feasible = static_cast<std::size_t>(std::count_if(
      evaluations.begin(), evaluations.end(), [](const Evaluation& e) { return e.feasible(); }));

  if (spec.objectives.size() == 1) {
    if (const std::optional<std::size_t> best = best_evaluation(spec, evaluations)) {
      outcome.files = write_best(dir, spec, evaluator, evaluations[*best], options.lanes);
    }
  } else if (outcome.feasible > 0) {
    outcome.files = write_front(dir, spec, evaluator);
  }
  folder.checkpoint(evaluations, outcome.generations_kept - 1, true);
  outcome.files.insert(outcome.files.begin(),
                       {"evaluations.csv", "evaluations.h5", "manifest.yaml"});
  return outcome;
}

}  // namespace quadsim::tune
