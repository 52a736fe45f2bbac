#pragma once
// Includes LibTorch. The mask term of decomposition (ours, profile mask_weight): a few nodes'
// Gaussians rendered one per colour channel (colour 1 in its node's channel, every other
// Gaussian black but still occluding) against where the view's mask shows those nodes' parts;
// the L1 mean over the pixels and channels counted. Its gradient moves, shrinks and fades
// Gaussians that draw another node's part (the learned arm's palm drawn over the finger
// bases) and grows those that draw their own.
#include <torch/torch.h>

#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/train/deform_model.h"
#include "mhg/train/deformation_source.h"
#include "mhg/train/rasterize.h"

namespace mhg::train {

// `base` (the canonical Gaussians as tensors) posed at `at`'s positions and rotations.
GaussianTensors posedAt(const GaussianTensors& base, const DeformedState& at);

// Per pixel of a mask (ids, 0 background): the node holding its id by `maskIdOfNode` (a mask
// id per node, 0 for none), -1 for the background, -2 for an id no node holds (not counted).
torch::Tensor maskNodeMap(const std::vector<int32_t>& mask, int width, int height, const std::vector<int>& maskIdOfNode);

// `posed`: the Gaussians at the view's time (their sh is replaced); `nodeOf`: [N] int64;
// `nodeAt`: maskNodeMap of the view; `group`: up to three node ids, one per channel.
torch::Tensor maskTerm(GaussianTensors posed, const torch::Tensor& nodeOf, const torch::Tensor& nodeAt,
                       const std::vector<int64_t>& group, const Camera& camera, const RasterOptions& options);

}  // namespace mhg::train
