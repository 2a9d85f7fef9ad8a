#pragma once
// ChildProcess: a process started by a host tool (a controller, QEMU) with its stdout
// collected by a thread; terminated on destruction if still running. Host only.
#include <lieact/host/stream/session.hpp>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

extern char** environ;

namespace lieact::host {

/// Throws std::runtime_error when the process cannot be started.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& args, const std::vector<std::string>& extra_env) {
    int p[2];
    if (::pipe2(p, O_CLOEXEC) != 0) throw std::runtime_error("pipe");
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, p[1], 1);
    std::vector<char*> av;
    for (const auto& s : args) av.push_back(const_cast<char*>(s.c_str()));
    av.push_back(nullptr);
    std::vector<std::string> env_store;
    for (char** e = environ; *e != nullptr; ++e) env_store.emplace_back(*e);
    for (const auto& e : extra_env) env_store.push_back(e);
    std::vector<char*> ev;
    for (auto& s : env_store) ev.push_back(s.data());
    ev.push_back(nullptr);
    if (posix_spawn(&pid_, av[0], &fa, nullptr, av.data(), ev.data()) != 0) throw std::runtime_error("cannot start " + args[0]);
    posix_spawn_file_actions_destroy(&fa);
    ::close(p[1]);
    fd_ = p[0];
    reader_ = std::thread([this] {
      char buf[4096];
      for (;;) {
        const ssize_t n = ::read(fd_, buf, sizeof buf);
        if (n <= 0) break;
        std::lock_guard<std::mutex> g(m_);
        out_.append(buf, static_cast<std::size_t>(n));
      }
    });
  }
  ~ChildProcess() {
    if (pid_ > 0 && !exited_) {
      ::kill(pid_, SIGTERM);
      wait(5'000'000'000);
    }
    if (reader_.joinable()) reader_.join();
    if (fd_ >= 0) ::close(fd_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  int wait(TimeNs timeout) {
    const TimeNs end = stream::host_now() + timeout;
    while (!exited()) {
      if (stream::host_now() > end) return -1;
      ::usleep(20000);
    }
    if (reader_.joinable()) reader_.join();
    return code_;
  }
  bool exited() {
    if (!exited_) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
    }
    return exited_;
  }
  std::string output() {
    std::lock_guard<std::mutex> g(m_);
    return out_;
  }

 private:
  pid_t pid_ = -1;
  int fd_ = -1;
  bool exited_ = false;
  int code_ = -1;
  std::thread reader_;
  std::mutex m_;
  std::string out_;
};

}  // namespace lieact::host
