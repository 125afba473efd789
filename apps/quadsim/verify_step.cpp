#include "verify_step.hpp"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>
#include <string_view>

#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::cli {

namespace {

double relative_change(double at_dt, double at_half_dt) {
  if (at_half_dt == at_dt) return 0.0;
  return (at_half_dt - at_dt) / std::abs(at_dt);
}

/// SPEC §13.6: ISE, IAE and FIT are judged (FIT_lumped of §13.7 is a FIT too).
bool is_judged(std::string_view metric) {
  return metric == "ISE" || metric == "IAE" || metric.starts_with("FIT");
}

std::string percent(double fraction) {
  if (std::isnan(fraction)) return "n/a";
  if (std::isinf(fraction)) return fraction > 0 ? "+inf" : "-inf";
  if (fraction == 0.0) return "0 %";
  return fmt::format("{:+.3g} %", 100.0 * fraction);
}

std::string status_name(RunStatus status) {
  switch (status) {
    case RunStatus::completed: return "completed";
    case RunStatus::diverged: return "diverged";
    case RunStatus::interrupted: return "interrupted";
  }
  return "unknown";
}

std::string format_table(const StepCheck& check) {
  std::string out = fmt::format(
      "\nStep-size check (--verify-step): dt = {:g} s against dt/2 = {:g} s, metrics only\n"
      "change = (at dt/2 - at dt) / |at dt|; * marks an ISE, IAE or FIT beyond {:g} %\n",
      check.dt, check.half_dt, 100.0 * kStepCheckTolerance);
  if (!check.comparable()) {
    out += fmt::format("not judged: at dt the run {}, at dt/2 it {}\n",
                       status_name(check.at_dt.status), status_name(check.at_half_dt.status));
  }
  out += fmt::format("{:<12} {:<8} {:<16} {:>15} {:>15} {:>11}\n", "table", "name", "metric",
                     "at dt", "at dt/2", "change");
  for (const StepChange& change : check.changes) {
    const bool beyond = check.comparable() && change.judged &&
                        std::abs(change.relative_change) > kStepCheckTolerance;
    out += fmt::format("{:<12} {:<8} {:<16} {:>15} {:>15} {:>11}{}\n", change.at_dt.table,
                       change.at_dt.name, change.at_dt.metric, io::table_number(change.at_dt.value),
                       io::table_number(change.at_half_dt), percent(change.relative_change),
                       beyond ? " *" : "");
  }
  return out;
}

std::string format_csv(const StepCheck& check) {
  std::string out = "table,name,metric,value,value_half_dt,relative_change\n";
  for (const StepChange& change : check.changes) {
    out += fmt::format("{},{},{},{},{},{}\n", change.at_dt.table, change.at_dt.name,
                       change.at_dt.metric, io::csv_number(change.at_dt.value),
                       io::csv_number(change.at_half_dt), io::csv_number(change.relative_change));
  }
  return out;
}

/// "verify_step": {"dt": .., "half_dt": .., "status_half_dt": "..", "tracking":
/// {"phi": {"ISE": {"value_half_dt": .., "relative_change": ..}, ..}, ..}, ..}
std::string format_json_member(const StepCheck& check) {
  std::string out = fmt::format(
      "  \"verify_step\": {{\n    \"dt\": {}, \"half_dt\": {}, \"status_half_dt\": \"{}\", "
      "\"tolerance\": {}",
      io::json_number(check.dt), io::json_number(check.half_dt), status_name(check.at_half_dt.status),
      io::json_number(kStepCheckTolerance));
  std::string_view table, name;
  for (const StepChange& change : check.changes) {
    const io::MetricRow& row = change.at_dt;
    if (row.table != table) {
      if (!table.empty()) out += "}\n    }";
      out += fmt::format(",\n    \"{}\": {{\n      \"{}\": {{", row.table, row.name);
      table = row.table;
      name = row.name;
    } else if (row.name != name) {
      out += fmt::format("}},\n      \"{}\": {{", row.name);
      name = row.name;
    } else {
      out += ", ";
    }
    out += fmt::format("\"{}\": {{\"value_half_dt\": {}, \"relative_change\": {}}}", row.metric,
                       io::json_number(change.at_half_dt), io::json_number(change.relative_change));
  }
  if (!table.empty()) out += "}\n    }";
  out += "\n  }";
  return out;
}

}  // namespace

