// Scenario -> YAML text with every key (SPEC §10), through the schema of
// scenario_schema.hpp: what a result stores as its resolved scenario.
#include <fmt/compile.h>
#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cstddef>
#include <iterator>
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
// and lists are written in flow style, one line each. The text is appended as
// the schema is walked (a tree of the output first, then rendered, took three
// times the instructions: a sweep writes this text twice a run).

/// Shortest text that reads back to the same double (fmt's default), with the
/// format compiled: the same writer as "{}" without parsing the format at
/// every number (a scenario writes some 150).
void append_number(std::string& out, double value) {
  std::array<char, 32> text;  // "-2.2250738585072014e-308" is 24
  const auto written = fmt::format_to_n(text.data(), text.size(), FMT_COMPILE("{}"), value);
  out.append(text.data(), std::min(written.size, text.size()));
}

/// `text` double-quoted as the emitter writes it: printable ASCII other than
/// '"' and '\\' stands for itself, so such a text (a scenario's name and file
/// name, as a rule) is only enclosed, without an emitter (three a scenario took
/// about a fifth of to_yaml's instructions); any other text goes through one.
std::string quoted(const std::string& text) {
  const bool as_is = std::all_of(text.begin(), text.end(), [](char c) {
    return c >= 0x20 && c <= 0x7e && c != '"' && c != '\\';
  });
  if (as_is) return '"' + text + '"';
  YAML::Emitter emitter;
  emitter << YAML::DoubleQuoted << text;
  return emitter.c_str();
}

class Writer {
 public:
  void scalar(std::string_view key, double value, Presence = Presence::optional) {
    begin_entry(key, false);
    append_number(out_, value);
    end_entry(false);
  }
  void scalar(std::string_view key, int value, Presence = Presence::optional) {
    leaf(key, fmt::format("{}", value));
  }
  void scalar(std::string_view key, std::uint64_t value, Presence = Presence::optional) {
    leaf(key, fmt::format("{}", value));
  }
  void scalar(std::string_view key, bool value, Presence = Presence::optional) {
    leaf(key, value ? "true" : "false");
  }
  void scalar(std::string_view key, const std::string& value, Presence = Presence::optional) {
    leaf(key, quoted(value));
  }

  template <class Enum, std::size_t N>
  void choice(std::string_view key, Enum value, const std::array<EnumName<Enum>, N>& names,
              Presence = Presence::optional) {
    leaf(key, name_of(names, value));
  }

  template <std::size_t N>
  void fixed_list(std::string_view key, const std::array<double, N>& values,
                  Presence = Presence::optional) {
    number_list(key, values);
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
    const std::size_t written = out_.size();
    const Frame parent = open_.back();
    if (section(key, describe) == 0) {
      out_.resize(written);
      open_.back() = parent;
    }
  }

  /// A scalar when all six channels agree, else the list of six.
  void per_channel(std::string_view key, const PerChannel& values) {
    const bool uniform = std::all_of(values.begin(), values.end(),
                                     [&](double value) { return value == values[0]; });
    if (uniform) {
      scalar(key, values[0]);
    } else {
      number_list(key, values);
    }
  }

  /// Returns the number of keys written in it.
  template <class Describe>
  std::size_t section(std::string_view key, Describe&& describe) {
    // Inside a flow container (a signal, a list's item) a section is flow too.
    const Kind kind = open_.back().kind == Kind::block_map ? Kind::block_map : Kind::flow_map;
    return within(key, kind, describe);
  }

  void signal(std::string_view key, const Signal& source) {
    within(key, Kind::flow_map, [&] { describe_signal(*this, source); });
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
    within(key, Kind::flow_list, [&] {
      for (const Item& item : items) {
        within({}, Kind::flow_map, [&] { describe_item(item); });
      }
    });
  }

  template <class Item, class Describe>
  void list_if_any(std::string_view key, const std::vector<Item>& items, Describe&& describe_item) {
    if (!items.empty()) list(key, items, describe_item);
  }

  void point_list(std::string_view key, const std::vector<std::array<double, 2>>& points,
                  Presence) {
    within(key, Kind::flow_list, [&] {
      for (const auto& point : points) number_list({}, point);
    });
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

  [[nodiscard]] std::string take() { return std::move(out_); }

 private:
  enum class Kind { block_map, flow_map, flow_list };
  /// A map or list being written: block maps put a key a line at `indent`
  /// spaces, flow maps and lists separate their entries with ", ".
  struct Frame {
    Kind kind;
    std::size_t indent;
    std::size_t entries = 0;
  };

  /// Starts an entry of the innermost container: its key (none in a list), and
  /// for a block map as the value a line of its own.
  void begin_entry(std::string_view key, bool block_value) {
    Frame& parent = open_.back();
    if (parent.kind == Kind::block_map) {
      out_.append(parent.indent, ' ').append(key).append(block_value ? ":\n" : ": ");
    } else {
      if (parent.entries > 0) out_ += ", ";
      if (parent.kind == Kind::flow_map) out_.append(key).append(": ");
    }
    ++parent.entries;
  }
  void end_entry(bool block_value) {
    if (open_.back().kind == Kind::block_map && !block_value) out_ += '\n';
  }

  void leaf(std::string_view key, std::string_view text) {
    begin_entry(key, false);
    out_ += text;
    end_entry(false);
  }

  template <std::size_t N>
  void number_list(std::string_view key, const std::array<double, N>& values) {
    within(key, Kind::flow_list, [&] {
      for (double value : values) scalar({}, value);
    });
  }

  /// Writes the entry `key` as a container of `kind` that `describe` fills;
  /// returns the number of entries it got.
  template <class Describe>
  std::size_t within(std::string_view key, Kind kind, Describe&& describe) {
    const bool block = kind == Kind::block_map;
    begin_entry(key, block);
    if (!block) out_ += kind == Kind::flow_list ? '[' : '{';
    open_.push_back({kind, open_.back().indent + 2});
    describe();
    const std::size_t entries = open_.back().entries;
    open_.pop_back();
    if (!block) out_ += kind == Kind::flow_list ? ']' : '}';
    end_entry(block);
    return entries;
  }

  std::string out_;
  std::vector<Frame> open_{{Kind::block_map, 0}};  // innermost last; the first is the document
};

}  // namespace

std::string to_yaml(const Scenario& scenario) {
  Writer writer;
  describe_scenario(writer, scenario);
  return writer.take();
}

}  // namespace quadsim::io
