// One scenario document from YAML text, bounded (SPEC §10). Internal to quadsim_scenario.
#pragma once

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>

namespace quadsim::io::detail {

/// Why a YAML text was refused; `syntax_error` when the parser itself refused it.
struct YamlRejection {
  YAML::Mark mark;
  std::string message;
  bool syntax_error = false;
};

/// The one YAML document in `text` (null when there is none), or YamlRejection:
/// a second document, an alias, more than kMaxNodes nodes, nesting deeper than
/// kMaxNesting, a scalar longer than kMaxScalarLength, or yaml-cpp's syntax error.
YAML::Node parse_screened(std::string_view text);

}  // namespace quadsim::io::detail
