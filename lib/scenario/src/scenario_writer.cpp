// Scenario -> YAML text with every key (SPEC §10), through the schema of
// scenario_schema.hpp: what a result stores as its resolved scenario.
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "quadsim/io/scenario_yaml.hpp"
#include "scenario_schema.hpp"

namespace quadsim::io {
namespace {

using detail::describe_scenario;
using detail::describe_signal;
using detail::Presence;

// ---------------------------------------------------------------------------
// Writer: Scenario -> YAML text with every key. Sections are block maps; signals
// and lists are written in flow style, one line each.

struct OutputNode {
  enum class Style { scalar, block_map, flow_map, flow_list };
  Style style = Style::scalar;
  std::string text;                // scalar
  std::vector<std::string> keys;   // maps: one per child
  std::vector<OutputNode> children;
};

/// Shortest text that reads back to the same double (fmt's default).
std::string format_number(double value) { return fmt::format("{}", value); }

std::string quoted(const std::string& text) {
  YAML::Emitter emitter;
  emitter << YAML::DoubleQuoted << text;
  return emitter.c_str();
}

class Writer {
 public:
  Writer() { root_.style = OutputNode::Style::block_map; }

  void scalar(std::string_view key, double value, Presence = Presence::optional) {
    add(key, leaf(format_number(value)));
  }
  void scalar(std::string_view key, int value, Presence = Presence::optional) {
    add(key, leaf(fmt::format("{}", value)));
  }
  void scalar(std::string_view key, std::uint64_t value, Presence = Presence::optional) {
    add(key, leaf(fmt::format("{}", value)));
  }
  void scalar(std::string_view key, bool value, Presence = Presence::optional) {
    add(key, leaf(value ? "true" : "false"));
  }
  void scalar(std::string_view key, const std::string& value, Presence = Presence::optional) {
    add(key, leaf(quoted(value)));
  }

  template <class Enum, std::size_t N>
  void choice(std::string_view key, Enum value, const std::array<EnumName<Enum>, N>& names,
              Presence = Presence::optional) {
    add(key, leaf(std::string(name_of(names, value))));
  }

  template <std::size_t N>
  void fixed_list(std::string_view key, const std::array<double, N>& values,
                  Presence = Presence::optional) {
    add(key, number_list(values));
  }

  /// Written only when given.
  void optional_scalar(std::string_view key, const std::optional<double>& value) {
    if (value) scalar(key, *value);
  }
  template <std::size_t N>
  void optional_fixed_list(std::string_view key, const std::optional<std::array<double, N>>& values) {
    if (values) fixed_list(key, *values);
  }

  /// A section written only when it has a key.
  template <class Describe>
  void optional_section(std::string_view key, Describe&& describe) {
    section(key, describe);
    OutputNode& parent = *open_.back();
    if (parent.children.back().children.empty()) {
      parent.children.pop_back();
      parent.keys.pop_back();
    }
  }

  /// A scalar when all six channels agree, else the list of six.
  void per_channel(std::string_view key, const PerChannel& values) {
    const bool uniform = std::all_of(values.begin(), values.end(),
                                     [&](double value) { return value == values[0]; });
    add(key, uniform ? leaf(format_number(values[0])) : number_list(values));
  }

  template <class Describe>
  void section(std::string_view key, Describe&& describe) {
    within(key, flow_depth_ > 0 ? OutputNode::Style::flow_map : OutputNode::Style::block_map,
           describe);
  }

  void signal(std::string_view key, const Signal& source) {
    ++flow_depth_;
    within(key, OutputNode::Style::flow_map, [&] { describe_signal(*this, source); });
    --flow_depth_;
  }

  /// Every channel written out by name; `all` is a reading convenience only.
  void signals_by_channel(std::string_view key, const std::array<Signal, kChannels>& signals,
                          std::optional<std::string_view> /*all_key*/) {
    section(key, [&] {
      for (std::size_t i = 0; i < kChannels; ++i) signal(kChannelNames[i], signals[i]);
    });
  }

