// Faults end to end (SPEC §8): a run that diverges keeps its trajectory
// up to the failure; SIGINT and SIGTERM give exit 130, leave no temporary file
// and an older result untouched; SIGKILL leaves an older result intact and
// readable; a full disk and a read-only folder (small tmpfs mounts) give exit 4,
// one clear line and no corrupt file.
#include <gtest/gtest.h>
#include <sys/mount.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "cli_runner.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::test {
namespace {

using namespace std::chrono_literals;

const std::string kCase3 = (fs::path(QUADSIM_SOURCE_DIR) / "configs" / "case3.yaml").string();
/// Long enough (6e6 steps, minutes) that a signal always lands mid-run.
const std::vector<std::string> kLongRun = {"run", kCase3, "--set", "simulation.duration=600",
                                           "-q", "-o", "r.h5"};
/// Generous for a sanitizer build on a busy machine.
constexpr auto kPatience = 30s;

constexpr const char* kShortScenario = "name: short\nsimulation: {duration: 0.01}\n";

/// The temporary file a run writes beside r.h5 (SPEC §8).
fs::path temporary_of(const fs::path& folder, const QuadsimProcess& process) {
  return folder / (".r.h5.tmp-" + std::to_string(process.pid()));
}

bool has_at_least(const fs::path& path, std::uintmax_t bytes) {
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  return !ec && size >= bytes;
}

/// Writes a small completed result at folder/r.h5 and returns its bytes.
std::string write_older_result(const fs::path& folder) {
  write_file(folder / "short.yaml", kShortScenario);
  const Outcome older = run_quadsim(folder, {"run", "short.yaml", "-q", "-o", "r.h5"});
  EXPECT_EQ(older.exit_code, 0) << older.err;
  fs::remove(folder / "short.yaml");
  return read_file(folder / "r.h5");
}

// ---------------------------------------------------------------------------
// Divergence

TEST(Divergence, KeepsTheTrajectoryUpToTheFailureAndTheStatus) {
  const ScratchFolder folder;
  write_file(folder / "unstable.yaml", R"(name: unstable
simulation: {duration: 1.0}
controller: {lambda: 0, k1: 0, k2: 0, compensation: false}
disturbance: {phi: {offset: 50}}
)");
  const Outcome o = run_quadsim(folder.path(), {"run", "unstable.yaml", "-q", "-o", "u.h5"});
  ASSERT_EQ(o.exit_code, 3) << o.err;
  EXPECT_TRUE(o.err.starts_with("quadsim: diverged at t = ")) << o.err;
  EXPECT_EQ(entry_names(folder.path()), (std::vector<std::string>{"u.h5", "unstable.yaml"}));

  const io::StoredResult stored = io::read_result(folder / "u.h5");
  EXPECT_EQ(stored.status, "diverged");
  EXPECT_EQ(stored.steps, 10000);  // as planned; the trajectory says how far it got
  // "diverged at t = 0.2506 s (step 2506, ...)": the last good sample.
  const std::string detail = stored.status_detail;
  ASSERT_TRUE(detail.starts_with("diverged at t = ")) << detail;
  const double failure_time = std::stod(detail.substr(std::string("diverged at t = ").size()));
  EXPECT_NEAR(failure_time, 0.2506, 1e-12);

  const io::StoredDataset time = io::read_trajectory_dataset(folder / "u.h5", "time");
  const io::StoredDataset state = io::read_trajectory_dataset(folder / "u.h5", "state");
  // Every 10th step up to 2500, then the last good step 2506.
  ASSERT_EQ(time.rows, 252U);
  EXPECT_EQ(state.rows, time.rows);
  EXPECT_DOUBLE_EQ(time.values[250], 0.25);
  EXPECT_DOUBLE_EQ(time.values.back(), failure_time);
  for (double value : state.values) ASSERT_TRUE(std::isfinite(value));

  // The readers say it did not complete; `check` fails it even on its own metrics.
  const Outcome metrics = run_quadsim(folder.path(), {"metrics", "u.h5", "--format", "csv"});
  EXPECT_EQ(metrics.exit_code, 0);
  EXPECT_NE(metrics.err.find("is a diverged run: diverged at t = 0.2506"), std::string::npos)
      << metrics.err;
  write_file(folder / "own.csv", metrics.out);
  const Outcome check = run_quadsim(folder.path(), {"check", "u.h5", "own.csv"});
  EXPECT_EQ(check.exit_code, 1);
  EXPECT_NE(check.out.find("u.h5: status diverged"), std::string::npos) << check.out;
}

// ---------------------------------------------------------------------------
// Interruption

class Interruption : public ::testing::TestWithParam<int> {};

TEST_P(Interruption, IsExit130WithNoTemporaryFileAndTheOlderResultUntouched) {
  // GIVEN an older result at r.h5
  const ScratchFolder folder;
  const std::string older = write_older_result(folder.path());
  // WHEN a long run to the same path is signalled while it writes its trajectory
  QuadsimProcess run(folder.path(), kLongRun);
  const fs::path temporary = temporary_of(folder.path(), run);
  ASSERT_TRUE(eventually([&] { return has_at_least(temporary, 1); }, kPatience))
      << "the run never created " << temporary;
  std::this_thread::sleep_for(300ms);
  const auto signalled = std::chrono::steady_clock::now();
  run.send(GetParam());
  const Outcome o = run.wait();
  // THEN it stops soon with exit 130, removes its temporary file, keeps r.h5
  EXPECT_EQ(o.exit_code, 130) << "signal " << o.signal << ": " << o.err;
  EXPECT_LT(std::chrono::steady_clock::now() - signalled, 10s);
  EXPECT_NE(o.err.find("quadsim: interrupted at t = "), std::string::npos) << o.err;
  EXPECT_EQ(entry_names(folder.path()), std::vector<std::string>{"r.h5"});
  EXPECT_TRUE(read_file(folder / "r.h5") == older) << "the older result changed";
  EXPECT_EQ(io::read_result(folder / "r.h5").status, "completed");
}

INSTANTIATE_TEST_SUITE_P(Signals, Interruption, ::testing::Values(SIGINT, SIGTERM),
                         [](const ::testing::TestParamInfo<int>& signal) {
                           return std::string(signal.param == SIGINT ? "SIGINT" : "SIGTERM");
                         });

TEST(Kill, LeavesTheOlderResultIntactAndReadable) {
  const ScratchFolder folder;
  const std::string older = write_older_result(folder.path());
  QuadsimProcess run(folder.path(), kLongRun);
  const fs::path temporary = temporary_of(folder.path(), run);
  // Past the first block of rows, so that the partial file is well under way.
  ASSERT_TRUE(eventually([&] { return has_at_least(temporary, 64 * 1024); }, kPatience))
      << "the run never wrote 64 KiB to " << temporary;
  run.send(SIGKILL);
  const Outcome o = run.wait();
  EXPECT_EQ(o.signal, SIGKILL);
  EXPECT_TRUE(read_file(folder / "r.h5") == older) << "the older result changed";
  const io::StoredResult stored = io::read_result(folder / "r.h5");
  EXPECT_EQ(stored.status, "completed");
  EXPECT_EQ(stored.scenario_name, "short");
  // SIGKILL cannot be caught: whatever partial file it leaves has a temporary
  // name of its own and does not stand in the way of the next run.
  write_file(folder / "short.yaml", kShortScenario);
  EXPECT_EQ(run_quadsim(folder.path(), {"run", "short.yaml", "-q", "-o", "r.h5"}).exit_code, 0);
}

// ---------------------------------------------------------------------------
// Full disk and read-only folder: a tmpfs mounted in the test's folder.

class Mounted : public ::testing::Test {
 protected:
  /// Mounts a tmpfs of `options` at folder/disk, or skips the test saying why.
  void mount_disk(unsigned long flags, const std::string& options) {
    fs::create_directory(disk_);
    if (::mount("tmpfs", disk_.c_str(), "tmpfs", flags, options.c_str()) != 0) {
      GTEST_SKIP() << "cannot mount a tmpfs (needs root with CAP_SYS_ADMIN): "
                   << std::strerror(errno);
    }
    mounted_ = true;
  }
  void TearDown() override {
    if (mounted_) ::umount2(disk_.c_str(), MNT_DETACH);
  }

