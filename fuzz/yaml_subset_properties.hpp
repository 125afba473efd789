// What the loader's own YAML parser (lib/io/src/yaml_subset.hpp) must do with
// any input, checked by the fuzzer (fuzz_scenario_yaml.cpp) and by the unit
// tests (tests/test_yaml_subset.cpp): a text it reads, yaml-cpp reads too, to
// the same tree.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "yaml_subset.hpp"

namespace quadsim::fuzz {

inline std::string describe_mark(const YAML::Mark& mark) {
  return std::to_string(mark.pos) + " (line " + std::to_string(mark.line) + ", column " +
         std::to_string(mark.column) + ")";
}

/// The first difference between two trees, node by node in document order:
/// type, tag, style, scalar, mark, and the order of map entries and list
/// items; nullopt when there is none. `path` names the node in the message.
inline std::optional<std::string> tree_difference(const YAML::Node& ours, const YAML::Node& theirs,
                                                  const std::string& path = "/") {
  const auto differ = [&](std::string_view what, const std::string& a, const std::string& b) {
    return std::optional<std::string>(path + ": " + std::string(what) + " " + a + " instead of " +
                                      b);
  };
  if (ours.Type() != theirs.Type()) {
    return differ("type", std::to_string(ours.Type()), std::to_string(theirs.Type()));
  }
  if (ours.Tag() != theirs.Tag()) return differ("tag", ours.Tag(), theirs.Tag());
  if (ours.Style() != theirs.Style()) {
    return differ("style", std::to_string(ours.Style()), std::to_string(theirs.Style()));
  }
  const YAML::Mark a = ours.Mark(), b = theirs.Mark();
  if (a.pos != b.pos || a.line != b.line || a.column != b.column) {
    return differ("mark", describe_mark(a), describe_mark(b));
  }
  if (ours.IsScalar() && ours.Scalar() != theirs.Scalar()) {
    return differ("scalar", '"' + ours.Scalar() + '"', '"' + theirs.Scalar() + '"');
  }
  if (ours.size() != theirs.size()) {
    return differ("size", std::to_string(ours.size()), std::to_string(theirs.size()));
  }
  if (ours.IsMap()) {
    std::size_t index = 0;
    for (auto mine = ours.begin(), other = theirs.begin(); mine != ours.end();
         ++mine, ++other, ++index) {
      const std::string entry = path + std::to_string(index);
      if (auto difference = tree_difference(mine->first, other->first, entry + " key/")) {
        return difference;
      }
      if (auto difference = tree_difference(mine->second, other->second, entry + "/")) {
        return difference;
      }
    }
  }
  if (ours.IsSequence()) {
    for (std::size_t index = 0; index < ours.size(); ++index) {
      if (auto difference = tree_difference(ours[index], theirs[index],
                                            path + std::to_string(index) + "/")) {
        return difference;
      }
    }
  }
  return std::nullopt;
}

/// What went wrong when the subset parser read `input` (it declines the rest):
/// yaml-cpp refused the text, or built another tree.
inline std::optional<std::string> broken_subset_property(std::string_view input) {
  const std::optional<YAML::Node> ours = io::detail::parse_yaml_subset(input);
  if (!ours) return std::nullopt;
  YAML::Node theirs;
  try {
    theirs = YAML::Load(std::string(input));
  } catch (const YAML::Exception& error) {
    return "the subset parser read a text that yaml-cpp refuses: " + std::string(error.what());
  }
  if (auto difference = tree_difference(*ours, theirs)) {
    return "the subset parser's tree differs from yaml-cpp's at " + *difference;
  }
  return std::nullopt;
}

}  // namespace quadsim::fuzz
