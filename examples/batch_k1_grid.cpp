// Loads a scenario through quadsim::io (overrides as KEY=VALUE, as for --set),
// makes eight variants of it with the switching gain k1 = 0.5, 1, ..., 4 on every
// channel, runs them in batches on the widest lane path this CPU has
// (quadsim/core/batch.hpp) and prints ISE of z for each. Each lane gives exactly
// what simulate() gives for its variant.
//   batch_k1_grid SCENARIO.yaml [KEY=VALUE]...
#include <fmt/format.h>

#include <algorithm>
#include <quadsim/core/batch.hpp>
#include <quadsim/io/scenario_yaml.hpp>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace io = quadsim::io;

int main(int argc, char** argv) {
  if (argc < 2) {
    fmt::print(stderr, "usage: {} SCENARIO.yaml [KEY=VALUE]...\n", argv[0]);
    return 2;
  }
  std::vector<quadsim::Scenario> variants;
  try {
    std::vector<io::Override> overrides;
    for (int i = 2; i < argc; ++i) overrides.push_back(io::parse_override(argv[i]));
    const quadsim::Scenario base = io::load_scenario_file(argv[1], overrides);
    for (int k = 1; k <= 8; ++k) {
      quadsim::Scenario variant = base;
      variant.controller.k1 = quadsim::filled(0.5 * k);  // numbers only: one batch_key
      variants.push_back(variant);
    }
  } catch (const io::ScenarioError& error) {
    fmt::print(stderr, "error: {}\n", error.what());
    return 2;
  }

  quadsim::RunOptions options;
  options.record = false;  // metrics only: no recorders
  std::vector<quadsim::RunResult> results;
  const quadsim::LanePath path = quadsim::widest_lane_path();
  const std::size_t lanes = quadsim::lanes_of(path);
  fmt::print("{}: batches of {} on the {} path\n", variants.front().name, lanes,
             quadsim::name_of(path));
  const std::span<const quadsim::Scenario> all(variants);
  for (std::size_t first = 0; first < all.size(); first += lanes) {
    const auto batch = all.subspan(first, std::min(lanes, all.size() - first));
    for (quadsim::RunResult& result : quadsim::simulate_batch(batch, options, {}, path)) {
      results.push_back(std::move(result));
    }
  }

  constexpr std::size_t kZ = static_cast<std::size_t>(quadsim::Channel::z);
  bool all_completed = true;
  for (std::size_t k = 0; k < variants.size(); ++k) {
    const quadsim::RunResult& result = results[k];
    fmt::print(
        "k1 = {:.1f}: ISE_z = {:.10g} m^2 s{}\n", variants[k].controller.k1[kZ],
        result.metrics.tracking[kZ].ISE,
        result.status == quadsim::RunStatus::completed ? "" : " (" + result.status_detail + ")");
    all_completed = all_completed && result.status == quadsim::RunStatus::completed;
  }
  return all_completed ? 0 : 3;
}
