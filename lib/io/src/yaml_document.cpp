// One scenario document from YAML text, bounded (SPEC §10): the parser's events
// are screened before a tree is built, so that nesting, size and aliases are
// refused before yaml-cpp's own recursion or any walk of the tree can grow with
// them. Internal to quadsim_io.
#include "yaml_document.hpp"

#include <fmt/format.h>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cstddef>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "quadsim/io/scenario_yaml.hpp"
#include "yaml_subset.hpp"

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

/// Feeds `node`'s tree to `handler` as the parser's events for it, in document
/// order. A tree built from text without aliases holds each node once.
void replay_events(const YAML::Node& node, YAML::EventHandler& handler) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      handler.OnNull(node.Mark(), YAML::NullAnchor);
      break;
    case YAML::NodeType::Scalar:
      handler.OnScalar(node.Mark(), node.Tag(), YAML::NullAnchor, node.Scalar());
      break;
    case YAML::NodeType::Sequence:
      handler.OnSequenceStart(node.Mark(), node.Tag(), YAML::NullAnchor, node.Style());
      for (const YAML::Node& item : node) replay_events(item, handler);
      handler.OnSequenceEnd();
      break;
    case YAML::NodeType::Map:
      handler.OnMapStart(node.Mark(), node.Tag(), YAML::NullAnchor, node.Style());
      for (const auto& entry : node) {
        replay_events(entry.first, handler);
        replay_events(entry.second, handler);
      }
      handler.OnMapEnd();
      break;
    case YAML::NodeType::Undefined:
      break;
  }
}

/// Whether screening the tree that YAML::Load builds from `text` refuses what
/// screening the parser's events would (issue 11: one parse instead of two):
/// `text` is small (its tree too), has no alias ('*'), no line that starts a
/// document or a directive ("---", "...", "%"), and fewer indicators that open
/// a level ("[{-?:") than yaml-cpp's own depth limit, so that the Screener's
/// nesting limit is what refuses a deep text.
bool screenable_as_tree(std::string_view text) {
  constexpr std::size_t kMaxTreeScreenedBytes = 16 * 1024;
  constexpr std::size_t kParserDepthLimit = 2000;  // yaml-cpp's DepthGuard
  if (text.size() > kMaxTreeScreenedBytes || text.find('*') != std::string_view::npos) {
    return false;
  }
  std::size_t openers = 0;
  for (std::size_t line = 0; line < text.size();) {
    const std::string_view rest = text.substr(line);
    if (rest.starts_with("---") || rest.starts_with("...") || rest.starts_with('%')) return false;
    const std::size_t end = std::min(text.find('\n', line), text.size());
    openers += static_cast<std::size_t>(std::count_if(
        text.begin() + static_cast<std::ptrdiff_t>(line), text.begin() + static_cast<std::ptrdiff_t>(end),
        [](char c) { return c == '[' || c == '{' || c == '-' || c == '?' || c == ':'; }));
    line = end + 1;
  }
  return openers < kParserDepthLimit;
}

/// `text` with the words of its comments and the blanks before them dropped,
/// each '#' and one blank before it kept, or nothing where that is not certain
/// to leave the document as it was. yaml-cpp scans a comment at some 500
/// instructions a character, and the configs explain themselves in comments
/// (half of case3.yaml's bytes; issue 11). What stays is the same tokens at the
/// same lines and columns. Given up on at a block scalar
/// indicator (a '#' line inside one is text), a quoted scalar that goes on over
/// a line, and a quote that may not open or close a quoted scalar (inside a
/// plain one: "it's").
std::optional<std::string> without_comment_words(std::string_view text) {
  const auto separates = [](char c) { return c == ' ' || c == '\t' || c == '\n'; };
  const auto opens_before = [&](char c) {
    return separates(c) || c == '[' || c == '{' || c == ',';
  };
  const auto closes_before = [&](char c) {
    return separates(c) || c == '\r' || c == ',' || c == ']' || c == '}' || c == ':';
  };
  std::string lean;
  lean.reserve(text.size());
  char quote = 0;        // the quote of the quoted scalar we are in, or 0
  char previous = '\n';  // a line start
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quote != 0) {
      if (c == '\n' || c == '\r') return std::nullopt;
      lean += c;
      if (quote == '"' && c == '\\') {
        if (++i == text.size() || text[i] == '\n' || text[i] == '\r') return std::nullopt;
        lean += text[i];
      } else if (c == quote) {
        if (i + 1 < text.size() && !closes_before(text[i + 1])) return std::nullopt;
        quote = 0;
      }
      previous = c;
      continue;
    }
    if (c == '\'' || c == '"') {
      if (!opens_before(previous)) return std::nullopt;
      quote = c;
    } else if (c == '|' || c == '>') {
      return std::nullopt;
    } else if (c == '#' && separates(previous)) {
      // The blanks that line the comments up go too, but the one before '#'.
      std::size_t blanks = lean.size();
      while (blanks > 0 && (lean[blanks - 1] == ' ' || lean[blanks - 1] == '\t')) --blanks;
      if (blanks + 1 < lean.size()) lean.erase(blanks, lean.size() - blanks - 1);
      while (i + 1 < text.size() && text[i + 1] != '\n' && text[i + 1] != '\r') ++i;
    }
    lean += c;
    previous = c;
  }
  if (quote != 0 || lean.size() == text.size()) return std::nullopt;
  return lean;
}

/// Screens the tree of a text that screenable_as_tree() passes.
void screen_tree(const YAML::Node& root) {
  Screener screener;
  screener.OnDocumentStart(root.Mark());
  replay_events(root, screener);
}

/// The tree of `text` by the parser of the scenario files' own YAML, without
/// yaml-cpp's scanner (issue 11): yaml-cpp's tree, screened as it would be;
/// nothing where that parser declines the text.
std::optional<YAML::Node> parse_subset_screened(std::string_view text) {
  if (!screenable_as_tree(text)) return std::nullopt;
  std::optional<YAML::Node> root = parse_yaml_subset(text);
  if (root) screen_tree(*root);
  return root;
}

/// yaml-cpp's tree of `text`, screened: the tree itself where
/// screenable_as_tree() allows, else the parser's events before the tree is built.
YAML::Node parse_with_yaml_cpp(std::string_view text) {
  const std::string owned(text);
  try {
    if (screenable_as_tree(owned)) {
      YAML::Node root = YAML::Load(owned);
      screen_tree(root);
      return root;
    }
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

}  // namespace

YAML::Node parse_screened(std::string_view text) {
  if (std::optional<YAML::Node> root = parse_subset_screened(text)) return *std::move(root);
  return parse_with_yaml_cpp(text);
}

/// parse_screened() of `text`: as written where the subset parser reads it
/// (it passes over a comment at a few instructions a character), else by
/// yaml-cpp, of a copy without its comments' words; a document that yaml-cpp
/// rejects is parsed again as it is, so that the error and its line and column
/// are yaml-cpp's own. The subset parser is tried on `text` alone: it declines
/// a copy for the same reasons but for a comment's tab or control byte, and
/// where it reads one, yaml-cpp builds the same tree.
YAML::Node parse_document(std::string_view text) {
  if (std::optional<YAML::Node> root = parse_subset_screened(text)) return *std::move(root);
  if (const std::optional<std::string> lean = without_comment_words(text)) {
    try {
      return parse_with_yaml_cpp(*lean);
    } catch (const YamlRejection&) {
      // Rejected again below, as written.
    }
  }
  return parse_with_yaml_cpp(text);
}

}  // namespace quadsim::io::detail
