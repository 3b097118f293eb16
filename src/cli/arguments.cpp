#include "gravel/cli/arguments.hpp"

#include "gravel/core/error.hpp"

namespace gravel::cli {

Arguments::Arguments(std::string command, std::vector<std::string> words)
    : command_(std::move(command)), words_(std::move(words)), used_(words_.size(), false) {}

bool Arguments::wants_help() const {
  for (const auto& w : words_)
    if (w == "--help" || w == "-h") return true;
  return false;
}

bool Arguments::flag(const std::string& name) {
  bool found = false;
  for (std::size_t i = 0; i < words_.size(); ++i) {
    if (!used_[i] && words_[i] == name) used_[i] = found = true;
  }
  return found;
}

std::vector<std::string> Arguments::options(const std::string& name) {
  std::vector<std::string> values;
  for (std::size_t i = 0; i < words_.size(); ++i) {
    if (used_[i]) continue;
    if (words_[i] == name) {
      if (i + 1 >= words_.size())
        throw UsageError("gravel " + command_ + ": " + name + " needs a value (see gravel " + command_ +
                         " --help).");
      used_[i] = used_[i + 1] = true;
      values.push_back(words_[i + 1]);
      ++i;
    } else if (words_[i].rfind(name + "=", 0) == 0) {
      used_[i] = true;
      values.push_back(words_[i].substr(name.size() + 1));
    }
  }
  return values;
}

std::optional<std::string> Arguments::option(const std::string& name) {
  auto values = options(name);
  if (values.empty()) return std::nullopt;
  return values.back();
}

std::string Arguments::positional_first() {
  if (words_.empty() || used_[0] || words_[0].empty() || words_[0][0] == '-') return "";
  used_[0] = true;
  return words_[0];
}

std::vector<std::string> Arguments::positional() {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < words_.size(); ++i) {
    if (used_[i]) continue;
    if (words_[i].size() > 1 && words_[i][0] == '-' &&
        !std::isdigit(static_cast<unsigned char>(words_[i][1])))
      throw UsageError("gravel " + command_ + ": unknown option " + words_[i] + " (see gravel " + command_ +
                       " --help).");
    out.push_back(words_[i]);
  }
  return out;
}

}  // namespace gravel::cli
