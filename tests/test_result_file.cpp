// HDF5 result files: layout version 1 (SPEC §9), atomic output (SPEC §8), and
// clear errors for files that are not readable quadsim results.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <fmt/format.h>

#include <hdf5.h>

#include "quadsim/io/fletcher32.hpp"
#include "quadsim/io/metrics_format.hpp"
#include "quadsim/io/result_file.hpp"

namespace quadsim::io {
namespace {

namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

// ---------------------------------------------------------------------------
// Synthetic data: every stored number says where it belongs.

/// The trajectory datasets in the order of SPEC §9, with their column count and
/// the `columns` and `units` attributes spelled out as SPEC §9 gives them.
struct ExpectedDataset {
  const char* name;
  std::size_t columns;
  const char* column_names;  // "" for the 1-D time
  const char* units;
};
const std::array<ExpectedDataset, 8> kExpectedDatasets = {{
    {"time", 1, "", "s"},
    {"state", 12, "phi,dphi,theta,dtheta,psi,dpsi,x,dx,y,dy,z,dz",
     "rad,rad/s,rad,rad/s,rad,rad/s,m,m/s,m,m/s,m,m/s"},
    {"reference", 18,
     "phi,dphi,ddphi,theta,dtheta,ddtheta,psi,dpsi,ddpsi,x,dx,ddx,y,dy,ddy,z,dz,ddz",
     "rad,rad/s,rad/s^2,rad,rad/s,rad/s^2,rad,rad/s,rad/s^2,m,m/s,m/s^2,m,m/s,m/s^2,m,m/s,m/s^2"},
    {"estimate", 12, "phi,dphi,theta,dtheta,psi,dpsi,x,dx,y,dy,z,dz",
     "rad,rad/s,rad,rad/s,rad,rad/s,m,m/s,m,m/s,m,m/s"},
    {"disturbance", 6, "phi,theta,psi,x,y,z", "rad/s^2,rad/s^2,rad/s^2,m/s^2,m/s^2,m/s^2"},
    {"disturbance_estimate", 6, "phi,theta,psi,x,y,z",
     "rad/s^2,rad/s^2,rad/s^2,m/s^2,m/s^2,m/s^2"},
    {"control", 6, "U1,U2,U3,U4,ux,uy", "N,N m,N m,N m,1,1"},
    {"sliding_surface", 6, "phi,theta,psi,x,y,z", "rad/s,rad/s,rad/s,m/s,m/s,m/s"},
}};

/// Value of column `column` of dataset number `dataset` (kExpectedDatasets order)
/// at row `row`. The 1/3 is not representable in binary, so storing as float or
/// mixing up rows, datasets or columns shows.
double encoded(std::size_t row, std::size_t dataset, std::size_t column) {
  return 1000.0 * static_cast<double>(row) + 100.0 * static_cast<double>(dataset) +
         static_cast<double>(column) + 1.0 / 3.0;
}

template <std::size_t N>
void fill_encoded(std::array<double, N>& values, std::size_t row, std::size_t dataset) {
  for (std::size_t column = 0; column < N; ++column) values[column] = encoded(row, dataset, column);
}

Sample encoded_sample(std::size_t row) {
  Sample sample;
  sample.step = static_cast<long long>(row);
  sample.time = encoded(row, 0, 0);
  fill_encoded(sample.state, row, 1);
  fill_encoded(sample.reference, row, 2);
  fill_encoded(sample.estimate, row, 3);
  fill_encoded(sample.disturbance, row, 4);
  fill_encoded(sample.disturbance_estimate, row, 5);
  fill_encoded(sample.control, row, 6);
  fill_encoded(sample.sliding_surface, row, 7);
  return sample;
}

/// Distinct values in every field; FIT of psi is NaN (a constant disturbance, SPEC §7).
MetricTables distinct_metrics() {
  double next = 0.5;
  const auto value = [&next] { return next += 1.25; };
  MetricTables metrics;
  for (TrackingMetrics& t : metrics.tracking) {
    t = {value(), value(), value(), value(), value(), value()};
  }
  for (DisturbanceMetrics& d : metrics.disturbance) d = {value(), value()};
  metrics.disturbance[static_cast<std::size_t>(Channel::psi)].FIT =
      std::numeric_limits<double>::quiet_NaN();
  for (ControlMetrics& c : metrics.control) c = {value(), value(), value()};
  return metrics;
}

Scenario small_scenario() {
  Scenario scenario;
  scenario.name = "round_trip";
  scenario.simulation.dt = 1e-3;
  scenario.simulation.duration = 0.5;  // N = 500
  scenario.simulation.integrator = IntegratorKind::euler;
  return scenario;
}

// Non-ASCII on purpose: the attributes are UTF-8 strings.
constexpr const char* kScenarioYaml =
    "name: round_trip\n"
    "description: \"ω = 2π f, ±1.3\"\n"
    "simulation: {duration: 0.5, dt: 0.001, integrator: euler}\n";

RunResult diverged_result() {
  RunResult result;
  result.status = RunStatus::diverged;
  result.status_detail = "diverged at t = 0.25 s: cos(phi) cos(theta) <= 1e-6";
  result.steps_completed = 250;
  result.end_time = 0.25;
  result.metrics = distinct_metrics();
  return result;
}

// ---------------------------------------------------------------------------
// Files

std::string file_contents(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void write_file(const fs::path& path, const std::string& contents) {
  std::ofstream(path, std::ios::binary) << contents;
}

std::vector<fs::path> folder_entries(const fs::path& folder) {
  std::vector<fs::path> entries;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) {
    entries.push_back(entry.path().filename());
  }
  return entries;
}

/// Offset of the only occurrence of `bytes` in `contents`, or npos (with a test
/// failure) when there is none or more than one.
/// Values of `stored` (dataset number `dataset`) that differ from encoded().
std::size_t encoding_mismatches(const StoredDataset& stored, std::size_t dataset) {
  std::size_t mismatches = 0;
  for (std::size_t row = 0; row < stored.rows; ++row) {
    for (std::size_t column = 0; column < stored.columns; ++column) {
      if (stored.values[row * stored.columns + column] != encoded(row, dataset, column)) {
        ++mismatches;
      }
    }
  }
  return mismatches;
}

/// Opens `path` for writing through HDF5 itself: results are checksummed, so
/// an edit of their bytes would only make them corrupt.
struct Hdf5Editor {
  explicit Hdf5Editor(const fs::path& path) : file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)) {
    EXPECT_GE(file, 0) << "cannot open " << path << " for writing";
  }
  ~Hdf5Editor() { H5Fclose(file); }
  Hdf5Editor(const Hdf5Editor&) = delete;
  Hdf5Editor& operator=(const Hdf5Editor&) = delete;