  /// Fills the disk up to its last bytes with a file named `filler`.
  void fill_disk() const {
    std::FILE* file = std::fopen((disk_ / "filler").c_str(), "wb");
    ASSERT_NE(file, nullptr);
    const std::vector<char> block(4096, 'f');
    while (std::fwrite(block.data(), 1, block.size(), file) == block.size()) {
    }
    std::fclose(file);
  }

  /// exit 4 and one error line naming the full disk.
  static void expect_disk_full_error(const Outcome& o) {
    EXPECT_EQ(o.exit_code, 4) << "signal " << o.signal << ": " << o.err;
    EXPECT_TRUE(o.err.starts_with("quadsim: error: ")) << o.err;
    EXPECT_EQ(std::count(o.err.begin(), o.err.end(), '\n'), 1) << o.err;
    EXPECT_NE(o.err.find("No space left on device"), std::string::npos) << o.err;
  }

  ScratchFolder folder_;
  fs::path disk_ = folder_ / "disk";
  bool mounted_ = false;
};

// 1 MiB holds a short run without trajectory (tens of KiB) but not 60 s of case 3
// at every 10th step (tens of MB); the run fails at the first block that does
// not fit, long before it would end.
const std::string kSmallDisk = "size=1m";
const std::vector<std::string> kFillingRun = {"run", kCase3, "--set", "simulation.duration=60",
                                              "-q", "-o", "disk/r.h5"};

TEST_F(Mounted, FullDiskIsAnIoErrorAndLeavesNoFile) {
  mount_disk(0, kSmallDisk);
  const Outcome o = run_quadsim(folder_.path(), kFillingRun);
  expect_disk_full_error(o);
  EXPECT_EQ(entry_names(disk_), std::vector<std::string>{});
}

TEST_F(Mounted, FullDiskKeepsTheOlderResult) {
  mount_disk(0, kSmallDisk);
  write_file(folder_ / "short.yaml", kShortScenario);
  ASSERT_EQ(run_quadsim(folder_.path(),
                        {"run", "short.yaml", "--no-trajectory", "-q", "-o", "disk/r.h5"})
                .exit_code,
            0);
  const std::string older = read_file(disk_ / "r.h5");
  const Outcome o = run_quadsim(folder_.path(), kFillingRun);
  expect_disk_full_error(o);
  EXPECT_EQ(entry_names(disk_), std::vector<std::string>{"r.h5"});
  EXPECT_TRUE(read_file(disk_ / "r.h5") == older) << "the older result changed";
  EXPECT_EQ(io::read_result(disk_ / "r.h5").scenario_name, "short");
}

TEST_F(Mounted, DiskFullBeforeTheFirstByteLeavesNoFile) {
  mount_disk(0, kSmallDisk);
  fill_disk();
  write_file(folder_ / "short.yaml", kShortScenario);
  const Outcome o = run_quadsim(
      folder_.path(), {"run", "short.yaml", "--no-trajectory", "-q", "-o", "disk/r.h5"});
  expect_disk_full_error(o);
  EXPECT_EQ(entry_names(disk_), std::vector<std::string>{"filler"});
}

TEST_F(Mounted, ReadOnlyFolderIsAnIoErrorBeforeAnyFile) {
  // As root, permission bits do not stop a write; a read-only mount does.
  mount_disk(MS_RDONLY, kSmallDisk);
  write_file(folder_ / "short.yaml", kShortScenario);
  const Outcome explicit_path =
      run_quadsim(folder_.path(), {"run", "short.yaml", "-o", "disk/r.h5"});
  EXPECT_EQ(explicit_path.exit_code, 4);
  EXPECT_EQ(explicit_path.err,
            "quadsim: error: cannot write in the output folder 'disk': Read-only file system\n");
  // The default results/ folder cannot be created in a read-only working folder.
  const Outcome default_path = run_quadsim(disk_, {"run", (folder_ / "short.yaml").string()});
  EXPECT_EQ(default_path.exit_code, 4);
  EXPECT_EQ(default_path.err,
            "quadsim: error: cannot create the output folder 'results': Read-only file system\n");
}

}  // namespace
}  // namespace quadsim::test
