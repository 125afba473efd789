// libFuzzer target for the scenario loader: every input must keep the
// properties of loader_properties.hpp; one that breaks them, or crashes, leaks,
// or trips ASan or UBSan, is a finding. Built and run by scripts/fuzz.sh.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "loader_properties.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  if (const std::optional<std::string> broken = quadsim::fuzz::broken_loader_property(input)) {
    std::fprintf(stderr, "fuzz_scenario_yaml: %s\n", broken->c_str());
    std::abort();
  }
  return 0;
}
