// libFuzzer target for the tuning-file reader (SPEC §14.1): tune::parse_tune
// must keep the properties of tune_properties.hpp; an input that breaks them,
// crashes, leaks, or trips ASan or UBSan is a finding. Built and run by
// scripts/fuzz.sh.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "tune_properties.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (const std::optional<std::string> broken =
          quadsim::fuzz::broken_tune_property(input, QUADSIM_SOURCE_DIR "/configs")) {
    std::fprintf(stderr, "fuzz_tune_file: %s\n", broken->c_str());
    std::abort();
  }
  return 0;
}
