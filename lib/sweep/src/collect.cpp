// `quadsim collect`: merging shard folders, or tabulating result files.
#include "quadsim/sweep/collect.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <bit>
#include <fstream>
#include <functional>
#include <iterator>
#include <map>
#include <optional>
#include <system_error>

#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/manifest.hpp"
#include "quadsim/sweep/plan.hpp"
#include "yaml_text.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::ResultFileError(fmt::format("{}: cannot read", path.string()));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool same_row(const SummaryRow& a, const SummaryRow& b) {
  return a.hash == b.hash && a.status == b.status && a.values == b.values &&
         std::equal(a.metrics.begin(), a.metrics.end(), b.metrics.begin(), b.metrics.end(),
                    [](double x, double y) {
                      return std::bit_cast<std::uint64_t>(x) == std::bit_cast<std::uint64_t>(y);
                    });
}

Collection collect_sweep_folders(const std::vector<fs::path>& folders) {
  Collection collection;
  std::optional<Manifest> first;
  fs::path first_folder;
  std::map<std::size_t, std::pair<SummaryRow, fs::path>> rows;  // run -> row, its file
  for (const fs::path& folder : folders) {
    const Manifest manifest = read_manifest(folder / "manifest.yaml");
    if (!first) {
      first = manifest;
      first_folder = folder;
    } else if (manifest.plan != first->plan || manifest.runs_total != first->runs_total ||
               manifest.parameters != first->parameters) {
      throw io::ScenarioError(
          fmt::format("{} holds another sweep than {} (plan {} of {} runs, not plan {} of {} runs)",
                      folder.string(), first_folder.string(), manifest.plan, manifest.runs_total,
                      first->plan, first->runs_total));
    }
    const fs::path summary = folder / "summary.csv";
    std::error_code error;
    if (!fs::exists(summary, error)) {
      collection.notes.push_back(fmt::format(
          "{}: no summary.csv (shard {} was interrupted or is still running; `quadsim sweep "
          "{} --shard {} -o {} --resume` finishes it)",
          folder.string(), manifest.shard.text(), manifest.sweep_file, manifest.shard.text(),
          folder.string()));
      continue;
    }
    for (SummaryRow& row :
         parse_summary_csv(read_text(summary), summary.string(), manifest.parameters).rows) {
      if (row.run >= manifest.runs_total) {
        throw io::ResultFileError(fmt::format("{}: run {} is beyond the sweep's {} runs",
                                              summary.string(), row.run, manifest.runs_total));
      }
      const auto [it, inserted] = rows.try_emplace(row.run, row, summary);
      if (inserted || same_row(it->second.first, row) || row.status == kStatusError) continue;
      if (it->second.first.status != kStatusError) {
        throw io::ScenarioError(fmt::format("run {} differs between {} and {}", row.run,
                                            it->second.second.string(), summary.string()));
      }
      it->second = {std::move(row), summary};
    }
  }
  collection.runs_total = first->runs_total;
  collection.table.parameters = first->parameters;
  for (std::size_t run = 0; run < collection.runs_total; ++run) {
    const auto it = rows.find(run);
    if (it == rows.end()) {
      collection.missing.push_back(run);
      continue;
    }
    if (it->second.first.status == kStatusError) collection.failed.push_back(run);
    collection.table.rows.push_back(std::move(it->second.first));
  }
  return collection;
}

/// Leaves of a scenario document as (dotted key, flow text), in document order;
/// a list of scalars (a per-channel list) is one leaf.
void flatten(const YAML::Node& node, const std::string& path,
             std::vector<std::pair<std::string, std::string>>& leaves) {
  const auto child = [&](const std::string& segment) {
    return path.empty() ? segment : fmt::format("{}.{}", path, segment);
  };
  if (node.IsMap()) {
    for (const auto& entry : node) flatten(entry.second, child(entry.first.Scalar()), leaves);
    return;
  }
  if (node.IsSequence() && std::any_of(node.begin(), node.end(),
                                       [](const YAML::Node& item) { return !item.IsScalar(); })) {
    for (std::size_t i = 0; i < node.size(); ++i)
      flatten(node[i], child(std::to_string(i)), leaves);
    return;
  }
  leaves.emplace_back(path, detail::flow_text(node));
}

