// The quadsim executable end to end: commands, output formats, exit codes
// (SPEC §8) and the scenario stored in a result running again.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

#include "quadsim/io/result_file.hpp"

namespace quadsim {
namespace {

namespace fs = std::filesystem;

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

std::string read_file(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    // The pid too: other checkouts on the machine run the same tests at once.
    dir_ = fs::temp_directory_path() /
           (std::string("quadsim_cli_") + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  /// Runs `quadsim ARGS` (a shell word list) in the source tree.
  Outcome quadsim(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string command = "cd '" + std::string(QUADSIM_SOURCE_DIR) + "' && '" +
                                std::string(QUADSIM_BINARY) + "' " + args + " >'" +
                                out.string() + "' 2>'" + err.string() + "' </dev/null";
    const int status = std::system(command.c_str());
    return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, read_file(out), read_file(err)};
  }

  fs::path write(const std::string& name, const std::string& text) const {
    std::ofstream(dir_ / name) << text;
    return dir_ / name;
  }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }

  fs::path dir_;
};

const std::string kShortCase3 = "configs/case3.yaml --set simulation.duration=0.5";

TEST_F(Cli, RunPrintsTheThreeTablesAndWritesTheResult) {
  const Outcome o = quadsim(kShortCase3 + " -o " + path("r.h5"));
  ASSERT_EQ(o.exit_code, 0) << o.err;
  for (const char* heading : {"Tracking error", "Disturbance reconstruction", "Control effort"}) {
    EXPECT_NE(o.out.find(heading), std::string::npos) << heading;
  }
  EXPECT_NE(o.out.find("total_variation"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "r.h5"));
  const io::StoredResult stored = io::read_result(dir_ / "r.h5");
  EXPECT_EQ(stored.status, "completed");
  EXPECT_EQ(stored.steps, 5000);
  EXPECT_EQ(stored.scenario_name, "case3");
}

TEST_F(Cli, RunSubcommandIsTheSameAsTheDefault) {
  const Outcome a = quadsim(kShortCase3 + " --format csv -o " + path("a.h5"));
  const Outcome b = quadsim("run " + kShortCase3 + " --format csv -o " + path("b.h5"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
}

TEST_F(Cli, CsvAndJsonFormats) {
  const Outcome csv = quadsim(kShortCase3 + " --no-trajectory --format csv -o " + path("r.h5"));
  ASSERT_EQ(csv.exit_code, 0) << csv.err;
  EXPECT_EQ(csv.out.rfind("table,name,metric,value\ntracking,phi,ISE,", 0), 0u) << csv.out;
  // 6 x 6 tracking + 6 x 4 disturbance + 6 x 3 control numbers, plus the header.
  EXPECT_EQ(std::count(csv.out.begin(), csv.out.end(), '\n'), 1 + 36 + 24 + 18);
  const Outcome json = quadsim(kShortCase3 + " --no-trajectory --format json -o " + path("r.h5"));
  ASSERT_EQ(json.exit_code, 0) << json.err;
  EXPECT_NE(json.out.find("\"disturbance\": {"), std::string::npos);
  EXPECT_NE(json.out.find("\"uy\": {\"total_variation\": "), std::string::npos);
}

TEST_F(Cli, MetricsReprintsTheStoredTables) {
  const Outcome run = quadsim(kShortCase3 + " --format csv -o " + path("r.h5"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Outcome metrics = quadsim("metrics " + path("r.h5") + " --format csv");
  ASSERT_EQ(metrics.exit_code, 0) << metrics.err;
  EXPECT_EQ(metrics.out, run.out);
}

TEST_F(Cli, StoredScenarioRunsAgainToIdenticalMetrics) {
  // GIVEN a result made with overrides on the command line
  const Outcome first =
      quadsim(kShortCase3 + " --set controller.k1=0.8 --every 7 --format csv -o " + path("a.h5"));
  ASSERT_EQ(first.exit_code, 0) << first.err;
  // WHEN its scenario_yaml attribute is run again (to another file)
  write("again.yaml", io::read_result(dir_ / "a.h5").scenario_yaml);
  const Outcome again =
      quadsim(path("again.yaml") + " --format csv -o " + path("b.h5"));
  // THEN the metrics are identical to the last digit
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(again.out, first.out);
}

TEST_F(Cli, CheckPassesOnItselfAndFailsWithADiff) {
  const Outcome run = quadsim(kShortCase3 + " --format csv -o " + path("r.h5"));
  ASSERT_EQ(run.exit_code, 0) << run.err;
  write("golden.csv", run.out);
  const Outcome same = quadsim("check " + path("r.h5") + " " + path("golden.csv"));
  EXPECT_EQ(same.exit_code, 0) << same.out << same.err;
  EXPECT_NE(same.out.find("all 78 metrics match"), std::string::npos) << same.out;

  // Change one number by 1 % relative.
  std::string altered = run.out;
  const std::string key = "tracking,x,ISE,";
  const auto at = altered.find(key) + key.size();
  const auto end = altered.find('\n', at);
  const double value = std::stod(altered.substr(at, end - at));
  altered.replace(at, end - at, std::to_string(value * 1.01));
  write("altered.csv", altered);
  const Outcome differs = quadsim("check " + path("r.h5") + " " + path("altered.csv"));
  EXPECT_EQ(differs.exit_code, 1);
  EXPECT_NE(differs.out.find("tracking     x      ISE"), std::string::npos) << differs.out;
  EXPECT_NE(differs.out.find("1 of 78 metrics differ"), std::string::npos) << differs.out;
  // A tolerance that covers it passes.
  EXPECT_EQ(quadsim("check " + path("r.h5") + " " + path("altered.csv") + " --rtol 0.02").exit_code,
            0);
}

TEST_F(Cli, ValidateChecksWithoutRunning) {
  const Outcome ok = quadsim("validate configs/case1.yaml");
  EXPECT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_NE(ok.out.find("ok (150000 steps"), std::string::npos) << ok.out;
  // Case 1 has k1 = 1 below the disturbance bound without compensation.
  EXPECT_NE(ok.err.find("warning: controller.k1.phi"), std::string::npos) << ok.err;
  const Outcome bad = quadsim("validate configs/case1.yaml --set controller.k1=-1");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("controller.k1"), std::string::npos) << bad.err;
}

TEST_F(Cli, BadScenarioIsExitTwoAndWritesNothing) {
  const fs::path scenario = write("bad.yaml", "name: bad\ncontroller:\n  k11: 0.8\n");
  const Outcome o = quadsim(scenario.string() + " -o " + path("out.h5"));
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("bad.yaml:3:3"), std::string::npos) << o.err;
  EXPECT_NE(o.err.find("did you mean 'k1'"), std::string::npos) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "out.h5"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}), 3)
      << "only bad.yaml and the captured output";
}

