// app: the local runner of a suite — its pending runs, J at a time, each under mpirun, then analysed.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "commands.hpp"
#include "gravel/cli/mpirun.hpp"
#include "gravel/core/error.hpp"
#include "gravel/core/strings.hpp"
#include "gravel/io/atomic_file.hpp"
#include "suite.hpp"

namespace gravel::app {
namespace {

namespace fs = std::filesystem;

volatile std::sig_atomic_t stop_requested = 0;

extern "C" void request_stop(int) {
  stop_requested = 1;
}

/// SIGTERM, SIGINT and SIGHUP stop the suite: no new runs; the running ones are asked to stop (they write a
/// checkpoint) and waited for. No SA_RESTART, so a wait returns at once.
void catch_stop_signals() {
  struct sigaction action {};
  action.sa_handler = request_stop;
  sigemptyset(&action.sa_mask);
  for (const int s : {SIGTERM, SIGINT, SIGHUP}) ::sigaction(s, &action, nullptr);
}

/// Each run's OpenMP threads, so that J runs of R ranks share the cores instead of each taking them all
/// (4 threads on 2 cores made every step 2x slower): OMP_NUM_THREADS if the user set it, else
/// cores / (J R), at least 1. Set in this process's environment, which mpirun passes to its local ranks.
std::string share_threads(std::int64_t jobs, std::int64_t ranks) {
  if (const char* set = std::getenv("OMP_NUM_THREADS"); set && *set)
    return std::string(set) + " (OMP_NUM_THREADS)";
  const long long cores = std::max(1u, std::thread::hardware_concurrency());
  const long long threads = std::max(1LL, cores / std::max<long long>(1, jobs * ranks));
  ::setenv("OMP_NUM_THREADS", std::to_string(threads).c_str(), 1);
  return std::to_string(threads) + " (" + std::to_string(cores) + " cores; set OMP_NUM_THREADS to choose)";
}

struct Job {
  const SuiteRun* run = nullptr;
  bool analysing = false;
  int pid = 0;
};

class Runner {
 public:
  Runner(const Suite& suite, std::int64_t jobs)
      : suite_(suite), jobs_(jobs), mpirun_(cli::mpirun_words(suite.ranks)), self_(cli::own_executable()) {}

  int run() {
    std::vector<const SuiteRun*> queue;
    std::size_t done = 0;
    for (const SuiteRun& r : suite_.runs) {
      const RunState state = run_state(r);
      if (state == RunState::done) ++done;
      if (state == RunState::running)
        std::printf("%s: running in another gravel suite (its suite.pid is alive): skipped\n",
                    r.name.c_str());
      if (state != RunState::done && state != RunState::running) queue.push_back(&r);
    }
    const std::string threads = share_threads(jobs_, suite_.ranks);
    std::printf(
        "suite %s: %zu runs, %zu done, %zu to run, %lld at a time on %lld rank(s) each, threads per rank "
        "%s\n",
        suite_.file.c_str(), suite_.runs.size(), done, queue.size(), static_cast<long long>(jobs_),
        static_cast<long long>(suite_.ranks), threads.c_str());
    std::fflush(stdout);
    catch_stop_signals();
    std::size_t next = 0;
    bool forwarded = false;
    while ((next < queue.size() && !stop_requested) || !active_.empty()) {
      while (!stop_requested && next < queue.size() && active_.size() < static_cast<std::size_t>(jobs_))
        start_run(*queue[next++]);
      if (active_.empty()) break;
      std::fflush(stdout);
      int status = 0;
      const pid_t pid = ::waitpid(-1, &status, 0);
      if (pid < 0) {
        if (errno != EINTR) break;
        if (stop_requested && !forwarded) {
          for (const Job& j : active_)  // an analysis takes seconds: it finishes, its run is then done
            if (!j.analysing) ::kill(j.pid, SIGTERM);
          forwarded = true;
        }
        continue;
      }
      for (std::size_t k = 0; k < active_.size(); ++k)
        if (active_[k].pid == pid) {
          const Job job = active_[k];
          active_.erase(active_.begin() + static_cast<std::ptrdiff_t>(k));
          finished(job, exit_status(status));
          break;
        }
      std::fflush(stdout);
    }
    if (stop_requested) {
      std::fprintf(stderr, "error: gravel suite %s was stopped by a signal; run it again to continue.\n",
                   suite_.file.c_str());
      return kExitStoppedBySignal;
    }
    if (!failed_.empty()) {
      std::fprintf(stderr, "error: %zu of %zu runs of %s failed: %s (see run.out in their folders).\n",
                   failed_.size(), suite_.runs.size(), suite_.file.c_str(), join(failed_, ", ").c_str());
      return 1;
    }
    std::printf("suite %s: all %zu runs done\n", suite_.file.c_str(), suite_.runs.size());
    return 0;
  }