bool StepCheck::comparable() const {
  return at_dt.status == RunStatus::completed && at_half_dt.status == RunStatus::completed;
}

std::vector<StepChange> StepCheck::beyond_tolerance() const {
  std::vector<StepChange> beyond;
  if (!comparable()) return beyond;
  for (const StepChange& change : changes) {
    if (change.judged && std::abs(change.relative_change) > kStepCheckTolerance) {
      beyond.push_back(change);
    }
  }
  return beyond;
}

Scenario half_step_scenario(const Scenario& scenario, const std::string& source) {
  // A spectrum keeps its realisation at dt/2 (it depends on the seed and its key
  // only); sensor noise is drawn per step, so at dt/2 it is another sequence.
  const double half_dt = 0.5 * scenario.simulation.dt;
  const io::Override half_step{"simulation.dt", io::csv_number(half_dt)};
  try {
    return io::load_scenario_string(io::to_yaml(scenario), "the resolved scenario",
                                    {&half_step, 1});
  } catch (const io::ScenarioError& error) {
    throw io::ScenarioError(fmt::format(
        "{}: --verify-step needs the scenario at dt/2 = {:g} s, which is refused: {}", source,
        half_dt, error.what()));
  }
}

StepCheck check_step(const Scenario& half_step, const RunResult& at_dt, bool (*should_stop)()) {
  StepCheck check;
  check.half_dt = half_step.simulation.dt;
  check.dt = 2.0 * check.half_dt;  // exact in binary
  check.at_dt = at_dt;
  RunOptions options;
  options.record = false;
  options.should_stop = should_stop;
  check.at_half_dt = simulate(half_step, options, nullptr);

  const std::vector<io::MetricRow> rows_dt = io::metric_rows(at_dt.metrics);
  const std::vector<io::MetricRow> rows_half = io::metric_rows(check.at_half_dt.metrics);
  for (std::size_t i = 0; i < rows_dt.size(); ++i) {
    const double half_value = rows_half.at(i).value;
    check.changes.push_back({rows_dt[i], half_value, relative_change(rows_dt[i].value, half_value),
                             is_judged(rows_dt[i].metric)});
  }
  return check;
}

std::string format_step_check(const StepCheck& check, io::TableFormat format) {
  switch (format) {
    case io::TableFormat::table:
      return format_table(check);
    case io::TableFormat::csv:
      return format_csv(check);
    case io::TableFormat::json: {
      // The run's own object, with one more member before its closing brace.
      std::string out = io::format_metrics(check.at_dt.metrics, io::TableFormat::json);
      const std::size_t close = out.rfind("\n}");
      if (close == std::string::npos) throw std::logic_error("format_metrics: JSON without '}'");
      out.replace(close, std::string::npos, ",\n" + format_json_member(check) + "\n}\n");
      return out;
    }
  }
  return {};
}

std::vector<std::string> step_check_warnings(const StepCheck& check) {
  std::vector<std::string> warnings;
  const RunStatus at_dt = check.at_dt.status, at_half = check.at_half_dt.status;
  if (at_dt == RunStatus::completed && at_half == RunStatus::diverged) {
    warnings.push_back(fmt::format(
        "--verify-step: at dt/2 = {:g} s the run {}; the metrics compared cover different "
        "spans and are not judged (the exit code is the dt run's)",
        check.half_dt, check.at_half_dt.status_detail));
  } else if (at_dt == RunStatus::diverged && at_half == RunStatus::completed) {
    warnings.push_back(fmt::format(
        "--verify-step: at dt/2 = {:g} s the run completes, so the divergence at dt = {:g} s "
        "may be the step's; the metrics compared cover different spans and are not judged",
        check.half_dt, check.dt));
  } else if (at_dt == RunStatus::diverged) {
    warnings.push_back(fmt::format("--verify-step: at dt/2 = {:g} s the run diverges too: {}",
                                   check.half_dt, check.at_half_dt.status_detail));
  }
  for (const StepChange& change : check.beyond_tolerance()) {
    warnings.push_back(fmt::format(
        "--verify-step: {} {} {} moves by {} from dt = {:g} s to dt/2 ({:.6g} -> {:.6g}), more "
        "than {:g} %: the step does not resolve it",
        change.at_dt.table, change.at_dt.name, change.at_dt.metric,
        percent(change.relative_change), check.dt, change.at_dt.value, change.at_half_dt,
        100.0 * kStepCheckTolerance));
  }
  return warnings;
}

}  // namespace quadsim::cli
