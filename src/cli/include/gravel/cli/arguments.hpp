// cli: a small command-line reader, shared by the subcommands of app/ and bench/. Knows no command.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace gravel::cli {

/// The words after the subcommand. Options are "--name value" or "--name=value"; everything else is
/// positional. Unknown options are a UsageError naming them and the subcommand.
class Arguments {
 public:
  Arguments(std::string command, std::vector<std::string> words);

  /// Consumes a flag ("--overwrite"); true if present.
  bool flag(const std::string& name);
  /// Consumes one option value (last one wins), or nullopt.
  std::optional<std::string> option(const std::string& name);
  /// Consumes every value of a repeatable option ("--set a=1 --set b=2").
  std::vector<std::string> options(const std::string& name);
  /// Consumes the first word if it is not an option (a sub-subcommand, as in "bench gravity"); else "".
  std::string positional_first();
  /// After the named ones are consumed: the positional words; throws for any option left over.
  std::vector<std::string> positional();

  [[nodiscard]] bool wants_help() const;
  [[nodiscard]] const std::string& command() const { return command_; }

 private:
  std::string command_;
  std::vector<std::string> words_;
  std::vector<bool> used_;
};

}  // namespace gravel::cli
