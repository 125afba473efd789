// Running a sweep on a pool of threads.
#include "quadsim/sweep/runner.hpp"

#include <fmt/format.h>
#include <hdf5.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "quadsim/core/batch.hpp"
#include "quadsim/core/simulation.hpp"
#include "quadsim/io/result_file.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/manifest.hpp"
#include "quadsim/sweep/statistics.hpp"
#include "quadsim/sweep/summary.hpp"

namespace quadsim::sweep {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr auto kProgressInterval = std::chrono::milliseconds(250);

std::string read_text(const fs::path& path, std::string_view what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io::ScenarioError(fmt::format("{}: cannot read the {}", path.string(), what));
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool stop_requested(const SweepOptions& options) {
  return options.should_stop != nullptr && options.should_stop();
}

/// What the sweep needs to resolve a run: the plan and the base scenario, read
/// and parsed once.
struct Resolver {
  const SweepPlan& plan;
  io::ScenarioSource base;

  /// The run's scenario through the scenario loader, so that its overrides pass
  /// the same checks as `--set`. A failure names where the sweep file gave the
  /// offending value, the run and its values, then the loader's message.
  [[nodiscard]] Scenario scenario(const RunPoint& point) const {
    const std::vector<io::Override> overrides = plan.overrides(point);
    try {
      return base.scenario(overrides);
    } catch (const io::ScenarioError& error) {
      const std::string_view message = error.what();
      const std::size_t fixed = plan.spec().set.size();
      std::string location = plan.spec().source_name;
      for (std::size_t i = 0; i < overrides.size(); ++i) {
        const std::string given = fmt::format("--set {}={}:", overrides[i].key, overrides[i].value);
        if (!message.starts_with(given)) continue;
        location = i < fixed ? plan.spec().set[i].values.front().location
                             : plan.location(point, i - fixed);
      }
      std::vector<std::string> values;
      for (std::size_t i = 0; i < point.values.size(); ++i) {
        values.push_back(fmt::format("{}={}", plan.parameters()[i], point.values[i]));
      }
      throw io::ScenarioError(fmt::format("{}: run {} ({}): {}", location, point.run,
                                          fmt::join(values, ", "), message));
    }
  }
};

/// Calls work(i) for i = 0, 1, ... count - 1 on `jobs` threads, handing out
/// indices in increasing order while keep_going() holds.
template <class Work, class KeepGoing>
void parallel_for(std::size_t count, unsigned jobs, Work&& work, KeepGoing&& keep_going) {
  std::atomic<std::size_t> next{0};
  const auto worker = [&] {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // per thread: errors become exceptions
    while (keep_going()) {
      const std::size_t i = next.fetch_add(1);
      if (i >= count) return;
      work(i);
    }
  };
  std::vector<std::jthread> threads;
  for (unsigned j = 1; j < jobs; ++j) threads.emplace_back(worker);
  worker();
}

/// One number per batch_key: runs of equal numbers can share a batch. Not
/// thread-safe.
class BatchKinds {
 public:
  [[nodiscard]] std::size_t of(std::string key) {
    return kinds_.try_emplace(std::move(key), kinds_.size()).first->second;
  }

 private:
  std::map<std::string, std::size_t> kinds_;
};

/// The scenario of `run` as the sweep runs it: --metrics-only turns its
/// trajectory off (which batch_key sees; scenario_hash does not).
Scenario sweep_scenario(const Resolver& resolver, std::size_t run, const SweepOptions& options) {
  Scenario scenario = resolver.scenario(resolver.plan.point(run));
  if (options.metrics_only) scenario.output.trajectory = false;
  return scenario;
}

/// Scenarios kept from the first pass over the runs, at most this many bytes
/// (kept_bytes): a spectrum term's realisation may take 1.5 MiB.
constexpr std::size_t kKeptScenarioBytes = std::size_t{64} << 20;

/// About what `scenario` holds in memory.
std::size_t kept_bytes(const Scenario& scenario) {
  std::size_t bytes = sizeof(Scenario);
  for (const auto* signals : {&scenario.reference, &scenario.disturbance}) {
    for (const Signal& signal : *signals) {
      bytes += signal.sines.size() * sizeof(SineTerm) + signal.steps.size() * sizeof(StepTerm) +
               signal.gusts.size() * sizeof(GustTerm);
      for (const SpectrumTerm& term : signal.spectra) {
        const SpectrumRealisation& r = term.realisation;
        bytes += sizeof(SpectrumTerm) + term.points.size() * sizeof(term.points[0]) +
                 (r.omega.size() + r.amplitude.size() + r.phase.size()) * sizeof(double);
      }
    }
  }
  return bytes;
}

/// What the runs need from the first pass over them: each run's hash and, when
/// the sweep runs batches, its kind (BatchKinds; else kRunsAlone); and each
/// run's scenario while they fit kKeptScenarioBytes, for the run to take rather
/// than resolve it again (a resolution costs what the file of a short run does).
struct ResolvedRuns {
  std::vector<std::uint64_t> hashes;
  std::vector<std::size_t> kinds;
  std::vector<std::optional<Scenario>> scenarios;
};

/// Resolves every run of the shard. On failure, throws the error of the lowest
/// failing run whatever the number of threads: indices are handed out in order
/// and no index past a known failure is started, so every lower one has been
/// tried.
ResolvedRuns resolve_runs(const Resolver& resolver, const std::vector<std::size_t>& runs,
                          unsigned jobs, bool batches, const SweepOptions& options) {
  ResolvedRuns resolved{std::vector<std::uint64_t>(runs.size()),
                        std::vector<std::size_t>(runs.size(), kRunsAlone),
                        std::vector<std::optional<Scenario>>(runs.size())};
  BatchKinds kinds;
  std::size_t kept = 0;  // bytes, under the mutex
  std::mutex mutex;
  std::size_t first_failure = std::numeric_limits<std::size_t>::max();
  std::string failure;
  std::atomic<bool> failed{false};
  parallel_for(
      runs.size(), jobs,
      [&](std::size_t i) {
        {
          const std::scoped_lock lock(mutex);
          if (i > first_failure) return;
        }
        try {
          Scenario scenario = sweep_scenario(resolver, runs[i], options);
          resolved.hashes[i] = scenario_hash(scenario);
          std::string key = batches ? batch_key(scenario) : std::string();
          const std::size_t bytes = kept_bytes(scenario);
          const std::scoped_lock lock(mutex);
          if (batches) resolved.kinds[i] = kinds.of(std::move(key));
          if (kept + bytes <= kKeptScenarioBytes) {
            kept += bytes;
            resolved.scenarios[i] = std::move(scenario);
          }
        } catch (const std::exception& error) {
          const std::scoped_lock lock(mutex);
          if (i < first_failure) {
            first_failure = i;
            failure = error.what();
          }
          failed = true;
        }
      },
      [&] { return !stop_requested(options); });
  if (failed) throw io::ScenarioError(failure);
  return resolved;
}

/// One run's outcome, as its summary row will show it.
struct RunRecord {
  std::string status;  // empty: not run (interrupted)
  std::vector<double> metrics;
  std::string detail;
  bool reused = false;
};

/// The result already at `file`, when --resume may keep it; else why not, in
/// `refused`, when a file was there (it is run again).
std::optional<RunRecord> reusable(const fs::path& file, std::string& refused) {
  std::error_code error;
  if (!fs::exists(file, error)) return std::nullopt;
  try {
    const io::StoredResult stored = io::read_result(file);
    if (stored.status != kStatusCompleted && stored.status != kStatusDiverged) return std::nullopt;
    return RunRecord{stored.status, metric_values(stored.metrics), stored.status_detail, true};
  } catch (const io::ResultFileError& unreadable) {
    refused = unreadable.what();  // corrupt, truncated or foreign
    return std::nullopt;
  }
}

RunRecord finished_record(const RunResult& result) {
  const std::string_view status =
      result.status == RunStatus::completed ? kStatusCompleted : kStatusDiverged;
  return {std::string(status), metric_values(result.metrics), result.status_detail, false};
}

RunRecord error_record(const std::exception& error) {
  return {std::string(kStatusError), {}, error.what(), false};
}

/// A run's result on its way to its file: a metrics-only run's, whose file is
/// written whole, or that of a run with a trajectory, which its `writer` holds.
struct WriteJob {
  std::size_t position = 0;  // in the shard's run list
  Scenario scenario;         // output.file: where the result goes
  RunResult result;
  std::unique_ptr<io::ResultWriter> writer;  // null: metrics only
  std::string scenario_yaml;  // metrics only: io::to_yaml(scenario), made by the pushing thread
};

/// The job of a run that has ended: a metrics-only run's YAML text is made
/// here, on the thread that ran it, rather than on the file thread, which
/// writes the files one after the other.
WriteJob write_job(std::size_t position, Scenario scenario, RunResult result,
                   std::unique_ptr<io::ResultWriter> writer) {
  std::string yaml = writer ? std::string() : io::to_yaml(scenario);
  return {position, std::move(scenario), std::move(result), std::move(writer), std::move(yaml)};
}

/// Writes the result files of metrics-only runs, and ends the files of runs
/// that keep trajectories (batch lanes and runs alone), on a thread of its own, so that the compute
/// threads never wait for the file system: creating, closing and renaming a file
/// takes milliseconds on a cluster file system, and HDF5 makes its callers wait
/// for each other anyway (one global lock). A batch's lanes are ended here while
/// the next batch runs: their last chunks are still being compressed when the
/// loop ends, and the batch thread would otherwise wait for them and close the
/// files one by one before starting the next batch, with a core idle once fewer
/// chunks than cores remain. push() blocks while `capacity` results wait, which
/// bounds the trajectories in flight, and the file thread wakes a blocked
/// pusher once half of them are written, not after each file: at a wake-up a
/// file, the pusher and the file thread took turns at the lock.
class ResultFileThread {
 public:
  using Done = std::function<void(std::size_t position, RunRecord record)>;

  ResultFileThread(std::size_t capacity, Done done)
      : capacity_(capacity), done_(std::move(done)), thread_([this] { run(); }) {}
  ResultFileThread(const ResultFileThread&) = delete;
  ResultFileThread& operator=(const ResultFileThread&) = delete;
  /// Writes every result pushed so far, then ends the thread.
  ~ResultFileThread() {
    {
      const std::scoped_lock lock(mutex_);
      closed_ = true;
    }
    ready_.notify_one();
    thread_.join();
  }

  /// Hands over the jobs of a batch's lanes (or of a run alone) at once.
  void push(std::vector<WriteJob> jobs) {
    if (jobs.empty()) return;
    std::unique_lock lock(mutex_);
    space_.wait(lock, [&] { return jobs_.size() < capacity_; });
    for (WriteJob& job : jobs) jobs_.push_back(std::move(job));
    ready_.notify_one();
  }

 private:
  void run() {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
    for (;;) {
      WriteJob job;
      {
        std::unique_lock lock(mutex_);
        ready_.wait(lock, [&] { return closed_ || !jobs_.empty(); });
        if (jobs_.empty()) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
        if (jobs_.size() <= capacity_ / 2) space_.notify_all();
      }
      done_(job.position, write(job));
    }
  }

  static RunRecord write(const WriteJob& job) {
    try {
      if (job.writer) {
        job.writer->finish(job.result);
      } else {
        io::ResultWriter writer(job.scenario.output.file, job.scenario, job.scenario_yaml, false);
        writer.finish(job.result);
      }
      return finished_record(job.result);
    } catch (const std::exception& error) {
      return error_record(error);
    }
  }

  std::size_t capacity_;
  Done done_;
  std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::deque<WriteJob> jobs_;
  bool closed_ = false;
  std::thread thread_;  // last: started once everything above exists
};

RunOptions options_for(const Scenario& scenario, bool (*should_stop)()) {
  RunOptions run_options;
  run_options.every = scenario.output.every;
  run_options.record = scenario.output.trajectory;
  run_options.should_stop = should_stop;
  return run_options;
}

/// What the jobs of a sweep's pool share. `finish` ends a run at its position
/// in the shard's run list (RunRecord{}: interrupted).
struct SweepJobs {
  const Resolver& resolver;
  const SweepOptions& options;
  const fs::path& dir;
  const std::vector<std::size_t>& runs;
  const std::vector<std::uint64_t>& hashes;
  std::vector<std::optional<Scenario>>& kept;  // resolve_runs' scenarios, taken once
  LanePath path;
  ResultFileThread& results;
  std::function<void(std::size_t position, RunRecord record)> finish;

  [[nodiscard]] fs::path file(std::size_t position) const {
    return dir / run_file(runs[position], resolver.plan.size(), hashes[position]);
  }
  /// The kept scenario the first time (each position is run by one thread),
  /// else resolved again (a batch's runs run again alone).
  [[nodiscard]] Scenario scenario(std::size_t position) const {
    std::optional<Scenario>& taken = kept[position];
    Scenario scenario =
        taken ? std::move(*taken) : sweep_scenario(resolver, runs[position], options);
    taken.reset();
    scenario.output.file = file(position).string();
    return scenario;
  }
};

/// Runs the run at `position` through simulate() and hands its result to the
/// file thread, which ends the run once the file is written: a run with a
/// trajectory streams into its file as it goes, and the file thread ends it as
/// it ends a batch lane's (ResultFileThread); a metrics-only run's file is
/// written there whole.
void run_alone(const SweepJobs& jobs, std::size_t position) {
  try {
    Scenario scenario = jobs.scenario(position);
    const RunOptions run_options = options_for(scenario, jobs.options.should_stop);
    std::unique_ptr<io::ResultWriter> writer;
    if (scenario.output.trajectory) {
      writer = std::make_unique<io::ResultWriter>(scenario.output.file, scenario,
                                                  io::to_yaml(scenario), true);
    }
    RunResult result = simulate(scenario, run_options, writer.get());
    // Interrupted: the writer's destructor removes its temporary file.
    if (result.status == RunStatus::interrupted) return jobs.finish(position, RunRecord{});
    std::vector<WriteJob> job;
    job.push_back(write_job(position, std::move(scenario), std::move(result), std::move(writer)));
    jobs.results.push(std::move(job));
  } catch (const std::exception& error) {
    jobs.finish(position, error_record(error));
  }
}

/// Runs the runs at `positions` (of one batch_key) in lockstep on jobs.path,
/// each lane with a writer of its own when they keep trajectories; the file
/// thread ends every lane's file (ResultFileThread). A lane whose
/// file cannot be started is an error row and stays out of the batch. A batch
/// that throws (a trajectory write failed) runs its runs again alone, so that
/// the error is the row of the run that caused it, as without batches.
void run_batch(const SweepJobs& jobs, std::span<const std::size_t> positions) {
  std::vector<std::size_t> lanes;  // the positions in the batch
  std::vector<Scenario> scenarios;
  std::vector<std::unique_ptr<io::ResultWriter>> writers;
  for (const std::size_t position : positions) {
    try {
      Scenario scenario = jobs.scenario(position);
      if (scenario.output.trajectory) {  // the same in every lane (batch_key)
        writers.push_back(std::make_unique<io::ResultWriter>(
            scenario.output.file, scenario, io::to_yaml(scenario), true));
      }
      scenarios.push_back(std::move(scenario));
      lanes.push_back(position);
    } catch (const std::exception& error) {
      jobs.finish(position, error_record(error));
    }
  }
  if (scenarios.empty()) return;
  std::vector<Recorder*> recorders;
  for (const std::unique_ptr<io::ResultWriter>& writer : writers) recorders.push_back(writer.get());
  std::vector<RunResult> results;
  try {
    results = simulate_batch(scenarios, options_for(scenarios.front(), jobs.options.should_stop),
                             recorders, jobs.path);
  } catch (const std::exception&) {
    writers.clear();  // removes their temporary files
    for (const std::size_t position : lanes) run_alone(jobs, position);
    return;
  }
  std::vector<WriteJob> ended;
  for (std::size_t k = 0; k < lanes.size(); ++k) {
    RunResult& result = results[k];
    if (result.status == RunStatus::interrupted) {
      jobs.finish(lanes[k], RunRecord{});
      continue;
    }
    std::unique_ptr<io::ResultWriter> writer =
        writers.empty() ? nullptr : std::move(writers[k]);
    ended.push_back(
        write_job(lanes[k], std::move(scenarios[k]), std::move(result), std::move(writer)));
  }
  jobs.results.push(std::move(ended));
}

/// Refuses a folder that holds another sweep or shard, so that runs of two
/// sweeps never mix in one summary.
void check_folder(const fs::path& dir, const Manifest& manifest) {
  const fs::path existing_path = dir / "manifest.yaml";
  std::error_code error;
  if (!fs::exists(existing_path, error)) return;
  Manifest existing;
  try {
    existing = read_manifest(existing_path);
  } catch (const io::ResultFileError& unreadable) {
    throw io::ScenarioError(fmt::format("{} (choose another -o)", unreadable.what()));
  }
  if (existing.plan != manifest.plan || existing.shard.text() != manifest.shard.text()) {
    throw io::ScenarioError(fmt::format(
        "{} holds another sweep (plan {}, shard {}; this one is plan {}, shard {} of {}): "
        "choose another -o or remove that folder",
        dir.string(), existing.plan, existing.shard.text(), manifest.plan, manifest.shard.text(),
        manifest.sweep_file));
  }
}

void create_folder(const fs::path& dir) {
  std::error_code error;
  fs::create_directories(dir / "runs", error);
  if (error) {
    throw io::ResultFileError(
        fmt::format("cannot create the sweep folder '{}': {}", dir.string(), error.message()));
  }
}

}  // namespace

std::string lane_counts_here() {
  std::vector<std::string> counts;
  std::vector<std::string_view> names;
  for (const LanePath path : available_lane_paths()) {
    counts.push_back(fmt::format("{}", lanes_of(path)));
    names.push_back(name_of(path));
  }
  const std::string last = counts.back();
  counts.pop_back();
  return fmt::format("{} or {} lanes ({})", fmt::join(counts, ", "), last, fmt::join(names, ", "));
}

LanePath lane_path_for(unsigned lanes) {
  if (lanes == 0) return widest_lane_path();
  const LanePath path = widest_lane_path(lanes);
  if (lanes_of(path) != lanes) {
    throw std::invalid_argument(
        fmt::format("{} lanes: this CPU runs {}", lanes, lane_counts_here()));
  }
  return path;
}

std::vector<std::vector<std::size_t>> batch_runs(std::span<const std::size_t> kinds,
                                                 std::size_t lanes) {
  std::vector<std::vector<std::size_t>> jobs;
  std::map<std::size_t, std::size_t> open;  // kind -> its job that is not full yet
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    if (kinds[i] == kRunsAlone || lanes <= 1) {
      jobs.push_back({i});
      continue;
    }
    const auto [job, opened] = open.try_emplace(kinds[i], jobs.size());
    if (opened) jobs.emplace_back();
    jobs[job->second].push_back(i);
    if (jobs[job->second].size() == lanes) open.erase(job);
  }
  return jobs;
}

