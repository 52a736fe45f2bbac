#pragma once
// Starts a real mhg-server (or any command) as a child process, reads its "listening on"
// line, and stops it with SIGTERM when the test ends.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <memory>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

namespace mhg::test {

struct ProcessResult {
  int exitCode = -1;
  std::string out, err;
};

class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv) {
    int out[2], err[2];
    if (pipe(out) != 0 || pipe(err) != 0) throw std::runtime_error("pipe failed");
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(out[1], 1);
      dup2(err[1], 2);
      close(out[0]);
      close(err[0]);
      std::vector<char*> args;
      for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
      args.push_back(nullptr);
      execv(args[0], args.data());
      _exit(127);
    }
    close(out[1]);
    close(err[1]);
    out_ = out[0];
    err_ = err[0];
    fcntl(out_, F_SETFL, O_NONBLOCK);
    fcntl(err_, F_SETFL, O_NONBLOCK);
  }
  ~ChildProcess() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    close(out_);
    close(err_);
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Reads stdout until a line starting with `prefix` arrives; returns the rest of that line.
  std::string waitForLine(const std::string& prefix, double seconds) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    while (std::chrono::steady_clock::now() < end) {
      for (size_t nl; (nl = outBuf_.find('\n', scanned_)) != std::string::npos; scanned_ = nl + 1) {
        const std::string line = outBuf_.substr(scanned_, nl - scanned_);
        if (line.rfind(prefix, 0) == 0) {
          scanned_ = nl + 1;
          return line.substr(prefix.size());
        }
      }
      if (!pump(100)) break;  // child exited
    }
    throw std::runtime_error("no '" + prefix + "' line; stderr: " + errBuf_);
  }

  // Sends `sig` and waits for the exit; returns the exit code (128+signal if killed).
  ProcessResult stop(int sig = SIGTERM, double seconds = 10.0) {
    if (pid_ > 0) kill(pid_, sig);
    return wait(seconds);
  }
  ProcessResult wait(double seconds) {
    ProcessResult r;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    int status = 0;
    while (pid_ > 0) {
      const pid_t done = waitpid(pid_, &status, WNOHANG);
      if (done == pid_) {
        pid_ = -1;
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        pid_ = -1;
        r.exitCode = -2;  // did not exit in time
        drain();
        r.out = outBuf_;
        r.err = errBuf_;
        return r;
      }
      pump(20);
    }
    drain();
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    r.out = outBuf_;
    r.err = errBuf_;
    return r;
  }
  pid_t pid() const { return pid_; }
  const std::string& stderrText() {
    pump(0);
    return errBuf_;
  }

 private:
  // Reads what is available; false when both pipes are closed.
  bool pump(int timeoutMs) {
    pollfd fds[2] = {{out_, POLLIN, 0}, {err_, POLLIN, 0}};
    poll(fds, 2, timeoutMs);
    bool open = false;
    open |= readInto(out_, outBuf_);
    open |= readInto(err_, errBuf_);
    return open;
  }
  void drain() {
    for (int i = 0; i < 50 && pump(10);) ++i;
  }
  static bool readInto(int fd, std::string& buf) {
    char tmp[4096];
    for (;;) {
      const ssize_t n = read(fd, tmp, sizeof tmp);
      if (n > 0) buf.append(tmp, n);
      else if (n == 0) return false;
      else return errno == EAGAIN || errno == EWOULDBLOCK;
    }
  }

  pid_t pid_ = -1;
  int out_ = -1, err_ = -1;
  std::string outBuf_, errBuf_;
  size_t scanned_ = 0;
};

// Runs a command to completion.
inline ProcessResult run(const std::vector<std::string>& argv, double seconds = 60.0) {
  ChildProcess p(argv);
  return p.wait(seconds);
}

#ifdef MHG_SERVER_BIN
// A running mhg-server on an ephemeral loopback port.
class ServerProcess {
 public:
  explicit ServerProcess(std::vector<std::string> args, double startSeconds = 240.0) {
    args.insert(args.begin(), MHG_SERVER_BIN);
    args.push_back("--listen");
    args.push_back("127.0.0.1:0");
    process_ = std::make_unique<ChildProcess>(args);
    address_ = process_->waitForLine("listening on ", startSeconds);
  }
  const std::string& address() const { return address_; }
  ChildProcess& process() { return *process_; }
  ProcessResult stop(int sig = SIGTERM) { return process_->stop(sig); }

 private:
  std::unique_ptr<ChildProcess> process_;
  std::string address_;
};
#endif

}  // namespace mhg::test
