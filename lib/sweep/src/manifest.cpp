// DIR/manifest.yaml written and read back.
#include "quadsim/sweep/manifest.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <fstream>
#include <iterator>
#include <map>
#include <optional>
#include <string_view>
#include <utility>

#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/manifest_header.hpp"

namespace quadsim::sweep {
namespace {

constexpr ManifestKind kSweepManifest{"quadsim-sweep-manifest", kManifestFormatVersion, "sweep"};

/// A value's YAML text as a node of the manifest (a number stays a number).
void emit_value(YAML::Emitter& out, const std::string& text) {
  if (io::is_plain_number(text)) {
    out << text;  // what the node would be
    return;
  }
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception&) {
    out << text;
    return;
  }
  if (node.IsScalar()) {
    out << node.Scalar();
  } else {
    out << YAML::Flow << node;
  }
}

/// Whether the emitter writes `text` as it is, a plain scalar of a flow map:
/// letters, digits and "._/-" after a letter or digit, and no null word
/// ("null" is quoted; "true" or "0x1f" are left as they are); a longer text
/// than any key or file name of a manifest goes through the emitter.
bool plain_as_is(std::string_view text) {
  constexpr std::size_t kLongest = 256;
  constexpr std::string_view kPlain =
      "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ._/-";
  constexpr std::string_view kFirst = kPlain.substr(0, 62);  // letters and digits
  return !text.empty() && text.size() <= kLongest && kFirst.find(text.front()) != text.npos &&
         text.find_first_not_of(kPlain) == text.npos && text != "null" && text != "Null" &&
         text != "NULL";
}

/// "key: value" as the emitter writes the pair inside a flow map, `emit`
/// writing the value.
template <class Emit>
std::string flow_pair(const std::string& key, Emit&& emit) {
  YAML::Emitter out;
  out << YAML::Flow << YAML::BeginMap << YAML::Key << key << YAML::Value;
  emit(out);
  out << YAML::EndMap;
  const std::string_view text = out.c_str();  // "{key: value}"
  return std::string(text.substr(1, text.size() - 2));
}

/// flow_pair of a string value, without the emitter when both are plain_as_is.
std::string string_pair(const std::string& key, const std::string& value) {
  if (plain_as_is(key) && plain_as_is(value)) return key + ": " + value;
  return flow_pair(key, [&](YAML::Emitter& out) { out << value; });
}

}  // namespace

std::string manifest_yaml(const Manifest& manifest) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  emit_manifest_header(out, kSweepManifest, manifest.quadsim_version);
  out << YAML::Key << "sweep_file" << YAML::Value << manifest.sweep_file;
  out << YAML::Key << "sweep_file_hash" << YAML::Value << manifest.sweep_file_hash;
  out << YAML::Key << "base" << YAML::Value << manifest.base;
  out << YAML::Key << "plan" << YAML::Value << manifest.plan;
  out << YAML::Key << "runs_total" << YAML::Value << manifest.runs_total;
  out << YAML::Key << "shard" << YAML::Value << manifest.shard.text();
  out << YAML::Key << "metrics_only" << YAML::Value << manifest.metrics_only;
  out << YAML::Key << "parameters" << YAML::Value << YAML::Flow << manifest.parameters;
  out << YAML::Key << "random" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key
      << "samples" << YAML::Value << manifest.random_samples << YAML::Key << "seed" << YAML::Value
      << manifest.random_seed << YAML::EndMap;
  out << YAML::EndMap;
  std::string text = std::string(out.c_str()) + "\n";
  if (manifest.runs.empty()) return text + "runs:\n  []\n";
  // A line a run, as the emitter writes a block list of flow maps: 0.30 M
  // instructions a run when the emitter wrote them, most of them its checks of
  // each string against the rules of plain scalars, which string_pair skips
  // for the plain strings a manifest mostly holds.
  text += "runs:\n";
  std::map<std::pair<std::size_t, std::string>, std::string> value_pairs;  // a grid repeats them
  for (const ManifestRun& run : manifest.runs) {
    text += fmt::format("  - {{run: {}, ", run.run);
    text += string_pair("hash", run.hash) + ", " + string_pair("file", run.file) + ", values: {";
    for (std::size_t i = 0; i < run.values.size(); ++i) {
      if (i > 0) text += ", ";
      const std::string& key = manifest.parameters.at(i);
      const std::string& value = run.values[i];
      if (io::is_plain_number(value)) {  // emit_value writes it as it is
        text += string_pair(key, value);
        continue;
      }
      const auto [entry, added] = value_pairs.try_emplace({i, value});
      if (added) entry->second = flow_pair(key, [&](YAML::Emitter& pair) { emit_value(pair, value); });
      text += entry->second;
    }
    text += '}';
    if (run.sample) text += fmt::format(", sample: {}, seed: {}", *run.sample, run.seed);
    text += "}\n";
  }
  return text;
}

