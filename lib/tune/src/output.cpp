// evaluations.csv/.h5, pareto.csv and manifest.yaml of a tuning folder (SPEC §14.3).
#include "output.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <limits>
#include <system_error>

#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/sweep/manifest_header.hpp"
#include "quadsim/sweep/summary.hpp"

namespace quadsim::tune::detail {
namespace {

constexpr sweep::ManifestKind kTuneManifest{"quadsim-tune-manifest", 1, "tune"};

std::vector<std::string> split(std::string_view text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  for (;;) {
    const std::size_t end = text.find(separator, start);
    parts.emplace_back(text.substr(start, end - start));
    if (end == std::string_view::npos) return parts;
    start = end + 1;
  }
}

template <class Number>
bool parse_number(const std::string& text, Number& value) {
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return !text.empty() && error == std::errc{} && end == text.data() + text.size();
}

/// A metric cell: csv_number's text, "nan" included.
bool parse_metric(const std::string& text, double& value) {
  if (text == "nan") {
    value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  return parse_number(text, value);
}

}  // namespace

std::vector<std::string> evaluation_columns(const TuneSpec& spec) {
  std::vector<std::string> columns = {"generation", "index"};
  for (const Parameter& parameter : spec.parameters) columns.push_back(parameter.key);
  columns.emplace_back("status");
  columns.emplace_back("diverged_seeds");
  for (const std::string& metric : spec.recorded_metrics()) columns.push_back(metric);
  columns.emplace_back("rank");
  return columns;
}

std::string evaluations_csv(const TuneSpec& spec, const std::vector<Evaluation>& evaluations) {
  std::string out = sweep::csv_record(evaluation_columns(spec));
  for (const Evaluation& evaluation : evaluations) {
    std::vector<std::string> cells = {fmt::format("{}", evaluation.generation),
                                      fmt::format("{}", evaluation.index)};
    cells.insert(cells.end(), evaluation.values.begin(), evaluation.values.end());
    cells.emplace_back(evaluation.feasible() ? kFeasible : kInfeasible);
    cells.push_back(fmt::format("{}", evaluation.diverged_seeds));
    for (const double metric : evaluation.metrics) cells.push_back(io::csv_number(metric));
    cells.push_back(fmt::format("{}", evaluation.rank));
    out += sweep::csv_record(cells);
  }
  return out;
}

void write_evaluations_h5(const std::filesystem::path& path, const TuneSpec& spec,
                          std::span<const Evaluation> evaluations) {
  const std::vector<std::string> names = evaluation_columns(spec);
  std::vector<std::int64_t> generation, index, diverged, rank;
  std::vector<std::string> status;
  std::vector<std::vector<double>> values(spec.parameters.size());
  std::vector<std::vector<double>> metrics(spec.recorded_metrics().size());
  for (const Evaluation& evaluation : evaluations) {
    generation.push_back(evaluation.generation);
    index.push_back(static_cast<std::int64_t>(evaluation.index));
    for (std::size_t p = 0; p < values.size(); ++p) {
      double value = 0.0;
      parse_number(evaluation.values[p], value);
      values[p].push_back(value);
    }
    status.emplace_back(evaluation.feasible() ? kFeasible : kInfeasible);
    diverged.push_back(static_cast<std::int64_t>(evaluation.diverged_seeds));
    for (std::size_t m = 0; m < metrics.size(); ++m) metrics[m].push_back(evaluation.metrics[m]);
    rank.push_back(static_cast<std::int64_t>(evaluation.rank));
  }
  std::vector<sweep::TableColumn> columns = {{names[0], std::move(generation)},
                                             {names[1], std::move(index)}};
  for (std::size_t p = 0; p < values.size(); ++p) {
    columns.push_back({names[2 + p], std::move(values[p])});
  }
  columns.push_back({"status", std::move(status)});
  columns.push_back({"diverged_seeds", std::move(diverged)});
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    columns.push_back({spec.recorded_metrics()[m], std::move(metrics[m])});
  }
  columns.push_back({"rank", std::move(rank)});
  sweep::write_table_h5(path, "quadsim-tune-evaluations", "evaluations", columns);
}

std::vector<Evaluation> parse_evaluations_csv(std::string_view text, std::string_view source_name,
                                              const TuneSpec& spec) {
  const std::vector<std::string> columns = evaluation_columns(spec);
  const std::string header = sweep::csv_record(columns);
  if (!text.starts_with(header)) {
    throw io::ResultFileError(fmt::format(
        "{}:1: the header is not that of this tune's evaluations ({} columns: {})", source_name,
        columns.size(), fmt::join(columns, ",")));
  }
  std::vector<Evaluation> evaluations;
  const std::vector<std::string> lines = split(text.substr(header.size()), '\n');
  const std::size_t parameters = spec.parameters.size();
  const std::size_t metrics = spec.recorded_metrics().size();
  for (std::size_t l = 0; l < lines.size(); ++l) {
    if (lines[l].empty() && l + 1 == lines.size()) break;
    const auto refuse = [&](std::string_view why) {
      throw io::ResultFileError(fmt::format("{}:{}: {}", source_name, l + 2, why));
    };
    const std::vector<std::string> cells = split(lines[l], ',');
    if (cells.size() != columns.size()) {
      refuse(fmt::format("{} cells, expected {}", cells.size(), columns.size()));
    }
    Evaluation evaluation;
    std::size_t c = 0;
    if (!parse_number(cells[c++], evaluation.generation) ||
        !parse_number(cells[c++], evaluation.index)) {
      refuse("generation and index must be whole numbers");
    }
    for (std::size_t p = 0; p < parameters; ++p) evaluation.values.push_back(cells[c++]);
    const std::string& status = cells[c++];
    if (status != kFeasible && status != kInfeasible) refuse(fmt::format("status '{}'", status));
    if (!parse_number(cells[c++], evaluation.diverged_seeds)) refuse("diverged_seeds");
    for (std::size_t m = 0; m < metrics; ++m) {
      double value = 0.0;
      if (!parse_metric(cells[c], value)) {
        refuse(fmt::format("{} = '{}' is not a number", columns[c], cells[c]));
      }
      evaluation.metrics.push_back(value);
      ++c;
    }
    evaluations.push_back(std::move(evaluation));
  }
  return evaluations;
}

std::string pareto_csv(const TuneSpec& spec, const std::vector<Evaluation>& evaluations,
                       const std::vector<std::size_t>& front,
                       const std::vector<std::string>& files) {
  std::vector<std::string> columns = {"point", "file", "generation", "index"};
  for (const Parameter& parameter : spec.parameters) columns.push_back(parameter.key);
  for (const std::string& metric : spec.recorded_metrics()) columns.push_back(metric);
  std::string out = sweep::csv_record(columns);
  for (std::size_t point = 0; point < front.size(); ++point) {
    const Evaluation& evaluation = evaluations[front[point]];
    std::vector<std::string> cells = {fmt::format("{}", point), files[point],
                                      fmt::format("{}", evaluation.generation),
                                      fmt::format("{}", evaluation.index)};
    cells.insert(cells.end(), evaluation.values.begin(), evaluation.values.end());
    for (const double metric : evaluation.metrics) cells.push_back(io::csv_number(metric));
    out += sweep::csv_record(cells);
  }
  return out;
}

std::string manifest_yaml(const TuneManifest& manifest) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  sweep::emit_manifest_header(out, kTuneManifest, manifest.quadsim_version);
  out << YAML::Key << "tune_file" << YAML::Value << manifest.tune_file;
  out << YAML::Key << "tune_hash" << YAML::Value << manifest.tune_hash;
  out << YAML::Key << "base_hash" << YAML::Value << manifest.base_hash;
  out << YAML::Key << "evaluations" << YAML::Value << manifest.evaluations;
  out << YAML::Key << "last_generation" << YAML::Value << manifest.last_generation;
  out << YAML::Key << "complete" << YAML::Value << manifest.complete;
  out << YAML::EndMap;
  // The resolved file indented under `tune:` as it is, not parsed and emitted
  // again: the manifest is written after every generation.
  std::string text = std::string(out.c_str()) + "\ntune:\n";
  for (const std::string& line : split(manifest.resolved, '\n')) {
    if (!line.empty()) text += "  " + line + "\n";
  }
  return text;
}

TuneManifest read_manifest(const std::filesystem::path& path) {
  const std::string name = path.string();
  try {
    const YAML::Node root = YAML::LoadFile(name);
    TuneManifest manifest;
    manifest.quadsim_version = sweep::read_manifest_header(root, name, kTuneManifest);
    manifest.tune_file = root["tune_file"].as<std::string>();
    manifest.tune_hash = root["tune_hash"].as<std::string>();
    manifest.base_hash = root["base_hash"].as<std::string>();
    manifest.evaluations = root["evaluations"].as<std::size_t>();
    manifest.last_generation = root["last_generation"].as<unsigned>();
    manifest.complete = root["complete"].as<bool>();
    return manifest;
  } catch (const YAML::Exception& error) {
    throw io::ResultFileError(
        fmt::format("{}: not a readable tune manifest: {}", name, error.what()));
  }
}

}  // namespace quadsim::tune::detail