  void remove_root_attribute(const char* name) const { EXPECT_GE(H5Adelete(file, name), 0); }

  void replace_root_text(const char* name, const std::string& text) const {
    remove_root_attribute(name);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, text.size());
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attribute = H5Acreate2(file, name, type, space, H5P_DEFAULT, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(attribute, type, text.data()), 0);
    H5Aclose(attribute);
    H5Sclose(space);
    H5Tclose(type);
  }

  void write_root_int(const char* name, int value) const {
    const hid_t attribute = H5Aopen(file, name, H5P_DEFAULT);
    EXPECT_GE(H5Awrite(attribute, H5T_NATIVE_INT, &value), 0);
    H5Aclose(attribute);
  }

  hid_t file;
};

/// Offset of the first occurrence of `bytes` in the file at `path` (a test
/// failure when there is none).
std::size_t offset_of(const fs::path& path, const std::string& bytes) {
  const std::size_t offset = file_contents(path).find(bytes);
  EXPECT_NE(offset, std::string::npos) << "no '" << bytes.c_str() << "' in " << path;
  return offset;
}

/// Flips the lowest bit of the byte at `offset` of the file at `path`.
void flip_bit(const fs::path& path, std::size_t offset) {
  std::string contents = file_contents(path);
  ASSERT_LT(offset, contents.size());
  contents[offset] = static_cast<char>(contents[offset] ^ 1);
  write_file(path, contents);
}

