// Writing HDF5 result files, layout version 1 (SPEC §9), under a temporary name
// renamed into place (SPEC §8). The trajectory is compressed and stored by a
// pool of worker threads while the simulation runs.
#include <H5Cpp.h>
#include <fcntl.h>
#include <stdio.h>
#include <fmt/format.h>
#include <sched.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <deque>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <span>
#include <system_error>
#include <thread>
#include <utility>

#include "hdf5_support.hpp"
#include "metric_tables.hpp"
#include "quadsim/io/fletcher32.hpp"
#include "quadsim/io/plane_deflate.hpp"
#include "quadsim/io/result_file.hpp"
#include "spectra_group.hpp"
#include "trajectory_layout.hpp"

namespace quadsim::io {

namespace {

using namespace detail;

inline constexpr std::array<EnumName<RunStatus>, 3> kRunStatusNames{
    {{RunStatus::completed, "completed"},
     {RunStatus::diverged, "diverged"},
     {RunStatus::interrupted, "interrupted"}}};


/// Anonymous memory of its own pages, so that they can be faulted in ahead of
/// use by another thread (MADV_POPULATE_WRITE maps pages without touching what
/// they hold, so it may run while the owner writes them).
class PageBuffer {
 public:
  PageBuffer() = default;
  explicit PageBuffer(std::size_t bytes) : bytes_(std::max<std::size_t>(bytes, 1)) {
    void* memory = ::mmap(nullptr, bytes_, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (memory == MAP_FAILED) throw std::bad_alloc();
    data_ = static_cast<double*>(memory);
  }
  PageBuffer(PageBuffer&& other) noexcept
      : data_(std::exchange(other.data_, nullptr)), bytes_(std::exchange(other.bytes_, 0)) {}
  PageBuffer& operator=(PageBuffer&& other) noexcept {
    std::swap(data_, other.data_);
    std::swap(bytes_, other.bytes_);
    return *this;
  }
  ~PageBuffer() {
    if (data_ != nullptr) ::munmap(data_, bytes_);
  }

  double* get() const { return data_; }

  /// Faults every page in now; on kernels before 5.14, the pages fault on first use.
  void populate() const { ::madvise(data_, bytes_, MADV_POPULATE_WRITE); }

 private:
  double* data_ = nullptr;
  std::size_t bytes_ = 0;
};

/// Copies `rows` rows of `width` doubles, kTrajectoryRowValues apart from
/// `first` on, to `out` one after another.
template <std::size_t Width>
void gather_rows(const double* first, std::size_t rows, double* out) {
  for (std::size_t r = 0; r < rows; ++r) {
    std::memcpy(out + r * Width, first + r * kTrajectoryRowValues, Width * sizeof(double));
  }
}

/// One dataset's columns of a block, row-major. The datasets' widths are known
/// at compile time, and a copy of a known size is a few moves, where a copy of
/// a width known only at run time is a call to memmove per row: the writer's
/// thread in a run of case 3 at every 10, 188.5 M -> 186.0 M instructions
/// (callgrind).
void gather_columns(const double* first, std::size_t width, std::size_t rows, double* out) {
  switch (width) {
    case 1: return gather_rows<1>(first, rows, out);
    case 4: return gather_rows<4>(first, rows, out);
    case kChannels: return gather_rows<kChannels>(first, rows, out);
    case kPlantStates: return gather_rows<kPlantStates>(first, rows, out);
    case 3 * kChannels: return gather_rows<3 * kChannels>(first, rows, out);
    default:
      for (std::size_t r = 0; r < rows; ++r) {
        std::copy_n(first + r * kTrajectoryRowValues, width, out + r * width);
      }
  }
}

/// Up to one chunk of trajectory rows, kTrajectoryRowValues doubles each.
struct TrajectoryBlock {
  PageBuffer rows;
  hsize_t count = 0;      // rows filled
  hsize_t first_row = 0;  // where its first row goes in the datasets
};

/// The threads that compress and store trajectory chunks, one pool for every
/// writer of the process and at most one thread per CPU. A batch has a writer
/// per lane, and a sweep ends one batch's files while the next runs: a thread
/// per writer put eight to sixteen compressing threads on two cores, each
/// started and ended per run. A thread is started only when a task finds
/// every thread busy, so that a single run starts one.
class ChunkWorkers {
 public:
  struct Task {
    void (*run)(void*);
    void* owner;
  };

