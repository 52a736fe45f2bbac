// The tools' progress line: one line per 5% on a pipe, redrawn in place on a terminal.
#include "mhg/cli/progress_bar.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

using mhg::cli::ProgressBar;

namespace {

// What `write` printed through a ProgressBar on a temporary file.
template <class Write>
std::string printed(Write write) {
  std::FILE* f = std::tmpfile();
  write(f);
  std::string out(static_cast<size_t>(std::ftell(f)), '\0');
  std::rewind(f);
  out.resize(std::fread(out.data(), 1, out.size(), f));
  std::fclose(f);
  return out;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  size_t from = 0;
  for (size_t nl; (nl = s.find('\n', from)) != std::string::npos; from = nl + 1) out.push_back(s.substr(from, nl - from));
  if (from < s.size()) out.push_back(s.substr(from));
  return out;
}

}  // namespace

TEST(ProgressBar, OnAPipeItPrintsTheStartALineEveryFivePercentAndTheTotalOnce) {
  const std::string out = printed([](std::FILE* f) {
    ProgressBar bar("train", 200, "views", 0, f, ProgressBar::Mode::Lines);
    for (int k = 1; k <= 200; ++k) bar.update(k, "loss 0.5");
    bar.update(200);  // a repeated total is not printed again
  });
  const std::vector<std::string> l = lines(out);
  ASSERT_EQ(l.size(), 21u) << out;  // the first update, then one per 10
  EXPECT_EQ(l.front().rfind("train [............................] 1/200  loss 0.5  ", 0), 0u) << l.front();
  EXPECT_EQ(l[1].rfind("train [#...........................] 10/200  loss 0.5  ", 0), 0u) << l[1];
  EXPECT_NE(l.front().find(" views/s  ETA "), std::string::npos) << l.front();
  EXPECT_EQ(l.back().rfind("train [############################] 200/200", 0), 0u) << l.back();
  EXPECT_NE(l.back().find("ETA 0m00s"), std::string::npos) << l.back();
  EXPECT_EQ(out.find('\r'), std::string::npos);
}

TEST(ProgressBar, CountsThatSkipStillPrintEachBucketOnce) {
  const std::string out = printed([](std::FILE* f) {
    ProgressBar bar("", 1000, "Gaussians", 0, f, ProgressBar::Mode::Lines);
    for (int got : {0, 300, 310, 700, 1000}) bar.update(got);
  });
  const std::vector<std::string> l = lines(out);
  ASSERT_EQ(l.size(), 4u) << out;
  EXPECT_EQ(l[0].rfind("[............................] 0/1000  0.0 Gaussians/s  ETA --", 0), 0u) << l[0];
  EXPECT_EQ(l[1].rfind("[########....................] 300/1000", 0), 0u) << l[1];
  EXPECT_EQ(l[3].rfind("[############################] 1000/1000", 0), 0u) << l[3];
}

TEST(ProgressBar, OnATerminalItRedrawsOneLineAndNotesDoNotBreakIt) {
  const std::string out = printed([](std::FILE* f) {
    ProgressBar bar("", 10, "it", 4, f, ProgressBar::Mode::Terminal);  // resumed at 4
    bar.update(5);
    bar.update(6);  // within 100 ms of the last draw: skipped
    bar.note("checkpoint 6");
    bar.update(10);
  });
  EXPECT_EQ(out.rfind("\r[##############..............] 5/10  ", 0), 0u) << out;
  EXPECT_EQ(out.find("6/10"), std::string::npos) << out;
  EXPECT_NE(out.find("\033[K\r\033[Kcheckpoint 6\n\r[############################] 10/10"), std::string::npos) << out;
  EXPECT_EQ(out.back(), '\n') << "finishing ends the line";
  EXPECT_EQ(lines(out).size(), 2u) << out;
}