namespace {

/// The manifest in `root`. Throws io::ResultFileError for another format or a
/// newer version, YAML::Exception where a key is missing or of the wrong type,
/// io::ScenarioError for a bad shard.
Manifest manifest_of(const YAML::Node& root, const std::string& name) {
  Manifest manifest;
  manifest.quadsim_version = read_manifest_header(root, name, kSweepManifest);
  manifest.sweep_file = root["sweep_file"].as<std::string>();
  manifest.sweep_file_hash = root["sweep_file_hash"].as<std::string>();
  manifest.base = root["base"].as<std::string>();
  manifest.plan = root["plan"].as<std::string>();
  manifest.runs_total = root["runs_total"].as<std::size_t>();
  manifest.shard = parse_shard(root["shard"].as<std::string>());
  manifest.metrics_only = root["metrics_only"].as<bool>();
  manifest.parameters = root["parameters"].as<std::vector<std::string>>();
  manifest.random_samples = root["random"]["samples"].as<std::size_t>();
  manifest.random_seed = root["random"]["seed"].as<std::uint64_t>();
  return manifest;
}

/// The text before the top-level `runs` key, which manifest_yaml writes last;
/// empty when no line starts with it.
std::string_view before_runs(std::string_view text) {
  if (text.starts_with("runs:")) return {};
  const std::size_t at = text.find("\nruns:");
  return at == std::string_view::npos ? std::string_view{} : text.substr(0, at + 1);
}

/// The manifest of the keys before `runs`, or nothing where they do not read
/// as one (read_manifest then reads the whole file, for its message).
std::optional<Manifest> manifest_before_runs(const std::filesystem::path& path,
                                             const std::string& name) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  const std::string_view header = before_runs(text);
  if (header.empty()) return std::nullopt;
  try {
    return manifest_of(YAML::Load(std::string(header)), name);
  } catch (const YAML::Exception&) {
    return std::nullopt;
  } catch (const io::ResultFileError&) {
    return std::nullopt;
  } catch (const io::ScenarioError&) {
    return std::nullopt;
  }
}

}  // namespace

Manifest read_manifest(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw io::ResultFileError(fmt::format("{}: not found (not a quadsim sweep folder?)", name));
  }
  // The runs are not read, and parsing their lines took 0.34 M instructions a
  // run (a sweep reads the manifest of its folder before it starts).
  if (std::optional<Manifest> manifest = manifest_before_runs(path, name)) return *manifest;
  try {
    return manifest_of(YAML::LoadFile(name), name);
  } catch (const YAML::Exception& yaml_error) {
    throw io::ResultFileError(
        fmt::format("{}: not a readable sweep manifest: {}", name, yaml_error.what()));
  } catch (const io::ScenarioError& shard_error) {
    throw io::ResultFileError(fmt::format("{}: bad shard: {}", name, shard_error.what()));
  }
}

}  // namespace quadsim::sweep
