// app: starting and waiting for the processes of a suite (the runs under mpirun, their analysis, plots).
#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "gravel/core/error.hpp"
#include "suite.hpp"

namespace gravel::app {

int spawn(const std::vector<std::string>& words, const std::string& output, bool append) {
  std::vector<char*> argv;
  for (const std::string& w : words) argv.push_back(const_cast<char*>(w.c_str()));
  argv.push_back(nullptr);
  const int fd = ::open(output.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0644);
  if (fd < 0) throw IoError(output + ": cannot write to it (" + std::strerror(errno) + ").");
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fd);
    throw IoError("cannot start " + words.front() + " (fork: " + std::strerror(errno) + ").");
  }
  if (pid == 0) {
    // The child: only async-signal-safe calls until exec.
    ::dup2(fd, STDOUT_FILENO);
    ::dup2(fd, STDERR_FILENO);
    const int null = ::open("/dev/null", O_RDONLY);
    if (null >= 0) ::dup2(null, STDIN_FILENO);
    ::execvp(argv[0], argv.data());
    const char message[] = "gravel suite: exec failed\n";
    [[maybe_unused]] const auto n = ::write(STDERR_FILENO, message, sizeof message - 1);
    ::_exit(127);
  }
  ::close(fd);
  return pid;
}

int exit_status(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 1;
}

int wait_for(int pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return 1;
  return exit_status(status);
}

}  // namespace gravel::app
