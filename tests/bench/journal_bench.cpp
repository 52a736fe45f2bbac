// What the journal adds to an edit: MotionController::apply with and without a journal
// (each edit written and flushed with fdatasync before it returns), p50 / p99 / max over
// N edits, in one run. The journal goes to --dir (a real disk, not tmpfs, to mean anything).
#include <CLI/CLI.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "../support/random_tree.h"
#include "mhg/control/journal.h"

namespace {

std::shared_ptr<const mhg::MotionTree> tree(int nodes) {
  std::vector<mhg::MotionNode> n(nodes);
  for (int i = 0; i < nodes; ++i) {
    n[i].id = i;
    n[i].name = "n" + std::to_string(i);
    n[i].parent = i == 0 ? -1 : (i - 1) / 2;
    n[i].layer = i == 0 ? 0 : n[n[i].parent].layer + 1;
    n[i].edge = i == 0 ? mhg::EdgeType::Root : mhg::EdgeType::Rigid;
  }
  return std::make_shared<const mhg::MotionTree>(n);
}

struct Stats {
  double p50, p99, max;
};

Stats run(mhg::MotionController& c, int edits) {
  std::vector<double> us;
  for (int k = 0; k < edits; ++k) {
    mhg::TimeWarpCommand w;
    w.node = k % 7;
    w.speed = 0.5 + 1e-4 * k;
    const auto t0 = std::chrono::steady_clock::now();
    if (!c.apply(w).ok) throw std::runtime_error("an edit was refused");
    us.push_back(std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(us.begin(), us.end());
  return {us[us.size() / 2], us[std::min(us.size() - 1, us.size() * 99 / 100)], us.back()};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg_journal_bench: the cost of journaling an edit"};
  std::string dir = "journal-bench";
  int edits = 2000;
  app.add_option("--dir", dir, "folder for the journal (removed after)")->capture_default_str();
  app.add_option("--edits", edits, "edits per run")->check(CLI::Range(100, 1000000))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  auto engine = std::make_shared<mhg::MotionEngine>(tree(64), mhg::test::randomBank(64, 3));
  mhg::MotionController plain(engine, 2.0, 2.0);
  const Stats a = run(plain, edits);
  std::filesystem::create_directories(dir);
  const std::string path = (std::filesystem::path(dir) / "journal").string();
  std::filesystem::remove(path);
  Stats b{};
  {
    mhg::MotionController journaled(engine, 2.0, 2.0);
    mhg::Journal j(path, {"bench", 0, 64}, journaled);
    b = run(journaled, edits);
  }
  const auto t0 = std::chrono::steady_clock::now();
  mhg::MotionController restarted(engine, 2.0, 2.0);
  mhg::Journal j(path, {"bench", 0, 64}, restarted);
  const double replayMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("edit without a journal: p50 %.1f us, p99 %.1f us, max %.1f us\n", a.p50, a.p99, a.max);
  std::printf("edit with the journal:  p50 %.1f us, p99 %.1f us, max %.1f us (%s)\n", b.p50, b.p99, b.max, path.c_str());
  std::printf("replaying %zu edits at start: %.1f ms; journal %ju bytes\n", j.replayed(), replayMs,
              static_cast<uintmax_t>(std::filesystem::file_size(path)));
  std::filesystem::remove_all(dir);
  return 0;
}
