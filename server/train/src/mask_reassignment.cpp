#include "mhg/train/mask_reassignment.h"

#include <algorithm>
#include <map>

#include "mhg/train/mask_parts.h"

namespace mhg::train {

MaskReassignment reassignByMasks(const DeformationSource& posed, int nodes, const dataset::Split& split,
                                 const MaskReassignOptions& o, const std::vector<bool>& stay) {
  const GaussianCloud& cloud = posed.canonical();
  const size_t n = cloud.size();
  const MaskVotes votes = maskVotes(posed, split, o.level, o.lowPass);
  MaskReassignment r;
  r.nodeOf = cloud.nodeIds;
  // Each node's part: the id its Gaussians' weight votes for most.
  std::vector<std::map<int, double>> weight(static_cast<size_t>(nodes));
  for (size_t i = 0; i < n; ++i)
    if (votes.id[i] > 0) weight[static_cast<size_t>(cloud.nodeIds[i])][votes.id[i]] += votes.share[i];
  r.maskIdOfNode.assign(static_cast<size_t>(nodes), 0);
  std::map<int, int> nodeOfId;  // the node holding most of each id's weight
  std::map<int, double> most;
  for (int k = 0; k < nodes; ++k) {
    double best = 0;
    for (const auto& [id, w] : weight[static_cast<size_t>(k)])
      if (w > best) best = w, r.maskIdOfNode[static_cast<size_t>(k)] = id;
    const int id = r.maskIdOfNode[static_cast<size_t>(k)];
    if (id > 0 && best > most[id]) most[id] = best, nodeOfId[id] = k;
  }

  // The weight a Gaussian of each node typically has: the median over its Gaussians that vote
  // for its part.
  std::vector<std::vector<float>> weights(static_cast<size_t>(nodes));
  for (size_t i = 0; i < n; ++i)
    if (votes.id[i] > 0 && votes.id[i] == r.maskIdOfNode[static_cast<size_t>(cloud.nodeIds[i])])
      weights[static_cast<size_t>(cloud.nodeIds[i])].push_back(votes.weight[i]);
  std::vector<float> typical(static_cast<size_t>(nodes), 0.0f);
  for (int k = 0; k < nodes; ++k) {
    std::vector<float>& w = weights[static_cast<size_t>(k)];
    if (w.empty()) continue;
    std::nth_element(w.begin(), w.begin() + static_cast<long>(w.size() / 2), w.end());
    typical[static_cast<size_t>(k)] = w[w.size() / 2];
  }

  std::vector<size_t> left(static_cast<size_t>(nodes), 0);
  for (int32_t k : cloud.nodeIds) ++left[static_cast<size_t>(k)];
  for (size_t i = 0; i < n; ++i) {
    const int id = votes.id[i];
    const int own = cloud.nodeIds[i];
    if (id <= 0 || votes.share[i] <= o.share || r.maskIdOfNode[static_cast<size_t>(own)] == id || (i < stay.size() && stay[i]))
      continue;
    const auto to = nodeOfId.find(id);
    if (to == nodeOfId.end() || votes.weight[i] < o.weight * typical[static_cast<size_t>(to->second)]) continue;
    r.nodeOf[i] = to->second;
    --left[static_cast<size_t>(own)], ++left[static_cast<size_t>(to->second)];
  }
  // A node left with too few keeps what it had.
  for (size_t i = 0; i < n; ++i)
    if (r.nodeOf[i] != cloud.nodeIds[i] && left[static_cast<size_t>(cloud.nodeIds[i])] < o.minGaussians) r.nodeOf[i] = cloud.nodeIds[i];

  std::map<std::pair<int, int>, MaskMove> pairs;
  for (size_t i = 0; i < n; ++i) {
    if (r.nodeOf[i] == cloud.nodeIds[i]) continue;
    MaskMove& m = pairs[{cloud.nodeIds[i], r.nodeOf[i]}];
    m.from = cloud.nodeIds[i], m.to = r.nodeOf[i];
    ++m.gaussians;
    m.share += votes.share[i];
    ++r.moved;
  }
  for (auto& [key, m] : pairs) {
    m.share /= static_cast<double>(m.gaussians);
    r.moves.push_back(m);
  }
  return r;
}

}  // namespace mhg::train
