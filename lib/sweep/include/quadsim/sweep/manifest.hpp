// DIR/manifest.yaml: what a sweep folder holds. Written before the
// first run, so that an interrupted shard still says which runs it owes.
//
//   format: quadsim-sweep-manifest
//   format_version: 1
//   quadsim_version: 0.1.0
//   sweep_file: configs/sweeps/robustness_k1_amplitude.yaml
//   sweep_file_hash: 5d1c0f3e9a2b    # FNV-1a of the sweep file's text
//   base: configs/case2.yaml
//   plan: 0c4e8d2f61a7               # SweepPlan::fingerprint
//   runs_total: 60                   # runs of the whole sweep, every shard
//   shard: 0/1
//   metrics_only: true
//   parameters: [controller.k1, ...]
//   random: {samples: 0, seed: 0}
//   runs:                            # this shard's runs
//     - {run: 0, hash: 3f9a0c1d2b7e, file: runs/000000-3f9a0c1d2b7e.h5,
//        values: {controller.k1: 0.25, ...}, sample: 2, seed: 8362...}  # sample/seed with random
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "quadsim/sweep/plan.hpp"

namespace quadsim::sweep {

inline constexpr int kManifestFormatVersion = 1;

struct ManifestRun {
  std::size_t run = 0;
  std::string hash;
  std::string file;                 // relative to the sweep folder
  std::vector<std::string> values;  // one per parameter, YAML text
  std::optional<std::size_t> sample;
  std::uint64_t seed = 0;  // written with `sample`
};

struct Manifest {
  std::string quadsim_version;
  std::string sweep_file;
  std::string sweep_file_hash;
  std::string base;
  std::string plan;
  std::size_t runs_total = 0;
  Shard shard;
  bool metrics_only = false;
  std::vector<std::string> parameters;
  std::size_t random_samples = 0;
  std::uint64_t random_seed = 0;
  std::vector<ManifestRun> runs;  // read_manifest leaves this empty
};

std::string manifest_yaml(const Manifest& manifest);

/// Reads everything but `runs`: the lines from the top-level `runs` key on are
/// not parsed when the keys before them read as a manifest (else the whole file
/// is, for its message). Throws io::ResultFileError when the file is missing or
/// is not a sweep manifest this build reads.
Manifest read_manifest(const std::filesystem::path& path);

}  // namespace quadsim::sweep