/// The ResultFileError message of `action`, or "" with a test failure.
template <class Action>
std::string result_file_error(Action&& action) {
  try {
    action();
  } catch (const ResultFileError& error) {
    return error.what();
  }
  ADD_FAILURE() << "expected a ResultFileError";
  return "";
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

std::string quoted(const fs::path& path) { return "'" + path.string() + "'"; }

/// Output and exit status of a shell command.
struct CommandResult {
  int status = -1;
  std::string output;
};
CommandResult run_command(const std::string& command) {
  CommandResult result;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  if (pipe == nullptr) return result;
  std::array<char, 512> chunk{};
  while (std::fgets(chunk.data(), static_cast<int>(chunk.size()), pipe) != nullptr) {
    result.output += chunk.data();
  }
  result.status = ::pclose(pipe);
  return result;
}

// ---------------------------------------------------------------------------

/// Each test gets a fresh folder under the system temporary directory.
class ResultFile : public ::testing::Test {
 protected:
  void SetUp() override {
    const std::string test_name = ::testing::UnitTest::GetInstance()->current_test_info()->name();
    folder_ = fs::temp_directory_path() /
              ("quadsim_test_result_file_" + std::to_string(::getpid()) + "_" + test_name);
    fs::remove_all(folder_);
    fs::create_directories(folder_);
    path_ = folder_ / "result.h5";
  }
  void TearDown() override { fs::remove_all(folder_); }

  /// A finished result with `rows` encoded samples and diverged_result().
  void write_result(std::size_t rows, bool trajectory = true) {
    ResultWriter writer(path_, small_scenario(), kScenarioYaml, trajectory);
    for (std::size_t row = 0; row < rows; ++row) writer.record(encoded_sample(row));
    writer.finish(diverged_result());
  }

  /// Every /trajectory dataset holds the `rows` encoded samples, in chunks of `chunk_rows`.
  void expect_encoded_rows(std::size_t rows, std::size_t chunk_rows) const {
    for (std::size_t dataset = 0; dataset < kExpectedDatasets.size(); ++dataset) {
      const ExpectedDataset& expected = kExpectedDatasets[dataset];
      SCOPED_TRACE(expected.name);
      const StoredDataset stored = read_trajectory_dataset(path_, expected.name);
      ASSERT_EQ(stored.rows, rows);
      EXPECT_EQ(stored.chunk_rows, chunk_rows);
      EXPECT_EQ(encoding_mismatches(stored, dataset), 0U);
    }
  }

  fs::path folder_;
  fs::path path_;
};

TEST_F(ResultFile, RoundTripsEveryRootAttribute) {
  write_result(3);
  const StoredResult stored = read_result(path_);
  EXPECT_EQ(stored.format_version, kResultFormatVersion);
  EXPECT_EQ(stored.quadsim_version, QUADSIM_VERSION);
  EXPECT_EQ(stored.scenario_name, "round_trip");
  EXPECT_EQ(stored.scenario_yaml, kScenarioYaml);
  EXPECT_EQ(stored.status, "diverged");
  EXPECT_EQ(stored.status_detail, diverged_result().status_detail);
  EXPECT_EQ(stored.dt, 1e-3);
  EXPECT_EQ(stored.duration, 0.5);
  EXPECT_EQ(stored.integrator, "euler");
  EXPECT_EQ(stored.steps, 500);
}

TEST_F(ResultFile, CompletedRunHasCompletedStatusAndEmptyDetail) {
  ResultWriter writer(path_, small_scenario(), kScenarioYaml, true);
  writer.record(encoded_sample(0));
  writer.finish(RunResult{});
  const StoredResult stored = read_result(path_);
  EXPECT_EQ(stored.status, "completed");
  EXPECT_EQ(stored.status_detail, "");
}

TEST_F(ResultFile, RoundTripsEveryMetricExactly) {
  write_result(3);
  const MetricTables expected = distinct_metrics();
  const MetricTables stored = read_result(path_).metrics;
  for (std::size_t i = 0; i < kChannels; ++i) {
    SCOPED_TRACE(kChannelNames[i]);
    EXPECT_EQ(stored.tracking[i].ISE, expected.tracking[i].ISE);
    EXPECT_EQ(stored.tracking[i].IAE, expected.tracking[i].IAE);
    EXPECT_EQ(stored.tracking[i].ITAE, expected.tracking[i].ITAE);
    EXPECT_EQ(stored.tracking[i].RMSE, expected.tracking[i].RMSE);
    EXPECT_EQ(stored.tracking[i].max_abs, expected.tracking[i].max_abs);
    EXPECT_EQ(stored.tracking[i].final_abs, expected.tracking[i].final_abs);
    if (std::isnan(expected.disturbance[i].FIT)) {
      EXPECT_TRUE(std::isnan(stored.disturbance[i].FIT));
    } else {
      EXPECT_EQ(stored.disturbance[i].FIT, expected.disturbance[i].FIT);
    }
    EXPECT_EQ(stored.disturbance[i].RMSE, expected.disturbance[i].RMSE);
  }
  for (std::size_t i = 0; i < kInputs; ++i) {
    SCOPED_TRACE(kInputNames[i]);
    EXPECT_EQ(stored.control[i].total_variation, expected.control[i].total_variation);
    EXPECT_EQ(stored.control[i].energy, expected.control[i].energy);
    EXPECT_EQ(stored.control[i].max_abs, expected.control[i].max_abs);
  }
}

TEST_F(ResultFile, TrajectoryDatasetsHaveSpecLayoutAndValues) {
  constexpr std::size_t kRows = 3;
  write_result(kRows);
  for (std::size_t dataset = 0; dataset < kExpectedDatasets.size(); ++dataset) {
    const ExpectedDataset& expected = kExpectedDatasets[dataset];
    SCOPED_TRACE(expected.name);
    const StoredDataset stored = read_trajectory_dataset(path_, expected.name);
    ASSERT_EQ(stored.rows, kRows);
    ASSERT_EQ(stored.columns, expected.columns);
    EXPECT_EQ(stored.column_names, expected.column_names);
    EXPECT_EQ(stored.units, expected.units);
    EXPECT_TRUE(stored.extendible);
    EXPECT_GT(stored.chunk_rows, 0U);
    EXPECT_TRUE(stored.shuffle);
    EXPECT_EQ(stored.deflate_level, 1);
    EXPECT_TRUE(stored.fletcher32);
    for (std::size_t row = 0; row < kRows; ++row) {
      for (std::size_t column = 0; column < expected.columns; ++column) {
        EXPECT_EQ(stored.values[row * expected.columns + column], encoded(row, dataset, column))
            << "row " << row << ", column " << column;
      }
    }
  }
}

TEST_F(ResultFile, RowsBeyondOneBufferBlockRoundTripExactly) {
  // 10000 rows where the scenario plans 51: 197 chunks of 51 rows, the datasets
  // extended as they go, and a partial last chunk written by finish().
  constexpr std::size_t kRows = 10000;
  write_result(kRows);
  for (std::size_t dataset = 0; dataset < kExpectedDatasets.size(); ++dataset) {
    const ExpectedDataset& expected = kExpectedDatasets[dataset];
    SCOPED_TRACE(expected.name);
    const StoredDataset stored = read_trajectory_dataset(path_, expected.name);
    ASSERT_EQ(stored.rows, kRows);
    ASSERT_EQ(stored.columns, expected.columns);
    EXPECT_EQ(encoding_mismatches(stored, dataset), 0U);
  }
}

TEST_F(ResultFile, AFullRunHasChunksOfOneHeightWithTheLastNearlyFull) {
  // 15001 rows, as case 3 stores at every 10: 30 chunks of 501 rows, the last
  // holding 472, rather than 29 full chunks and a last one of 153 rows.
  Scenario scenario = small_scenario();
  scenario.simulation.duration = 15.0;
  scenario.output.every = 1;
  constexpr std::size_t kRows = 15001;
  ASSERT_EQ(scenario.trajectory_rows(), static_cast<long long>(kRows));
  {
    ResultWriter writer(path_, scenario, kScenarioYaml, true);
    for (std::size_t row = 0; row < kRows; ++row) writer.record(encoded_sample(row));
    writer.finish(diverged_result());
  }
  expect_encoded_rows(kRows, 501);
}

TEST_F(ResultFile, RowsPastTheLastPlannedOneRewriteTheChunkHandedOverEarly) {
  // 1001 rows planned: chunks of 501, the second handed over with 500 rows at
  // the last planned row, then filled and written again, and a third after it.
  Scenario scenario = small_scenario();
  scenario.simulation.duration = 1.0;
  scenario.output.every = 1;
  ASSERT_EQ(scenario.trajectory_rows(), 1001);
  constexpr std::size_t kRows = 1500;
  {
    ResultWriter writer(path_, scenario, kScenarioYaml, true);
    for (std::size_t row = 0; row < kRows; ++row) writer.record(encoded_sample(row));
    writer.finish(diverged_result());
  }
  expect_encoded_rows(kRows, 501);
}

TEST(TrajectoryChunkRows, AboutThirtyTwoChunksOf512To2048RowsAllOfOneHeight) {
  EXPECT_EQ(trajectory_chunk_rows(1), 1U);
  EXPECT_EQ(trajectory_chunk_rows(51), 51U);       // one chunk
  EXPECT_EQ(trajectory_chunk_rows(600), 300U);     // two, not 512 + 88
  EXPECT_EQ(trajectory_chunk_rows(15001), 501U);   // 30
  EXPECT_EQ(trajectory_chunk_rows(150001), 2028U); // 74, the last holding 1957
  for (long long rows : {1LL, 7LL, 512LL, 513LL, 15001LL, 65537LL, 150001LL, 15000001LL}) {
    SCOPED_TRACE(rows);
    const auto height = static_cast<long long>(trajectory_chunk_rows(rows));
    const long long chunks = (rows + height - 1) / height;
    EXPECT_LE(height, 2048);
    EXPECT_LT(chunks * height - rows, chunks);  // padding under a row a chunk
  }
}

TEST_F(ResultFile, WithoutTrajectoryOmitsTheGroup) {
  write_result(0, /*trajectory=*/false);
  EXPECT_EQ(read_result(path_).steps, 500);
  EXPECT_TRUE(contains(result_file_error([&] { read_trajectory_dataset(path_, "time"); }),
                       "has no /trajectory"));
}

TEST_F(ResultFile, RecordWithoutTrajectoryIsAProgrammingError) {
  ResultWriter writer(path_, small_scenario(), kScenarioYaml, /*trajectory=*/false);
  EXPECT_THROW(writer.record(encoded_sample(0)), std::logic_error);
}

TEST_F(ResultFile, WritesToAHiddenTemporaryInTheSameFolderUntilFinish) {
  ResultWriter writer(path_, small_scenario(), kScenarioYaml, true);
  const fs::path temporary = writer.temporary_path();
  EXPECT_EQ(temporary.parent_path(), folder_);
  EXPECT_EQ(temporary.filename().string(), ".result.h5.tmp-" + std::to_string(::getpid()));
  EXPECT_TRUE(fs::exists(temporary));
  EXPECT_FALSE(fs::exists(path_));

  writer.finish(diverged_result());
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_EQ(folder_entries(folder_), std::vector<fs::path>{"result.h5"});
  EXPECT_EQ(read_result(path_).status, "diverged");
}

TEST_F(ResultFile, FinishReplacesAnExistingResult) {
  write_file(path_, "an older result\n");
  write_result(3);
  EXPECT_EQ(read_result(path_).scenario_name, "round_trip");
  EXPECT_EQ(folder_entries(folder_), std::vector<fs::path>{"result.h5"});
}

TEST_F(ResultFile, ReplaceFileSwapsOnlyRegularFilesAsRenameWould) {
  // A symlink at the destination is replaced itself, its target untouched.
  const fs::path target = folder_ / "target";
  write_file(target, "target\n");
  fs::create_symlink(target, path_);
  write_file(folder_ / "new", "new\n");
  std::error_code error;
  replace_file(folder_ / "new", path_, error);
  EXPECT_FALSE(error) << error.message();
  EXPECT_FALSE(fs::is_symlink(path_));
  EXPECT_EQ(file_contents(path_), "new\n");
  EXPECT_EQ(file_contents(target), "target\n");
  std::vector<fs::path> entries = folder_entries(folder_);
  std::sort(entries.begin(), entries.end());
  EXPECT_EQ(entries, (std::vector<fs::path>{"result.h5", "target"}));
  // A folder is never swapped out (and then removed): rename's error instead.
  const fs::path folder = folder_ / "folder";
  fs::create_directory(folder);
  write_file(folder / "kept", "kept\n");
  replace_file(path_, folder, error);
  EXPECT_TRUE(error);
  EXPECT_EQ(file_contents(folder / "kept"), "kept\n");
  EXPECT_EQ(file_contents(path_), "new\n");
}

TEST_F(ResultFile, WriterDestroyedWithoutFinishRemovesTemporaryAndKeepsDestination) {
  // GIVEN an existing result, WHEN a new run is abandoned (exception, signal)
  // before finish(), THEN the old file is untouched and nothing else is left.
  const std::string previous = "previous result, must survive\n";
  write_file(path_, previous);
  fs::path temporary;
  {
    ResultWriter writer(path_, small_scenario(), kScenarioYaml, true);
    temporary = writer.temporary_path();
    for (std::size_t row = 0; row < 5000; ++row) writer.record(encoded_sample(row));
    EXPECT_TRUE(fs::exists(temporary));
  }
  EXPECT_FALSE(fs::exists(temporary));
  EXPECT_EQ(file_contents(path_), previous);
  EXPECT_EQ(folder_entries(folder_), std::vector<fs::path>{"result.h5"});
}

TEST_F(ResultFile, MissingDestinationFolderIsAClearError) {
  const fs::path path = folder_ / "missing" / "result.h5";
  const std::string message = result_file_error(
      [&] { ResultWriter writer(path, small_scenario(), kScenarioYaml, true); });
  EXPECT_EQ(message, "cannot create results file " + quoted(path) + ": No such file or directory");
  EXPECT_TRUE(folder_entries(folder_).empty());
}

TEST_F(ResultFile, DestinationFolderThatIsAFileIsAClearError) {
  write_file(folder_ / "plain_file", "");
  const fs::path path = folder_ / "plain_file" / "result.h5";
  const std::string message = result_file_error(
      [&] { ResultWriter writer(path, small_scenario(), kScenarioYaml, true); });
  EXPECT_EQ(message, "cannot create results file " + quoted(path) + ": Not a directory");
}

TEST_F(ResultFile, ReadingAMissingFileIsAClearError) {
  EXPECT_EQ(result_file_error([&] { read_result(path_); }),
            "cannot read results file " + quoted(path_) + ": No such file or directory");
}

TEST_F(ResultFile, ReadingANonHdf5FileIsAClearError) {
  write_file(path_, "table,name,metric,value\ntracking,phi,ISE,0.1\n");
  EXPECT_EQ(result_file_error([&] { read_result(path_); }),
            quoted(path_) + " is not an HDF5 file");
}

TEST_F(ResultFile, ReadingHdf5WithoutFormatAttributeIsAClearError) {
  write_result(3);
  Hdf5Editor(path_).remove_root_attribute("format");
  EXPECT_EQ(result_file_error([&] { read_result(path_); }),
            quoted(path_) + " is not a quadsim result (no 'format' attribute)");
}

TEST_F(ResultFile, ReadingHdf5WithAnotherFormatIsAClearError) {
  write_result(3);
  Hdf5Editor(path_).replace_root_text("format", "quadsim-resulx");
  EXPECT_EQ(result_file_error([&] { read_result(path_); }),
            quoted(path_) +
                " is not a quadsim result (format is 'quadsim-resulx', not 'quadsim-result')");
}

TEST_F(ResultFile, ReadingANewerFormatVersionIsAClearError) {
  write_result(3);
  Hdf5Editor(path_).write_root_int("format_version", kResultFormatVersion + 1);
  EXPECT_EQ(result_file_error([&] { read_result(path_); }),
            quoted(path_) +
                " was written by a newer quadsim (format_version 2; this build reads 1)");
}

TEST_F(ResultFile, ReadingATruncatedFileIsAClearError) {
  write_result(10000);
  const std::string contents = file_contents(path_);
  const fs::path truncated = folder_ / "truncated.h5";
  write_file(truncated, contents.substr(0, contents.size() / 2));
  const std::string message = result_file_error([&] { read_result(truncated); });
  EXPECT_TRUE(contains(message, "cannot read results file " + quoted(truncated) +
                                    ": truncated or corrupt"));
}

TEST_F(ResultFile, H5pyReadsAttributesAndMetricsAsTables) {
  if (run_command(std::string(kPython) + " -c 'import h5py'").status != 0) {
    GTEST_SKIP() << kPython << " cannot import h5py";
  }
  write_result(3);
  const fs::path script = folder_ / "check.py";
  write_file(script, R"(import sys, h5py
f = h5py.File(sys.argv[1], "r")
# Fixed-length strings (checksummed in the object header) read as bytes.
assert f.attrs["format"].decode() == "quadsim-result", repr(f.attrs["format"])
assert f.attrs["format_version"] == 1
assert f.attrs["status"].decode() == "diverged"
assert f.attrs["status_detail"].decode().startswith("diverged at t = 0.25 s")
assert f.attrs["scenario_yaml"].decode("utf-8").startswith("name: round_trip\n")
assert "ω = 2π f" in f.attrs["scenario_yaml"].decode("utf-8")
assert f.libver == ("v110", "v110"), f.libver
assert f["trajectory/state"].fletcher32 and f["trajectory/state"].compression == "gzip"
assert f["metrics/tracking"].id.get_create_plist().get_layout() == h5py.h5d.COMPACT
tracking = f["metrics/tracking"][:]
assert tracking.dtype.names == ("channel", "ISE", "IAE", "ITAE", "RMSE", "max_abs", "final_abs"), tracking.dtype
assert [c.decode() for c in tracking["channel"]] == ["phi", "theta", "psi", "x", "y", "z"]
assert tracking["ISE"][0] == 1.75, tracking["ISE"]
assert f["metrics/disturbance"].dtype.names == ("channel", "FIT", "RMSE", "FIT_lumped", "RMSE_lumped")
control = f["metrics/control"][:]
assert control.dtype.names == ("input", "total_variation", "energy", "max_abs")
assert [c.decode() for c in control["input"]] == ["U1", "U2", "U3", "U4", "ux", "uy"]
assert f["trajectory/state"].shape == (3, 12)
assert f["trajectory/state"].attrs["columns"].decode().split(",")[1] == "dphi"
# Every metric by its field name, as the long CSV form names it.
for table, key in (("tracking", "channel"), ("disturbance", "channel"), ("control", "input")):
    rows = f["metrics/" + table][:]
    for row in rows:
        for field in rows.dtype.names[1:]:
            print(f"{table},{row[key].decode()},{field},{float(row[field]):.17g}")
print("ok")
)");
  const CommandResult result =
      run_command(std::string(kPython) + " " + script.string() + " " + path_.string());
  EXPECT_EQ(result.status, 0) << result.output;
  // An independent reader finds each value under the name metric_rows gives it,
  // so a field written under the wrong name cannot pass unseen.
  std::string expected;
  for (const MetricRow& row : metric_rows(distinct_metrics())) {
    expected += fmt::format("{},{},{},{}\n", row.table, row.name, row.metric, csv_number(row.value));
  }
  EXPECT_EQ(result.output, expected + "ok\n");
}


// ---------------------------------------------------------------------------
// Checksums

/// The raw bytes HDF5's own Fletcher32 filter stores for a one-chunk dataset of
/// `data` (uint8), read back unfiltered with H5Dread_chunk.
std::vector<std::uint8_t> hdf5_fletcher32_chunk(const fs::path& path,
                                                const std::vector<std::uint8_t>& data) {
  const hid_t file = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  const hsize_t size = data.size();
  const hid_t space = H5Screate_simple(1, &size, nullptr);
  const hid_t creation = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(creation, 1, &size);
  H5Pset_fletcher32(creation);
  const hid_t dataset = H5Dcreate2(file, "bytes", H5T_NATIVE_UINT8, space, H5P_DEFAULT, creation,
                                   H5P_DEFAULT);
  EXPECT_GE(H5Dwrite(dataset, H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
  H5Dflush(dataset);
  std::vector<std::uint8_t> raw(data.size() + kFletcher32Bytes + 16);
  const hsize_t origin = 0;
  hsize_t stored_size = 0;
  EXPECT_GE(H5Dget_chunk_storage_size(dataset, &origin, &stored_size), 0);
  std::uint32_t filters = 0;
  EXPECT_GE(H5Dread_chunk(dataset, H5P_DEFAULT, &origin, &filters, raw.data()), 0);
  raw.resize(stored_size);
  H5Dclose(dataset);
  H5Pclose(creation);
  H5Sclose(space);
  H5Fclose(file);
  return raw;
}

TEST_F(ResultFile, Fletcher32IsTheChecksumHdf5sFilterAppends) {
  std::mt19937 generator(10);
  // Across the eight-word steps, the folds every 360 words, odd sizes, and
  // all-ones bytes (the largest sums).
  for (const std::size_t size : {1U, 2U, 3U, 15U, 16U, 17U, 33U, 719U, 720U, 721U, 735U, 1441U,
                                 100001U}) {
    for (const bool ones : {false, true}) {
      SCOPED_TRACE(fmt::format("{} bytes{}", size, ones ? " of 0xff" : ""));
      std::vector<std::uint8_t> data(size, 0xff);
      if (!ones) {
        for (std::uint8_t& byte : data) byte = static_cast<std::uint8_t>(generator());
      }
      const std::vector<std::uint8_t> stored = hdf5_fletcher32_chunk(folder_ / "f32.h5", data);
      std::vector<std::uint8_t> ours(data);
      ours.resize(size + kFletcher32Bytes);
      EXPECT_EQ(append_fletcher32(ours.data(), size), size + kFletcher32Bytes);
      EXPECT_EQ(ours, stored);
    }
  }
}

TEST_F(ResultFile, AChunkThatFailsItsChecksumIsRefused) {
  write_result(3);
  std::uint64_t chunk_offset = 0;
  {
    const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
    const hid_t dataset = H5Dopen2(file, "trajectory/state", H5P_DEFAULT);
    hsize_t size = 0;
    hsize_t logical[2] = {0, 0};
    unsigned mask = 0;
    haddr_t address = 0;
    const hid_t space = H5Dget_space(dataset);
    ASSERT_GE(H5Dget_chunk_info(dataset, space, 0, logical, &mask, &address, &size), 0);
    chunk_offset = address + size / 2;
    H5Sclose(space);
    H5Dclose(dataset);
    H5Fclose(file);
  }
  flip_bit(path_, chunk_offset);
  EXPECT_TRUE(contains(result_file_error([&] { read_trajectory_dataset(path_, "state"); }),
                       "Fletcher32"));
  EXPECT_NO_THROW(read_trajectory_dataset(path_, "control"));  // the other datasets read
}

TEST_F(ResultFile, AttributesAndMetricsAreUnderTheHeaderChecksum) {
  write_result(3);
  const std::string original = file_contents(path_);
  const double first_ise = distinct_metrics().tracking[0].ISE;
  std::string ise_bytes(sizeof first_ise, '\0');
  std::memcpy(ise_bytes.data(), &first_ise, sizeof first_ise);
  for (const std::string& target :
       {std::string("name: round_trip"), std::string("quadsim-result"), std::string("diverged at"),
        ise_bytes}) {
    SCOPED_TRACE(target.c_str());
    write_file(path_, original);
    flip_bit(path_, offset_of(path_, target) + 3);
    EXPECT_TRUE(contains(result_file_error([&] { read_result(path_); }), "checksum"));
  }
}

TEST_F(ResultFile, ALongScenarioYamlRoundTripsAndIsChecked) {
  // 40 KiB stays in the object header; 100 KiB cannot (a header message is at
  // most 64 KiB), goes to the attribute heap, and carries its own checksum.
  for (const std::size_t length : {40'000U, 100'000U}) {
    SCOPED_TRACE(length);
    const std::string yaml = std::string(kScenarioYaml) + "# " + std::string(length, 'x') + "\n";
    {
      ResultWriter writer(path_, small_scenario(), yaml, false);
      writer.finish(diverged_result());
    }
    EXPECT_EQ(read_result(path_).scenario_yaml, yaml);
    {
      const hid_t file = H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
      EXPECT_EQ(H5Aexists(file, "scenario_yaml_fletcher32") > 0, length > 60'000U);
      H5Fclose(file);
    }
    flip_bit(path_, offset_of(path_, std::string(100, 'x')) + 50);
    const std::string message = result_file_error([&] { read_result(path_); });
    EXPECT_TRUE(contains(message, length > 60'000U
                                      ? "attribute 'scenario_yaml' does not match its checksum"
                                      : "checksum"));
    EXPECT_TRUE(contains(message, quoted(path_)));
  }
}

TEST_F(ResultFile, ResultsOfTheEarlierUncheckedLayoutStillRead) {
  // Written by quadsim before the checksum policy (variable-length strings, contiguous
  // /metrics, v1 B-tree chunk index): case 3 over 0.01 s, its metrics beside it.
  const fs::path fixtures = fs::path(QUADSIM_SOURCE_DIR) / "tests" / "mutation" / "fixtures";
  const StoredResult stored = read_result(fixtures / "case3_unchecked_layout.h5");
  EXPECT_EQ(stored.scenario_name, "case3");
  EXPECT_EQ(stored.status, "completed");
  EXPECT_TRUE(stored.scenario_yaml.starts_with("name: \"case3\"\n")) << stored.scenario_yaml;
  std::string csv = "table,name,metric,value\n";
  for (const MetricRow& row : metric_rows(stored.metrics)) {
    if (row.metric.ends_with("_lumped")) continue;  // SPEC §13.7 came later
    csv += fmt::format("{},{},{},{}\n", row.table, row.name, row.metric, csv_number(row.value));
  }
  EXPECT_EQ(csv, file_contents(fixtures / "case3_unchecked_layout.csv"));
  // Before §13.7 there was no mismatch or rotor model: the lumped disturbance was d.
  for (const DisturbanceMetrics& row : stored.metrics.disturbance) {
    EXPECT_EQ(row.FIT_lumped, row.FIT);
    EXPECT_EQ(row.RMSE_lumped, row.RMSE);
  }
  const StoredDataset state = read_trajectory_dataset(fixtures / "case3_unchecked_layout.h5", "state");
  EXPECT_EQ(state.rows, 11U);
  EXPECT_FALSE(state.fletcher32);
}

TEST(CsvNumber, IsPrintfsSeventeenSignificantDigits) {
  // csv_number is printf's "%.17g" (nan spelled "nan"): checked against the C
  // library's printf on random bit patterns, decimal values and the edges.
  std::mt19937_64 random(20261224);
  std::vector<double> values = {0.0,    -0.0, 1.0,   0.5,   1e16,   1e17,  9.999999999999999e16,
                                1e-4,   1e-5, 0.05,  1e300, 5e-324, std::numeric_limits<double>::max(),
                                std::numeric_limits<double>::infinity(),
                                -std::numeric_limits<double>::infinity()};
  for (int i = 0; i < 200000; ++i) {
    const std::uint64_t bits = random();
    double value = 0.0;
    std::memcpy(&value, &bits, sizeof value);
    if (!std::isnan(value)) values.push_back(value);
    values.push_back(static_cast<double>(i % 2000) / 1000.0);
  }
  for (const double value : values) {
    std::array<char, 64> expected{};
    std::snprintf(expected.data(), expected.size(), "%.17g", value);
    ASSERT_EQ(csv_number(value), expected.data()) << "bits " << std::bit_cast<std::uint64_t>(value);
  }
  EXPECT_EQ(csv_number(std::numeric_limits<double>::quiet_NaN()), "nan");
}

}  // namespace
}  // namespace quadsim::io
