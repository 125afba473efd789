// The /metrics compound tables of a result (SPEC §9). Internal to quadsim_results.
#pragma once

#include <H5Cpp.h>

#include <filesystem>

#include "quadsim/core/metrics.hpp"

namespace quadsim::io::detail {

/// Writes /metrics/tracking, /metrics/disturbance and /metrics/control.
void write_metrics(H5::H5File& file, const MetricTables& metrics);

/// Reads them back, checking row counts and row names; throws ResultFileError
/// naming `path` when a table is missing or malformed.
MetricTables read_metrics(const H5::H5File& file, const std::filesystem::path& path);

}  // namespace quadsim::io::detail
