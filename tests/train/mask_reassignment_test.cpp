// Reassignment by the masks: Gaussians put in the wrong node go back to the node whose mask part
// they show, and the true hierarchy stays as it is.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <random>

#include "../support/synth_data.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/train/mask_parts.h"
#include "mhg/train/mask_reassignment.h"
#include "mhg/train/mask_term.h"

namespace fs = std::filesystem;
using namespace mhg;

namespace {

// A source's motion with other node ids: what a hierarchy that misassigned some Gaussians serves
// (the true motion, so the masks show where each one belongs).
class Relabelled : public train::DeformationSource {
 public:
  // `hidden`: Gaussians made transparent, which no pixel shows.
  Relabelled(const train::DeformationSource& s, std::vector<int32_t> nodeOf, const std::vector<size_t>& hidden = {})
      : source_(s), cloud_(s.canonical()) {
    cloud_.nodeIds = std::move(nodeOf);
    for (size_t i : hidden) cloud_.opacity[i] = -30.0f;
  }
  const GaussianCloud& canonical() const override { return cloud_; }
  train::DeformedState at(double t) const override { return source_.at(t); }
  std::string description() const override { return "relabelled"; }
  float lowPass() const override { return source_.lowPass(); }

 private:
  const train::DeformationSource& source_;
  GaussianCloud cloud_;
};

// The Gaussians the masks show clearly: most of their weight on their own part, and at least the
// median weight of their part's.
std::vector<bool> clearlyShown(const train::MaskVotes& v, const std::vector<int32_t>& truth, float share) {
  std::map<int, std::vector<float>> weights;
  for (size_t i = 0; i < truth.size(); ++i)
    if (v.id[i] == truth[i] + 1) weights[truth[i]].push_back(v.weight[i]);
  std::map<int, float> median;
  for (auto& [k, w] : weights) {
    std::sort(w.begin(), w.end());
    median[k] = w[w.size() / 2];
  }
  std::vector<bool> clear(truth.size());
  for (size_t i = 0; i < truth.size(); ++i)
    clear[i] = v.id[i] == truth[i] + 1 && v.share[i] > share && v.weight[i] >= median[truth[i]];
  return clear;
}

}  // namespace

TEST(MaskReassignment, GaussiansInTheWrongNodeGoBackAndTheTrueOnesStay) {
  test::TempDir dir;
  const std::string data = test::synthData(dir, "robot_arm", 2, 3000, 48, 12);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto source = train::openGroundTruthSource(data);
  const dataset::Split split = dataset::readSplit(data, "train");
  const std::vector<int32_t>& truth = source->canonical().nodeIds;
  const int nodes = *std::max_element(truth.begin(), truth.end()) + 1;
  train::MaskReassignOptions o;
  o.level = split.maskLevels();
  o.lowPass = source->lowPass();

  // The true hierarchy: every node's part is its own mask id (node id + 1), and few Gaussians
  // move (at 48x48 a Gaussian at a joint can put most of its weight on the next part's pixels).
  const train::MaskReassignment intact = train::reassignByMasks(*source, nodes, split, o);
  ASSERT_EQ(intact.maskIdOfNode.size(), static_cast<size_t>(nodes));
  for (int k = 0; k < nodes; ++k) EXPECT_EQ(intact.maskIdOfNode[static_cast<size_t>(k)], k + 1);
  EXPECT_LT(intact.moved, truth.size() / 50);

  // A fifth of the Gaussians the masks show clearly, of every link and finger, put in the base.
  const std::vector<bool> clear = clearlyShown(train::maskVotes(*source, split, o.level, o.lowPass), truth, 0.5f);
  std::vector<int32_t> broken = truth;
  std::vector<size_t> moved;
  std::mt19937 rng(7);
  for (size_t i = 0; i < truth.size(); ++i)
    if (truth[i] > 0 && clear[i] && rng() % 5 == 0) broken[i] = 0, moved.push_back(i);
  ASSERT_GT(moved.size(), 50u);
  const train::MaskReassignment fixed = train::reassignByMasks(Relabelled(*source, broken), nodes, split, o);
  size_t back = 0;
  for (size_t i : moved) back += fixed.nodeOf[i] == truth[i];
  EXPECT_GE(static_cast<double>(back), 0.95 * static_cast<double>(moved.size()));
  size_t wrong = 0, logged = 0;
  for (size_t i = 0; i < truth.size(); ++i) wrong += fixed.nodeOf[i] != truth[i];
  EXPECT_LE(wrong, intact.moved + moved.size() / 20);  // no worse than the true hierarchy after its own round
  for (const train::MaskMove& m : fixed.moves) {
    logged += m.gaussians;
    EXPECT_NE(m.from, m.to);
    EXPECT_GT(m.share, o.share);
  }
  EXPECT_EQ(logged, fixed.moved);

  // Gaussians told to stay, stay.
  EXPECT_EQ(train::reassignByMasks(Relabelled(*source, broken), nodes, split, o, std::vector<bool>(truth.size(), true)).moved, 0u);

  // Off (a share no Gaussian can exceed) nothing moves; a level the split lacks is refused.
  o.share = 1;
  EXPECT_EQ(train::reassignByMasks(Relabelled(*source, broken), nodes, split, o).moved, 0u);
  o.level = split.maskLevels() + 1;
  EXPECT_THROW(train::reassignByMasks(*source, nodes, split, o), std::invalid_argument);
}

