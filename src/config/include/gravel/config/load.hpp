// config: TOML -> Config. Every error is one sentence "file:line: key ..." thrown as ConfigError.
#pragma once

#include <string>
#include <vector>

#include "gravel/config/config.hpp"

namespace gravel::config {

/// A value set on top of a config file: "section.key=value" as --set takes it, and what errors about that
/// value name in place of a file:line ("--set <assignment>" for --set; a suite names its file, line and
/// axis).
struct Override {
  std::string assignment;
  std::string origin;
};

/// The overrides of --set arguments, each named "--set <assignment>".
[[nodiscard]] std::vector<Override> command_line_overrides(const std::vector<std::string>& assignments);

/// "a.b . c" -> {"a", "b", "c"} (each part trimmed): the key path an override sets; empty if a part is empty.
[[nodiscard]] std::vector<std::string> split_key(const std::string& path);

/// Reads `path` and validates it. `overrides` are "section.key=value" strings (from --set) applied on
/// top of the file before validation; a value is read as TOML if it parses, as a string otherwise.
[[nodiscard]] Config load_file(const std::string& path, const std::vector<std::string>& overrides = {});

/// Same from text already read (every MPI rank parses the text rank 0 read, so all agree).
[[nodiscard]] Config parse(const std::string& text, const std::string& file_name,
                           const std::vector<std::string>& overrides = {});

/// The [handoff] section alone (`gravel handoff`): other sections may be present and are not read (their
/// names are still checked, so a misspelt [handof] is an error). Its keys are appended to `resolved`.
[[nodiscard]] Handoff parse_handoff(const std::string& text, const std::string& file_name,
                                    const std::vector<std::string>& overrides = {},
                                    std::vector<ResolvedKey>* resolved = nullptr);

/// Same with overrides that name their own origin (`gravel suite`: the suite file's axis).
[[nodiscard]] Config parse(const std::string& text, const std::string& file_name,
                           const std::vector<Override>& overrides);

/// The TOML text of `text` with `overrides` applied, for writing a config that parse() reads as it would
/// read `text` with them (not validated here; comments and the order of the keys are not kept).
[[nodiscard]] std::string with_overrides(const std::string& text, const std::string& file_name,
                                         const std::vector<Override>& overrides);

/// Reads a whole file into a string; IoError naming the file if it cannot.
[[nodiscard]] std::string read_text_file(const std::string& path);

/// The resolved configuration as TOML (every key, defaults filled in, values in SI).
[[nodiscard]] std::string to_toml(const Config& config);

/// docs/config.md: every section and key of the key tables (keys.hpp) as Markdown.
[[nodiscard]] std::string reference_markdown();

}  // namespace gravel::config
