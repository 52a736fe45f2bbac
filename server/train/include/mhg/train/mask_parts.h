#pragma once
// Parts from instance masks (paper Sec. 3.2 takes its segmentation from masks): each training
// view's mask of one level labels, at every pixel the object covers, the Gaussian that
// contributes most there (the rasterizer's largest contribution, the Gaussians posed at the
// view's time). A Gaussian takes the label most pixels gave it; one that no pixel shows takes
// the label of its nearest labelled Gaussian in canonical space. This is the one-hot limit of
// the paper's ID features (a per-pixel argmax instead of a rendered feature and a classifier).
// No LibTorch in this header.
#include <vector>

#include "mhg/dataset/dnerf.h"
#include "mhg/train/deformation_source.h"

namespace mhg::train {

struct MaskParts {
  std::vector<int> labels;        // per Gaussian: its part 0 .. parts-1
  int parts = 0;
  std::vector<int> maskIdOfPart;  // the mask id each part stands for
  double shown = 0;               // share of the Gaussians some pixel labelled
};

// `split`: views with masks; `level`: 1 (coarse) .. split.maskLevels() (fine). Throws
// std::invalid_argument when the split has no masks of that level.
MaskParts partsFromMasks(const DeformationSource& source, const dataset::Split& split, int level, float lowPass);

}  // namespace mhg::train