  static ChunkWorkers& shared() {
    static ChunkWorkers workers;
    return workers;
  }

  void post(Task task) {
    {
      const std::scoped_lock lock(mutex_);
      tasks_.push_back(task);
      // A woken thread counts as idle until it takes the lock again: in a burst
      // of posts (a batch's lanes handing over their last chunks in one step)
      // the queue, not idle_ alone, tells whether the waiting threads suffice.
      if (tasks_.size() > idle_ && threads_.size() < limit_) {
        threads_.emplace_back([this] { work(); });
        return;
      }
    }
    ready_.notify_one();
  }

 private:
  ChunkWorkers() : limit_(available_cpus()) {}
  /// At exit: every writer has ended, so the threads only wait.
  ~ChunkWorkers() {
    {
      const std::scoped_lock lock(mutex_);
      stopping_ = true;
    }
    ready_.notify_all();
    for (std::thread& thread : threads_) thread.join();
  }

  void work() {
    // HDF5's error stack, and whether it prints, is per thread.
    H5::Exception::dontPrint();
    for (;;) {
      Task task{};
      {
        std::unique_lock lock(mutex_);
        ++idle_;
        ready_.wait(lock, [&] { return stopping_ || !tasks_.empty(); });
        --idle_;
        if (tasks_.empty()) return;
        task = tasks_.front();
        tasks_.pop_front();
      }
      task.run(task.owner);
    }
  }

  std::size_t limit_;
  std::mutex mutex_;
  std::condition_variable ready_;
  std::deque<Task> tasks_;
  std::size_t idle_ = 0;  // threads waiting for a task
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

/// Filters full chunks itself (the shuffle, deflate and Fletcher32 filters the
/// datasets declare, SPEC §9) and stores them with H5Dwrite_chunk on the shared
/// ChunkWorkers, so that compression runs on the other cores while the
/// simulation goes on. Two blocks alternate: the caller fills one while a worker
/// writes the other; at most one task of a writer is queued or running, so its
/// chunks are written in order. HDF5 is only ever called by one thread at a
/// time for a file: the workers between construction and finish(), the caller
/// before and after.
/// The first task also creates the datasets, and fresh memory costs a page fault a
/// page (some 10 us on a virtual machine), so it first faults in both blocks, the
/// first while the caller starts filling it: the caller's simulation starts at once.
/// A trajectory of one chunk (a run of at most kMinChunkRows rows) has nothing
/// to overlap: it fills one block and writes it in finish(), with no task
/// to hand over, and the same HDF5 calls in the same order.
class BackgroundChunkWriter {
 public:
  /// Creates /trajectory in `file` with datasets `rows` long, in chunks of
  /// `chunk_rows`; a failure to create them is reported by the first hand-over or finish().
  BackgroundChunkWriter(H5::H5File& file, std::vector<TrajectoryField> fields, hsize_t rows,
                        hsize_t chunk_rows)
      : file_(file),
        fields_(std::move(fields)),
        rows_(rows),
        chunk_rows_(chunk_rows),
        threaded_(rows > chunk_rows) {
    const std::size_t block_bytes = chunk_rows_ * kTrajectoryRowValues * sizeof(double);
    if (!threaded_) {
      blocks_[0].rows = PageBuffer(block_bytes);
      blocks_[0].rows.populate();  // one call maps the pages cheaper than a fault each
      busy_ = false;
      return;
    }
    for (TrajectoryBlock& block : blocks_) block.rows = PageBuffer(block_bytes);
    scheduled_ = true;
    ChunkWorkers::shared().post({&BackgroundChunkWriter::drain, this});
  }
  BackgroundChunkWriter(const BackgroundChunkWriter&) = delete;
  BackgroundChunkWriter& operator=(const BackgroundChunkWriter&) = delete;
  ~BackgroundChunkWriter() { stop(); }

