// libFuzzer target for the scenario loader (issue 6): every input must keep the
// properties of loader_properties.hpp, and those of yaml_subset_properties.hpp
// (the loader's own YAML parser reads a text as yaml-cpp does, issue 11); one
// that breaks them, or crashes, leaks, or trips ASan or UBSan, is a finding.
// Built and run by scripts/fuzz.sh.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <string_view>

#include "loader_properties.hpp"
#include "yaml_subset_properties.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  for (const auto& broken_property :
       {quadsim::fuzz::broken_loader_property, quadsim::fuzz::broken_subset_property}) {
    if (const std::optional<std::string> broken = broken_property(input)) {
      std::fprintf(stderr, "fuzz_scenario_yaml: %s\n", broken->c_str());
      std::abort();
    }
  }
  return 0;
}
