// HDBSCAN on the shapes it is meant for (blobs, noise, bridges, mixed densities), its
// degenerate cases, the k-d tree against brute force, and the subsampled path.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <stdexcept>

#include "mhg/cluster/hdbscan.h"

using namespace mhg::cluster;

namespace {

struct Cloud {
  std::vector<float> xyz;
  std::vector<int> truth;  // which shape made each point (-1: background noise)
  size_t size() const { return truth.size(); }
  void add(float x, float y, float z, int who) {
    xyz.insert(xyz.end(), {x, y, z});
    truth.push_back(who);
  }
};

void blob(Cloud& c, std::mt19937& rng, float cx, float cy, float cz, float sigma, int count, int who) {
  std::normal_distribution<float> g(0.f, sigma);
  for (int i = 0; i < count; ++i) c.add(cx + g(rng), cy + g(rng), cz + g(rng), who);
}

HdbscanResult run(const Cloud& c, HdbscanOptions o = {}) { return hdbscan(c.xyz.data(), c.size(), 3, o); }

// For each shape: the share of its points carrying its most common label; the majority labels
// of different shapes must differ (checked here) and not be noise.
std::map<int, double> purity(const Cloud& c, const HdbscanResult& r) {
  std::map<int, std::map<int, int>> counts;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.truth[i] >= 0) ++counts[c.truth[i]][r.labels[i]];
  std::map<int, double> out;
  std::set<int> majorities;
  for (auto& [who, labels] : counts) {
    int best = -1, bestCount = -1, total = 0;
    for (auto& [label, n] : labels) {
      total += n;
      if (label >= 0 && n > bestCount) best = label, bestCount = n;
    }
    EXPECT_GE(best, 0) << "shape " << who << " is all noise";
    EXPECT_TRUE(majorities.insert(best).second) << "shape " << who << " shares its cluster with another";
    out[who] = static_cast<double>(bestCount) / total;
  }
  return out;
}

}  // namespace

TEST(Hdbscan, ThreeBlobsAreThreeClusters) {
  std::mt19937 rng(1);
  Cloud c;
  blob(c, rng, 0, 0, 0, 0.1f, 200, 0);
  blob(c, rng, 2, 0, 0, 0.1f, 200, 1);
  blob(c, rng, 0, 2, 1, 0.1f, 200, 2);
  const HdbscanResult r = run(c, {.minClusterSize = 15});
  EXPECT_EQ(r.clusters, 3);
  ASSERT_EQ(r.stability.size(), 3u);
  for (auto [who, share] : purity(c, r)) EXPECT_GE(share, 0.95) << "blob " << who;
  for (double s : r.stability) EXPECT_GT(s, 0);
}

TEST(Hdbscan, BackgroundNoiseIsLabelledNoise) {
  std::mt19937 rng(2);
  Cloud c;
  blob(c, rng, -1, 0, 0, 0.08f, 250, 0);
  blob(c, rng, 1, 0, 0, 0.08f, 250, 1);
  std::uniform_real_distribution<float> u(-3.f, 3.f);
  for (int i = 0; i < 120; ++i) c.add(u(rng), u(rng), u(rng), -1);
  const HdbscanResult r = run(c, {.minClusterSize = 20});
  EXPECT_EQ(r.clusters, 2);
  for (auto [who, share] : purity(c, r)) EXPECT_GE(share, 0.95) << "blob " << who;
  int noise = 0, background = 0;
  for (size_t i = 0; i < c.size(); ++i)
    if (c.truth[i] < 0) ++background, noise += r.labels[i] < 0;
  EXPECT_GE(noise, background * 8 / 10) << noise << " of " << background << " background points are noise";
}

TEST(Hdbscan, OneBlobIsOneCluster) {
  std::mt19937 rng(3);
  Cloud c;
  blob(c, rng, 0, 0, 0, 0.2f, 400, 0);
  const HdbscanResult r = run(c, {.minClusterSize = 20});
  EXPECT_EQ(r.clusters, 1);
  for (int l : r.labels) EXPECT_EQ(l, 0);
  // Without the root as a candidate a lone blob has no cluster to give but its fragments.
  const HdbscanResult parts = run(c, {.minClusterSize = 20, .allowSingleCluster = false});
  EXPECT_NE(parts.clusters, 1);
}

TEST(Hdbscan, AThinBridgeDoesNotJoinTwoBlobs) {
  std::mt19937 rng(4);
  Cloud c;
  blob(c, rng, -2, 0, 0, 0.15f, 300, 0);
  blob(c, rng, 2, 0, 0, 0.15f, 300, 1);
  for (int i = 0; i <= 40; ++i) c.add(-1.5f + 3.f * i / 40, 0, 0, -1);  // single linkage would chain along it
  const HdbscanResult r = run(c, {.minClusterSize = 25});
  EXPECT_EQ(r.clusters, 2);
  for (auto [who, share] : purity(c, r)) EXPECT_GE(share, 0.95) << "blob " << who;
}