  /// Appends one row; hands the block over when it holds a chunk, or the last
  /// row the scenario plans: then the worker compresses the last chunk while
  /// the caller ends its run, and a batch's lanes all hand their last chunks
  /// over in the loop's last step, so that their workers compress them at once
  /// rather than one lane's finish() after another's.
  void add(const double* row) {
    if (tail_handed_) reopen_tail();
    TrajectoryBlock& block = blocks_[filling_];
    std::memcpy(block.rows.get() + block.count * kTrajectoryRowValues, row,
                kTrajectoryRowValues * sizeof(double));
    ++block.count;
    if (block.count == chunk_rows_) {
      submit();
    } else if (block.first_row + block.count == rows_) {
      tail_ = {block.first_row, block.count};
      submit();
      tail_handed_ = true;
    }
  }

  /// Writes what is buffered and waits until the workers are done with it; a
  /// run that stopped early leaves the datasets as long as what it recorded.
  void finish() {
    const TrajectoryBlock& last = blocks_[filling_];
    const hsize_t rows = last.first_row + last.count;
    // Without a worker, the datasets are created here even when no row came.
    if (last.count > 0 || (!threaded_ && !prepared_)) submit();
    stop();
    throw_failure();
    if (rows != rows_) resize(rows);
  }

 private:
  /// Hands the filled block to the worker and starts the other one; waits while
  /// the worker is still on that one. Throws what the worker failed with.
  void submit() {
    if (!threaded_) {
      write_inline();
      return;
    }
    bool post = false;
    {
      std::unique_lock lock(mutex_);
      idle_.wait(lock, [&] { return !busy_ && pending_ == nullptr; });
      throw_failure();
      const hsize_t next_row = blocks_[filling_].first_row + blocks_[filling_].count;
      pending_ = &blocks_[filling_];
      filling_ ^= 1;
      blocks_[filling_].count = 0;
      blocks_[filling_].first_row = next_row;
      post = !std::exchange(scheduled_, true);  // a running task takes it otherwise
    }
    if (post) ChunkWorkers::shared().post({&BackgroundChunkWriter::drain, this});
  }

  /// A row past the last one planned (only a caller other than simulate()):
  /// the partial chunk handed over goes on in the block being filled, so that it
  /// is written again whole, at its own offset.
  void reopen_tail() {
    tail_handed_ = false;
    TrajectoryBlock& block = blocks_[filling_];
    if (threaded_) {
      std::memcpy(block.rows.get(), blocks_[filling_ ^ 1].rows.get(),
                  tail_.count * kTrajectoryRowValues * sizeof(double));
    }
    block.first_row = tail_.first_row;
    block.count = tail_.count;
  }

  void throw_failure() const {
    if (!failure_.empty()) throw ResultFileError(failure_);
  }

  void resize(hsize_t rows) {
    const auto& fields = fields_;
    for (std::size_t d = 0; d < datasets_.size(); ++d) {
      const std::array<hsize_t, 2> extent = {rows, fields[d].width};
      datasets_[d].extend(extent.data());
    }
    rows_ = rows;
  }

  /// Waits until no task of this writer is queued or running.
  void stop() {
    std::unique_lock lock(mutex_);
    idle_.wait(lock, [&] { return !scheduled_; });
  }

  /// Runs `action`, returning what it failed with ("" if nothing).
  template <class Action>
  static std::string failure_of(Action&& action) {
    try {
      action();
    } catch (const H5::Exception& error) {
      return describe(error);
    } catch (const std::exception& error) {
      return error.what();
    }
    return {};
  }

