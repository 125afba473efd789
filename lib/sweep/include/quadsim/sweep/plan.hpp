// A sweep file expanded into its numbered runs. Run r takes one value
// per swept parameter: the grid is a Cartesian product with the first axis
// varying slowest, then the zip rows, then the Monte Carlo samples fastest:
//
//   r = ((g_1 n_2 + g_2) n_3 + ... + g_k) * Z * S + z * S + s
//
// with Z zip rows (1 without zip) and S samples (1 without random). Sample s
// draws the same values at every grid point (common random numbers), so grid
// points are compared on one Monte Carlo population.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "quadsim/core/scenario.hpp"
#include "quadsim/io/scenario_yaml.hpp"
#include "quadsim/sweep/sweep_file.hpp"

namespace quadsim::sweep {

/// --shard K/N: run r belongs to shard r mod N, so every shard gets a slice of
/// every part of the grid and similar work.
struct Shard {
  std::size_t index = 0;
  std::size_t count = 1;
  [[nodiscard]] bool contains(std::size_t run) const { return run % count == index; }
  [[nodiscard]] std::string text() const;  // "K/N"
};

/// Parses "K/N" with 0 <= K < N; throws io::ScenarioError (a usage error).
Shard parse_shard(std::string_view text);

/// What run r varies: one YAML value text per SweepPlan::parameters().
struct RunPoint {
  std::size_t run = 0;
  std::vector<std::string> values;
  std::optional<std::size_t> sample;  // the Monte Carlo sample, when random is used
  std::uint64_t seed = 0;             // that sample's generator seed
};

/// Seed of sample s: output s + 1 of splitmix64 seeded with `seed`, i.e. its mix
/// of seed + (s + 1) * 0x9E3779B97F4A7C15. Each sample has its own stream, so
/// adding samples or shards never changes the earlier ones.
std::uint64_t sample_seed(std::uint64_t seed, std::size_t sample);

/// u in [0, 1) from the top 53 bits of one std::mt19937_64 draw: the same on
/// every platform, unlike std::uniform_real_distribution.
double unit_interval(std::uint64_t draw);

class SweepPlan {
 public:
  explicit SweepPlan(SweepSpec spec);

  [[nodiscard]] std::size_t size() const { return size_; }
  /// Swept keys: grid axes, zip axes, random parameters, in file order.
  [[nodiscard]] const std::vector<std::string>& parameters() const { return parameters_; }
  [[nodiscard]] const SweepSpec& spec() const { return spec_; }

  /// Throws std::out_of_range past size().
  [[nodiscard]] RunPoint point(std::size_t run) const;

  /// `set`, then the point's values, as `--set` overrides.
  [[nodiscard]] std::vector<io::Override> overrides(const RunPoint& point) const;

  /// Where the value of `parameter` at `point` is written ("file:line:col").
  [[nodiscard]] std::string location(const RunPoint& point, std::size_t parameter) const;

  /// Identifies the run list (every run's overrides, in order): two plans with the
  /// same fingerprint run the same overrides under the same numbers.
  [[nodiscard]] std::uint64_t fingerprint() const;

 private:
  /// Index into each axis's values (grid then zip) for `run`, and the sample.
  struct Indices {
    std::vector<std::size_t> axis;
    std::size_t sample = 0;
  };
  [[nodiscard]] Indices indices(std::size_t run) const;

  SweepSpec spec_;
  std::vector<std::string> parameters_;
  std::size_t zip_rows_ = 1;
  std::size_t samples_ = 1;
  std::size_t size_ = 1;
  std::vector<std::string> sampled_;  // samples x random parameters, value text
};

/// FNV-1a, 64 bits.
std::uint64_t fnv1a64(std::string_view text);

/// The first 12 hex digits (48 bits) of a 64-bit hash: names run files.
std::string short_hash(std::uint64_t hash);

/// The hash of a resolved scenario: FNV-1a of io::to_yaml with `output` at its
/// defaults, since where and how much is stored does not change what is
/// computed. Equal hashes: equal runs.
std::uint64_t scenario_hash(const Scenario& scenario);

}  // namespace quadsim::sweep
