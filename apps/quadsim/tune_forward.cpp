// `quadsim tune` in quadsim: the command runs in quadsim-tune, the executable
// beside quadsim that links pagmo2. Loading pagmo2's shared library (with TBB
// and Boost.Serialization) costs every process ~21 M instructions and ~4,000
// page faults before main — its static initialisers copy ~14 MB of benchmark
// tables — and ~37 MiB of RSS (docs/tuning.md); no other command needs it.
#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include "commands.hpp"

namespace quadsim::cli {

int run_tune(const TuneArguments& args) {
  std::error_code error;
  const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", error);
  // Beside quadsim in the build tree; installed, in libexec (apps/CMakeLists.txt).
  std::filesystem::path tune = self.parent_path() / "quadsim-tune";
  if (!std::filesystem::exists(tune, error)) {
    tune = (self.parent_path() / QUADSIM_TUNE_FROM_BIN / "quadsim-tune").lexically_normal();
  }
  std::vector<std::string> words = {tune.string(), "tune"};
  if (!args.output.empty()) words.insert(words.end(), {"-o", args.output});
  if (args.jobs > 0) words.insert(words.end(), {"-j", fmt::format("{}", args.jobs)});
  if (args.lanes > 0) words.insert(words.end(), {"--lanes", fmt::format("{}", args.lanes)});
  if (args.resume) words.emplace_back("--resume");
  if (args.quiet) words.emplace_back("-q");
  words.insert(words.end(), {"--", args.tune_file});
  std::vector<char*> argv;
  for (std::string& word : words) argv.push_back(word.data());
  argv.push_back(nullptr);
  std::fflush(stdout);
  std::fflush(stderr);
  ::execv(argv.front(), argv.data());
  print_error(fmt::format("cannot start {}, which runs `quadsim tune`: {}", tune.string(),
                          std::strerror(errno)));
  return kIoError;
}

}  // namespace quadsim::cli
