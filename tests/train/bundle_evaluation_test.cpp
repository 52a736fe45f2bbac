// BundlePoser, what mhg-eval and the stages score a bundle with: per node it moves each
// Gaussian as MotionEngine serves it, and a view at t = 1 gets the clip's last pose (looping
// playback would wrap it to t = 0); per Gaussian it follows the paper's composition. And the
// parts' ceiling a deformation source leaves (mhg-eval --parts-ceiling).
#include "mhg/train/bundle_evaluation.h"

#include <gtest/gtest.h>
#include <torch/torch.h>

#include <random>

#include "../support/random_tree.h"
#include "../support/synth_data.h"
#include "mhg/dataset/dnerf.h"

using namespace mhg;

namespace {

networks::Model randomModel(int nodes, unsigned seed) {
  networks::Model m;
  m.bundle.tree = test::randomTree(nodes, seed);
  m.networks = test::randomBank(nodes, seed);
  m.bundle.networkConfig = m.networks->config();
  GaussianCloud& c = m.bundle.cloud;
  c.resize(static_cast<size_t>(4 * nodes), 0);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.f, 1.f);
  for (size_t i = 0; i < c.size(); ++i) {
    c.setPosition(i, Vec3f(u(rng), u(rng), u(rng)));
    c.nodeIds[i] = static_cast<int32_t>(i % static_cast<size_t>(nodes));
  }
  return m;
}

// The per-node motion at node time tau in LibTorch, which does not wrap.
std::vector<Vec3> servedAt(const networks::Model& m, double tau) {
  torch::NoGradGuard noGrad;
  networks::NetworkStack stack(m.networks->config(), m.networks->size());
  stack->load(*m.networks);
  const GaussianCloud& c = m.bundle.cloud;
  const torch::Tensor x =
      torch::from_blob(const_cast<float*>(c.positions.data()), {static_cast<int64_t>(c.size()), 3}, torch::kFloat32)
          .clone();
  const torch::Tensor of = torch::tensor(std::vector<int64_t>(c.nodeIds.begin(), c.nodeIds.end()), torch::kInt64);
  const networks::RigidBatch g = networks::hierarchyMotion(stack, m.networks->normalization(), m.bundle.tree, of, x,
                                                           tau, networks::MotionMode::PerNode);
  const torch::Tensor p = g.apply(x);
  std::vector<Vec3> out;
  for (int64_t i = 0; i < p.size(0); ++i)
    out.emplace_back(p[i][0].item<double>(), p[i][1].item<double>(), p[i][2].item<double>());
  return out;
}

}  // namespace

TEST(BundlePoser, PerNodeIsTheServedMotionToTheClipsEnd) {
  const networks::Model m = randomModel(5, 4);
  const train::BundlePoser poser(m, networks::MotionMode::PerNode);
  for (double t : {0.0, 0.37, 1.0}) {
    const GaussianCloud posed = poser.at(t);
    const std::vector<Vec3> want = servedAt(m, t);
    for (size_t i = 0; i < posed.size(); ++i)
      EXPECT_LT((posed.position(i).cast<double>() - want[i]).norm(), 1e-4) << "t " << t << ", Gaussian " << i;
  }
  // The clip's two ends differ here, so a wrap would show.
  const std::vector<Vec3> start = servedAt(m, 0.0), end = servedAt(m, 1.0);
  double apart = 0;
  for (size_t i = 0; i < start.size(); ++i) apart = std::max(apart, (start[i] - end[i]).norm());
  EXPECT_GT(apart, 0.01);
}

// The true Gaussians moving as they truly do reach the true parts; with every Gaussian moved
// nowhere (the canonical pose at every time) the labels no longer follow the parts.
TEST(PartsCeiling, TheTrueMotionReachesTheTrueParts) {
  test::TempDir dir;
  const std::string data = test::synthData(dir, "robot_arm", 1, 3000, 96, 6);
  dataset::ReadOptions read;
  read.maskRoot = data + "/gt/parts";
  const dataset::Split train = dataset::readSplit(data, "train", read), test = dataset::readSplit(data, "test", read);
  const auto source = train::openGroundTruthSource(data);
  train::BundleRenderOptions options;
  options.lowPass = source->lowPass();
  const train::PartScore moving = train::partsCeiling(*source, train, test, options);
  EXPECT_EQ(moving.level, test.maskLevels());
  EXPECT_EQ(moving.match.truthLabels.size(), 7u);
  EXPECT_GE(moving.match.meanIoU, 0.8);

  struct Still : train::DeformationSource {
    const train::DeformationSource& of;
    explicit Still(const train::DeformationSource& s) : of(s) {}
    const GaussianCloud& canonical() const override { return of.canonical(); }
    train::DeformedState at(double t) const override {
      train::DeformedState s = of.at(t);
      const GaussianCloud& c = of.canonical();
      for (size_t i = 0; i < c.size(); ++i) s.positions[i] = c.position(i);
      return s;
    }
    std::string description() const override { return "still"; }
    float lowPass() const override { return of.lowPass(); }
  };
  const train::PartScore still = train::partsCeiling(Still(*source), train, test, options);
  EXPECT_LT(still.match.meanIoU, moving.match.meanIoU - 0.3);

  read.masks = false;
  EXPECT_THROW(train::partsCeiling(*source, dataset::readSplit(data, "train", read), test, options),
               std::invalid_argument);
}
