// The YAML that scenario files are written in, parsed at a few instructions a
// byte (issue 11). Every rule here is the outcome of yaml-cpp 0.7's scanner
// and parser on the same text, checked node by node against YAML::Load by
// tests/test_yaml_subset.cpp; where the outcome would take more than these
// rules to reproduce, the text is declined and yaml-cpp parses it.
//
// The subset, line by line: blank lines; comment lines; and lines of a block
// map, `key: value` or `key:` with the value's block map on the lines below,
// indented by spaces. A key is a plain word. A value is a plain scalar of
// the characters is_plain_char() admits and inner blanks, a quoted scalar on
// one line (no backslash escapes), or a flow map or list on one line whose
// items are such values. A comment follows a blank. A document may also be
// one such value alone (a `--set` value). Internal to quadsim_io.
#include "yaml_subset.hpp"

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::io::detail {
namespace {
struct SubsetTree;  // names the as_if specialisation below
}  // namespace
}  // namespace quadsim::io::detail

namespace YAML {
/// The one door that yaml-cpp's public API lacks: a Node wraps a tree of
/// detail::node only through a private constructor, and Node befriends every
/// as_if<T, S>, so this specialisation for a type of ours may call it. The
/// tree is built as yaml-cpp's NodeBuilder builds it (create_node, set_mark,
/// set_scalar/set_tag, insert/push_back, all public members of detail::node),
/// so nodes, marks and entry order are those of YAML::Load.
template <>
struct as_if<quadsim::io::detail::SubsetTree, void> {
  static Node wrap(detail::node& root, const detail::shared_memory_holder& memory) {
    return Node(root, memory);
  }
};
}  // namespace YAML

namespace quadsim::io::detail {
namespace {

using TreeNode = YAML::detail::node;

/// Thrown where the text leaves the subset; parse_yaml_subset() returns nullopt.
struct Declined {};

/// yaml-cpp reads a simple key only if its ':' is within 1024 bytes of its start.
constexpr std::size_t kLongestKey = 1000;

/// The characters of plain scalars and keys: those of numbers, names and
/// paths, and none of YAML's indicators, so that a plain scalar can only end
/// at a line end, at a blank before '#', or in a flow at ',', ']' or '}'.
bool is_plain_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '.' || c == '-' || c == '+' || c == '/' || c == '~';
}

bool is_key_start(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}

/// Control characters and DEL: not text to yaml-cpp (0x04 ends its stream), or
/// not in the subset (tabs, carriage returns), or a line's end.
bool is_control(char c) {
  const auto byte = static_cast<unsigned char>(c);
  return byte < 0x20 || byte == 0x7f;
}

/// The plain scalars that yaml-cpp makes null nodes (its IsNullString).
bool names_null(std::string_view text) {
  return text == "~" || text == "null" || text == "Null" || text == "NULL";
}

enum class Context { block, flow };

class SubsetParser {
 public:
  explicit SubsetParser(std::string_view text)
      : text_(text), memory_(std::make_shared<YAML::detail::memory_holder>()) {}

  YAML::Node parse() {
    if (!next_content_line()) throw Declined{};  // no document: left to yaml-cpp
    TreeNode* root = nullptr;
    if (starts_block_map()) {
      root = &block_map(column());
    } else {
      // One value alone. yaml-cpp folds the lines below a plain one into it
      // ("0.01\nx" is "0.01 x"), so nothing may follow that.
      const bool plain = peek() != '[' && peek() != '{' && peek() != '"' && peek() != '\'';
      root = &inline_value(Context::block);
      finish_line();
      if (plain && !at_end()) throw Declined{};
      next_content_line();
    }
    // yaml-cpp's Load ends the document with its first node ("[1]\nx" is [1]).
    if (!at_end()) throw Declined{};
    return YAML::as_if<SubsetTree, void>::wrap(*root, memory_);
  }

 private:
  // -- Nodes, as NodeBuilder makes them: a mark first, then the content.

  TreeNode& new_node(std::size_t at) { return new_node(mark_at(at)); }
  TreeNode& new_node(const YAML::Mark& mark) {
    TreeNode& node = memory_->create_node();
    node.set_mark(mark);
    return node;
  }

  TreeNode& null_node(const YAML::Mark& mark) {
    TreeNode& node = new_node(mark);
    node.set_null();
    return node;
  }

  TreeNode& scalar_node(std::size_t at, std::string_view text, bool quoted) {
    TreeNode& node = new_node(at);
    node.set_scalar(std::string(text));
    node.set_tag(quoted ? quoted_tag_ : plain_tag_);
    return node;
  }

