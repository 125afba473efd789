// Strict reading of sweep and tuning files: the checks they share.
#include "quadsim/sweep/yaml_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <system_error>
#include <utility>

#include "quadsim/io/scenario_yaml.hpp"
#include "yaml_text.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using detail::flow_text;
using io::ScenarioError;

/// Messages show at most this much of a value, as the scenario loader's do.
constexpr std::size_t kLongestValueExcerpt = 40;
constexpr std::size_t kLongestParserMessage = 120;
constexpr std::size_t kLongestMessage = 800;

}  // namespace

std::optional<double> parse_finite(std::string_view text) {
  if (text.starts_with('+')) text.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc{} || end != text.data() + text.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

bool is_plain_scalar(const YAML::Node& node) { return node.IsScalar() && node.Tag() != "!"; }

std::string one_line(std::string_view text, std::size_t longest) {
  std::string line;
  std::size_t used = 0;
  for (; used < text.size() && line.size() < longest; ++used) {
    const auto byte = static_cast<unsigned char>(text[used]);
    line += byte < 0x20 || byte == 0x7f ? fmt::format("\\x{:02x}", byte) : std::string(1, text[used]);
  }
  if (used < text.size()) line += fmt::format("... ({} bytes)", text.size());
  return line;
}

std::string describe_node(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.IsScalar()) return fmt::format("'{}'", one_line(node.Scalar(), kLongestValueExcerpt));
  return "nothing";
}

YAML::Node parse_root(std::string_view yaml, std::string_view source_name,
                      std::string_view empty_message) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml));
  } catch (const YAML::ParserException& error) {
    throw ScenarioError(fmt::format("{}:{}:{}: YAML syntax error: {}", source_name,
                                    error.mark.line + 1, error.mark.column + 1,
                                    one_line(error.msg, kLongestParserMessage)));
  }
  if (root.IsNull()) throw ScenarioError(fmt::format("{}: {}", source_name, empty_message));
  return root;
}

std::string read_driver_file(const std::filesystem::path& path, std::string_view what) {
  const std::string name = path.string();
  std::error_code error;
  if (!fs::is_regular_file(path, error)) {
    throw ScenarioError(fmt::format("{}: {} not found", name, what));
  }
  if (fs::file_size(path, error) > kMaxDriverFileBytes) {
    throw ScenarioError(
        fmt::format("{}: larger than {} bytes; not a {}", name, kMaxDriverFileBytes, what));
  }
  std::ifstream in(path, std::ios::binary);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (!in && !in.eof()) throw ScenarioError(fmt::format("{}: cannot read the {}", name, what));
  return text;
}

StrictReader::StrictReader(std::string source_name, fs::path base_directory,
                           std::string file_kind, std::string output_reason)
    : source_name_(std::move(source_name)),
      base_directory_(std::move(base_directory)),
      file_kind_(std::move(file_kind)),
      output_reason_(std::move(output_reason)) {}

std::string StrictReader::at(const YAML::Node& node) const {
  const YAML::Mark mark = node.Mark();
  if (mark.is_null()) return source_name_;
  return fmt::format("{}:{}:{}", source_name_, mark.line + 1, mark.column + 1);
}

void StrictReader::fail(const YAML::Node& node, std::string_view path,
                        std::string_view message) const {
  // Keys and paths come from the file, and may hold newlines or run long.
  const std::string text = path.empty() ? std::string(message)
                                        : fmt::format("{}: {}", one_line(path, kLongestPath), message);
  throw ScenarioError(fmt::format("{}: {}", at(node), one_line(text, kLongestMessage)));
}

std::vector<Member> StrictReader::members(const YAML::Node& map, std::string_view path,
                                          const std::vector<std::string>& allowed) const {
  if (map.IsNull()) return {};
  if (!map.IsMap()) fail(map, path, fmt::format("expected a map, got {}", describe_node(map)));
  std::vector<Member> found;
  for (const auto& entry : map) {
    if (!is_plain_scalar(entry.first)) fail(entry.first, path, "expected a key name");
    const std::string name = entry.first.Scalar();
    const std::string key_path = path.empty() ? name : fmt::format("{}.{}", path, name);
    for (const Member& earlier : found) {
      if (earlier.name == name) {
        fail(entry.first, key_path,
             fmt::format("duplicate key (first given at line {})", earlier.key.Mark().line + 1));
      }
    }
    if (!allowed.empty() && std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      fail(entry.first, key_path, "unknown key" + io::key_suggestion(name, allowed));
    }
    found.push_back({name, entry.first, entry.second});
  }
  return found;
}

double StrictReader::number(const YAML::Node& node, std::string_view path) const {
  const std::optional<double> value =
      is_plain_scalar(node) ? parse_finite(node.Scalar()) : std::nullopt;
  if (!value) fail(node, path, fmt::format("expected a finite number, got {}", describe_node(node)));
  return *value;
}

std::uint64_t StrictReader::count(const YAML::Node& node, std::string_view path,
                                  std::uint64_t minimum, std::uint64_t maximum) const {
  std::uint64_t value = 0;
  const std::string text = is_plain_scalar(node) ? node.Scalar() : std::string();
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc{} || end != text.data() + text.size()) {
    fail(node, path, fmt::format("expected a whole number, got {}", describe_node(node)));
  }
  if (value < minimum || value > maximum) {
    fail(node, path, fmt::format("{} is out of range [{}, {}]", value, minimum, maximum));
  }
  return value;
}

void StrictReader::claim_key(const Member& member, std::string_view section) {
  const std::string path = fmt::format("{}.{}", section, member.name);
  if (member.name.empty() || member.name.front() == '.' || member.name.back() == '.' ||
      member.name.find("..") != std::string::npos) {
    fail(member.key, path, "expected a dotted scenario key such as controller.k1");
  }
  if (member.name == "output" || member.name == "output.file" ||
      member.name.starts_with("output.file.")) {
    fail(member.key, path, "output.file " + output_reason_);
  }
  const auto [it, inserted] = claimed_.emplace(member.name, at(member.key));
  if (!inserted) fail(member.key, path, fmt::format("also given at {}", it->second));
}

void StrictReader::claim_key_as(const Member& member, const std::string& key,
                                std::string_view path) {
  const auto [it, inserted] = claimed_.emplace(key, at(member.key));
  if (!inserted) fail(member.key, path, fmt::format("{} is also given at {}", key, it->second));
}

std::vector<Axis> StrictReader::fixed_settings(const YAML::Node& map) {
  std::vector<Axis> settings;
  for (const Member& member : members(map, "set", {})) {
    claim_key(member, "set");
    if (member.value.IsNull()) fail(member.value, "set." + member.name, "expected a value");
    settings.push_back(
        {member.name, at(member.key), {{flow_text(member.value), at(member.value)}}});
  }
  return settings;
}

fs::path StrictReader::base_path(const YAML::Node& node) const {
  if (!node.IsScalar() || node.Scalar().empty()) {
    fail(node, "base",
         fmt::format("expected the path of a scenario file, got {}", describe_node(node)));
  }
  const fs::path given = node.Scalar();
  const fs::path resolved =
      given.is_absolute() ? given : (base_directory_ / given).lexically_normal();
  std::error_code error;
  if (!fs::is_regular_file(resolved, error)) {
    fail(node, "base",
         fmt::format("scenario file '{}' not found (relative to the {}: '{}')",
                     one_line(node.Scalar(), kLongestPath), file_kind_,
                     one_line(resolved.string(), kLongestPath)));
  }
  return resolved;
}

}  // namespace quadsim::sweep
