// Feasibility and ranking (SPEC §14.2), and what pagmo minimises.
#include <algorithm>
#include <cmath>
#include <numeric>
#include <tuple>

#include "quadsim/tune/tune.hpp"

namespace quadsim::tune {
namespace {

std::size_t failures(const Evaluation& evaluation) {
  return evaluation.diverged_seeds + evaluation.failed_constraints;
}

/// The objective as pagmo minimises it: negated for maximize.
double directed(const TuneSpec& spec, double value) {
  return spec.direction == Direction::maximize ? -value : value;
}

/// Order-preserving map of the real line onto (-1, 1): x / (1 + |x|).
double squashed(double x) { return x / (1.0 + std::abs(x)); }

}  // namespace

std::size_t failed_constraints(const TuneSpec& spec, const std::vector<double>& metrics) {
  const std::vector<std::string> recorded = spec.recorded_metrics();
  std::size_t failed = 0;
  for (const Constraint& constraint : spec.constraints) {
    const auto column = static_cast<std::size_t>(
        std::find(recorded.begin(), recorded.end(), constraint.metric) - recorded.begin());
    const double value = metrics.at(column);
    failed += std::isnan(value) || !constraint.holds(value) ? 1 : 0;
  }
  return failed;
}

bool ranks_before(const TuneSpec& spec, const Evaluation& a, const Evaluation& b) {
  if (a.feasible() != b.feasible()) return a.feasible();
  if (failures(a) != failures(b)) return failures(a) < failures(b);
  const double x = a.metrics.front();
  const double y = b.metrics.front();
  if (std::isnan(x) || std::isnan(y)) return !std::isnan(x) && std::isnan(y);
  return directed(spec, x) < directed(spec, y);
}

bool dominates(const Evaluation& a, const Evaluation& b) {
  const double a0 = a.metrics[0], a1 = a.metrics[1], b0 = b.metrics[0], b1 = b.metrics[1];
  return a0 <= b0 && a1 <= b1 && (a0 < b0 || a1 < b1);
}

std::vector<double> fitness(const TuneSpec& spec, const Evaluation& evaluation) {
  std::vector<double> values;
  for (std::size_t i = 0; i < spec.objectives.size(); ++i) {
    const double objective = evaluation.metrics[i];
    const bool known = !std::isnan(objective);
    if (evaluation.feasible()) {
      // A feasible NaN objective ranks after every feasible number, before
      // every infeasible candidate.
      values.push_back(known ? squashed(directed(spec, objective)) : 1.0);
    } else {
      // [2 + 2k, 3 + 2k] for k failures: fewer failures first, then the objective.
      const double k = static_cast<double>(failures(evaluation));
      values.push_back(2.0 + 2.0 * k +
                       (known ? 0.5 * (squashed(directed(spec, objective)) + 1.0) : 1.0));
    }
  }
  return values;
}

std::size_t rank_after_run(const TuneSpec& spec, const std::vector<Evaluation>& evaluations,
                           std::size_t i) {
  const Evaluation& candidate = evaluations[i];
  std::size_t ahead = 0;
  for (std::size_t j = 0; j < i; ++j) {
    const Evaluation& other = evaluations[j];
    if (spec.objectives.size() == 1) {
      ahead += ranks_before(spec, candidate, other) ? 0 : 1;
    } else if (other.feasible() != candidate.feasible()) {
      ahead += other.feasible() ? 1 : 0;
    } else if (!other.feasible()) {
      ahead += failures(other) < failures(candidate) ? 1 : 0;
    } else {
      ahead += dominates(other, candidate) ? 1 : 0;
    }
  }
  return ahead + 1;
}

std::optional<std::size_t> best_evaluation(const TuneSpec& spec,
                                           const std::vector<Evaluation>& evaluations) {
  std::optional<std::size_t> best;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    if (!evaluations[i].feasible()) continue;
    if (!best || ranks_before(spec, evaluations[i], evaluations[*best])) best = i;
  }
  return best;
}

std::vector<std::size_t> pareto_front(const std::vector<Evaluation>& evaluations) {
  std::vector<std::size_t> front;
  for (std::size_t i = 0; i < evaluations.size(); ++i) {
    const Evaluation& candidate = evaluations[i];
    if (!candidate.feasible() || std::isnan(candidate.metrics[0]) ||
        std::isnan(candidate.metrics[1])) {
      continue;
    }
    bool kept = true;
    for (std::size_t j = 0; j < evaluations.size() && kept; ++j) {
      const Evaluation& other = evaluations[j];
      if (!other.feasible()) continue;
      if (dominates(other, candidate)) kept = false;
      if (j < i && other.values == candidate.values) kept = false;  // the same point again
    }
    if (kept) front.push_back(i);
  }
  std::stable_sort(front.begin(), front.end(), [&](std::size_t a, std::size_t b) {
    return std::tie(evaluations[a].metrics[0], evaluations[a].metrics[1]) <
           std::tie(evaluations[b].metrics[0], evaluations[b].metrics[1]);
  });
  return front;
}

}  // namespace quadsim::tune
