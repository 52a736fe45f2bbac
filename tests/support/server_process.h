#pragma once
// Starts a real mhg-server (or any command) as a child process, reads its "listening on"
// line, and stops it with SIGTERM when the test ends.
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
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

struct ChildOptions {
  std::vector<std::string> env;  // NAME=VALUE, added to (or replacing in) this process's environment
  bool stdinPipe = false;        // else stdin is inherited
};

class ChildProcess {
 public:
  explicit ChildProcess(const std::vector<std::string>& argv, const ChildOptions& options = {}) {
    int out[2], err[2], in[2] = {-1, -1};
    if (pipe(out) != 0 || pipe(err) != 0 || (options.stdinPipe && pipe(in) != 0)) throw std::runtime_error("pipe failed");
    // Built before fork: the child only execs.
    std::vector<std::string> envStrings = options.env;
    for (char** e = environ; *e; ++e) {
      const std::string var(*e);
      const std::string name = var.substr(0, var.find('='));
      bool replaced = false;
      for (const std::string& o : options.env) replaced |= o.rfind(name + "=", 0) == 0;
      if (!replaced) envStrings.push_back(var);
    }
    std::vector<char*> envp, args;
    for (std::string& v : envStrings) envp.push_back(v.data());
    envp.push_back(nullptr);
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(out[1], 1);
      dup2(err[1], 2);
      close(out[0]);
      close(err[0]);
      if (options.stdinPipe) {
        dup2(in[0], 0);
        close(in[1]);
      }
      execve(args[0], args.data(), envp.data());
      _exit(127);
    }
    close(out[1]);
    close(err[1]);
    if (options.stdinPipe) {
      close(in[0]);
      stdin_ = in[1];
      signal(SIGPIPE, SIG_IGN);  // a child that has exited fails the write instead
    }
    // Drained continuously, so a chatty child never blocks on a full pipe.
    drain_ = std::thread([this, o = out[0], e = err[0]] { drain(o, e); });
  }
  ~ChildProcess() {
    closeStdin();
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, nullptr, 0);
    }
    drain_.join();
  }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;

  // Waits until stdout has a line starting with `prefix`; returns the rest of that line.
  std::string waitForLine(const std::string& prefix, double seconds) {
    std::unique_lock<std::mutex> lock(mu_);
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    for (;;) {
      for (size_t nl; (nl = out_.find('\n', scanned_)) != std::string::npos; scanned_ = nl + 1) {
        const std::string line = out_.substr(scanned_, nl - scanned_);
        if (line.rfind(prefix, 0) == 0) {
          scanned_ = nl + 1;
          return line.substr(prefix.size());
        }
      }
      if (closed_ || cv_.wait_until(lock, end) == std::cv_status::timeout) break;
    }
    throw std::runtime_error("no '" + prefix + "' line; stderr: " + err_);
  }

  // Sends `sig` and waits for the exit.
  ProcessResult stop(int sig = SIGTERM, double seconds = 10.0) {
    if (pid_ > 0) kill(pid_, sig);
    return wait(seconds);
  }
  // Waits for the exit; the exit code is 128+signal if killed, -2 if it had to be killed.
  ProcessResult wait(double seconds) {
    ProcessResult r;
    const auto end = std::chrono::steady_clock::now() + std::chrono::milliseconds(static_cast<int>(seconds * 1000));
    int status = 0;
    while (pid_ > 0) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        break;
      }
      if (std::chrono::steady_clock::now() > end) {
        kill(pid_, SIGKILL);
        waitpid(pid_, &status, 0);
        pid_ = -1;
        r.exitCode = -2;
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait_for(lock, std::chrono::seconds(5), [this] { return closed_; });
    r.out = out_;
    r.err = err_;
    return r;
  }
  pid_t pid() const { return pid_; }

  // With ChildOptions::stdinPipe: writes to the child's stdin, and closes it (end of file).
  void writeStdin(const std::string& text) {
    if (stdin_ >= 0 && ::write(stdin_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
      throw std::runtime_error("writing the child's stdin failed");
  }
  void closeStdin() {
    if (stdin_ >= 0) close(stdin_);
    stdin_ = -1;
  }

 private:
  void drain(int out, int err) {
    pollfd fds[2] = {{out, POLLIN, 0}, {err, POLLIN, 0}};
    int open = 2;
    char buf[4096];
    while (open > 0) {
      if (poll(fds, 2, -1) < 0 && errno != EINTR) break;
      for (int i = 0; i < 2; ++i) {
        if (fds[i].fd < 0 || !(fds[i].revents & (POLLIN | POLLHUP | POLLERR))) continue;
        const ssize_t n = read(fds[i].fd, buf, sizeof buf);
        if (n <= 0) {
          close(fds[i].fd);
          fds[i].fd = -1;
          --open;
          continue;
        }
        std::lock_guard<std::mutex> lock(mu_);
        (i == 0 ? out_ : err_).append(buf, n);
        cv_.notify_all();
      }
    }
    std::lock_guard<std::mutex> lock(mu_);
    closed_ = true;
    cv_.notify_all();
  }

  pid_t pid_ = -1;
  int stdin_ = -1;
  std::thread drain_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::string out_, err_;
  size_t scanned_ = 0;
  bool closed_ = false;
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
  explicit ServerProcess(std::vector<std::string> args, double startSeconds = 240.0,
                         const std::string& listen = "127.0.0.1:0") {
    args.insert(args.begin(), MHG_SERVER_BIN);
    args.push_back("--listen");
    args.push_back(listen);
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
