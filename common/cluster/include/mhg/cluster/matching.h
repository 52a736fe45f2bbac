#pragma once
// Comparing a segmentation with the truth: the one-to-one matching of predicted and true
// labels that maximises the summed IoU (the Hungarian algorithm), and the mean IoU over the
// true labels it gives, an unmatched true label scoring 0. Labels are per element (pixel or
// Gaussian); a negative label is background / noise and belongs to no part.
#include <cstddef>
#include <vector>

namespace mhg::cluster {

// For a cost matrix of `rows` x `cols` (row-major), the column assigned to each row (-1 where
// rows outnumber columns) minimising the summed cost of the assignment. O(n^3).
std::vector<int> minimumCostAssignment(const std::vector<double>& cost, size_t rows, size_t cols);

struct PartMatch {
  double meanIoU = 0;
  std::vector<int> truthLabels;   // the true labels, ascending
  std::vector<int> matched;       // per true label: the predicted label it is matched to, or -1
  std::vector<double> iou;        // per true label: the IoU with its match (0 unmatched)
};

// `predicted` and `truth` label the same elements. Throws std::invalid_argument on unequal sizes.
PartMatch matchParts(const std::vector<int>& predicted, const std::vector<int>& truth);

}  // namespace mhg::cluster
