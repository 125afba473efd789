// The keys every manifest quadsim writes starts with (a sweep folder's, a tuning
// folder's): its format, the format's version and the quadsim that wrote it.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

namespace quadsim::sweep {

/// A manifest kind: its format name, the version this quadsim writes, and the
/// word its messages use ("sweep", "tune").
struct ManifestKind {
  std::string_view format;
  int version;
  std::string_view name;
};

/// format, format_version and quadsim_version, as the map's first keys.
void emit_manifest_header(YAML::Emitter& out, const ManifestKind& kind,
                          const std::string& quadsim_version);

/// The quadsim_version of a manifest of `kind` read from `file`. Throws
/// io::ResultFileError for another format or a newer version, YAML::Exception
/// where a key is missing or of the wrong type.
[[nodiscard]] std::string read_manifest_header(const YAML::Node& root, const std::string& file,
                                               const ManifestKind& kind);

}  // namespace quadsim::sweep
