// One scenario document from YAML text, bounded (SPEC §10): the parser's events
// are screened before a tree is built, so that nesting, size and aliases are
// refused before yaml-cpp's own recursion or any walk of the tree can grow with
// them. Internal to quadsim_scenario.
#include "yaml_document.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <sstream>
#include <string>
#include <utility>

#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::io::detail {
namespace {

class Screener final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override {
    if (++documents_ > 1) {
      refuse(mark, "a second YAML document starts here; a scenario file holds one");
    }
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { count_node(mark); }
  /// Refused rather than expanded: an alias bomb ("billion laughs") cannot grow,
  /// and a --set below an alias cannot silently change the other places it names.
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t) override {
    refuse(mark, "YAML aliases (*name) are not accepted in a scenario; write the value out "
                 "(a per-channel scalar or disturbance.all covers the usual repetition)");
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    count_node(mark);
    if (value.size() > kMaxScalarLength) {
      refuse(mark, fmt::format("a key or value of {} bytes; at most {} are accepted",
                               value.size(), kMaxScalarLength));
    }
  }
  void OnSequenceStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open_collection(mark);
  }
  void OnSequenceEnd() override { --depth_; }
  void OnMapStart(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    open_collection(mark);
  }
  void OnMapEnd() override { --depth_; }

 private:
  [[noreturn]] static void refuse(const YAML::Mark& mark, std::string message) {
    throw YamlRejection{mark, std::move(message)};
  }
  void count_node(const YAML::Mark& mark) {
    if (++nodes_ > kMaxNodes) {
      refuse(mark, fmt::format("more than {} YAML nodes; a scenario has a few hundred", kMaxNodes));
    }
  }
  void open_collection(const YAML::Mark& mark) {
    count_node(mark);
    if (++depth_ > kMaxNesting) {
      refuse(mark, fmt::format("maps and lists nested deeper than {} levels; a scenario needs 5",
                               kMaxNesting));
    }
  }

  int documents_ = 0;
  int depth_ = 0;
  std::size_t nodes_ = 0;
};

}  // namespace

/// The parser's events are screened first, then YAML::Load builds the tree from
/// the same text: a refused text never becomes a tree, and a syntax error is
/// reported with yaml-cpp's own message, line and column.
YAML::Node parse_screened(std::string_view text) {
  const std::string owned(text);
  try {
    std::istringstream events(owned);
    YAML::Parser parser(events);
    Screener screener;
    while (parser.HandleNextDocument(screener)) {
    }
    return YAML::Load(owned);
  } catch (const YAML::ParserException& error) {
    // yaml-cpp quotes the offending token whole ("bad YAML version: <500 bytes>").
    constexpr std::size_t kLongestParserMessage = 120;
    std::string message = error.msg;
    if (message.size() > kLongestParserMessage) {
      message = fmt::format("{}... ({} bytes)", message.substr(0, kLongestParserMessage),
                            error.msg.size());
    }
    throw YamlRejection{error.mark, std::move(message), true};
  }
}

}  // namespace quadsim::io::detail
