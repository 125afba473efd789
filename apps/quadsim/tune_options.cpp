// The options of `quadsim tune` (SPEC §14), the same in quadsim, which hands
// the command to quadsim-tune, and in quadsim-tune, which runs it.
#include <memory>

#include "commands.hpp"

namespace quadsim::cli {

Command add_tune_options(CLI::App& tune) {
  auto args = std::make_shared<TuneArguments>();
  tune.add_option("tune", args->tune_file, "Tuning YAML file")->required();
  add_batch_options(tune, "Tuning folder (default: results/tune-<tuning file name>)",
                    args->output, args->jobs, args->lanes);
  tune.add_flag("--resume", args->resume,
                "Continue an interrupted tune in the folder: its completed generations are "
                "replayed, not run again");
  tune.add_flag("-q,--quiet", args->quiet, "No progress lines and no summary line on success");
  return {&tune, [args] { return run_tune(*args); }};
}

}  // namespace quadsim::cli
