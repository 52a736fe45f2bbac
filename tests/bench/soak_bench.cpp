// The soak and the faults (issue 16): K clients at 90 Hz for a long while with random edits,
// then clients killed mid-download, mid-stream and mid-command, then the server killed with
// kill -9 under that load and restarted on the same port and state folder. Reports the
// lowest per-client rate, dropped streams, the server's RSS drift after warm-up, how long the
// clients took to come back by themselves, and whether every acknowledged edit survived.
#include <signal.h>
#include <sys/wait.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <random>
#include <thread>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/hierarchy/clock.h"
#include "mhg/net/session.h"

namespace {

using mhg::steadySeconds;

long rssKb(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  return 0;
}

std::unique_ptr<mhg::test::ChildProcess> startServer(const std::string& bin, const std::string& cache,
                                                     const std::string& state, const std::string& listen,
                                                     std::string* address) {
  auto p = std::make_unique<mhg::test::ChildProcess>(std::vector<std::string>{
      bin, "--scene", "robot_arm", "--gaussians", "20000", "--cache", cache, "--state", state, "--listen", listen,
      "--log-level", "warn"});
  *address = p->waitForLine("listening on ", 600);
  return p;
}

// Kills a client process after `after` seconds, the way a headset's battery does.
void killAfter(const std::vector<std::string>& argv, double after) {
  mhg::test::ChildProcess p(argv);
  std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(after * 1000)));
  p.stop(SIGKILL, 5);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg_soak_bench: clients at 90 Hz with random edits for a long while, then client and server faults"};
  std::string serverBin, ctlBin, renderBin, cache = "/tmp/mhg-bench-cache";
  int clients = 32;
  double seconds = 600, warmup = 30, rate = 90, editHz = 20;
  app.add_option("--server-bin", serverBin, "mhg-server")->required()->check(CLI::ExistingFile);
  app.add_option("--ctl-bin", ctlBin, "mhg-ctl (killed mid-stream and mid-command)")->required()->check(CLI::ExistingFile);
  app.add_option("--render-bin", renderBin, "mhg-render (killed mid-download)")->required()->check(CLI::ExistingFile);
  app.add_option("--cache", cache, "cache of fitted scenes")->capture_default_str();
  app.add_option("--clients", clients, "clients")->capture_default_str();
  app.add_option("--seconds", seconds, "soak length")->capture_default_str();
  app.add_option("--warmup", warmup, "seconds before RSS and rates count")->capture_default_str();
  app.add_option("--edit-hz", editHz, "random edits per second (one editor)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  mhg::test::TempDir dir;
  std::string address;
  auto server = startServer(serverBin, cache, dir.file("state"), "127.0.0.1:0", &address);
  std::printf("server %s, %d clients at %.0f Hz, %.0f s (+%.0f s warm-up), %.0f edits/s\n", address.c_str(), clients,
              rate, seconds, warmup, editHz);

  std::vector<std::unique_ptr<mhg::net::ClientSession>> sessions;
  for (int i = 0; i < clients; ++i) {
    mhg::net::SessionOptions o;
    o.address = address;
    o.client = "soak-" + std::to_string(i);
    o.rateHz = rate;
    sessions.push_back(std::make_unique<mhg::net::ClientSession>(o));
  }
  for (auto& s : sessions)
    if (!s->waitLive(120)) {
      std::fprintf(stderr, "mhg_soak_bench: a client did not connect: %s\n", s->status().message.c_str());
      return 1;
    }

  // One editor: random freezes, offsets, scales and time warps; the newest acknowledged version.
  std::atomic<bool> editing{true};
  std::atomic<uint64_t> acknowledged{0};
  std::atomic<int> refused{0};
  mhg::net::SessionOptions eo;
  eo.address = address;
  eo.client = "soak-editor";
  eo.rateHz = 0;
  mhg::net::ClientSession editor(eo);
  editor.waitLive(60);
  std::thread edits([&] {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> node(1, 6), kind(0, 3);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    while (editing) {
      mhg::Command c;
      const int n = node(rng);
      switch (kind(rng)) {
        case 0: c = mhg::FreezeCommand{n, u(rng) < 0.5 ? mhg::FreezeMode::None : mhg::FreezeMode::Rest}; break;
        case 1: c = mhg::OffsetCommand{n, mhg::Vec3(0.1 * u(rng), 0, 0), std::nullopt, std::nullopt}; break;
        case 2: c = mhg::ScaleCommand{n, 0.5 + u(rng), std::nullopt}; break;
        default: c = mhg::TimeWarpCommand{n, 0.5 + u(rng), std::nullopt, std::nullopt, false}; break;
      }
      const mhg::CommandResult r = editor.send(c);
      if (r.ok) acknowledged = std::max<uint64_t>(acknowledged, r.version);
      else if (refused++ == 0)
        std::fprintf(stderr, "mhg_soak_bench: first refused edit: %s (link: %s)\n", r.error.c_str(),
                     editor.status().message.c_str());
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(1e6 / editHz)));
    }
  });

  // The soak: every second, each client's rate over the last second and its link.
  double lowest = 1e9;
  int drops = 0;
  std::vector<bool> live(clients, true);
  long rssStart = 0, rssMax = 0, rssEnd = 0;
  const double start = steadySeconds();
  for (int tick = 1; steadySeconds() - start < warmup + seconds; ++tick) {
    std::this_thread::sleep_until(std::chrono::steady_clock::time_point(
        std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(start + tick))));
    const bool counting = steadySeconds() - start > warmup;
    for (int i = 0; i < clients; ++i) {
      const bool now = sessions[i]->status().link == mhg::net::Link::Live;
      if (live[i] && !now) ++drops;
      live[i] = now;
      if (counting) lowest = std::min(lowest, sessions[i]->stats().fps);
    }
    const long rss = rssKb(server->pid());
    if (counting && !rssStart) rssStart = rss;
    if (counting) rssMax = std::max(rssMax, rss);
    rssEnd = rss;
    if (tick % 60 == 0) {
      std::printf("  %4d s: lowest client rate so far %.0f Hz, dropped streams %d, RSS %ld KB, edits acknowledged %llu\n",
                  tick, lowest, drops, rss, static_cast<unsigned long long>(acknowledged.load()));
      std::fflush(stdout);
    }
  }
  std::printf("\n| soak measure | value |\n|---|---|\n");
  std::printf("| lowest per-second rate of any client after warm-up | %.0f Hz |\n", lowest);
  std::printf("| streams dropped | %d |\n", drops);
  std::printf("| server RSS after warm-up, highest, at the end | %ld / %ld / %ld KB (%+.1f%%) |\n", rssStart, rssMax, rssEnd,
              rssStart ? 100.0 * (rssEnd - rssStart) / rssStart : 0.0);
  std::printf("| edits acknowledged / refused | %llu / %d |\n", static_cast<unsigned long long>(acknowledged.load()),
              refused.load());

  // Client faults: killed mid-download, mid-stream, mid-command; the others do not notice.
  const int dropsBefore = drops;
  killAfter({renderBin, "--server", address, "--frames", "50", "--out", dir.file("render")}, 0.05);
  killAfter({ctlBin, "--server", address, "watch", "--seconds", "5"}, 0.5);
  for (int i = 0; i < 5; ++i) killAfter({ctlBin, "--server", address, "freeze", "3", "--mode", "rest"}, 0.002 * i);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  int liveAfterClientFaults = 0;
  for (auto& s : sessions) liveAfterClientFaults += s->status().link == mhg::net::Link::Live;
  std::printf("| clients live after clients were killed mid-download, mid-stream, mid-command | %d of %d |\n",
              liveAfterClientFaults, clients);

  // kill -9 under load, then a restart on the same port and state folder.
  const uint64_t before = acknowledged;
  kill(server->pid(), SIGKILL);
  server->wait(10);
  editing = false;
  edits.join();
  const uint64_t lastAcknowledged = acknowledged;
  const double killed = steadySeconds();
  std::string again;
  server = startServer(serverBin, cache, dir.file("state"), address, &again);
  double back = 0;
  for (;;) {
    int up = 0;
    for (auto& s : sessions) up += s->status().link == mhg::net::Link::Live && s->stats().fps > 0;
    if (up == clients) {
      back = steadySeconds() - killed;
      break;
    }
    if (steadySeconds() - killed > 60) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const auto state = sessions[0]->state();
  std::printf("| after kill -9 and restart: every client streaming again | %s |\n",
              back > 0 ? (std::to_string(back).substr(0, 4) + " s after the kill").c_str() : "NO (60 s)");
  std::printf("| state version after restart / last acknowledged (%llu when the kill was sent) | %llu / %llu |\n",
              static_cast<unsigned long long>(before), static_cast<unsigned long long>(state ? state->version : 0),
              static_cast<unsigned long long>(lastAcknowledged));
  (void)dropsBefore;
  sessions.clear();
  server->stop();
  const bool ok = lowest >= 0.99 * rate - 0.5 && drops == 0 && back > 0 && state && state->version >= lastAcknowledged;
  std::printf("\n%s\n", ok ? "soak held" : "soak FAILED");
  return ok ? 0 : 1;
}
