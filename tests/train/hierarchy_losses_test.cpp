// The decomposition's regularisers against their formulas, written out as loops over pairs,
// Gaussians and edges (include/mhg/train/hierarchy_losses.h says how they are normalised).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "mhg/math/so3.h"
#include "mhg/train/hierarchy_losses.h"

using namespace mhg;

namespace {

// root(0) -> uc 1 -> rc 2 -> nc 3, and an empty rc node 4 under the root.
MotionTree chain() {
  std::vector<MotionNode> n(5);
  const EdgeType e[5] = {EdgeType::Root, EdgeType::Unconstrained, EdgeType::Rigid, EdgeType::NonRigid, EdgeType::Rigid};
  const int parent[5] = {-1, 0, 1, 2, 0};
  for (int i = 0; i < 5; ++i) {
    n[i].id = i;
    n[i].parent = parent[i];
    n[i].layer = i == 4 ? 1 : i;
    n[i].edge = e[i];
    n[i].name = "n" + std::to_string(i);
  }
  return MotionTree(n);
}

train::LocalPredictions randomPredictions(int gaussians) {
  torch::manual_seed(3);
  train::LocalPredictions p;
  p.nodeOf = torch::randint(0, 4, {gaussians}, torch::kInt64);  // node 4 stays empty
  p.rotation = torch::randn({gaussians, 3}, torch::kFloat64) * 0.7;
  p.center = torch::randn({gaussians, 3}, torch::kFloat64);
  p.translation = torch::randn({gaussians, 3}, torch::kFloat64) * 0.3;
  return p;
}

Vec3 row(const torch::Tensor& t, int64_t i) { return Vec3(t[i][0].item<double>(), t[i][1].item<double>(), t[i][2].item<double>()); }

}  // namespace

TEST(HierarchyLosses, SpatialConsistencyIsTheMeanPairDistance) {
  const MotionTree tree = chain();
  const train::LocalPredictions p = randomPredictions(60);
  const std::vector<double> alpha = train::paperAlpha(tree);
  EXPECT_EQ(alpha, (std::vector<double>{0, 0, 0.05, 0.05, 0.05}));
  const double scale = 1.7;
  double total = 0;
  int used = 0;
  for (int node = 0; node < 5; ++node) {
    double sum = 0;
    int n = 0;
    for (int64_t i = 0; i < 60; ++i) {
      if (p.nodeOf[i].item<int64_t>() != node) continue;
      ++n;
      for (int64_t j = 0; j < 60; ++j)
        if (p.nodeOf[j].item<int64_t>() == node) sum += (row(p.center, i) - row(p.center, j)).squaredNorm();
    }
    if (n == 0) continue;
    total += alpha[node] * sum / (double(n) * n) / (scale * scale);
    ++used;
  }
  EXPECT_NEAR(train::spatialConsistency(p, alpha, scale).item<double>(), total / used, 1e-12);
}

TEST(HierarchyLosses, TemporalConsistencyIsTheSpreadOfRotationAndTranslation) {
  const train::LocalPredictions p = randomPredictions(50);
  const double scale = 0.5;
  double total = 0;
  int used = 0;
  for (int node = 0; node < 5; ++node) {
    Vec3 mr = Vec3::Zero(), mt = Vec3::Zero();
    int n = 0;
    for (int64_t i = 0; i < 50; ++i)
      if (p.nodeOf[i].item<int64_t>() == node) mr += row(p.rotation, i), mt += row(p.translation, i), ++n;
    if (n == 0) continue;
    mr /= n;
    mt /= n;
    double v = 0;
    for (int64_t i = 0; i < 50; ++i)
      if (p.nodeOf[i].item<int64_t>() == node)
        v += (row(p.rotation, i) - mr).squaredNorm() + (row(p.translation, i) - mt).squaredNorm() / (scale * scale);
    total += v / n;
    ++used;
  }
  EXPECT_NEAR(train::temporalConsistency(p, 5, scale).item<double>(), total / used, 1e-12);
  // Equal predictions in every node: nothing to pay.
  train::LocalPredictions same = p;
  same.rotation = torch::ones_like(p.rotation) * 0.2;
  same.translation = torch::zeros_like(p.translation);
  EXPECT_NEAR(train::temporalConsistency(same, 5, scale).item<double>(), 0, 1e-15);
}

TEST(HierarchyLosses, OrthogonalityFallsAsChildTurnsAwayFromParent) {
  const MotionTree tree = chain();
  train::LocalPredictions p = randomPredictions(80);
  double total = 0;
  int edges = 0;
  std::vector<Vec3> mean(5, Vec3::Zero());
  std::vector<int> count(5, 0);
  for (int64_t i = 0; i < 80; ++i) {
    const int64_t n = p.nodeOf[i].item<int64_t>();
    mean[n] += row(p.rotation, i);
    ++count[n];
  }
  for (const MotionNode& n : tree.nodes()) {
    if (n.parent < 0 || !count[n.id] || !count[n.parent]) continue;
    const Quat rp = so3::exp(mean[n.parent] / count[n.parent]), rc = so3::exp(mean[n.id] / count[n.id]);
    // |log R|_F of the skew matrix [w]x is sqrt(2) |w|.
    total += std::exp(-std::sqrt(2.0) * so3::log(rp.conjugate() * rc).norm());
    ++edges;
  }
  EXPECT_EQ(edges, 3) << "the empty node's edge takes no part";
  EXPECT_NEAR(train::hierarchicalOrthogonality(p, tree).item<double>(), total / edges, 1e-9);
  // A child turning exactly as its parent costs the most, 1 per edge; and it has a gradient.
  p.rotation = torch::full({80, 3}, 0.3, torch::kFloat64).requires_grad_(true);
  const torch::Tensor same = train::hierarchicalOrthogonality(p, tree);
  EXPECT_NEAR(same.item<double>(), 1.0, 1e-9);
  same.backward();
  EXPECT_TRUE(torch::isfinite(p.rotation.grad()).all().item<bool>());
}