  template <class Item, class Describe>
  void list(std::string_view key, const std::vector<Item>& items, Describe&& describe_item) {
    OutputNode& list_node = add(key, OutputNode{OutputNode::Style::flow_list, {}, {}, {}});
    for (const Item& item : items) {
      list_node.children.push_back(OutputNode{OutputNode::Style::flow_map, {}, {}, {}});
      open_.push_back(&list_node.children.back());
      ++flow_depth_;
      describe_item(item);
      --flow_depth_;
      open_.pop_back();
    }
  }

  template <class Item, class Describe>
  void list_if_any(std::string_view key, const std::vector<Item>& items, Describe&& describe_item) {
    if (!items.empty()) list(key, items, describe_item);
  }

  void point_list(std::string_view key, const std::vector<std::array<double, 2>>& points,
                  Presence) {
    OutputNode& list_node = add(key, OutputNode{OutputNode::Style::flow_list, {}, {}, {}});
    for (const auto& point : points) list_node.children.push_back(number_list(point));
  }

  void exactly_one_of(std::string_view first_key, double first, std::string_view second_key,
                      double second, bool second_given) {
    if (second_given) {
      scalar(second_key, second);
    } else {
      scalar(first_key, first);
    }
  }

  template <std::size_t N, class Describe>
  void keys_of_choice(std::string_view /*choice_key*/, std::string_view /*chosen*/,
                      const std::array<std::string_view, N>& /*dependent_keys*/,
                      Describe&& describe) {
    describe();
  }

  /// Always written as omega [rad/s]; `frequency` exists only for reading.
  void angular_frequency(std::string_view omega_key, std::string_view /*frequency_key*/,
                         double omega) {
    scalar(omega_key, omega);
  }

  [[nodiscard]] std::string render() const {
    std::string out;
    render_block(root_, 0, out);
    return out;
  }

 private:
  static OutputNode leaf(std::string text) {
    return OutputNode{OutputNode::Style::scalar, std::move(text), {}, {}};
  }

  template <std::size_t N>
  static OutputNode number_list(const std::array<double, N>& values) {
    OutputNode node{OutputNode::Style::flow_list, {}, {}, {}};
    for (double value : values) node.children.push_back(leaf(format_number(value)));
    return node;
  }

  OutputNode& add(std::string_view key, OutputNode node) {
    OutputNode& parent = *open_.back();
    parent.keys.emplace_back(key);
    return parent.children.emplace_back(std::move(node));
  }

  template <class Describe>
  void within(std::string_view key, OutputNode::Style style, Describe&& describe) {
    open_.push_back(&add(key, OutputNode{style, {}, {}, {}}));
    describe();
    open_.pop_back();
  }

  static std::string render_flow(const OutputNode& node) {
    std::vector<std::string> parts;
    for (std::size_t i = 0; i < node.children.size(); ++i) {
      const std::string value = render_flow(node.children[i]);
      parts.push_back(node.keys.empty() ? value : fmt::format("{}: {}", node.keys[i], value));
    }
    switch (node.style) {
      case OutputNode::Style::scalar: return node.text;
      case OutputNode::Style::flow_list: return fmt::format("[{}]", fmt::join(parts, ", "));
      default: return fmt::format("{{{}}}", fmt::join(parts, ", "));
    }
  }

  static void render_block(const OutputNode& map, std::size_t indent, std::string& out) {
    for (std::size_t i = 0; i < map.children.size(); ++i) {
      const OutputNode& child = map.children[i];
      if (child.style == OutputNode::Style::block_map) {
        out += fmt::format("{:{}}{}:\n", "", indent, map.keys[i]);
        render_block(child, indent + 2, out);
      } else {
        out += fmt::format("{:{}}{}: {}\n", "", indent, map.keys[i], render_flow(child));
      }
    }
  }

  OutputNode root_;
  std::vector<OutputNode*> open_{&root_};  // the maps being filled, innermost last
  int flow_depth_ = 0;
};

}  // namespace

std::string to_yaml(const Scenario& scenario) {
  Writer writer;
  describe_scenario(writer, scenario);
  return writer.render();
}

}  // namespace quadsim::io
