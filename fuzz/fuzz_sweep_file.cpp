// libFuzzer target for the sweep-file reader: sweep::parse_sweep and
// the plan it expands to must keep the properties of sweep_properties.hpp; an
// input that breaks them, crashes, leaks, or trips ASan or UBSan is a finding.
// Built and run by scripts/fuzz.sh.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "sweep_properties.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (const std::optional<std::string> broken =
          quadsim::fuzz::broken_sweep_property(input, QUADSIM_SOURCE_DIR "/configs")) {
    std::fprintf(stderr, "fuzz_sweep_file: %s\n", broken->c_str());
    std::abort();
  }
  return 0;
}
