// /spectra (SPEC §12.4): each spectrum term's realisation, so that d(t) can be
// rebuilt from the result alone. Internal to quadsim_results.
#pragma once

#include <H5Cpp.h>

#include "quadsim/core/scenario.hpp"

namespace quadsim::io::detail {

/// /spectra/<key> with datasets omega, amplitude, phase [N] and the attributes
/// shape and key, for every spectrum term of the scenario (none: no group).
void write_spectra(H5::H5File& file, const Scenario& scenario);

}  // namespace quadsim::io::detail