 private:
  void start_run(const SuiteRun& r) {
    const fs::path dir(r.folder);
    fs::remove(dir / "failed");
    io::write_text_atomically((dir / "suite.pid").string(), std::to_string(::getpid()) + "\n");
    std::vector<std::string> words = mpirun_;
    words.insert(words.end(), {"run", (dir / "config.toml").string()});
    std::string how = "fresh";
    if (has_checkpoint(r.folder)) {
      words.insert(words.end(), {"--restart", "latest"});
      how = "continued from its latest checkpoint";
    } else if (has_output(r.folder)) {
      words.emplace_back("--overwrite");
      how = "again from the start (output but no checkpoint)";
    }
    const std::string log = (dir / "run.out").string();
    {
      std::ofstream out(log, std::ios::app);
      out << "== gravel suite: " << join(words, " ") << "\n";
    }
    active_.push_back({&r, false, spawn(words, log, true)});
    std::printf("start %s: %s\n", r.name.c_str(), how.c_str());
  }

  void finished(const Job& job, int status) {
    const SuiteRun& r = *job.run;
    const fs::path dir(r.folder);
    if (!job.analysing && status == 0) {
      const std::string snapshot = newest_snapshot(r.folder);
      if (snapshot.empty())
        return fail(r, "it wrote no snapshot to analyse (set output.final_snapshot = true)");
      const std::vector<std::string> words{self_, "analyse", snapshot, "--json"};
      active_.push_back(
          {&r, true, spawn(words, io::temporary_path((dir / "analysis.json").string()), false)});
      return;
    }
    if (job.analysing) {
      const std::string temp = io::temporary_path((dir / "analysis.json").string());
      if (status != 0 && stop_requested) {  // a Ctrl-C reached it too: the next suite analyses again
        fs::remove(temp);
        fs::remove(dir / "suite.pid");
        std::printf("stop  %s: finished, its analysis interrupted; the next gravel suite analyses it\n",
                    r.name.c_str());
        return;
      }
      if (status != 0) {
        fs::remove(temp);
        return fail(r, "gravel analyse " + newest_snapshot(r.folder) + " failed (exit status " +
                           std::to_string(status) + ")");
      }
      fs::rename(temp, dir / "analysis.json");
      io::write_text_atomically((dir / "done").string(), newest_snapshot(r.folder) + "\n");
      fs::remove(dir / "suite.pid");
      std::printf("done  %s\n", r.name.c_str());
      return;
    }
    fs::remove(dir / "suite.pid");
    if (stop_requested || status == kExitStoppedBySignal) {
      std::printf("stop  %s: interrupted (exit status %d); the next gravel suite continues it\n",
                  r.name.c_str(), status);
      return;
    }
    fail(r, "gravel run exited with status " + std::to_string(status));
  }

  void fail(const SuiteRun& r, const std::string& why) {
    const fs::path dir(r.folder);
    io::write_text_atomically((dir / "failed").string(), why + "\n");
    fs::remove(dir / "suite.pid");
    std::fprintf(stderr, "failed %s: %s, see %s\n", r.name.c_str(), why.c_str(), (dir / "run.out").c_str());
    failed_.push_back(r.name);
  }

  const Suite& suite_;
  std::int64_t jobs_;
  std::vector<std::string> mpirun_;
  std::string self_;
  std::vector<Job> active_;
  std::vector<std::string> failed_;
};

}  // namespace

int run_suite(const Suite& suite, std::int64_t jobs) {
  return Runner(suite, jobs).run();
}

}  // namespace gravel::app
