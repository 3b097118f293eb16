#include "gravel/cli/mpirun.hpp"

#include <unistd.h>

#include <climits>

#include "gravel/core/error.hpp"

#ifndef GRAVEL_MPIEXEC
#error "GRAVEL_MPIEXEC (the mpirun CMake found) is set by CMakeLists.txt"
#endif

extern char** environ;

namespace gravel::cli {

std::string own_executable() {
  char self[PATH_MAX];
  const ssize_t length = readlink("/proc/self/exe", self, sizeof self - 1);
  if (length <= 0)
    throw IoError("gravel: cannot find its own executable (/proc/self/exe) to start it again.");
  self[length] = '\0';
  return self;
}

void forget_mpi_environment() {
  std::vector<std::string> inherited;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry(*e);
    for (const char* prefix : {"OMPI_", "PMIX_", "OPAL_", "PRTE_", "ORTE_"})
      if (entry.rfind(prefix, 0) == 0) inherited.push_back(entry.substr(0, entry.find('=')));
  }
  for (const std::string& name : inherited) unsetenv(name.c_str());
}

std::vector<std::string> mpirun_words(std::int64_t ranks) {
  const std::string self = own_executable();
  forget_mpi_environment();
  std::vector<std::string> words{GRAVEL_MPIEXEC, "-np", std::to_string(ranks), "--oversubscribe"};
  if (geteuid() == 0) words.emplace_back("--allow-run-as-root");
  words.push_back(self);
  return words;
}

}  // namespace gravel::cli
