#include "yaml_text.hpp"

#include <fmt/format.h>

#include <vector>

namespace quadsim::sweep::detail {

std::string flow_text(const YAML::Node& node) {
  if (node.IsScalar()) {
    if (node.Tag() != "!") return node.Scalar();
    std::string quoted = "'";
    for (const char c : node.Scalar()) quoted += c == '\'' ? std::string("''") : std::string(1, c);
    return quoted + "'";
  }
  std::vector<std::string> parts;
  for (const auto& entry : node) {
    parts.push_back(node.IsMap()
                        ? fmt::format("{}: {}", flow_text(entry.first), flow_text(entry.second))
                        : flow_text(entry));
  }
  return node.IsMap() ? fmt::format("{{{}}}", fmt::join(parts, ", "))
                      : fmt::format("[{}]", fmt::join(parts, ", "));
}

}  // namespace quadsim::sweep::detail
