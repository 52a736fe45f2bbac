#include "mhg/train/mask_term.h"

#include <map>
#include <stdexcept>

#include "mhg/scene/gaussian_cloud.h"

namespace mhg::train {

GaussianTensors posedAt(const GaussianTensors& base, const DeformedState& at) {
  const int64_t n = static_cast<int64_t>(at.positions.size());
  GaussianTensors g = base;
  g.means = torch::from_blob(const_cast<Vec3f*>(at.positions.data()), {n, 3}, torch::kFloat32).clone();
  torch::Tensor q = torch::empty({n, 4}, torch::kFloat32);
  float* qd = q.data_ptr<float>();
  for (int64_t i = 0; i < n; ++i) {
    const Quatf& r = at.rotations[static_cast<size_t>(i)];
    qd[4 * i] = r.w(), qd[4 * i + 1] = r.x(), qd[4 * i + 2] = r.y(), qd[4 * i + 3] = r.z();
  }
  g.rotations = q;
  return g;
}

torch::Tensor maskNodeMap(const std::vector<int32_t>& mask, int width, int height, const std::vector<int>& maskIdOfNode) {
  if (mask.size() != static_cast<size_t>(width) * static_cast<size_t>(height))
    throw std::invalid_argument("mask term: the mask has " + std::to_string(mask.size()) + " pixels, the view " +
                                std::to_string(width) + "x" + std::to_string(height));
  std::map<int, int64_t> nodeOfId;
  for (size_t k = 0; k < maskIdOfNode.size(); ++k)
    if (maskIdOfNode[k] > 0) nodeOfId.emplace(maskIdOfNode[k], static_cast<int64_t>(k));
  torch::Tensor t = torch::empty({height, width}, torch::kInt64);
  int64_t* d = t.data_ptr<int64_t>();
  for (size_t p = 0; p < mask.size(); ++p) {
    const auto it = nodeOfId.find(mask[p]);
    d[p] = mask[p] <= 0 ? -1 : it == nodeOfId.end() ? -2 : it->second;
  }
  return t;
}

torch::Tensor maskTerm(GaussianTensors posed, const torch::Tensor& nodeOf, const torch::Tensor& nodeAt,
                       const std::vector<int64_t>& group, const Camera& camera, const RasterOptions& options) {
  if (group.empty() || group.size() > 3) throw std::invalid_argument("mask term: one to three nodes a render");
  // colour = C0 dc + 1/2: 1 in the node's channel, 0 (clamped there) elsewhere.
  const double on = 0.5 / kShC0;
  torch::Tensor dc = torch::full({posed.means.size(0), 1, 3}, -on, posed.means.options());
  torch::Tensor target = torch::zeros({nodeAt.size(0), nodeAt.size(1), 3}, posed.means.options());
  for (size_t c = 0; c < group.size(); ++c) {
    dc.select(2, static_cast<int64_t>(c)).masked_fill_((nodeOf == group[c]).unsqueeze(1), on);
    target.select(2, static_cast<int64_t>(c)).copy_((nodeAt == group[c]).to(target.dtype()));
  }
  posed.sh = dc;
  const torch::Tensor image = rasterize(posed, camera, options);
  const torch::Tensor counted = (nodeAt != -2).unsqueeze(2).to(image.dtype());
  return ((image - target).abs() * counted).sum() / (counted.sum() * static_cast<double>(group.size())).clamp_min(1);
}

}  // namespace mhg::train
