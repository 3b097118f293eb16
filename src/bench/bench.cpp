#include "bench.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <string>
#include <vector>

#include "gravel/cli/mpirun.hpp"
#include "gravel/core/error.hpp"
#include "kernel_bench.hpp"

namespace gravel::bench {

std::int64_t BenchOptions::integer(const std::string& name, std::int64_t fallback) {
  const auto text = args_.option(name);
  if (!text) return fallback;
  try {
    std::size_t used = 0;
    const double value = std::stod(*text, &used);  // accepts 1e6
    if (used == text->size() && value == static_cast<double>(static_cast<std::int64_t>(value)))
      return static_cast<std::int64_t>(value);
  } catch (const std::exception&) {
  }
  throw UsageError("gravel " + args_.command() + ": " + name + " needs a whole number, got \"" + *text +
                   "\".");
}

double BenchOptions::number(const std::string& name, double fallback) {
  const auto text = args_.option(name);
  if (!text) return fallback;
  try {
    std::size_t used = 0;
    const double value = std::stod(*text, &used);
    if (used == text->size()) return value;
  } catch (const std::exception&) {
  }
  throw UsageError("gravel " + args_.command() + ": " + name + " needs a number, got \"" + *text + "\".");
}

std::string fill_in(std::string text,
                    std::initializer_list<std::pair<std::string_view, std::string>> values) {
  for (const auto& [name, value] : values) {
    const std::string token = "{" + std::string(name) + "}";
    for (auto at = text.find(token); at != std::string::npos; at = text.find(token, at + value.size()))
      text.replace(at, token.size(), value);
  }
  return text;
}

void BenchOptions::finish() {
  const auto rest = args_.positional();
  if (!rest.empty()) throw UsageError("gravel " + args_.command() + ": unexpected \"" + rest.front() + "\".");
}

std::string relaunch_under_mpirun(std::int64_t ranks) {
  std::string command;
  for (const std::string& word : cli::mpirun_words(ranks))
    command += (command.empty() ? "\"" : " \"") + word + "\"";
  return command;
}

std::vector<std::string> comma_list(const std::string& command, const std::string& option,
                                    const std::string& text) {
  std::vector<std::string> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::string item =
        text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    if (item.empty())
      throw UsageError(command + ": " + option + " needs a comma-separated list, got \"" + text + "\".");
    items.push_back(item);
    if (comma == std::string::npos) return items;
    start = comma + 1;
  }
}

std::vector<std::int64_t> whole_numbers(const std::string& command, const std::string& option,
                                        const std::string& text) {
  std::vector<std::int64_t> numbers;
  for (const std::string& item : comma_list(command, option, text)) {
    std::size_t used = 0;
    double value = 0.0;
    try {
      value = std::stod(item, &used);  // accepts 1e5
    } catch (const std::exception&) {
    }
    if (used != item.size() || !(value >= 1.0) || value != std::floor(value) || value > 1e12)
      throw UsageError(command + ": " + option + " needs whole numbers >= 1, got \"" + item + "\".");
    numbers.push_back(static_cast<std::int64_t>(value));
  }
  return numbers;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t m = values.size() / 2;
  return values.size() % 2 ? values[m] : 0.5 * (values[m - 1] + values[m]);
}

int bench_command(Arguments& args, const parallel::Communicator& comm) {
  const auto what = args.positional_first();
  if (what == "gravity") return bench_gravity(args, comm);
  if (what == "kernels") return bench_kernels(args, comm);
  if (what == "contacts") return bench_contacts(args, comm);
  if (what == "collisions") return bench_collisions(args, comm);
  if (what == "reaccumulation") return bench_reaccumulation(args, comm);
  if (args.wants_help() || what.empty()) {
    if (comm.is_root())
      std::puts(
          "usage: gravel bench gravity|kernels|contacts|collisions|reaccumulation [options] [--json]   "
          "(gravel bench "
          "gravity --help "
          "for the options)");
    return what.empty() && !args.wants_help() ? 2 : 0;
  }
  throw UsageError("gravel bench: unknown benchmark \"" + what +
                   "\" (available: gravity, kernels, contacts, collisions, reaccumulation).");
}

int bench_kernels(Arguments& args, const parallel::Communicator& comm) {
  if (args.wants_help()) {
    if (comm.is_root())
      std::puts(
          "usage: gravel bench kernels [--json]\n\nThe tree kernels alone, one core, data in cache: "
          "interactions per second for "
          "each instruction set this CPU has, a double-precision P2P for comparison, and the float kernels' "
          "largest relative error against double on the same inputs.");
    return 0;
  }
  const bool json = args.flag("--json");
  BenchOptions(args).finish();
  const auto b = benchmark_kernels();
  if (!comm.is_root()) return 0;
  BenchReport r;
  r.add("isa_used", b.best_isa);
  for (const auto& k : b.rates) {
    std::string key = k.kernel + " " + k.isa;
    for (char& c : key)
      if (c == ' ' || c == '(' || c == ')' || c == '-') c = '_';
    r.add(key, k.interactions_per_second);
  }
  r.add("p2p_float_vs_double_max_rel", b.p2p_float_vs_double)
      .add("m2p_float_vs_double_max_rel", b.m2p_float_vs_double);
  r.print(json);
  return 0;
}

}  // namespace gravel::bench
