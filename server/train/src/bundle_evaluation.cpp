#include "mhg/train/bundle_evaluation.h"

#include <algorithm>
#include <stdexcept>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/train/image_tensor.h"

namespace mhg::train {

BundlePoser::BundlePoser(const networks::Model& model, networks::MotionMode mode)
    : model_(model), mode_(mode), tree_(std::make_shared<const MotionTree>(model.bundle.tree)) {
  if (!model_.networks) throw std::invalid_argument("the bundle has no node networks");
  if (mode_ == networks::MotionMode::PerGaussian) {
    const GaussianCloud& c = model_.bundle.cloud;
    stack_ = networks::NetworkStack(model_.networks->config(), model_.networks->size());
    stack_->load(*model_.networks);
    stack_->to(torch::kFloat64);
    nodeOf_ = torch::tensor(std::vector<int64_t>(c.nodeIds.begin(), c.nodeIds.end()), torch::kInt64);
    canonical_ =
        torch::from_blob(const_cast<float*>(c.positions.data()), {static_cast<int64_t>(c.size()), 3}, torch::kFloat32)
            .to(torch::kFloat64);
  }
}

GaussianCloud BundlePoser::at(double t) const {
  const GaussianCloud& c = model_.bundle.cloud;
  GaussianCloud out = c;
  auto move = [&](size_t i, const Quat& q, const Vec3& shift) {
    out.setPosition(i, (q * c.position(i).cast<double>() + shift).cast<float>());
    const float* r = &c.rotations[4 * i];
    out.setRotation(i, (q * Quat(r[0], r[1], r[2], r[3]).normalized()).cast<float>());
  };
  if (mode_ == networks::MotionMode::PerNode) {
    const MotionEngine engine(tree_, model_.networks);
    ControlState state;
    state.nodes.resize(static_cast<size_t>(tree_->size()));
    // Played once: a view at t = 1 is the clip's last pose, which looping would wrap to t = 0.
    state.playback.loop = false;
    MotionFrame frame;
    engine.evaluate(t, state, &frame);
    for (size_t i = 0; i < c.size(); ++i) {
      const Rigid& g = frame.nodes[static_cast<size_t>(c.nodeIds[i])].global;
      move(i, g.q, g.t);
    }
    return out;
  }
  torch::NoGradGuard guard;
  const networks::RigidBatch m = networks::hierarchyMotion(stack_, model_.networks->normalization(), *tree_, nodeOf_,
                                                           canonical_, t, networks::MotionMode::PerGaussian);
  const torch::Tensor q = m.q.contiguous(), s = m.t.contiguous();
  const auto qa = q.accessor<double, 2>();
  const auto sa = s.accessor<double, 2>();
  for (size_t i = 0; i < c.size(); ++i) {
    const int64_t k = static_cast<int64_t>(i);
    move(i, Quat(qa[k][0], qa[k][1], qa[k][2], qa[k][3]).normalized(), Vec3(sa[k][0], sa[k][1], sa[k][2]));
  }
  return out;
}

namespace {

splat::RenderOptions renderOptions(const BundleRenderOptions& o, bool nodeIds) {
  splat::RenderOptions r;
  r.background = o.background;
  r.lowPass = o.lowPass;
  r.nodeIds = nodeIds;
  return r;
}

}  // namespace

SplitScore evaluateBundle(const BundlePoser& poser, const dataset::Split& split, const BundleRenderOptions& options,
                          const std::function<void(size_t, const torch::Tensor&)>& onView) {
  const splat::RenderOptions r = renderOptions(options, false);
  return evaluateRenders(
      split, options.background,
      [&](const dataset::View& v) { return imageTensor(splat::render(poser.at(v.time), v.camera, r)); }, onView);
}

namespace {

// The node drawn at each pixel against the finest true level, over the split's views, as the
// masks are drawn: the part of the largest contribution where the object covers half the
// pixel; mask ids are node id + 1, 0 the background.
PartScore scoreParts(const std::function<GaussianCloud(double)>& pose, const dataset::Split& split,
                     const BundleRenderOptions& options) {
  if (split.maskLevels() < 1) throw std::invalid_argument("the split has no part masks to score against");
  PartScore s;
  s.level = split.maskLevels();
  const splat::RenderOptions r = renderOptions(options, true);
  std::vector<int> predicted, truth;
  for (const dataset::View& v : split.views) {
    const Image img = splat::render(pose(v.time), v.camera, r);
    const std::vector<int32_t>& mask = v.masks.back();
    for (size_t p = 0; p < mask.size(); ++p) {
      const int mine = img.nodeId[p] >= 0 && img.alpha[p] >= 0.5f ? img.nodeId[p] : -1;
      const int theirs = mask[p] - 1;
      if (mine < 0 && theirs < 0) continue;
      predicted.push_back(mine);
      truth.push_back(theirs);
    }
  }
  s.match = cluster::matchParts(predicted, truth);
  return s;
}

// The source's Gaussians at t, each labelled with `labels` (as node ids).
GaussianCloud posedSource(const DeformationSource& source, double t, const std::vector<int32_t>& labels) {
  GaussianCloud c = source.canonical();
  const DeformedState at = source.at(t);
  for (size_t i = 0; i < c.size(); ++i) {
    c.setPosition(i, at.positions[i]);
    c.setRotation(i, at.rotations[i]);
  }
  c.nodeIds = labels;
  return c;
}

}  // namespace

PartScore scoreBundleParts(const BundlePoser& poser, const dataset::Split& split, const BundleRenderOptions& options) {
  return scoreParts([&](double t) { return poser.at(t); }, split, options);
}

PartScore partsCeiling(const DeformationSource& source, const dataset::Split& train, const dataset::Split& split,
                       const BundleRenderOptions& options) {
  if (train.maskLevels() < 1) throw std::invalid_argument("the training split has no part masks to label from");
  const size_t n = source.canonical().size();
  // Each Gaussian's own index as its "node": the render then names the Gaussian drawn most.
  std::vector<int32_t> self(n);
  for (size_t i = 0; i < n; ++i) self[i] = static_cast<int32_t>(i);
  const splat::RenderOptions r = renderOptions(options, true);
  std::vector<std::vector<int64_t>> votes(n);
  for (const dataset::View& v : train.views) {
    const Image img = splat::render(posedSource(source, v.time, self), v.camera, r);
    const std::vector<int32_t>& mask = v.masks.back();
    for (size_t p = 0; p < mask.size(); ++p) {
      const int32_t g = img.nodeId[p];
      if (g < 0 || img.alpha[p] < 0.5f || mask[p] < 1) continue;
      std::vector<int64_t>& mine = votes[static_cast<size_t>(g)];
      if (mine.size() < static_cast<size_t>(mask[p])) mine.resize(static_cast<size_t>(mask[p]), 0);
      ++mine[static_cast<size_t>(mask[p] - 1)];
    }
  }
  std::vector<int32_t> labels(n, -1);
  for (size_t i = 0; i < n; ++i)
    if (!votes[i].empty())
      labels[i] = static_cast<int32_t>(std::max_element(votes[i].begin(), votes[i].end()) - votes[i].begin());
  return scoreParts([&](double t) { return posedSource(source, t, labels); }, split, options);
}

}  // namespace mhg::train
