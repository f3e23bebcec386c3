#pragma once
// End-to-end test support: the real programs run as separate processes (fork/exec) with their
// output in a log file; limits, blocked signals and a launcher (mpiexec) set up in the child.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include "test_files.hpp"

namespace sphero::test {

using Args = std::vector<std::string>;

struct Proc {
  pid_t pid = -1;
  std::string log;  // stdout and stderr of the program
};

struct Outcome {
  int code = -1;  // exit status; 128 + signal when killed
  std::string out;
};

// How the child is set up before it executes the program.
struct Child {
  long long file_size_limit = -1;     // RLIMIT_FSIZE in bytes (ulimit -f); -1: none
  bool stop_signals_blocked = false;  // SIGTERM, SIGUSR1, SIGINT blocked (stay pending)
  std::string launcher;               // e.g. mpiexec, with launcher_args before the program
  Args launcher_args;
};

// Starts `program` with `args` in directory `cwd`, stdout and stderr into `log`, in a process
// group of its own (so that a test can signal or kill a whole MPI job: kill_group).
inline Proc start_program(const std::string& program, const Args& args, const std::string& cwd,
                          const std::string& log, const Child& child = {}) {
  std::vector<std::string> all;
  if (!child.launcher.empty()) {
    all.push_back(child.launcher);
    all.insert(all.end(), child.launcher_args.begin(), child.launcher_args.end());
  }
  all.push_back(program);
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(&a[0]);
  argv.push_back(nullptr);
  Proc p;
  p.log = log;
  // Blocked before the fork, so that a signal sent right after it stays pending in the child
  // (which inherits the mask through exec) whatever the timing.
  sigset_t stop_set, old_set;
  sigemptyset(&stop_set);
  for (const int sig : {SIGTERM, SIGUSR1, SIGINT}) sigaddset(&stop_set, sig);
  if (child.stop_signals_blocked) sigprocmask(SIG_BLOCK, &stop_set, &old_set);
  p.pid = ::fork();
  if (p.pid != 0 && child.stop_signals_blocked) sigprocmask(SIG_SETMASK, &old_set, nullptr);
  if (p.pid == 0) {
    ::setpgid(0, 0);
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0 || ::chdir(cwd.c_str()) != 0) ::_exit(126);
    // Open MPI singletons started at the same moment race for one session directory
    // (mkdir: File exists); each process gets its own.
    const std::string session = log + ".ompi";
    ::mkdir(session.c_str(), 0700);
    ::setenv("OMPI_MCA_orte_tmpdir_base", session.c_str(), 1);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::close(fd);
    if (child.file_size_limit >= 0) {
      const rlim_t lim = rlim_t(child.file_size_limit);
      const struct rlimit rl { lim, lim };
      if (::setrlimit(RLIMIT_FSIZE, &rl) != 0) ::_exit(125);
    }
    ::execvp(argv[0], argv.data());
    ::_exit(127);
  }
  EXPECT_GT(p.pid, 0) << "fork failed";
  return p;
}

// Waits for the process (killing it after `timeout_s`) and returns its exit status and output.
inline Outcome finish(Proc& p, double timeout_s = 120) {
  Outcome o;
  if (p.pid <= 0) return o;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  int status = 0;
  while (true) {
    const pid_t r = ::waitpid(p.pid, &status, WNOHANG);
    if (r == p.pid) break;
    if (r < 0) {
      ADD_FAILURE() << "waitpid failed: " << std::strerror(errno);
      return o;
    }
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(-p.pid, SIGKILL);
      ::waitpid(p.pid, &status, 0);
      ADD_FAILURE() << "the program did not finish within " << timeout_s << " s:\n" << slurp(p.log);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  p.pid = -1;
  o.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  o.out = slurp(p.log);
  return o;
}

// Sends `sig` to every process of the group `p` leads (mpiexec and its ranks).
inline void kill_group(const Proc& p, int sig) {
  if (p.pid > 0) ::kill(-p.pid, sig);
}

}  // namespace sphero::test