  /// A plain scalar or a key: null for yaml-cpp's null words.
  TreeNode& plain_node(std::size_t at, std::string_view text) {
    if (names_null(text)) return null_node(mark_at(at));
    return scalar_node(at, text, false);
  }

  TreeNode& collection_node(std::size_t at, YAML::NodeType::value type,
                            YAML::EmitterStyle::value style) {
    // Deeper than the Screener accepts: its refusal then comes from yaml-cpp's tree.
    if (++depth_ > kMaxNesting) throw Declined{};
    TreeNode& node = new_node(at);
    node.set_type(type);
    node.set_tag(plain_tag_);
    node.set_style(style);
    return node;
  }

  // -- Block maps.

  /// Whether the line goes on with a key: a word, ':' and a blank or the line's end.
  [[nodiscard]] bool starts_block_map() const {
    std::size_t end = pos_;
    while (end < text_.size() && is_plain_char(text_[end])) ++end;
    if (end == pos_ || end >= text_.size() || text_[end] != ':') return false;
    return end + 1 == text_.size() || text_[end + 1] == ' ' || text_[end + 1] == '\n';
  }

  /// The block map whose keys start at `indent`, from its first key to the
  /// first line indented less (or the end).
  TreeNode& block_map(std::size_t indent) {
    TreeNode& map = collection_node(pos_, YAML::NodeType::Map, YAML::EmitterStyle::Block);
    while (true) {
      TreeNode& key = key_node(Context::block);
      TreeNode& value = block_value(indent);
      map.insert(key, value, memory_);
      if (at_end() || column() < indent) break;
      if (column() > indent) throw Declined{};  // not where a key may be
    }
    --depth_;
    return map;
  }

  /// The value after a block map's `key:`, up to the next line with content.
  TreeNode& block_value(std::size_t indent) {
    skip_blanks();
    if (!at_end() && peek() != '\n' && peek() != '#') {
      TreeNode& value = inline_value(Context::block);
      finish_line();
      next_content_line();
      return value;
    }
    finish_line();
    if (!next_content_line()) {
      // yaml-cpp marks the null with the end of its stream, the column reset.
      YAML::Mark end;
      end.pos = static_cast<int>(text_.size());
      end.line = line_;
      end.column = 0;
      return null_node(end);
    }
    if (column() > indent) {
      if (!starts_block_map()) throw Declined{};
      return block_map(column());
    }
    // Marked where the token after it starts: the next key, or the map's end there.
    return null_node(mark_at(pos_));
  }

  /// A word and its ':', which must be followed by a blank (or, in a block
  /// map, the line's end).
  TreeNode& key_node(Context context) {
    const std::size_t start = pos_;
    if (!is_key_start(peek())) throw Declined{};
    while (is_plain_char(peek())) ++pos_;
    if (pos_ - start > kLongestKey || peek() != ':') throw Declined{};
    ++pos_;
    const bool blank_follows = peek() == ' ';
    if (!blank_follows && !(context == Context::block && (at_end() || peek() == '\n'))) {
      throw Declined{};
    }
    return plain_node(start, text_.substr(start, pos_ - 1 - start));
  }

  // -- Values on one line.

  TreeNode& inline_value(Context context) {
    switch (peek()) {
      case '[': return flow_sequence();
      case '{': return flow_map();
      case '"':
      case '\'': return quoted_scalar();
      default: return plain_scalar(context);
    }
  }

  /// A flow list or map on one line, from its opening bracket past `close`,
  /// its items read by read_item(collection) between separators.
  template <class ReadItem>
  TreeNode& flow_collection(YAML::NodeType::value type, char close, ReadItem&& read_item) {
    TreeNode& collection = collection_node(pos_, type, YAML::EmitterStyle::Flow);
    ++pos_;
    skip_blanks();
    if (peek() != close) {
      do {
        read_item(collection);
      } while (flow_separator(close));
    }
    ++pos_;
    --depth_;
    return collection;
  }

  TreeNode& flow_sequence() {
    return flow_collection(YAML::NodeType::Sequence, ']', [&](TreeNode& sequence) {
      sequence.push_back(inline_value(Context::flow), memory_);
    });
  }

  TreeNode& flow_map() {
    return flow_collection(YAML::NodeType::Map, '}', [&](TreeNode& map) {
      TreeNode& key = key_node(Context::flow);
      skip_blanks();
      map.insert(key, inline_value(Context::flow), memory_);
    });
  }

