#include <cstdio>
#include <filesystem>
#include <variant>

#include "commands.hpp"
#include "gravel/cli/load_config.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/parallel/agree.hpp"
#include "gravel/sim/scene.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp = R"(usage: gravel check CONFIG [--set section.key=value ...]
       gravel check --reference

Validates CONFIG without running it: prints the fully resolved configuration (every key, defaults
filled in, values in SI) and the modules the run would construct. Exit status 1 with one sentence on
stderr if anything is wrong, so it can guard a batch submission.

--reference prints the reference of every section and key (type, unit, default, allowed values, one
line of help) as Markdown, from the key tables of src/config/include/gravel/config/keys.hpp.
docs/config.md is its output: after changing a key, run  build/gravel check --reference > docs/config.md
)";

/// Input files named by the config must exist now, not hours into a queued job.
void check_input_files(const config::Config& c) {
  std::string path;
  if (const auto* f = std::get_if<config::SnapshotFile>(&c.initial)) path = f->path;
  if (const auto* f = std::get_if<config::SsFile>(&c.initial)) path = f->path;
  if (!path.empty() && !std::filesystem::is_regular_file(path))
    throw IoError(c.file + ": initial.file \"" + path + "\" does not exist or is not a regular file.");
}

}  // namespace

int check_command(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root()) std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.flag("--reference")) {
    if (!args.positional().empty())
      throw UsageError("gravel check --reference takes no CONFIG (see gravel check --help).");
    if (comm.is_root()) std::fputs(config::reference_markdown().c_str(), stdout);
    return 0;
  }
  const auto overrides = args.options("--set");
  const auto files = args.positional();
  if (files.size() != 1)
    throw UsageError("gravel check needs exactly one CONFIG file (see gravel check --help).");
  const config::Config c = cli::load_config(files[0], overrides, comm);
  parallel::agree(comm, [&] { check_input_files(c); });
  if (comm.is_root()) {
    std::fputs(config::to_toml(c).c_str(), stdout);
    std::puts("\n# Modules this run constructs:");
    for (const auto& line : sim::describe_modules(c)) std::printf("#   %s\n", line.c_str());
  }
  return 0;
}

}  // namespace gravel::app
