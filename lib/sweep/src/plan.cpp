// Expanding a sweep into runs, the Monte Carlo draws and the hashes.
#include "quadsim/sweep/plan.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>
#include <random>
#include <stdexcept>
#include <system_error>

namespace quadsim::sweep {
namespace {

/// More runs than this is a mistake in the sweep file, not a plan.
constexpr std::size_t kMaxRuns = 1'000'000'000;

constexpr std::uint64_t kFnvOffsetBasis = 0xcbf29ce484222325ULL;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ULL;

class Fnv1a {
 public:
  void add(std::string_view text) {
    for (const char c : text) {
      hash_ ^= static_cast<unsigned char>(c);
      hash_ *= kFnvPrime;
    }
  }
  [[nodiscard]] std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = kFnvOffsetBasis;
};

std::size_t checked_product(std::size_t runs, std::size_t factor, const SweepSpec& spec) {
  if (factor != 0 && runs > kMaxRuns / factor) {
    throw io::ScenarioError(
        fmt::format("{}: the sweep has more than {} runs", spec.source_name, kMaxRuns));
  }
  return runs * factor;
}

double draw(const RandomParameter& parameter, double u) {
  if (parameter.distribution == Distribution::uniform) {
    return parameter.low + (parameter.high - parameter.low) * u;
  }
  const double log_low = std::log(parameter.low);
  return std::exp(log_low + (std::log(parameter.high) - log_low) * u);
}

std::optional<std::size_t> parse_count(std::string_view text) {
  std::size_t value = 0;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (text.empty() || error != std::errc{} || end != text.data() + text.size()) return std::nullopt;
  return value;
}

}  // namespace

std::string Shard::text() const { return fmt::format("{}/{}", index, count); }

Shard parse_shard(std::string_view text) {
  const std::size_t slash = text.find('/');
  const std::optional<std::size_t> index =
      slash == std::string_view::npos ? std::nullopt : parse_count(text.substr(0, slash));
  const std::optional<std::size_t> count =
      slash == std::string_view::npos ? std::nullopt : parse_count(text.substr(slash + 1));
  if (!index || !count || *count == 0 || *index >= *count) {
    throw io::ScenarioError(
        fmt::format("--shard {}: expected K/N with 0 <= K < N, for example 0/4", text));
  }
  return {*index, *count};
}

std::uint64_t sample_seed(std::uint64_t seed, std::size_t sample) {
  std::uint64_t z = seed + (static_cast<std::uint64_t>(sample) + 1) * 0x9E3779B97F4A7C15ULL;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

double unit_interval(std::uint64_t draw) { return static_cast<double>(draw >> 11) * 0x1.0p-53; }

SweepPlan::SweepPlan(SweepSpec spec) : spec_(std::move(spec)) {
  for (const Axis& axis : spec_.grid) {
    parameters_.push_back(axis.key);
    size_ = checked_product(size_, axis.values.size(), spec_);
  }
  for (const Axis& axis : spec_.zip) parameters_.push_back(axis.key);
  if (!spec_.zip.empty()) zip_rows_ = spec_.zip.front().values.size();
  size_ = checked_product(size_, zip_rows_, spec_);

  const RandomSpec& random = spec_.random;
  if (random.samples > 0) {
    samples_ = random.samples;
    size_ = checked_product(size_, samples_, spec_);
    for (const RandomParameter& parameter : random.parameters) parameters_.push_back(parameter.key);
    sampled_.reserve(samples_ * random.parameters.size());
    for (std::size_t sample = 0; sample < samples_; ++sample) {
      std::mt19937_64 generator(sample_seed(random.seed, sample));
      for (const RandomParameter& parameter : random.parameters) {
        sampled_.push_back(fmt::format("{}", draw(parameter, unit_interval(generator()))));
      }
    }
  }
}

SweepPlan::Indices SweepPlan::indices(std::size_t run) const {
  if (run >= size_) {
    throw std::out_of_range(fmt::format("run {} of a sweep of {} runs", run, size_));
  }
  Indices result;
  result.sample = run % samples_;
  std::size_t rest = run / samples_;
  result.axis.resize(spec_.grid.size() + spec_.zip.size());
  const std::size_t zip_row = rest % zip_rows_;
  rest /= zip_rows_;
  for (std::size_t i = 0; i < spec_.zip.size(); ++i) result.axis[spec_.grid.size() + i] = zip_row;
  for (std::size_t i = spec_.grid.size(); i-- > 0;) {
    result.axis[i] = rest % spec_.grid[i].values.size();
    rest /= spec_.grid[i].values.size();
  }
  return result;
}

RunPoint SweepPlan::point(std::size_t run) const {
  const Indices at = indices(run);
  RunPoint point;
  point.run = run;
  for (std::size_t i = 0; i < spec_.grid.size(); ++i) {
    point.values.push_back(spec_.grid[i].values[at.axis[i]].text);
  }
  for (std::size_t i = 0; i < spec_.zip.size(); ++i) {
    point.values.push_back(spec_.zip[i].values[at.axis[spec_.grid.size() + i]].text);
  }
  if (spec_.random.samples > 0) {
    const std::size_t drawn = spec_.random.parameters.size();
    for (std::size_t i = 0; i < drawn; ++i) point.values.push_back(sampled_[at.sample * drawn + i]);
    point.sample = at.sample;
    point.seed = sample_seed(spec_.random.seed, at.sample);
  }
  return point;
}

std::vector<io::Override> SweepPlan::overrides(const RunPoint& point) const {
  std::vector<io::Override> result;
  result.reserve(spec_.set.size() + point.values.size());
  for (const Axis& setting : spec_.set)
    result.push_back({setting.key, setting.values.front().text});
  for (std::size_t i = 0; i < point.values.size(); ++i) {
    result.push_back({parameters_[i], point.values[i]});
  }
  return result;
}

std::string SweepPlan::location(const RunPoint& point, std::size_t parameter) const {
  const Indices at = indices(point.run);
  if (parameter < spec_.grid.size())
    return spec_.grid[parameter].values[at.axis[parameter]].location;
  if (parameter < at.axis.size()) {
    return spec_.zip[parameter - spec_.grid.size()].values[at.axis[parameter]].location;
  }
  return spec_.random.parameters.at(parameter - at.axis.size()).location;
}

std::uint64_t SweepPlan::fingerprint() const {
  Fnv1a hash;
  for (const Axis& setting : spec_.set) {
    hash.add(fmt::format("set {}={}\n", setting.key, setting.values.front().text));
  }
  for (std::size_t run = 0; run < size_; ++run) {
    const RunPoint at = point(run);
    hash.add(fmt::format("run {}\n", run));
    for (std::size_t i = 0; i < at.values.size(); ++i) {
      hash.add(fmt::format("{}={}\n", parameters_[i], at.values[i]));
    }
  }
  return hash.value();
}

std::uint64_t fnv1a64(std::string_view text) {
  Fnv1a hash;
  hash.add(text);
  return hash.value();
}

std::string short_hash(std::uint64_t hash) { return fmt::format("{:016x}", hash).substr(0, 12); }

std::uint64_t scenario_hash(const Scenario& scenario) {
  Scenario computed = scenario;
  computed.output = OutputConfig{};
  return fnv1a64(io::to_yaml(computed));
}

}  // namespace quadsim::sweep