TEST(MaskReassignment, ANodeIsNeverEmptiedBelowItsMinimum) {
  test::TempDir dir;
  const std::string data = test::synthData(dir, "pendulum", 1, 2000, 40, 10);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto source = train::openGroundTruthSource(data);
  const dataset::Split split = dataset::readSplit(data, "train");
  const std::vector<int32_t>& truth = source->canonical().nodeIds;
  train::MaskReassignOptions o;
  o.level = split.maskLevels();
  o.lowPass = source->lowPass();
  // The ball's node (3) holds three clearly shown ball Gaussians and two of the bob's (node 2);
  // the rest of the ball is hidden.
  const std::vector<bool> clear = clearlyShown(train::maskVotes(*source, split, o.level, o.lowPass), truth, 0.8f);
  std::vector<int32_t> broken = truth;
  std::vector<size_t> hidden;
  size_t ball = 0, bob = 0;
  for (size_t i = 0; i < truth.size(); ++i) {
    if (truth[i] == 3 && (!clear[i] || ball == 3)) hidden.push_back(i), broken[i] = 0;
    else if (truth[i] == 3) ++ball;
    else if (truth[i] == 2 && clear[i] && bob < 2) broken[i] = 3, ++bob;
  }
  ASSERT_EQ(ball, 3u);
  ASSERT_EQ(bob, 2u);
  auto inBall = [&](const train::MaskReassignment& m) {
    size_t n = 0;
    for (int32_t k : m.nodeOf) n += k == 3;
    return n;
  };
  // The bob's two go back to its node, leaving three ...
  o.minGaussians = 3;
  EXPECT_EQ(inBall(train::reassignByMasks(Relabelled(*source, broken, hidden), 4, split, o)), 3u);
  // ... unless that leaves fewer than the minimum.
  o.minGaussians = 4;
  EXPECT_EQ(inBall(train::reassignByMasks(Relabelled(*source, broken, hidden), 4, split, o)), 5u);
}

TEST(MaskTerm, IsSmallOnTheTrueNodesAndGrowsWithGaussiansInTheWrongOne) {
  test::TempDir dir;
  const std::string data = test::synthData(dir, "robot_arm", 2, 3000, 48, 4);
  ASSERT_FALSE(::testing::Test::HasFailure());
  const auto source = train::openGroundTruthSource(data);
  const dataset::Split split = dataset::readSplit(data, "train");
  const GaussianCloud& c = source->canonical();
  const std::vector<int32_t>& truth = c.nodeIds;
  const int nodes = *std::max_element(truth.begin(), truth.end()) + 1;
  std::vector<int> maskIdOfNode;
  for (int k = 0; k < nodes; ++k) maskIdOfNode.push_back(k + 1);  // the finest level's ids are node id + 1
  // Every link's Gaussians (nodes 1-4) put in the base.
  std::vector<int64_t> right(truth.begin(), truth.end()), wrong = right;
  for (int64_t& k : wrong)
    if (k >= 1 && k <= 4) k = 0;
  const train::GaussianTensors base = train::deformed(train::CanonicalGaussians::fromCloud(c), train::DeformNet(nullptr), 0.0);
  train::RasterOptions ro;
  ro.lowPass = source->lowPass();
  double onTruth = 0, onWrong = 0;
  for (const dataset::View& v : split.views) {
    const torch::Tensor nodeAt = train::maskNodeMap(v.masks.back(), v.camera.width, v.camera.height, maskIdOfNode);
    const train::GaussianTensors g = train::posedAt(base, source->at(v.time));
    onTruth += train::maskTerm(g, torch::tensor(right), nodeAt, {0, 2, 5}, v.camera, ro).item<double>();
    onWrong += train::maskTerm(g, torch::tensor(wrong), nodeAt, {0, 2, 5}, v.camera, ro).item<double>();
  }
  // On the truth only the masks' hard edges differ from the soft render.
  EXPECT_LT(onTruth / split.views.size(), 0.03);
  EXPECT_GT(onWrong, 2 * onTruth);
  // Ids no node holds are not counted; bad input is refused.
  const dataset::View& v = split.views.front();
  const torch::Tensor none = train::maskNodeMap(v.masks.back(), v.camera.width, v.camera.height, {});
  EXPECT_EQ((none == -2).sum().item<int64_t>(), (torch::tensor(v.masks.back()) > 0).sum().item<int64_t>());
  EXPECT_THROW(train::maskNodeMap(v.masks.back(), v.camera.width + 1, v.camera.height, maskIdOfNode), std::invalid_argument);
  EXPECT_THROW(train::maskTerm(train::posedAt(base, source->at(0.5)), torch::tensor(right), none, {}, v.camera, ro),
               std::invalid_argument);
}