  /// submit() without a worker: writes the block at once and starts it again.
  void write_inline() {
    TrajectoryBlock& block = blocks_[0];
    if (!prepared_) {
      prepared_ = true;
      failure_ = failure_of([&] { prepare(); });
    }
    throw_failure();
    if (block.count > 0) failure_ = failure_of([&] { write_block(block); });
    throw_failure();
    block.first_row += block.count;
    block.count = 0;
  }

  void prepare() {
    if (threaded_) {
      for (const TrajectoryBlock& block : blocks_) block.rows.populate();
    }
    H5::Group group = file_.createGroup("trajectory");
    datasets_ = create_trajectory_datasets(group, fields_, rows_, chunk_rows_);
    std::size_t widest = 0;
    for (const TrajectoryField& field : fields_) widest = std::max<std::size_t>(widest, field.width);
    const std::size_t chunk_values = chunk_rows_ * widest;
    gathered_.resize(chunk_values);
    shuffled_.resize(chunk_values * sizeof(double));
    compressed_.resize(deflate_planes_bound(shuffled_.size(), chunk_values) + kFletcher32Bytes);
  }

  /// A task on ChunkWorkers: the preparation the first time, then every block
  /// handed over until none is pending. Once it clears scheduled_, the writer
  /// may be gone.
  static void drain(void* owner) {
    auto& writer = *static_cast<BackgroundChunkWriter*>(owner);
    if (!writer.prepared_) {
      writer.prepared_ = true;
      const std::string failure = failure_of([&] { writer.prepare(); });
      std::lock_guard lock(writer.mutex_);
      writer.busy_ = false;
      writer.failure_ = failure;
    }
    for (;;) {
      TrajectoryBlock* block = nullptr;
      {
        std::lock_guard lock(writer.mutex_);
        if (writer.pending_ == nullptr) {
          writer.scheduled_ = false;
          writer.idle_.notify_all();
          return;
        }
        block = std::exchange(writer.pending_, nullptr);
        writer.busy_ = true;
      }
      const std::string failure = failure_of([&] { writer.write_block(*block); });
      {
        std::lock_guard lock(writer.mutex_);
        writer.busy_ = false;
        if (!failure.empty() && writer.failure_.empty()) writer.failure_ = failure;
      }
      writer.idle_.notify_all();
    }
  }

  void write_block(const TrajectoryBlock& block) {
    const auto& fields = fields_;
    // More rows than the scenario said (only a caller other than simulate()).
    if (block.first_row + block.count > rows_) resize(block.first_row + block.count);
    for (std::size_t d = 0; d < datasets_.size(); ++d) {
      const std::size_t width = fields[d].width;
      gather_columns(block.rows.get() + fields[d].first_value, width, block.count,
                     gathered_.data());
      // An edge chunk is still a whole chunk to the filters: padded with zeros.
      const std::size_t elements = chunk_rows_ * width;
      const std::size_t bytes = elements * sizeof(double);
      shuffle_doubles(gathered_.data(), block.count * width, elements, shuffled_.data());
      const std::size_t deflated_size =
          deflate_planes(std::span(shuffled_.data(), bytes), elements, compressed_);
      const std::size_t compressed_size = append_fletcher32(compressed_.data(), deflated_size);
      const std::array<hsize_t, 2> offset = {block.first_row, 0};
      if (H5Dwrite_chunk(datasets_[d].getId(), H5P_DEFAULT, 0, offset.data(), compressed_size,
                         compressed_.data()) < 0) {
        throw ResultFileError(innermost_hdf5_message());
      }
    }
  }

  H5::H5File& file_;
  std::vector<TrajectoryField> fields_;  // the datasets this result stores
  std::vector<H5::DataSet> datasets_;  // the worker's, from prepare() until it ends
  hsize_t rows_;                       // the datasets' extent
  hsize_t chunk_rows_;
  bool threaded_;         // false: one chunk, written by the caller in finish()
  bool prepared_ = false;  // whether prepare() ran (the first task's, or finish()'s)
  std::array<TrajectoryBlock, 2> blocks_;
  int filling_ = 0;
  bool tail_handed_ = false;  // the last planned row's partial chunk was handed over
  struct {
    hsize_t first_row = 0, count = 0;
  } tail_;  // that chunk's rows