TEST_F(Cli, UsageErrorsAreExitTwo) {
  EXPECT_EQ(quadsim("").exit_code, 2);
  EXPECT_EQ(quadsim("configs/case3.yaml --no-such-flag").exit_code, 2);
  EXPECT_EQ(quadsim("configs/case3.yaml --format xml").exit_code, 2);
  EXPECT_EQ(quadsim("configs/case3.yaml --every 0").exit_code, 2);
  EXPECT_EQ(quadsim("check only_one_argument.h5").exit_code, 2);
}

TEST_F(Cli, HelpAndVersion) {
  for (const char* command : {"--help", "run --help", "validate --help", "metrics --help",
                              "check --help"}) {
    const Outcome o = quadsim(command);
    EXPECT_EQ(o.exit_code, 0) << command;
    EXPECT_NE(o.out.find("Usage"), std::string::npos) << command << o.out;
  }
  const Outcome version = quadsim("--version");
  EXPECT_EQ(version.exit_code, 0);
  EXPECT_EQ(version.out.rfind("quadsim ", 0), 0u) << version.out;
}

TEST_F(Cli, DivergedRunIsExitThreeAndKeepsWhatItHad) {
  const fs::path scenario = write("unstable.yaml", R"(name: unstable
simulation: {duration: 1.0}
controller: {lambda: 0, k1: 0, k2: 0, compensation: false}
disturbance: {phi: {offset: 50}}
)");
  const Outcome o = quadsim(scenario.string() + " -o " + path("u.h5"));
  EXPECT_EQ(o.exit_code, 3) << o.err;
  EXPECT_NE(o.err.find("diverged at t = 0.25"), std::string::npos) << o.err;
  const io::StoredResult stored = io::read_result(dir_ / "u.h5");
  EXPECT_EQ(stored.status, "diverged");
  EXPECT_NE(stored.status_detail.find("cos(phi) cos(theta)"), std::string::npos);
}

TEST_F(Cli, MissingOutputFolderIsAnIoError) {
  const Outcome o = quadsim(kShortCase3 + " -o " + path("no/such/folder/r.h5"));
  EXPECT_EQ(o.exit_code, 4) << o.err;
  EXPECT_FALSE(fs::exists(dir_ / "no"));
}

TEST_F(Cli, ExistingResultSurvivesAFailedRun) {
  const Outcome good = quadsim(kShortCase3 + " -o " + path("r.h5"));
  ASSERT_EQ(good.exit_code, 0);
  const std::string before = read_file(dir_ / "r.h5");
  const Outcome bad = quadsim(kShortCase3 + " --set controller.k1=oops -o " + path("r.h5"));
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(read_file(dir_ / "r.h5"), before);
}

}  // namespace
}  // namespace quadsim