  /// After a flow item: true at a ',' before another item, false at `close`
  /// (left for the caller). Anything else, and a ',' before `close`, which
  /// yaml-cpp takes without an item, declines.
  bool flow_separator(char close) {
    skip_blanks();
    if (peek() == close) return false;
    if (peek() != ',') throw Declined{};
    ++pos_;
    skip_blanks();
    if (peek() == close) throw Declined{};
    return true;
  }

  /// A plain scalar, its inner blanks kept and the trailing ones dropped.
  TreeNode& plain_scalar(Context context) {
    const std::size_t start = pos_;
    // A '-' before a blank or a line end starts a list entry instead.
    if (!is_plain_char(peek()) || (peek() == '-' && !is_plain_char(peek(1)))) throw Declined{};
    std::size_t end = pos_;
    for (; pos_ < text_.size() && (is_plain_char(text_[pos_]) || text_[pos_] == ' '); ++pos_) {
      if (text_[pos_] != ' ') end = pos_ + 1;
    }
    const char stop = peek();
    const bool ends_here = context == Context::block
                               ? at_end() || stop == '\n' || (stop == '#' && text_[pos_ - 1] == ' ')
                               : stop == ',' || stop == ']' || stop == '}';
    if (!ends_here) throw Declined{};
    return plain_node(start, text_.substr(start, end - start));
  }

  /// A quoted scalar on one line: '' stands for ' in single quotes; a
  /// backslash escape in double quotes declines.
  TreeNode& quoted_scalar() {
    const std::size_t start = pos_;
    const char quote = text_[pos_++];
    std::string value;
    std::size_t run = pos_;  // the start of the text not yet in `value`
    while (true) {
      if (at_end() || is_control(peek()) || (quote == '"' && peek() == '\\')) throw Declined{};
      if (peek() == quote) {
        value.append(text_, run, pos_ - run);
        ++pos_;
        if (quote != '\'' || peek() != '\'') break;
        run = pos_++;  // the second quote of '' is the text
        continue;
      }
      ++pos_;
    }
    return scalar_node(start, value, true);
  }

  // -- Lines.

  /// After a value: blanks, a comment after a blank, then the line's end.
  void finish_line() {
    skip_blanks();
    if (peek() == '#') {
      if (text_[pos_ - 1] != ' ') throw Declined{};
      skip_comment();
    }
    if (at_end()) return;
    if (peek() != '\n') throw Declined{};
    next_line();
  }

  /// Moves to the first character of the next line with more than blanks and
  /// a comment; false at the end of the text.
  bool next_content_line() {
    while (!at_end()) {
      skip_blanks();
      if (peek() == '#') skip_comment();
      if (at_end()) return false;
      if (peek() != '\n') {
        // Document markers are left to yaml-cpp.
        const std::string_view rest = text_.substr(pos_);
        if (pos_ == line_start_ && (rest.starts_with("---") || rest.starts_with("..."))) {
          throw Declined{};
        }
        return true;
      }
      next_line();
    }
    return false;
  }

  void skip_comment() {
    for (; !at_end() && peek() != '\n'; ++pos_) {
      if (is_control(peek())) throw Declined{};
    }
  }

  void skip_blanks() {
    while (peek() == ' ') ++pos_;
  }

  void next_line() {
    ++pos_;
    ++line_;
    line_start_ = pos_;
  }

  [[nodiscard]] bool at_end() const { return pos_ >= text_.size(); }
  /// The character at pos_ + ahead, '\0' past the end (a NUL in the text declines anyway).
  [[nodiscard]] char peek(std::size_t ahead = 0) const {
    return pos_ + ahead < text_.size() ? text_[pos_ + ahead] : '\0';
  }
  [[nodiscard]] std::size_t column() const { return pos_ - line_start_; }

  [[nodiscard]] YAML::Mark mark_at(std::size_t at) const {
    YAML::Mark mark;
    mark.pos = static_cast<int>(at);
    mark.line = line_;
    mark.column = static_cast<int>(at - line_start_);
    return mark;
  }

  std::string_view text_;
  YAML::detail::shared_memory_holder memory_;
  std::size_t pos_ = 0;
  std::size_t line_start_ = 0;
  int line_ = 0;
  int depth_ = 0;
  const std::string plain_tag_ = "?";   // yaml-cpp's non-specific tags
  const std::string quoted_tag_ = "!";
};

}  // namespace

std::optional<YAML::Node> parse_yaml_subset(std::string_view text) {
  try {
    return SubsetParser(text).parse();
  } catch (const Declined&) {
    return std::nullopt;
  }
}

}  // namespace quadsim::io::detail
