// Loopback figures for the server: command-to-frame latency at 90 Hz (p50/p99) and how many
// 90 Hz clients one server holds. Starts its own mhg-server unless --server is given; with
// --compare-security it starts two, plain and with TLS and tokens, and measures both in one run.
#include <grpcpp/grpcpp.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <thread>

#include "../support/certificates.h"
#include "../support/server_process.h"
#include "mhg/auth/auth_file.h"
#include "mhg/net/rpc.h"
#include "mhg/v1/motion.grpc.pb.h"

namespace v1 = mhg::v1;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(p * (v.size() - 1) + 0.5))];
}

// How the clients of the current run connect (TLS, token).
mhg::net::ClientSecurity security;
// The frames' encoding they ask for.
v1::FrameEncoding encoding = v1::FRAME_ENCODING_FLOAT;

// A separate TCP connection per client, as separate headsets would have.
std::shared_ptr<grpc::Channel> channel(const std::string& address, int id) {
  grpc::ChannelArguments args;
  args.SetInt("mhg.bench.client", id);
  return mhg::net::openChannel(address, security, args);
}

// Reads pushed frames on its own thread, keeping (arrival, version) pairs.
class Reader {
 public:
  Reader(const std::string& address, int id, double rate) : stub_(v1::MotionService::NewStub(channel(address, id))) {
    stream_ = stub_->StreamMotion(&ctx_);
    v1::MotionRequest r;
    r.mutable_subscribe()->set_rate_hz(rate);
    r.mutable_subscribe()->set_encoding(encoding);
    stream_->Write(r);
    thread_ = std::thread([this] {
      v1::MotionFrame f;
      while (stream_->Read(&f)) {
        std::lock_guard<std::mutex> lock(mu_);
        arrivals_.push_back({Clock::now(), f.version()});
        cv_.notify_all();
      }
    });
  }
  ~Reader() {
    ctx_.TryCancel();
    thread_.join();
    stream_->Finish();
  }
  // Arrival of the first frame with version >= v (waits up to 1 s).
  std::optional<Clock::time_point> waitVersion(uint64_t v) {
    std::unique_lock<std::mutex> lock(mu_);
    const auto deadline = Clock::now() + std::chrono::seconds(1);
    for (;;) {
      for (auto it = arrivals_.rbegin(); it != arrivals_.rend() && it->second >= v; ++it)
        if (std::next(it) == arrivals_.rend() || std::next(it)->second < v) return it->first;
      if (cv_.wait_until(lock, deadline) == std::cv_status::timeout) return std::nullopt;
    }
  }
  std::vector<Clock::time_point> arrivalsBetween(Clock::time_point a, Clock::time_point b) {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<Clock::time_point> out;
    for (const auto& [t, v] : arrivals_)
      if (t >= a && t < b) out.push_back(t);
    return out;
  }

 private:
  std::unique_ptr<v1::MotionService::Stub> stub_;
  grpc::ClientContext ctx_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::MotionRequest, v1::MotionFrame>> stream_;
  std::thread thread_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<std::pair<Clock::time_point, uint64_t>> arrivals_;
};

// A subscriber on gRPC's callback API: no thread of its own (gRPC's few threads run every
// client's reactions), so one bench process can hold a thousand streams on 2 cores. Keeps the
// arrival time of every frame.
class Counter : public grpc::ClientBidiReactor<v1::MotionRequest, v1::MotionFrame> {
 public:
  Counter(v1::MotionService::Stub& stub, double rate) {
    request_.mutable_subscribe()->set_rate_hz(rate);
    request_.mutable_subscribe()->set_encoding(encoding);
    arrivals_.reserve(4096);
    stub.async()->StreamMotion(&ctx_, this);
    StartWrite(&request_);
    StartRead(&frame_);
    StartCall();
  }
  ~Counter() {
    ctx_.TryCancel();
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [&] { return done_; });
  }
  std::vector<Clock::time_point> arrivalsBetween(Clock::time_point a, Clock::time_point b) {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<Clock::time_point> out;
    for (const Clock::time_point& t : arrivals_)
      if (t >= a && t < b) out.push_back(t);
    return out;
  }
  size_t bytes() {
    std::lock_guard<std::mutex> lock(mu_);
    return bytes_;
  }

 private:
  void OnWriteDone(bool) override {}
  void OnReadDone(bool ok) override {
    if (!ok) return;
    {
      std::lock_guard<std::mutex> lock(mu_);
      arrivals_.push_back(Clock::now());
      bytes_ += frame_.ByteSizeLong();
    }
    StartRead(&frame_);
  }
  void OnDone(const grpc::Status&) override {
    std::lock_guard<std::mutex> lock(mu_);
    done_ = true;
    cv_.notify_all();
  }

  grpc::ClientContext ctx_;
  v1::MotionRequest request_;
  v1::MotionFrame frame_;
  std::mutex mu_;
  std::condition_variable cv_;
  bool done_ = false;
  size_t bytes_ = 0;
  std::vector<Clock::time_point> arrivals_;
};

