// Bad input end to end (docs/reliability.md). The corpus tests/bad_configs/ of malformed and
// hostile scenarios runs through the quadsim executable: each is refused with the
// exit code and the message that its row of expected.tsv gives, as one short
// line, with nothing in its folder created or changed. Also: files given to
// `metrics` and `check` that are not readable quadsim results, and the inputs the
// fuzzer once broke the loader with (fuzz/regressions/).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <filesystem>
#include <optional>
#include <ostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_runner.hpp"
#include "loader_properties.hpp"
#include "quadsim/io/scenario_yaml.hpp"

namespace quadsim::test {
namespace {

const fs::path kCorpus = fs::path(QUADSIM_SOURCE_DIR) / "tests" / "bad_configs";
const fs::path kExpected = kCorpus / "expected.tsv";
const fs::path kFuzzRegressions = fs::path(QUADSIM_SOURCE_DIR) / "fuzz" / "regressions";

/// One row of expected.tsv.
struct BadConfig {
  std::string file;
  int exit_code = -1;
  std::string message;                 // a part of the error line
  std::vector<std::string> arguments;  // after `quadsim run FILE`
};

void PrintTo(const BadConfig& bad, std::ostream* out) { *out << bad.file; }

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t end = text.find(separator, start);
    parts.push_back(text.substr(start, end - start));
    if (end == std::string::npos) return parts;
    start = end + 1;
  }
}

/// The table's rows; a malformed row becomes a case that fails and says why.
std::vector<BadConfig> read_expected() {
  std::vector<BadConfig> cases;
  std::istringstream table(read_file(kExpected));
  std::string line;
  while (std::getline(table, line)) {
    if (line.empty() || line[0] == '#') continue;
    const std::vector<std::string> columns = split(line, '\t');
    BadConfig bad;
    bad.file = columns[0];
    int exit_code = -1;
    const bool well_formed =
        columns.size() >= 3 && columns.size() <= 4 &&
        std::from_chars(columns[1].data(), columns[1].data() + columns[1].size(), exit_code).ec ==
            std::errc{};
    if (!well_formed) {
      bad.message = "malformed row in expected.tsv: " + line;
    } else {
      bad.exit_code = exit_code;
      bad.message = columns[2];
      if (columns.size() == 4) bad.arguments = split(columns[3], ' ');
    }
    cases.push_back(bad);
  }
  return cases;
}

