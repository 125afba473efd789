// YAML nodes as one line of flow YAML (private to quadsim_sweep).
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>

namespace quadsim::sweep::detail {

/// The text `--set KEY=VALUE` parses back to `node`: plain scalars as written,
/// quoted ones single-quoted (so they stay strings), lists and maps in flow style.
std::string flow_text(const YAML::Node& node);

}  // namespace quadsim::sweep::detail
