#include <cstdio>
#include <filesystem>
#include <variant>

#include "commands.hpp"
#include "gravel/cli/load_config.hpp"
#include "gravel/config/load.hpp"
#include "gravel/core/error.hpp"
#include "gravel/parallel/agree.hpp"
#include "gravel/sim/impact_scene.hpp"
#include "gravel/sim/scene.hpp"

namespace gravel::app {

namespace {

constexpr const char* kHelp = R"(usage: gravel check CONFIG [--set section.key=value ...]
       gravel check --reference

Validates CONFIG without running it: prints the fully resolved configuration (every key, defaults
filled in, values in SI) and the modules the run would construct. Exit status 1 with one sentence on
stderr if anything is wrong, so it can guard a batch submission. Input files must exist, and an impact
scene is aimed (its rubble piles built, unless settled ones) so that an orbit that cannot make the
bodies meet as asked is refused here, not when the job starts.

--reference prints the reference of every section and key (type, unit, default, allowed values, one
line of help) as Markdown, from the key tables of src/config/include/gravel/config/keys.hpp.
docs/config.md is its output: after changing a key, run  build/gravel check --reference > docs/config.md
)";

/// Input files named by the config must exist now, not hours into a queued job.
void check_input_files(const config::Config& c) {
  const auto require = [&](const std::string& key, const std::string& path) {
    if (!path.empty() && !std::filesystem::is_regular_file(path))
      throw IoError(c.file + ": " + key + " \"" + path + "\" does not exist or is not a regular file.");
  };
  if (const auto* f = std::get_if<config::SnapshotFile>(&c.initial)) require("initial.file", f->path);
  if (const auto* f = std::get_if<config::SsFile>(&c.initial)) require("initial.file", f->path);
  if (const auto* impact = std::get_if<config::Impact>(&c.initial)) {
    require("initial.target.file", impact->target.file);
    require("initial.impactor.file", impact->impactor.file);
  }
}

/// An impact is aimed now (a speed the bodies cannot meet at from that separation, a grazing angle): the
/// scene's line, or why it is left to the run (a settled pile is built by a settling run).
std::string aim_impact(const config::Config& c) {
  const auto* impact = std::get_if<config::Impact>(&c.initial);
  if (!impact) return {};
  using Kind = config::ImpactBody::Kind;
  if (impact->target.kind == Kind::settled || impact->impactor.kind == Kind::settled)
    return "impact: aimed when the run starts (a settled body is built by settling it)";
  return sim::build_impact_scene(*impact, config::gravitational_constant(c), c.run.seed).summary;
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
  std::string impact;
  parallel::agree(comm, [&] {
    check_input_files(c);
    if (comm.is_root()) impact = aim_impact(c);
  });
  if (comm.is_root()) {
    std::fputs(config::to_toml(c).c_str(), stdout);
    std::puts("\n# Modules this run constructs:");
    for (const auto& line : sim::describe_modules(c)) std::printf("#   %s\n", line.c_str());
    if (!impact.empty()) std::printf("#   %s\n", impact.c_str());
  }
  return 0;
}

}  // namespace gravel::app
