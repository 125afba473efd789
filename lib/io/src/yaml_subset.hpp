// The YAML that scenario files are written in, parsed without yaml-cpp's scanner
// (issue 11: it costs ~2000 instructions a byte). Internal to quadsim_io.
#pragma once

#include <yaml-cpp/yaml.h>

#include <optional>
#include <string_view>

namespace quadsim::io::detail {

/// The tree that YAML::Load(text) builds, node for node (type, scalar, tag,
/// style, mark, the order of map entries and list items), when `text` is in
/// the subset of YAML that scenario files use: block maps of plain keys, with
/// plain or quoted one-line scalars and one-line flow maps and lists as
/// values, and comments. std::nullopt for anything else (yaml-cpp then parses
/// it as before), so that what yaml-cpp refuses, and how, stays its own.
std::optional<YAML::Node> parse_yaml_subset(std::string_view text);

}  // namespace quadsim::io::detail