/// The keys whose values differ between the files, each with its values.
std::vector<std::pair<std::string, std::vector<std::string>>> varying_keys(
    const std::vector<std::vector<std::pair<std::string, std::string>>>& documents) {
  std::vector<std::string> keys;
  std::map<std::string, std::vector<std::string>> values;
  for (std::size_t d = 0; d < documents.size(); ++d) {
    for (const auto& [key, text] : documents[d]) {
      if (key.starts_with("output.")) continue;  // where a run was written, not what it did
      auto [it, inserted] = values.try_emplace(key, documents.size());
      if (inserted) keys.push_back(key);
      it->second[d] = text;
    }
  }
  std::vector<std::pair<std::string, std::vector<std::string>>> varying;
  for (const std::string& key : keys) {
    const std::vector<std::string>& column = values[key];
    if (std::adjacent_find(column.begin(), column.end(), std::not_equal_to<>()) != column.end()) {
      varying.emplace_back(key, column);
    }
  }
  // disturbance.<channel>.<rest> equal on all six channels in every file was
  // written as disturbance.all.<rest> (SPEC §10): show it so.
  const std::string first_channel = fmt::format("disturbance.{}.", kChannelNames[0]);
  for (std::size_t i = 0; i < varying.size(); ++i) {
    if (!varying[i].first.starts_with(first_channel)) continue;
    const std::string rest = varying[i].first.substr(first_channel.size());
    std::vector<std::size_t> others;
    for (std::size_t c = 1; c < kChannels; ++c) {
      const std::string key = fmt::format("disturbance.{}.{}", kChannelNames[c], rest);
      const auto found = std::find_if(varying.begin(), varying.end(),
                                      [&](const auto& entry) { return entry.first == key; });
      if (found == varying.end() || found->second != varying[i].second) break;
      others.push_back(static_cast<std::size_t>(found - varying.begin()));
    }
    if (others.size() + 1 != kChannels) continue;
    varying[i].first = fmt::format("disturbance.all.{}", rest);
    std::sort(others.rbegin(), others.rend());
    for (const std::size_t other : others) {
      varying.erase(varying.begin() + static_cast<std::ptrdiff_t>(other));
    }
  }
  return varying;
}

Collection collect_result_files(const std::vector<fs::path>& places) {
  std::vector<fs::path> files;
  for (const fs::path& place : places) {
    if (!fs::is_directory(place)) {
      files.push_back(place);
      continue;
    }
    std::vector<fs::path> inside;
    for (const fs::directory_entry& entry : fs::directory_iterator(place)) {
      const std::string name = entry.path().filename().string();
      // Dot files are the temporary files of writes in progress.
      if (entry.is_regular_file() && entry.path().extension() == ".h5" && !name.starts_with(".")) {
        inside.push_back(entry.path());
      }
    }
    if (inside.empty()) {
      throw io::ResultFileError(fmt::format(
          "{}: neither a sweep folder (no manifest.yaml) nor a folder of result files (no *.h5)",
          place.string()));
    }
    std::sort(inside.begin(), inside.end());
    files.insert(files.end(), inside.begin(), inside.end());
  }

  Collection collection;
  std::vector<std::vector<std::pair<std::string, std::string>>> documents;
  for (std::size_t run = 0; run < files.size(); ++run) {
    io::StoredResult stored;
    try {
      stored = io::read_result(files[run]);
    } catch (const io::ResultFileError& error) {
      // Corrupt, truncated or foreign: no numbers from it.
      collection.missing.push_back(run);
      collection.notes.push_back(fmt::format("run {} is missing: {}", run, error.what()));
      continue;
    }
    Scenario scenario;
    try {
      scenario = io::load_scenario_string(stored.scenario_yaml, files[run].string());
    } catch (const io::ScenarioError& error) {
      throw io::ResultFileError(fmt::format("{}: its stored scenario does not load: {}",
                                            files[run].string(), error.what()));
    }
    const std::string status = stored.status == kStatusCompleted || stored.status == kStatusDiverged
                                   ? stored.status
                                   : std::string(kStatusError);
    collection.table.rows.push_back(
        {run, short_hash(scenario_hash(scenario)), status, {}, metric_values(stored.metrics)});
    if (status == kStatusError) collection.failed.push_back(run);
    flatten(YAML::Load(stored.scenario_yaml), "", documents.emplace_back());
  }
  for (const auto& [key, column] : varying_keys(documents)) {
    collection.table.parameters.push_back(key);
    for (std::size_t row = 0; row < collection.table.rows.size(); ++row) {
      collection.table.rows[row].values.push_back(column[row]);
    }
  }
  collection.runs_total = files.size();
  return collection;
}

}  // namespace

Collection collect(const std::vector<fs::path>& places) {
  if (places.empty()) throw io::ScenarioError("collect: name at least one folder");
  std::size_t sweep_folders = 0;
  for (const fs::path& place : places) {
    std::error_code error;
    if (!fs::exists(place, error)) {
      throw io::ResultFileError(fmt::format("{}: no such file or folder", place.string()));
    }
    if (fs::is_directory(place, error) && fs::exists(place / "manifest.yaml", error)) {
      ++sweep_folders;
    }
  }
  if (sweep_folders == places.size()) return collect_sweep_folders(places);
  if (sweep_folders == 0) return collect_result_files(places);
  throw io::ScenarioError(
      "collect: give either sweep folders (with manifest.yaml) or result files and their "
      "folders, not both");
}

std::string describe_runs(const std::vector<std::size_t>& runs) {
  std::vector<std::string> ranges;
  for (std::size_t i = 0; i < runs.size();) {
    std::size_t j = i;
    while (j + 1 < runs.size() && runs[j + 1] == runs[j] + 1) ++j;
    ranges.push_back(i == j ? fmt::format("{}", runs[i]) : fmt::format("{}-{}", runs[i], runs[j]));
    i = j + 1;
  }
  return fmt::format("{}", fmt::join(ranges, ", "));
}

}  // namespace quadsim::sweep