std::vector<ScenarioRun> run_scenarios(std::span<const Scenario> scenarios,
                                       const ScenarioRunOptions& options) {
  const LanePath path = lane_path_for(options.lanes);
  std::vector<std::size_t> kinds(scenarios.size(), kRunsAlone);
  if (lanes_of(path) > 1) {
    BatchKinds keys;
    for (std::size_t i = 0; i < scenarios.size(); ++i) kinds[i] = keys.of(batch_key(scenarios[i]));
  }
  const std::vector<std::vector<std::size_t>> jobs = batch_runs(kinds, lanes_of(path));
  std::vector<ScenarioRun> runs(scenarios.size());
  const unsigned threads = static_cast<unsigned>(std::clamp<std::size_t>(
      options.jobs == 0 ? available_cpus() : options.jobs, 1, std::max<std::size_t>(1, jobs.size())));
  // Exceptions stay on their thread; the one of the lowest job is rethrown.
  std::vector<std::exception_ptr> errors(jobs.size());
  parallel_for(
      jobs.size(), threads,
      [&](std::size_t j) {
        const std::vector<std::size_t>& job = jobs[j];
        try {
          RunOptions metrics_only = options_for(scenarios[job.front()], options.should_stop);
          metrics_only.record = false;
          std::vector<RunResult> results;
          if (kinds[job.front()] == kRunsAlone) {
            results.push_back(simulate(scenarios[job.front()], metrics_only, nullptr));
          } else {
            std::vector<Scenario> batch;
            for (const std::size_t i : job) batch.push_back(scenarios[i]);
            results = simulate_batch(batch, metrics_only, {}, path);
          }
          for (std::size_t k = 0; k < job.size(); ++k) {
            runs[job[k]] = {results[k].status, std::move(results[k].status_detail),
                            results[k].metrics};
          }
        } catch (...) {
          errors[j] = std::current_exception();
        }
      },
      [&] { return options.should_stop == nullptr || !options.should_stop(); });
  for (const std::exception_ptr& error : errors) {
    if (error) std::rethrow_exception(error);
  }
  return runs;
}

