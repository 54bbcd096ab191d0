#include "app/child_process.hpp"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <stdexcept>

namespace tt::app {

Child run_self(const std::vector<std::string>& args) {
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  int fd[2];
  if (pipe(fd) != 0) throw std::runtime_error("run_self: pipe() failed");
  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(exe.c_str()));
  for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("run_self: fork() failed");
  if (pid == 0) {
    dup2(fd[1], STDOUT_FILENO);
    close(fd[0]);
    close(fd[1]);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  close(fd[1]);
  Child c;
  char buf[65536];
  for (ssize_t n; (n = read(fd[0], buf, sizeof buf)) > 0;) c.out.append(buf, static_cast<size_t>(n));
  close(fd[0]);
  rusage ru{};
  int st = 0;
  wait4(pid, &st, 0, &ru);
  c.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.status = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  c.peak_mb = static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
  const auto secs = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  c.cpu_s = secs(ru.ru_utime) + secs(ru.ru_stime);
  return c;
}

}  // namespace tt::app
