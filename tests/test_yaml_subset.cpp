// The loader's own parser for the scenario files' YAML (issue 11,
// lib/io/src/yaml_subset.hpp) against yaml-cpp: every text it reads, on the
// repository's YAML files and on mutated copies of them, is one that
// YAML::Load reads to the same tree, node by node; and each rule it follows
// (tags, marks, nulls) is shown on its own below, as is what it declines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstddef>
#include <filesystem>
#include <iostream>
#include <optional>
#include <random>
#include <string>
#include <string_view>
#include <vector>

#include "cli_runner.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "yaml_subset.hpp"
#include "yaml_subset_properties.hpp"

namespace quadsim::test {
namespace {

using io::detail::parse_yaml_subset;

const fs::path kSource(QUADSIM_SOURCE_DIR);

struct TextFile {
  std::string name;  // relative to the source folder
  std::string text;
};

/// Every YAML file in configs/ and tests/, and every saved fuzzer input.
std::vector<TextFile> repository_yaml_files() {
  std::vector<TextFile> files;
  for (const char* folder : {"configs", "tests", "fuzz"}) {
    for (const auto& entry : fs::recursive_directory_iterator(kSource / folder)) {
      if (!entry.is_regular_file()) continue;
      const fs::path& path = entry.path();
      const bool yaml = path.extension() == ".yaml" || path.extension() == ".yml";
      const bool fuzz_input = path.parent_path().filename().string().starts_with("regressions");
      if (yaml || fuzz_input) {
        files.push_back({fs::relative(path, kSource).string(), read_file(path)});
      }
    }
  }
  std::sort(files.begin(), files.end(),
            [](const TextFile& a, const TextFile& b) { return a.name < b.name; });
  return files;
}

/// The tree of `text`, which the subset parser must read as yaml-cpp does.
YAML::Node read(std::string_view text) {
  const std::optional<YAML::Node> ours = parse_yaml_subset(text);
  EXPECT_TRUE(ours.has_value()) << "declined:\n" << text;
  if (!ours) return {};
  const std::optional<std::string> broken = fuzz::broken_subset_property(text);
  EXPECT_FALSE(broken.has_value()) << *broken << "\nin:\n" << text;
  return *ours;
}

void expect_mark(const YAML::Node& node, int pos, int line, int column) {
  EXPECT_EQ(node.Mark().pos, pos);
  EXPECT_EQ(node.Mark().line, line);
  EXPECT_EQ(node.Mark().column, column);
}

// ---------------------------------------------------------------------------
// Differential: the repository's files and their mutants.

TEST(YamlSubset, ReadsEveryShippedScenarioAsYamlCppDoes) {
  std::size_t scenarios = 0;
  for (const char* folder : {"configs", "configs/beyond", "tests/configs"}) {
    for (const auto& entry : fs::directory_iterator(kSource / folder)) {
      if (entry.path().extension() != ".yaml") continue;
      SCOPED_TRACE(entry.path().string());
      read(read_file(entry.path()));
      ++scenarios;
    }
  }
  EXPECT_GE(scenarios, 16u);  // case1-4, configs/beyond, tests/configs
}

TEST(YamlSubset, ReadsTheRepositoryFilesAsYamlCppDoesOrDeclines) {
  const std::vector<TextFile> files = repository_yaml_files();
  std::size_t accepted = 0;
  for (const TextFile& file : files) {
    if (parse_yaml_subset(file.text)) ++accepted;
    const std::optional<std::string> broken = fuzz::broken_subset_property(file.text);
    EXPECT_FALSE(broken.has_value()) << file.name << ": " << *broken;
  }
  std::cout << "the subset parser read " << accepted << " of " << files.size()
            << " YAML files; yaml-cpp parses the others\n";
  EXPECT_GE(files.size(), 170u);
  EXPECT_GE(accepted, 140u);  // all of configs/ but a sweep's block list, most of tests/
}

/// One edit of `text` at `position`: a deletion, or `c` inserted or put in place.
std::string edited(std::string text, std::size_t position, int kind, char c) {
  position = std::min(position, text.size());
  if (kind == 0 && position < text.size()) {
    text.erase(position, 1);
  } else if (kind == 1 || position == text.size()) {
    text.insert(text.begin() + static_cast<std::ptrdiff_t>(position), c);
  } else {
    text[position] = c;
  }
  return text;
}

TEST(YamlSubset, ReadsMutatedFilesAsYamlCppDoesOrDeclines) {
  // YAML's indicators, blanks and breaks, and ordinary text.
  constexpr std::string_view kCharacters = " :#-[]{},\"'\t\na1~.\\!&*|>?%\r";
  constexpr int kSingleEdits = 240, kDoubleEdits = 120;
  std::mt19937 random(20240611);  // fixed: the same mutants on every run
  std::size_t mutants = 0, accepted = 0;
  for (const TextFile& file : repository_yaml_files()) {
    for (int round = 0; round < kSingleEdits + kDoubleEdits; ++round) {
      std::string text = file.text;
      for (int edit = 0; edit < (round < kSingleEdits ? 1 : 2); ++edit) {
        text = edited(std::move(text), random() % (text.size() + 1), static_cast<int>(random() % 3),
                      kCharacters[random() % kCharacters.size()]);
      }
      ++mutants;
      if (!parse_yaml_subset(text)) continue;
      ++accepted;
      const std::optional<std::string> broken = fuzz::broken_subset_property(text);
      ASSERT_FALSE(broken.has_value()) << file.name << " mutated: " << *broken << "\nin:\n" << text;
    }
  }
  std::cout << "the subset parser read " << accepted << " of " << mutants
            << " mutated YAML files as yaml-cpp does\n";
  EXPECT_GE(accepted, mutants / 10);  // it must not decline them all
}

// ---------------------------------------------------------------------------
// The rules, one at a time.

TEST(YamlSubset, TagsPlainScalarsQuestionMarkAndQuotedOnesExclamationMark) {
  const YAML::Node root = read("a: x\nb: \"x y\"\nc: 'it''s'\nd: ''\ne: \"null\"\n");
  EXPECT_EQ(root.Tag(), "?");
  EXPECT_EQ(root["a"].Tag(), "?");
  EXPECT_EQ(root["b"].Tag(), "!");
  EXPECT_EQ(root["b"].Scalar(), "x y");
  EXPECT_EQ(root["c"].Scalar(), "it's");
  EXPECT_EQ(root["d"].Scalar(), "");
  EXPECT_TRUE(root["e"].IsScalar());  // a quoted null word is text
  EXPECT_EQ(root["e"].Tag(), "!");
}

TEST(YamlSubset, KeepsInnerBlanksOfAPlainScalarAndDropsTrailingOnes) {
  const YAML::Node root = read("a: x  y   # comment\nb: [p q , r]\n");
  EXPECT_EQ(root["a"].Scalar(), "x  y");
  EXPECT_EQ(root["b"][0].Scalar(), "p q");
}

TEST(YamlSubset, ReadsTheNullWordsAsNullNodesWithoutTag) {
  const YAML::Node root = read("a: ~\nb: null\nc: Null\nd: NULL\ne: nULL\nf: [~, null]\nnull: 1\n");
  for (const char* key : {"a", "b", "c", "d"}) {
    EXPECT_TRUE(root[key].IsNull()) << key;
    EXPECT_EQ(root[key].Tag(), "") << key;
  }
  expect_mark(root["a"], 3, 0, 3);  // the word's own place
  EXPECT_TRUE(root["e"].IsScalar());
  EXPECT_TRUE(root["f"][0].IsNull());
  EXPECT_TRUE(root["f"][1].IsNull());
  const auto last = std::next(root.begin(), 6);
  EXPECT_TRUE(last->first.IsNull());  // a null word is a null key too
  expect_mark(last->first, 50, 6, 0);
}

TEST(YamlSubset, MarksABlockMapAtItsFirstKeyAndFlowCollectionsAtTheirBracket) {
  const YAML::Node root = read("# intro\n  top: 1\n  inner:\n     deep: {a: [1, 2]}\n");
  expect_mark(root, 10, 1, 2);
  EXPECT_EQ(root.Style(), YAML::EmitterStyle::Block);
  expect_mark(root["inner"], 31, 3, 5);
  EXPECT_EQ(root["inner"].Style(), YAML::EmitterStyle::Block);
  const YAML::Node flow = root["inner"]["deep"];
  expect_mark(flow, 37, 3, 11);
  EXPECT_EQ(flow.Style(), YAML::EmitterStyle::Flow);
  EXPECT_EQ(flow.Tag(), "?");
  expect_mark(flow["a"], 41, 3, 15);
  EXPECT_EQ(flow["a"].Style(), YAML::EmitterStyle::Flow);
  expect_mark(flow["a"][1], 45, 3, 19);
}

TEST(YamlSubset, MarksAnEmptyValueWhereTheNextTokenStarts) {
  // Before a key of the same map: that key.
  const YAML::Node sibling = read("a:\nb: 1\n");
  EXPECT_TRUE(sibling["a"].IsNull());
  EXPECT_EQ(sibling["a"].Tag(), "");
  expect_mark(sibling["a"], 3, 1, 0);
  // Before a line indented less: where that line's text starts, however many maps end.
  const YAML::Node dedent = read("a:\n  b:\n    c:   # nothing\n\n  # note\nd: 1\n");
  expect_mark(dedent["a"]["b"]["c"], 37, 5, 0);
}

TEST(YamlSubset, MarksAnEmptyValueAtTheEndWithColumnZero) {
  expect_mark(read("a: 1\nb:")["b"], 7, 1, 0);
  expect_mark(read("a: 1\nb:\n")["b"], 8, 2, 0);
  expect_mark(read("a: 1\nb: # c\n\n# end")["b"], 18, 3, 0);
  expect_mark(read("a:\n  b:\n")["a"]["b"], 8, 2, 0);
}

TEST(YamlSubset, KeepsBothEntriesOfARepeatedKeyInOrder) {
  const YAML::Node root = read("a: 1\nb: 2\na: 3\nm: {x: 1, x: 2}\n");
  ASSERT_EQ(root.size(), 4u);
  auto entry = root.begin();
  EXPECT_EQ((entry++)->second.Scalar(), "1");
  EXPECT_EQ((entry++)->second.Scalar(), "2");
  EXPECT_EQ(entry->first.Scalar(), "a");
  EXPECT_EQ(entry->second.Scalar(), "3");
  EXPECT_EQ(root["m"].size(), 2u);
}

TEST(YamlSubset, ReadsAValueAloneAsAnOverrideGivesIt) {
  expect_mark(read("0.01"), 0, 0, 0);
  EXPECT_EQ(read("-1.5e-3").Scalar(), "-1.5e-3");
  EXPECT_EQ(read("[0.1, 0.2]").size(), 2u);
  EXPECT_EQ(read("{default: 1.0, z: 2}\n# trailing comment\n").size(), 2u);
  EXPECT_EQ(read("\"quoted: text\"").Tag(), "!");
  EXPECT_TRUE(read("~").IsNull());
}

TEST(YamlSubset, ReadsCommentsAndBlankLinesAnywhere) {
  const YAML::Node root =
      read("# head\n\nname: x # after a value\n   # indented\n#\nsub:   # after a key\n"
           "  # inside\n\n  k: {a: 1}  # after a flow map\n  j: 'q' #\n");
  EXPECT_EQ(root["sub"]["k"]["a"].Scalar(), "1");
  EXPECT_EQ(root["sub"]["j"].Scalar(), "q");
}

TEST(YamlSubset, ReadsEmptyFlowCollections) {
  const YAML::Node root = read("a: {}\nb: [ ]\nc: [{}, []]\n");
  EXPECT_TRUE(root["a"].IsMap());
  EXPECT_EQ(root["a"].size(), 0u);
  EXPECT_TRUE(root["b"].IsSequence());
  expect_mark(root["c"][1], 21, 2, 8);
}

TEST(YamlSubset, PassesNonAsciiBytesInQuotedScalarsAndCommentsThrough) {
  const YAML::Node root = read("a: \"caf\xe9 \xc2\xa7 12\"  # \xff\xfe\n");
  EXPECT_EQ(root["a"].Scalar(), "caf\xe9 \xc2\xa7 12");
}

TEST(YamlSubset, DeclinesWhatItDoesNotReproduce) {
  const char* const outside[] = {
      "",                            // no document
      "# only a comment\n",          //
      "a:\tb\n",                     // tabs
      "a: b\r\nc: d\r\n",            // carriage returns
      "%YAML 1.2\n---\na: b\n",      // directives and document markers
      "---\na: b\n",                 //
      "a: b\n...\n",                 //
      "a: &x 1\nb: *x\n",            // anchors, aliases
      "a: !!str 1\n",                // tags
      "a: |\n  text\n",              // block scalars
      "a: >\n  text\n",              //
      "a: [1,\n  2]\n",              // flow collections over lines
      "a: {b: 1\n  }\n",             //
      "a: b\n  c\n",                 // a plain scalar over lines
      "a:\n  text\n",                // a value on the line below
      "? a\n: b\n",                  // complex keys
      "\"a\": 1\n",                  // quoted keys
      "a b: 1\n",                    // keys with blanks
      "a: \"x\\ty\"\n",              // backslash escapes
      "a: [1, 2,]\n",                // a trailing comma
      "a: {b: , c: 1}\n",            // flow entries without a value
      "a: {b}\n",                    //
      "a: {b:1}\n",                  //
      "a: [b: 1]\n",                 // a map inside a flow list
      "- a\n- b\n",                  // block lists
      "a:\n- b\n",                   //
      "a: b: c\n",                   // a second ':' on a line
      "a: b#c\n",                    // '#' inside a plain scalar
      "a: 'b'c\n",                   // text after a quoted scalar
      "a: [1] 2\n",                  // text after a flow collection
      "a:\n    b: 1\n  c: 2\n",      // an indentation that matches no map
      "  a: 1\nb: 2\n",              // a line left of the first key
      "0.01\n# c\n",                 // a line after a plain value alone
      "[1]\nx\n",                    // text after a value alone
      "a: \xc3\xa9\n",               // non-ASCII plain scalars
      "\xef\xbb\xbf" "a: 1\n",       // a byte-order mark
      "a: \"x\x04y\"\n",             // control characters (0x04 ends yaml-cpp's stream)
      "a: 1 # x\x01\n",              //
      "a: -\n",                      // '-' before a line end
      "a: [-]\n",                    //
  };
  for (const char* text : outside) {
    EXPECT_FALSE(parse_yaml_subset(text).has_value()) << text;
  }
  // A key yaml-cpp may not take as a simple key (1024 bytes to its ':').
  EXPECT_FALSE(parse_yaml_subset(std::string(1001, 'k') + ": 1\n").has_value());
  read(std::string(1000, 'k') + ": 1\n");
  // Deeper than the Screener accepts: yaml-cpp's tree gives its refusal.
  const auto nested = [](int depth) {
    return "a: " + std::string(depth, '[') + std::string(depth, ']');
  };
  EXPECT_FALSE(parse_yaml_subset(nested(io::kMaxNesting)).has_value());
  read(nested(io::kMaxNesting - 1));
}

}  // namespace
}  // namespace quadsim::test