fs::path run_file(std::size_t run, std::size_t runs_total, std::uint64_t hash) {
  const std::size_t width =
      std::max<std::size_t>(6, fmt::format("{}", runs_total == 0 ? 0 : runs_total - 1).size());
  return fs::path("runs") / fmt::format("{:0{}}-{}.h5", run, width, short_hash(hash));
}

SweepOutcome run_sweep(const SweepOptions& options, const ProgressCallback& on_progress) {
  const SweepSpec spec = load_sweep_file(options.sweep_file);
  const SweepPlan plan(spec);
  const Resolver resolver{plan, io::ScenarioSource(read_text(spec.base, "base scenario"), spec.base.string())};

  SweepOutcome outcome;
  outcome.runs_total = plan.size();
  outcome.output_dir = options.output_dir.empty() ? fs::path("results") / options.sweep_file.stem()
                                                  : options.output_dir;
  std::vector<std::size_t> runs;
  for (std::size_t run = options.shard.index; run < plan.size(); run += options.shard.count) {
    runs.push_back(run);
  }
  outcome.progress.total = runs.size();
  const std::size_t requested_jobs = options.jobs == 0 ? available_cpus() : options.jobs;
  outcome.jobs = static_cast<unsigned>(
      std::clamp<std::size_t>(requested_jobs, 1, std::max<std::size_t>(1, runs.size())));

  outcome.path = lane_path_for(options.lanes);
  const bool batched = lanes_of(outcome.path) > 1;
  // The work before the runs (resolving them; --resume reading their files) takes
  // as many threads as the runs keep busy: the jobs and the file thread, within
  // the CPUs there are.
  const unsigned preparing = std::clamp<unsigned>(available_cpus(), outcome.jobs, outcome.jobs + 1);
  ResolvedRuns resolved = resolve_runs(resolver, runs, preparing, batched, options);
  const std::vector<std::uint64_t>& hashes = resolved.hashes;
  if (stop_requested(options)) {
    outcome.interrupted = true;
    return outcome;
  }

  Manifest manifest;
  manifest.quadsim_version = QUADSIM_VERSION;
  manifest.sweep_file = options.sweep_file.string();
  manifest.sweep_file_hash = short_hash(fnv1a64(read_text(options.sweep_file, "sweep file")));
  manifest.base = spec.base.string();
  manifest.plan = short_hash(plan.fingerprint());
  manifest.runs_total = plan.size();
  manifest.shard = options.shard;
  manifest.metrics_only = options.metrics_only;
  manifest.parameters = plan.parameters();
  manifest.random_samples = spec.random.samples;
  manifest.random_seed = spec.random.seed;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const RunPoint point = plan.point(runs[i]);
    manifest.runs.push_back({runs[i], short_hash(hashes[i]),
                             run_file(runs[i], plan.size(), hashes[i]).string(), point.values,
                             point.sample, point.seed});
  }
  const fs::path& dir = outcome.output_dir;
  check_folder(dir, manifest);
  create_folder(dir);
  write_file_atomically(dir / "manifest.yaml", manifest_yaml(manifest));
  // A summary in the folder always describes a finished sweep: an earlier one
  // goes now, and the new one is written only if no run is interrupted.
  std::error_code ignored;
  fs::remove(dir / "summary.csv", ignored);
  fs::remove(dir / "summary.h5", ignored);
  remove_sweep_statistics(dir);

  // The runs. A record is filled once, by the worker or the file thread that
  // ends the run; records and counters go under the mutex.
  std::vector<RunRecord> records(runs.size());
  std::vector<std::string> refused(runs.size());  // each written by the run's own worker
  std::mutex mutex;
  std::condition_variable changed;
  SweepProgress& progress = outcome.progress;
  bool workers_done = false;
  const auto finish = [&](std::size_t i, RunRecord record) {
    const std::scoped_lock lock(mutex);
    if (!record.status.empty()) {
      ++progress.done;
      progress.reused += record.reused ? 1 : 0;
      progress.diverged += record.status == kStatusDiverged ? 1 : 0;
      progress.errors += record.status == kStatusError ? 1 : 0;
    }
    records[i] = std::move(record);
  };
  const Clock::time_point start = Clock::now();
  std::jthread pool([&] {
    {
      const std::size_t lanes = lanes_of(outcome.path);
      ResultFileThread files(2 * lanes * outcome.jobs, finish);
      const SweepJobs jobs{resolver, options, dir, runs, hashes, resolved.scenarios,
                           outcome.path, files, finish};
      // --resume first, so that only the runs to run go into batches.
      std::vector<std::size_t> to_run;
      if (options.resume) {
        std::vector<char> kept(runs.size(), 0);
        parallel_for(
            runs.size(), preparing,
            [&](std::size_t i) {
              if (std::optional<RunRecord> record = reusable(jobs.file(i), refused[i])) {
                kept[i] = 1;
                finish(i, std::move(*record));
              }
            },
            [&] { return !stop_requested(options); });
        for (std::size_t i = 0; i < runs.size(); ++i) {
          if (kept[i] == 0) {
            to_run.push_back(i);
          } else {
            resolved.scenarios[i].reset();
          }
        }
      } else {
        to_run.resize(runs.size());
        std::iota(to_run.begin(), to_run.end(), std::size_t{0});
      }
      std::vector<std::size_t> kinds;
      for (const std::size_t i : to_run) kinds.push_back(resolved.kinds[i]);
      std::vector<std::vector<std::size_t>> batches = batch_runs(kinds, lanes);
      for (std::vector<std::size_t>& batch : batches) {
        for (std::size_t& k : batch) k = to_run[k];
        (resolved.kinds[batch.front()] == kRunsAlone ? outcome.runs_alone : outcome.batches) += 1;
      }
      parallel_for(
          batches.size(), outcome.jobs,
          [&](std::size_t b) {
            const std::vector<std::size_t>& batch = batches[b];
            if (resolved.kinds[batch.front()] == kRunsAlone) {
              run_alone(jobs, batch.front());
            } else {
              run_batch(jobs, batch);
            }
          },
          [&] { return !stop_requested(options); });
    }  // every result handed to the file thread is written
    const std::scoped_lock lock(mutex);
    workers_done = true;
    changed.notify_one();
  });
  // Progress every interval, and once at the end: a finished run does not wake
  // this thread, which would then contend for the mutex with the thread that
  // ends the runs (the file thread, whose files are a short sweep's slowest
  // part). With a predicate: the end's notification is not lost while
  // on_progress runs.
  for (bool done = false; !done;) {
    SweepProgress snapshot;
    {
      std::unique_lock lock(mutex);
      changed.wait_for(lock, kProgressInterval, [&] { return workers_done; });
      progress.elapsed_s = std::chrono::duration<double>(Clock::now() - start).count();
      snapshot = progress;
      done = workers_done;
    }
    if (on_progress) on_progress(snapshot);
  }
  pool.join();

  SummaryTable table;
  table.parameters = plan.parameters();
  for (std::size_t i = 0; i < runs.size(); ++i) {
    if (!refused[i].empty()) {
      outcome.rerun_details.push_back(fmt::format("run {}: {}; ran it again", runs[i], refused[i]));
    }
    RunRecord& record = records[i];
    if (record.status.empty()) {
      outcome.interrupted = true;
      continue;
    }
    if (record.status == kStatusError) {
      outcome.error_details.push_back(fmt::format("run {}: {}", runs[i], record.detail));
    }
    table.rows.push_back({runs[i], short_hash(hashes[i]), record.status, manifest.runs[i].values,
                          std::move(record.metrics)});
  }
  if (outcome.interrupted) return outcome;
  write_file_atomically(dir / "summary.csv", summary_csv(table));
  write_summary_h5(dir / "summary.h5", table);
  // A shard's runs are a slice of every group: its statistics come from `collect`.
  if (options.shard.count == 1) {
    write_sweep_statistics(dir, spec, table);
    outcome.statistics_files = sweep_statistics_files(spec);
  }
  return outcome;
}

}  // namespace quadsim::sweep
