// `quadsim tune` (SPEC §14): a search of a tuning file's parameters with one of
// pagmo2's algorithms, every candidate an ordinary run per seed through the
// sweep runner (sweep::run_scenarios), and the output folder of §14.3.
//
// The search runs on the unit cube (Parameter::value maps it). Each candidate's
// seeds run together; for the algorithms that evaluate a generation as a batch
// (pagmo's batch fitness evaluation: nsga2, pso_gen), and for every initial
// population, the whole generation goes to the runner at once, so `-j` spreads
// it over the CPUs and its runs of one structure share batches (`--lanes`).
// Results depend neither on `-j` nor on the lanes: every run is a deterministic
// function of its scenario, pagmo's algorithms run on one thread from their
// seed, and evaluations are recorded in the order the algorithm asks for them.
//
// Interruption and --resume: after each generation the evaluations so far are
// written; --resume runs the seeded algorithm again from the start and answers
// its requests from the stored rows (checking that each asks for the stored
// candidate) until they run out, so it ends with the table an uninterrupted run
// writes.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "quadsim/tune/tune_file.hpp"

namespace quadsim::tune {

/// One evaluated candidate, a row of evaluations.csv.
struct Evaluation {
  unsigned generation = 0;  // 0: the initial population
  std::size_t index = 0;    // within its generation
  std::vector<std::string> values;  // per parameter, 17 significant digits
  std::size_t diverged_seeds = 0;
  std::vector<double> metrics;  // TuneSpec::recorded_metrics(), aggregated over seeds
  std::size_t failed_constraints = 0;
  std::size_t rank = 0;  // among the evaluations up to it (1: best so far)

  [[nodiscard]] bool feasible() const { return diverged_seeds == 0 && failed_constraints == 0; }
};

/// The number of constraints of `spec` that `metrics` (recorded_metrics order)
/// fails; a NaN fails.
std::size_t failed_constraints(const TuneSpec& spec, const std::vector<double>& metrics);

/// SPEC §14.2 for one objective: feasible before infeasible; infeasible ones by
/// failed seeds plus failed constraints; then by the objective in the tuning
/// file's direction, NaN last. Strict: false for equals.
bool ranks_before(const TuneSpec& spec, const Evaluation& a, const Evaluation& b);

/// Two objectives, both feasible: a is no worse in both and better in one.
bool dominates(const Evaluation& a, const Evaluation& b);

/// What pagmo minimises for `evaluation`: one value per objective, in the order
/// of ranks_before (and, for two objectives, every feasible point dominating
/// every infeasible one). The algorithms used compare fitness values only by
/// their order (CMA-ES and xNES rank their samples, SADE, PSO and NSGA-II
/// compare), so an order-preserving map into (-1, 1) for feasible candidates
/// and [4, ...) for infeasible ones changes none of their steps but ranks
/// infeasible candidates after every feasible one.
std::vector<double> fitness(const TuneSpec& spec, const Evaluation& evaluation);

/// The rank of evaluations[i] after its run: 1 + the number of evaluations
/// before it that rank before it or equal it (one objective), or that rank
/// before it by feasibility and failures or dominate it (two objectives).
std::size_t rank_after_run(const TuneSpec& spec, const std::vector<Evaluation>& evaluations,
                           std::size_t i);

/// Index of the best feasible evaluation (one objective), if any.
std::optional<std::size_t> best_evaluation(const TuneSpec& spec,
                                           const std::vector<Evaluation>& evaluations);

/// The feasible evaluations no other feasible one dominates, each set of
/// values once (its first evaluation), sorted by the first objective, then
/// the second.
std::vector<std::size_t> pareto_front(const std::vector<Evaluation>& evaluations);

struct TuneOptions {
  std::filesystem::path tune_file;
  std::filesystem::path output_dir;  // empty: results/tune-<tuning file stem>
  unsigned jobs = 0;                 // 0: the CPUs available
  unsigned lanes = 0;                // runs per batch (sweep::ScenarioRunOptions::lanes)
  bool resume = false;
  bool (*should_stop)() = nullptr;   // SIGINT; may be null
};

/// After each generation.
struct GenerationProgress {
  unsigned generation = 0;  // 0: the initial population
  unsigned generations = 0;
  std::size_t evaluations = 0;
  std::size_t evaluations_total = 0;
  std::size_t feasible = 0;
  std::size_t replayed = 0;  // answered from the stored table (--resume)
  std::string objective;       // the first objective's metric
  std::optional<double> best;  // one objective: the best feasible value so far
  std::size_t front = 0;       // two objectives: points on the front so far
  double evaluations_per_s = 0.0;  // of the evaluations run, not replayed
  double eta_s = 0.0;
};

struct TuneOutcome {
  std::filesystem::path output_dir;
  unsigned jobs = 1;
  bool interrupted = false;
  std::size_t evaluations = 0;  // of the generations kept
  std::size_t feasible = 0;
  unsigned generations_kept = 0;   // completed, the initial population counted
  std::vector<std::string> files;  // written into output_dir
};

/// Runs the tune. Throws io::ScenarioError for a bad tuning file or a folder
/// that holds another tune (nothing written then), io::ResultFileError when the
/// folder cannot be written.
TuneOutcome run_tune(const TuneOptions& options,
                     const std::function<void(const GenerationProgress&)>& on_generation);

}  // namespace quadsim::tune
