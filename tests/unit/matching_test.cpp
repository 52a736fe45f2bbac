// The assignment solver against every permutation, and mean IoU on segmentations whose
// answer is known (renamed, split, merged, missing parts, background).
#include <gtest/gtest.h>

#include <algorithm>
#include <numeric>
#include <random>

#include "mhg/cluster/matching.h"

using namespace mhg::cluster;

TEST(Matching, TheAssignmentIsTheCheapestOfAllPermutations) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0, 10);
  for (int trial = 0; trial < 30; ++trial) {
    const size_t rows = 1 + trial % 5, cols = 1 + (trial / 5) % 6;
    std::vector<double> cost(rows * cols);
    for (double& c : cost) c = u(rng);
    const std::vector<int> a = minimumCostAssignment(cost, rows, cols);
    double got = 0;
    std::vector<int> seen;
    for (size_t i = 0; i < rows; ++i)
      if (a[i] >= 0) got += cost[i * cols + a[i]], seen.push_back(a[i]);
    std::sort(seen.begin(), seen.end());
    EXPECT_EQ(std::adjacent_find(seen.begin(), seen.end()), seen.end()) << "a column used twice";
    EXPECT_EQ(seen.size(), std::min(rows, cols));
    // Brute force over assignments of min(rows, cols) pairs.
    std::vector<int> perm(std::max(rows, cols));
    std::iota(perm.begin(), perm.end(), 0);
    double best = 1e300;
    do {
      double s = 0;
      for (size_t i = 0; i < rows; ++i)
        if (static_cast<size_t>(perm[i]) < cols) s += cost[i * cols + perm[i]];
      best = std::min(best, s);
    } while (std::next_permutation(perm.begin(), perm.end()));
    EXPECT_NEAR(got, best, 1e-9) << rows << "x" << cols;
  }
}

TEST(Matching, MeanIoUOfKnownSegmentations) {
  const std::vector<int> truth{0, 0, 0, 0, 1, 1, 1, 1, 2, 2, -1, -1};
  // Renamed labels are a perfect match.
  const std::vector<int> renamed{7, 7, 7, 7, 3, 3, 3, 3, 5, 5, -1, -1};
  PartMatch m = matchParts(renamed, truth);
  EXPECT_DOUBLE_EQ(m.meanIoU, 1.0);
  EXPECT_EQ(m.matched, (std::vector<int>{7, 3, 5}));
  // Parts 1 and 2 merged: part 1 keeps 4/6, part 2 is unmatched and scores 0.
  const std::vector<int> merged{0, 0, 0, 0, 1, 1, 1, 1, 1, 1, -1, -1};
  m = matchParts(merged, truth);
  EXPECT_NEAR(m.meanIoU, (1.0 + 4.0 / 6.0 + 0.0) / 3.0, 1e-12);
  EXPECT_EQ(m.matched[2], -1);
  // Part 0 split in halves: one half is matched (IoU 1/2), the other left over.
  const std::vector<int> split{0, 0, 9, 9, 1, 1, 1, 1, 2, 2, -1, -1};
  EXPECT_NEAR(matchParts(split, truth).meanIoU, (0.5 + 1.0 + 1.0) / 3.0, 1e-12);
  // Background predicted as a part lowers that part's IoU; a part predicted as noise too.
  const std::vector<int> spill{0, 0, 0, 0, 1, 1, 1, 1, 2, 2, 2, -1};
  EXPECT_NEAR(matchParts(spill, truth).meanIoU, (1.0 + 1.0 + 2.0 / 3.0) / 3.0, 1e-12);
  // Nothing predicted: every part scores 0.
  EXPECT_DOUBLE_EQ(matchParts(std::vector<int>(12, -1), truth).meanIoU, 0.0);
  EXPECT_THROW(matchParts({0, 1}, truth), std::invalid_argument);
}
