#include "quadsim/sweep/manifest_header.hpp"

#include <fmt/format.h>

#include "quadsim/io/result_file.hpp"

namespace quadsim::sweep {

void emit_manifest_header(YAML::Emitter& out, const ManifestKind& kind,
                          const std::string& quadsim_version) {
  out << YAML::Key << "format" << YAML::Value << std::string(kind.format);
  out << YAML::Key << "format_version" << YAML::Value << kind.version;
  out << YAML::Key << "quadsim_version" << YAML::Value << quadsim_version;
}

std::string read_manifest_header(const YAML::Node& root, const std::string& file,
                                 const ManifestKind& kind) {
  if (!root.IsMap() || !root["format"] || root["format"].as<std::string>() != kind.format) {
    throw io::ResultFileError(fmt::format("{}: not a quadsim {} manifest", file, kind.name));
  }
  if (root["format_version"].as<int>() > kind.version) {
    throw io::ResultFileError(fmt::format("{}: written by a newer quadsim (format_version {})",
                                          file, root["format_version"].as<int>()));
  }
  return root["quadsim_version"].as<std::string>();
}

}  // namespace quadsim::sweep