/// An error is one line, "quadsim: error: ...", short enough to read.
::testing::AssertionResult is_one_error_line(const std::string& err) {
  if (std::count(err.begin(), err.end(), '\n') != 1 || !err.ends_with('\n')) {
    return ::testing::AssertionFailure() << "not exactly one line: " << err;
  }
  if (!err.starts_with("quadsim: error: ")) {
    return ::testing::AssertionFailure() << "not an error line: " << err;
  }
  if (err.size() > fuzz::kMaxMessageLength) {
    return ::testing::AssertionFailure() << err.size() << " bytes long: " << err;
  }
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

// ---------------------------------------------------------------------------
// The corpus

class BadConfigs : public ::testing::TestWithParam<BadConfig> {};

TEST_P(BadConfigs, AreRefusedInOneLineAndTouchNothing) {
  const BadConfig& bad = GetParam();
  ASSERT_NE(bad.exit_code, -1) << bad.message;
  // GIVEN a folder holding only the scenario
  const ScratchFolder folder;
  fs::copy_file(kCorpus / bad.file, folder / bad.file);
  const Snapshot before = snapshot(folder.path());
  // WHEN it is run there (a default output would go to results/ in the folder)
  std::vector<std::string> args = {"run", bad.file};
  args.insert(args.end(), bad.arguments.begin(), bad.arguments.end());
  const Outcome outcome = run_quadsim(folder.path(), args);
  // THEN it is refused with its exit code and message, and nothing changed
  EXPECT_EQ(outcome.exit_code, bad.exit_code) << outcome.err;
  EXPECT_EQ(outcome.out, "");
  EXPECT_TRUE(is_one_error_line(outcome.err));
  EXPECT_TRUE(contains(outcome.err, bad.message));
  const Snapshot after = snapshot(folder.path());
  EXPECT_TRUE(after == before) << "the folder changed; it now holds "
                               << ::testing::PrintToString(entry_names(folder.path()));
}

std::string case_name(const ::testing::TestParamInfo<BadConfig>& info) {
  std::string name = fs::path(info.param.file).stem().string();
  std::replace_if(
      name.begin(), name.end(), [](char c) { return !std::isalnum(static_cast<unsigned char>(c)); },
      '_');
  return name;
}

INSTANTIATE_TEST_SUITE_P(Corpus, BadConfigs, ::testing::ValuesIn(read_expected()), case_name);

TEST(BadConfigCorpus, EveryFileHasOneRowAndTheCorpusIsLarge) {
  std::vector<std::string> files;
  for (const fs::directory_entry& entry : fs::directory_iterator(kCorpus)) {
    if (entry.path() != kExpected) files.push_back(entry.path().filename().string());
  }
  std::vector<std::string> rows;
  for (const BadConfig& bad : read_expected()) rows.push_back(bad.file);
  std::sort(files.begin(), files.end());
  std::sort(rows.begin(), rows.end());
  EXPECT_EQ(rows, files) << "expected.tsv and the files of tests/bad_configs/ differ";
  EXPECT_GE(rows.size(), 40U);
}

// ---------------------------------------------------------------------------
// Limits seen from both sides

TEST(TrajectoryLimit, GivesWayToEveryAndNoTrajectory) {
  const ScratchFolder folder;
  const std::string huge = (kCorpus / "huge_trajectory.yaml").string();
  // 1e10 steps: every 3242nd row fits in 2 GiB, every 3241st does not.
  EXPECT_EQ(run_quadsim(folder.path(), {"validate", huge, "--set", "output.every=3242"}).exit_code,
            0);
  const Outcome over = run_quadsim(folder.path(), {"validate", huge, "--set", "output.every=3241"});
  EXPECT_EQ(over.exit_code, 2);
  EXPECT_TRUE(contains(over.err, "over the 2 GiB limit"));
  EXPECT_EQ(
      run_quadsim(folder.path(), {"validate", huge, "--set", "output.trajectory=false"}).exit_code,
      0);
}

TEST(ScenarioSizeLimit, OneMebibyteIsReadAndOneByteMoreIsNot) {
  const ScratchFolder folder;
  const std::string scenario = "name: big\nsimulation: {duration: 0.01}\n# ";
  const std::string padding(io::kMaxScenarioBytes - scenario.size() - 1, 'x');
  write_file(folder / "largest.yaml", scenario + padding + "\n");
  ASSERT_EQ(fs::file_size(folder / "largest.yaml"), io::kMaxScenarioBytes);
  EXPECT_EQ(run_quadsim(folder.path(), {"validate", "largest.yaml"}).exit_code, 0);

  write_file(folder / "too_large.yaml", scenario + padding + "x\n");
  const Snapshot before = snapshot(folder.path());
  const Outcome o = run_quadsim(folder.path(), {"run", "too_large.yaml"});
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_TRUE(is_one_error_line(o.err));
  EXPECT_TRUE(contains(o.err, "too_large.yaml: the file is larger than the 1 MiB accepted"));
  EXPECT_TRUE(snapshot(folder.path()) == before);
}

TEST(OutputPath, AnExistingNonRegularFileIsRefusedAndKept) {
  // Renaming the result over it would replace it; -o /dev/null as root would
  // replace the device. A pipe in the test's folder stands in for it.
  const ScratchFolder folder;
  write_file(folder / "s.yaml", "name: s\nsimulation: {duration: 0.01}\n");
  ASSERT_EQ(::mkfifo((folder / "pipe").c_str(), 0644), 0);
  const Outcome o = run_quadsim(folder.path(), {"run", "s.yaml", "-o", "pipe"});
  EXPECT_EQ(o.exit_code, 4);
  EXPECT_TRUE(contains(o.err, "the output 'pipe' exists and is not a regular file"));
  EXPECT_TRUE(fs::is_fifo(folder / "pipe"));
  EXPECT_EQ(entry_names(folder.path()), (std::vector<std::string>{"pipe", "s.yaml"}));
}

// ---------------------------------------------------------------------------
// Files that are not readable quadsim results, given to `metrics` and `check`

class BadResults : public ::testing::Test {
 protected:
  void SetUp() override {
    write_file(folder_ / "s.yaml", "name: s\nsimulation: {duration: 0.01}\n");
    const Outcome run =
        run_quadsim(folder_.path(), {"run", "s.yaml", "--format", "csv", "-o", "good.h5"});
    ASSERT_EQ(run.exit_code, 0) << run.err;
    write_file(folder_ / "golden.csv", run.out);
  }

  /// Both readers refuse `result` with exit code 4 and `message` in one line.
  void expect_refused(const std::string& result, const std::string& message) const {
    for (const std::vector<std::string>& args :
         {std::vector<std::string>{"metrics", result},
          std::vector<std::string>{"check", result, "golden.csv"}}) {
      const Outcome o = run_quadsim(folder_.path(), args);
      EXPECT_EQ(o.exit_code, 4) << args[0] << ": " << o.err;
      EXPECT_EQ(o.out, "") << args[0];
      EXPECT_TRUE(is_one_error_line(o.err)) << args[0];
      EXPECT_TRUE(contains(o.err, message)) << args[0];
    }
  }

  /// Runs a Python snippet with h5py on the folder; false when h5py is missing.
  bool run_h5py(const std::string& code) const {
    const std::string command = "cd '" + folder_.path().string() +
                                "' && /usr/bin/python3 -c 'import h5py, numpy\n" + code +
                                "' >/dev/null 2>&1";
    return std::system(command.c_str()) == 0;
  }

  ScratchFolder folder_;
};

TEST_F(BadResults, MissingFile) {
  expect_refused("missing.h5", "cannot read results file 'missing.h5': No such file or directory");
}

TEST_F(BadResults, Folder) {
  fs::create_directory(folder_ / "folder.h5");
  expect_refused("folder.h5", "cannot read results file 'folder.h5': Is a directory");
}

TEST_F(BadResults, EmptyFile) {
  write_file(folder_ / "empty.h5", "");
  expect_refused("empty.h5", "'empty.h5' is not an HDF5 file");
}

TEST_F(BadResults, TextFile) {
  expect_refused("golden.csv", "'golden.csv' is not an HDF5 file");
}

TEST_F(BadResults, TruncatedResult) {
  const std::string contents = read_file(folder_ / "good.h5");
  write_file(folder_ / "truncated.h5", contents.substr(0, contents.size() / 2));
  expect_refused("truncated.h5", "cannot read results file 'truncated.h5': truncated or corrupt");
}

TEST_F(BadResults, Hdf5FileOfAnotherProgram) {
  if (!run_h5py("h5py.File(\"other.h5\", \"w\").create_dataset(\"x\", data=[1.0, 2.0])")) {
    GTEST_SKIP() << "python3 with h5py is needed to write a foreign HDF5 file";
  }
  expect_refused("other.h5", "'other.h5' is not a quadsim result (no 'format' attribute)");
}

TEST_F(BadResults, NewerFormatVersion) {
  if (!run_h5py("import shutil\nshutil.copy(\"good.h5\", \"newer.h5\")\n"
                "h5py.File(\"newer.h5\", \"r+\").attrs[\"format_version\"] = numpy.int32(2)")) {
    GTEST_SKIP() << "python3 with h5py is needed to change format_version";
  }
  expect_refused("newer.h5", "'newer.h5' was written by a newer quadsim (format_version 2; "
                             "this build reads 1)");
}

TEST_F(BadResults, GoldenTableThatIsNotCsv) {
  fs::copy_file(fs::path(QUADSIM_SOURCE_DIR) / "tests" / "bad_configs" / "binary_garbage.yaml",
                folder_ / "garbage.csv");
  const Outcome o = run_quadsim(folder_.path(), {"check", "good.h5", "garbage.csv"});
  EXPECT_EQ(o.exit_code, 4) << o.err;
  EXPECT_TRUE(is_one_error_line(o.err));
  EXPECT_TRUE(contains(o.err, "garbage.csv"));
}

// ---------------------------------------------------------------------------
// The fuzzer's properties (fuzz/loader_properties.hpp) in every build: on the
// inputs that once broke them (scripts/fuzz.sh saves those), on the corpus and on
// the shipped scenarios.

void expect_loader_properties_on(const fs::path& folder) {
  std::size_t inputs = 0;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file()) continue;
    const std::optional<std::string> broken = fuzz::broken_loader_property(read_file(entry.path()));
    EXPECT_FALSE(broken.has_value()) << entry.path() << ": " << broken.value_or("");
    ++inputs;
  }
  EXPECT_GT(inputs, 0U) << folder << " is empty";
}

TEST(LoaderProperties, HoldOnTheFuzzRegressions) { expect_loader_properties_on(kFuzzRegressions); }

TEST(LoaderProperties, HoldOnTheBadConfigs) { expect_loader_properties_on(kCorpus); }

TEST(LoaderProperties, HoldOnTheShippedConfigs) {
  expect_loader_properties_on(fs::path(QUADSIM_SOURCE_DIR) / "configs");
}

}  // namespace
}  // namespace quadsim::test