double processCpuSeconds(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string s((std::istreambuf_iterator<char>(in)), {});
  std::istringstream fields(s.substr(s.rfind(')') + 2));
  std::string f;
  long utime = 0, stime = 0;
  for (int i = 3; i <= 15 && fields >> f; ++i) {
    if (i == 14) utime = std::stol(f);
    if (i == 15) stime = std::stol(f);
  }
  return static_cast<double>(utime + stime) / sysconf(_SC_CLK_TCK);
}

void latency(const std::string& address, int commands) {
  Reader reader(address, 0, 90.0);
  auto stub = v1::MotionService::NewStub(channel(address, 1));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::mt19937 rng(1);
  std::uniform_int_distribution<int> pause(0, 25);
  std::vector<double> toFrame, roundTrip;
  int missed = 0;
  for (int i = 0; i < commands; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(pause(rng)));
    v1::OffsetRequest r;
    r.set_node(1);
    r.mutable_trans()->set_x(1e-4 * (i % 100));
    v1::CommandReply reply;
    grpc::ClientContext ctx;
    const auto t0 = Clock::now();
    if (!stub->Offset(&ctx, r, &reply).ok()) {
      ++missed;
      continue;
    }
    roundTrip.push_back(ms(Clock::now() - t0));
    const auto seen = reader.waitVersion(reply.version());
    if (!seen) {
      ++missed;
      continue;
    }
    toFrame.push_back(ms(*seen - t0));
  }
  std::printf("| command round trip (unary Offset) | %.3f ms | %.3f ms | |\n", percentile(roundTrip, 0.5),
              percentile(roundTrip, 0.99));
  std::printf("| command to first frame with its version, 90 Hz push | %.3f ms | %.3f ms | <= 3 ms |\n",
              percentile(toFrame, 0.5), percentile(toFrame, 0.99));
  std::printf("| commands measured / lost | %zu / %d | | |\n", toFrame.size(), missed);
}

// Streams sharing one TCP connection (1: a connection per client, as headsets have; more: as
// a gRPC proxy in front of the server multiplexes its clients' streams upstream).
int streamsPerConnection = 1;

void capacity(const std::string& address, const std::vector<int>& counts, double seconds, int serverPid) {
  std::printf(
      "\n| 90 Hz clients | min rate per client | mean rate | p99 frame gap | bytes per frame | server CPU | "
      "server CPU per client | held |\n");
  std::printf("|---|---|---|---|---|---|---|---|\n");
  for (int k : counts) {
    // A connection (and so a client, to the server's limits) per stream, as headsets would have.
    std::vector<std::unique_ptr<v1::MotionService::Stub>> stubs;
    std::vector<std::unique_ptr<Counter>> readers;
    for (int i = 0; i < k; ++i) {
      if (i % streamsPerConnection == 0)
        stubs.push_back(v1::MotionService::NewStub(channel(address, 100 + i / streamsPerConnection)));
      readers.push_back(std::make_unique<Counter>(*stubs.back(), 90.0));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(700 + k));
    const double cpu0 = serverPid > 0 ? processCpuSeconds(serverPid) : 0.0;
    std::vector<size_t> bytes0;
    for (auto& r : readers) bytes0.push_back(r->bytes());
    const auto a = Clock::now();
    std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)));
    const auto b = Clock::now();
    const double cpu1 = serverPid > 0 ? processCpuSeconds(serverPid) : 0.0;
    double minRate = 1e9, sumRate = 0.0;
    size_t frames = 0, bytes = 0;
    std::vector<double> gaps;
    for (size_t j = 0; j < readers.size(); ++j) {
      const auto t = readers[j]->arrivalsBetween(a, b);
      const double rate = t.size() / seconds;
      minRate = std::min(minRate, rate);
      sumRate += rate;
      frames += t.size();
      bytes += readers[j]->bytes() - bytes0[j];
      for (size_t i = 1; i < t.size(); ++i) gaps.push_back(ms(t[i] - t[i - 1]));
    }
    const bool held = minRate >= 0.95 * 90.0;
    const double cpu = serverPid > 0 ? 100.0 * (cpu1 - cpu0) / ms(b - a) * 1000.0 : 0.0;
    std::printf("| %d | %.1f Hz | %.1f Hz | %.2f ms | %.1f B | %.0f%% | %.3f%% | %s |\n", k, minRate, sumRate / k,
                percentile(gaps, 0.99), frames ? double(bytes) / frames : 0.0, cpu, cpu / k, held ? "yes" : "no");
    std::fflush(stdout);
    readers.clear();
  }
}