  std::mutex mutex_;
  std::condition_variable idle_;
  TrajectoryBlock* pending_ = nullptr;
  bool busy_ = true;        // until the first task has made the datasets and memory
  bool scheduled_ = false;  // a task of this writer is queued or running
  std::string failure_;  // the workers' first failure, reported by the caller

  // The worker's scratch, sized once for the widest chunk.
  std::vector<double> gathered_;  // one dataset's rows of a block, row-major
  std::vector<std::uint8_t> shuffled_, compressed_;
};

fs::path temporary_path_for(const fs::path& destination) {
  return destination.parent_path() /
         fmt::format(".{}.tmp-{}", destination.filename().string(), ::getpid());
}

}  // namespace

struct ResultWriter::Impl {
  fs::path destination;
  fs::path temporary;  // empty until created, and again once renamed or removed
  std::optional<H5::H5File> file;
  std::optional<BackgroundChunkWriter> trajectory;  // empty without a trajectory

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  /// Without finish(), the partial file is closed and removed (SPEC §8).
  ~Impl() {
    // A file whose close fails is left half-destroyed by HDF5 1.10, and closing
    // it again (~H5File, or H5close at exit) crashes. Emptying the doomed file
    // first gives the closing flush room on a full disk.
    if (!temporary.empty() && file) ::truncate(temporary.c_str(), 0);
    try {
      close();
    } catch (const H5::Exception&) {
      // Being discarded anyway; H5::Exception is no std::exception.
    } catch (const std::exception&) {
      // Being discarded anyway.
    }
    std::error_code ignored;
    if (!temporary.empty()) fs::remove(temporary, ignored);
  }

  /// The datasets are created as long as a full run makes them, so that chunks
  /// are written without extending them each time.
  void create_trajectory(const Scenario& scenario, long long expected_rows) {
    trajectory.emplace(*file, stored_trajectory_fields(scenario), static_cast<hsize_t>(expected_rows),
                       static_cast<hsize_t>(trajectory_chunk_rows(expected_rows)));
  }

  /// Runs a trajectory hand-over; a failure of the worker (HDF5) names
  /// the destination like every other write error.
  template <class Action>
  void writing_trajectory(Action&& action) {
    try {
      action(*trajectory);
    } catch (const ResultFileError& error) {
      throw ResultFileError(
          fmt::format("cannot write results file {}: {}", quoted(destination), error.what()));
    }
  }