TEST(Hdbscan, DenseAndSparseBlobsAreBothFound) {
  std::mt19937 rng(5);
  Cloud c;
  blob(c, rng, 0, 0, 0, 0.05f, 300, 0);
  blob(c, rng, 6, 0, 0, 0.6f, 300, 1);  // twelve times as spread: one radius cannot fit both
  const HdbscanResult r = run(c, {.minClusterSize = 20});
  EXPECT_EQ(r.clusters, 2);
  for (auto [who, share] : purity(c, r)) EXPECT_GE(share, 0.9) << "blob " << who;
}

TEST(Hdbscan, TheTreeAgreesWithBruteForce) {
  std::mt19937 rng(6);
  Cloud c;
  blob(c, rng, 0, 0, 0, 0.1f, 150, 0);
  blob(c, rng, 1, 1, 0, 0.3f, 150, 1);
  std::uniform_real_distribution<float> u(-2.f, 3.f);
  for (int i = 0; i < 60; ++i) c.add(u(rng), u(rng), u(rng), -1);
  for (size_t minSamples : {size_t{0}, size_t{3}, size_t{12}}) {
    HdbscanOptions o{.minClusterSize = 10, .minSamples = minSamples};
    const HdbscanResult tree = run(c, o);
    o.useTree = false;
    const HdbscanResult brute = run(c, o);
    EXPECT_EQ(tree.labels, brute.labels) << "min_samples " << minSamples;
    ASSERT_EQ(tree.stability.size(), brute.stability.size());
    for (size_t i = 0; i < tree.stability.size(); ++i)
      EXPECT_NEAR(tree.stability[i], brute.stability[i], 1e-9 * brute.stability[i]);
  }
}

TEST(Hdbscan, DegenerateSetsAreOneClusterOrNone) {
  const HdbscanResult none = hdbscan(nullptr, 0, 3);
  EXPECT_EQ(none.clusters, 0);
  EXPECT_TRUE(none.labels.empty());
  const std::vector<float> three{0, 0, 0, 5, 5, 5, 9, 0, 1};
  const HdbscanResult few = hdbscan(three.data(), 3, 3, {.minClusterSize = 5});
  EXPECT_EQ(few.clusters, 1);
  EXPECT_EQ(few.labels, (std::vector<int>{0, 0, 0}));
  const std::vector<float> same(3 * 50, 0.5f);  // fifty points at one spot
  const HdbscanResult spot = hdbscan(same.data(), 50, 3, {.minClusterSize = 5});
  EXPECT_EQ(spot.clusters, 1);
  for (int l : spot.labels) EXPECT_EQ(l, 0);
}

TEST(Hdbscan, ManyPointsAreClusteredOnASubsampleAndAssigned) {
  std::mt19937 rng(7);
  Cloud c;
  blob(c, rng, 0, 0, 0, 0.1f, 3000, 0);
  blob(c, rng, 2, 0, 0, 0.1f, 3000, 1);
  blob(c, rng, 0, 2, 0, 0.1f, 3000, 2);
  const HdbscanOptions o{.minClusterSize = 15, .exactLimit = 1500};
  const HdbscanResult r = run(c, o);
  EXPECT_EQ(r.clusters, 3);
  EXPECT_EQ(r.labels.size(), c.size());
  for (auto [who, share] : purity(c, r)) EXPECT_GE(share, 0.97) << "blob " << who;
  EXPECT_EQ(run(c, o).labels, r.labels) << "the same seed draws the same subsample";
}

TEST(Hdbscan, BadInputIsRefusedWithItsReason) {
  std::vector<float> p{0, 0, 0, 1, 1, 1, 2, 2, NAN};
  try {
    hdbscan(p.data(), 3, 3);
    FAIL() << "a NaN was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("point 2"), std::string::npos) << e.what();
  }
  p[8] = 2;
  EXPECT_THROW(hdbscan(p.data(), 3, 3, {.minClusterSize = 1}), std::invalid_argument);
  EXPECT_THROW(hdbscan(p.data(), 3, 0), std::invalid_argument);
}

TEST(Hdbscan, NoiseBelowTheResolutionMakesNoClusters) {
  std::mt19937 rng(8);
  Cloud c;
  blob(c, rng, 0, 0, 0, 1e-6f, 400, 0);  // a still part: one spot up to rounding
  blob(c, rng, 1, 0, 0, 1e-6f, 100, 1);
  const HdbscanResult coarse = run(c, {.minClusterSize = 20, .minDistance = 1e-3f});
  EXPECT_EQ(coarse.clusters, 2);
  for (auto [who, share] : purity(c, coarse)) EXPECT_EQ(share, 1.0) << "blob " << who;
  const HdbscanResult alone = run(c, {.minClusterSize = 20, .minDistance = 2.f});  // both within it
  EXPECT_EQ(alone.clusters, 1);
  EXPECT_THROW(run(c, {.minClusterSize = 20, .minDistance = -1.f}), std::invalid_argument);
}