// The measured server: the 64-node branching scene, limits out of the way (the bench measures
// capacity; one token or one proxy connection carries many streams).
std::vector<std::string> serverArgs(const std::string& bin, const std::string& cache) {
  return {bin,      "--scene",       "branching", "--nodes",  "64",          "--gaussians",
          "30000",  "--cache",       cache,       "--listen", "127.0.0.1:0", "--max-streams-per-client",
          "100000", "--max-clients", "100000"};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg_net_bench: loopback latency and client capacity of mhg-server at 90 Hz"};
  std::string server, serverBin, cache = "/tmp/mhg-bench-cache";
  int commands = 300;
  double seconds = 4.0;
  std::vector<int> counts = {8, 16, 32, 48, 64, 96};
  app.add_option("--server", server, "an already running server (else one is started)");
  app.add_option("--server-bin", serverBin, "mhg-server binary to start")->check(CLI::ExistingFile);
  app.add_option("--cache", cache, "cache for the started server's fitted scene")->capture_default_str();
  app.add_option("--commands", commands, "commands for the latency run")->capture_default_str();
  app.add_option("--seconds", seconds, "measuring time per client count")->capture_default_str();
  app.add_option("--clients", counts, "client counts to try")->capture_default_str();
  bool compare = false, compact = false, deltas = false;
  app.add_flag("--compact", compact, "clients ask for the compact frame encoding");
  app.add_flag("--delta", deltas, "clients ask for delta frames (each against the one before)");
  app.add_option("--streams-per-connection", streamsPerConnection,
                 "client streams sharing one TCP connection (as behind a gRPC proxy)")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  app.add_flag("--compare-security", compare,
               "with --server-bin: measure a plain server, then one with TLS and tokens, in the same run");
  CLI11_PARSE(app, argc, argv);
  if (compact) encoding = v1::FRAME_ENCODING_COMPACT;
  if (deltas) encoding = v1::FRAME_ENCODING_COMPACT_DELTA;
  if (compare) {
    if (serverBin.empty()) {
      std::fprintf(stderr, "mhg_net_bench: --compare-security needs --server-bin\n");
      return 2;
    }
    mhg::test::TempDir dir;
    const mhg::test::Certificates certs = mhg::test::makeCertificates(dir);
    const std::string token = "bench-token-0123456789";
    std::ofstream(dir.file("auth")) << mhg::auth::authLine("bench", mhg::auth::Role::Editor, token) << "\n";
    const std::vector<std::string> scene = serverArgs(serverBin, cache);
    for (const bool secure : {false, true}) {
      std::vector<std::string> args = scene;
      if (secure)
        args.insert(args.end(),
                    {"--tls-cert", certs.serverCert, "--tls-key", certs.serverKey, "--auth", dir.file("auth")});
      mhg::test::ChildProcess child(args);
      const std::string address = child.waitForLine("listening on ", 600);
      security = {};
      if (secure) {
        security.tls.caPem = mhg::tls::loadClientFiles(certs.ca, "", "").caPem;
        security.token = token;
      }
      std::printf("\n%s server %s (64-node branching scene)\n\n| measure | p50 | p99 | budget |\n|---|---|---|---|\n",
                  secure ? "TLS + token" : "plain", address.c_str());
      latency(address, commands);
      capacity(address, counts, seconds, child.pid());
      child.stop();
    }
    return 0;
  }
  if (server.empty() && serverBin.empty()) {
    std::fprintf(stderr, "mhg_net_bench: give --server ADDR or --server-bin PATH\n");
    return 2;
  }
  std::unique_ptr<mhg::test::ChildProcess> child;
  int pid = -1;
  if (server.empty()) {
    child = std::make_unique<mhg::test::ChildProcess>(serverArgs(serverBin, cache));
    server = child->waitForLine("listening on ", 600);
    pid = child->pid();
  }
  std::printf("server %s (64-node branching scene)\n\n| measure | p50 | p99 | budget |\n|---|---|---|---|\n",
              server.c_str());
  latency(server, commands);
  capacity(server, counts, seconds, pid);
  if (child) child->stop();
  return 0;
}
