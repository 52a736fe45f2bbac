#pragma once
// Parts from instance masks (paper Sec. 3.2 takes its segmentation from masks): each training
// view's mask of one level votes, at every pixel the object covers by half or more, for each
// Gaussian by the weight it has in that pixel (the Gaussians posed at the view's time); the
// render is linear in the Gaussians' colours, so the weights are read as the gradient of the
// rendered image against them, three mask ids per pass. A Gaussian takes the id of most
// weight; one no pixel shows takes the label of its nearest labelled Gaussian in canonical
// space. This is the first step of the paper's ID features trained with a linear classifier
// from zero (per-pixel weights times the one-hot masks), without the iterations after it.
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

struct MaskVotes {
  std::vector<int> id;      // per Gaussian: the mask id of most weight, -1 where no pixel shows it
  std::vector<float> share; // that id's share of the Gaussian's weight over the masked pixels
  std::vector<float> weight; // the Gaussian's weight over the masked pixels, summed over the views
};

// `split`: views with masks; `level`: 1 (coarse) .. split.maskLevels() (fine). Throws
// std::invalid_argument when the split has no masks of that level.
MaskVotes maskVotes(const DeformationSource& source, const dataset::Split& split, int level, float lowPass);
// The votes made parts.
MaskParts partsFromMasks(const DeformationSource& source, const dataset::Split& split, int level, float lowPass);

}  // namespace mhg::train
