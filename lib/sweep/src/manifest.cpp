// DIR/manifest.yaml written and read back.
#include "quadsim/sweep/manifest.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::sweep {
namespace {

constexpr const char* kManifestFormat = "quadsim-sweep-manifest";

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

}  // namespace

std::string manifest_yaml(const Manifest& manifest) {
  YAML::Emitter out;
  out << YAML::BeginMap;
  out << YAML::Key << "format" << YAML::Value << kManifestFormat;
  out << YAML::Key << "format_version" << YAML::Value << kManifestFormatVersion;
  out << YAML::Key << "quadsim_version" << YAML::Value << manifest.quadsim_version;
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
  out << YAML::Key << "runs" << YAML::Value << YAML::BeginSeq;
  for (const ManifestRun& run : manifest.runs) {
    out << YAML::Flow << YAML::BeginMap;
    out << YAML::Key << "run" << YAML::Value << run.run;
    out << YAML::Key << "hash" << YAML::Value << run.hash;
    out << YAML::Key << "file" << YAML::Value << run.file;
    out << YAML::Key << "values" << YAML::Value << YAML::Flow << YAML::BeginMap;
    for (std::size_t i = 0; i < run.values.size(); ++i) {
      out << YAML::Key << manifest.parameters.at(i) << YAML::Value;
      emit_value(out, run.values[i]);
    }
    out << YAML::EndMap;
    if (run.sample) {
      out << YAML::Key << "sample" << YAML::Value << *run.sample;
      out << YAML::Key << "seed" << YAML::Value << run.seed;
    }
    out << YAML::EndMap;
  }
  out << YAML::EndSeq << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

Manifest read_manifest(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code error;
  if (!std::filesystem::is_regular_file(path, error)) {
    throw io::ResultFileError(fmt::format("{}: not found (not a quadsim sweep folder?)", name));
  }
  try {
    const YAML::Node root = YAML::LoadFile(name);
    if (!root.IsMap() || !root["format"] || root["format"].as<std::string>() != kManifestFormat) {
      throw io::ResultFileError(fmt::format("{}: not a quadsim sweep manifest", name));
    }
    if (root["format_version"].as<int>() > kManifestFormatVersion) {
      throw io::ResultFileError(fmt::format("{}: written by a newer quadsim (format_version {})",
                                            name, root["format_version"].as<int>()));
    }
    Manifest manifest;
    manifest.quadsim_version = root["quadsim_version"].as<std::string>();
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
  } catch (const YAML::Exception& yaml_error) {
    throw io::ResultFileError(
        fmt::format("{}: not a readable sweep manifest: {}", name, yaml_error.what()));
  } catch (const io::ScenarioError& shard_error) {
    throw io::ResultFileError(fmt::format("{}: bad shard: {}", name, shard_error.what()));
  }
}

}  // namespace quadsim::sweep