  void close() {
    trajectory.reset();
    if (file) {
      file->close();
      file.reset();
    }
  }
};

ResultWriter::ResultWriter(const fs::path& path, const Scenario& scenario,
                           const std::string& scenario_yaml, bool trajectory)
    : impl_(std::make_unique<Impl>()) {
  H5::Exception::dontPrint();
  Impl& impl = *impl_;
  impl.destination = path;
  std::error_code ignored;
  if (path.filename().empty()) {
    throw ResultFileError(
        fmt::format("cannot create results file {}: not a file name", quoted(path)));
  }
  if (fs::is_directory(path, ignored)) {
    throw ResultFileError(
        fmt::format("cannot create results file {}: {}", quoted(path), std::strerror(EISDIR)));
  }
  // HDF5 creates the file itself (it is new: a leftover of a process with this
  // pid is truncated). Only when that fails is the file opened with open(2), so
  // that a missing or read-only folder gets errno's words.
  const fs::path temporary = temporary_path_for(path);
  impl.temporary = temporary;

  translating_hdf5_errors(path, "create", [&] {
    // Checksummed metadata (hdf5_support.hpp). Through the C API: the C++
    // constructor's unwinding clears the error stack that says why (e.g. "No
    // space left on device") before it can be read.
    const hid_t id = H5Fcreate(temporary.c_str(), H5F_ACC_TRUNC, checksummed_file_creation(),
                               checksummed_file_access());
    if (id < 0) {
      const std::string why = innermost_hdf5_message();
      const int descriptor =
          ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
      if (descriptor < 0) {
        throw ResultFileError(
            fmt::format("cannot create results file {}: {}", quoted(path), std::strerror(errno)));
      }
      ::close(descriptor);
      throw ResultFileError(fmt::format("cannot create results file {}: {}", quoted(path), why));
    }
    impl.file.emplace(id);
    H5Idec_ref(id);  // the wrapper took its own reference
    H5::H5File& file = *impl.file;
    write_attribute(file, "format", kFormatName);
    write_attribute(file, "format_version", H5T_STD_I32LE, H5T_NATIVE_INT,
                    kResultFormatVersion);
    write_attribute(file, "quadsim_version", QUADSIM_VERSION);
    write_attribute(file, "scenario_name", scenario.name);
    write_attribute(file, "scenario_yaml", scenario_yaml);
    write_attribute(file, "seed", H5T_STD_U64LE, H5T_NATIVE_UINT64,
                    scenario.seed);  // SPEC §12.1
    write_attribute(file, "dt", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    scenario.simulation.dt);
    write_attribute(file, "duration", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE,
                    scenario.simulation.duration);
    write_attribute(file, "integrator", name_of(kIntegratorNames, scenario.simulation.integrator));
    write_attribute(file, "steps", H5T_STD_I64LE, H5T_NATIVE_LLONG,
                    scenario.steps());
    write_spectra(file, scenario);  // SPEC §12.4
    if (trajectory) impl.create_trajectory(scenario, scenario.trajectory_rows());
  });
}

ResultWriter::~ResultWriter() = default;

void ResultWriter::record(const Sample& sample) {
  Impl& impl = *impl_;
  if (!impl.trajectory) {
    throw std::logic_error("ResultWriter::record: the writer was created without a trajectory");
  }
  impl.writing_trajectory([&](BackgroundChunkWriter& writer) { writer.add(&sample.time); });
}

void ResultWriter::finish(const RunResult& result) {
  Impl& impl = *impl_;
  if (!impl.file) throw std::logic_error("ResultWriter::finish called twice");
  if (impl.trajectory) {
    impl.writing_trajectory([](BackgroundChunkWriter& writer) { writer.finish(); });
  }
  translating_hdf5_errors(impl.destination, "write", [&] {
    write_metrics(*impl.file, result.metrics);
    write_attribute(*impl.file, "status", name_of(kRunStatusNames, result.status));
    write_attribute(*impl.file, "status_detail", result.status_detail);
    impl.file->flush(H5F_SCOPE_GLOBAL);
    impl.close();
  });
  std::error_code error;
  replace_file(impl.temporary, impl.destination, error);
  if (error) {
    throw ResultFileError(fmt::format("cannot move {} onto results file {}: {}",
                                      quoted(impl.temporary), quoted(impl.destination),
                                      error.message()));
  }
  impl.temporary.clear();
}

unsigned available_cpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0 && CPU_COUNT(&set) > 0) {
    return static_cast<unsigned>(CPU_COUNT(&set));
  }
  return std::max(1u, std::thread::hardware_concurrency());
}

void replace_file(const fs::path& from, const fs::path& to, std::error_code& error) {
  error.clear();
  // Only a regular file is swapped: a folder swapped out would then be removed.
  if (fs::is_regular_file(fs::symlink_status(to, error)) &&
      ::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_EXCHANGE) == 0) {
    // `from` now names the old result; the new one is in place whatever follows.
    std::error_code ignored;
    fs::remove(from, ignored);
    return;
  }
  // Nothing to replace, or a file system without RENAME_EXCHANGE.
  fs::rename(from, to, error);
}

const fs::path& ResultWriter::temporary_path() const { return impl_->temporary; }

}  // namespace quadsim::io
