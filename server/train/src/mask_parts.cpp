#include "mhg/train/mask_parts.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "mhg/cluster/nearest.h"
#include "mhg/splat/rasterizer.h"

namespace mhg::train {

MaskParts partsFromMasks(const DeformationSource& source, const dataset::Split& split, int level, float lowPass) {
  if (level < 1 || level > split.maskLevels())
    throw std::invalid_argument("parts from masks: the split has no mask level " + std::to_string(level) + " (it has " +
                                std::to_string(split.maskLevels()) + ")");
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size();
  GaussianCloud posed = c;
  posed.nodeIds.resize(n);
  for (size_t i = 0; i < n; ++i) posed.nodeIds[i] = static_cast<int32_t>(i);  // the render names the Gaussian
  splat::RenderOptions ro;
  ro.nodeIds = true;
  ro.lowPass = lowPass;
  std::vector<std::map<int, int>> votes(n);
  for (const dataset::View& v : split.views) {
    const DeformedState at = source.at(v.time);
    for (size_t i = 0; i < n; ++i) {
      posed.setPosition(i, at.positions[i]);
      posed.setRotation(i, at.rotations[i]);
    }
    const Image img = splat::render(posed, v.camera, ro);
    const std::vector<int32_t>& mask = v.masks[static_cast<size_t>(level - 1)];
    for (size_t p = 0; p < mask.size(); ++p)
      if (mask[p] > 0 && img.nodeId[p] >= 0 && img.alpha[p] >= 0.5f) ++votes[static_cast<size_t>(img.nodeId[p])][mask[p]];
  }
  MaskParts out;
  std::map<int, int> partOfId;
  std::vector<int> id(n, -1);
  std::vector<float> shown;
  std::vector<size_t> shownIndex;
  for (size_t i = 0; i < n; ++i) {
    if (votes[i].empty()) continue;
    id[i] = std::max_element(votes[i].begin(), votes[i].end(), [](auto& a, auto& b) { return a.second < b.second; })->first;
    shownIndex.push_back(i);
    const Vec3f x = c.position(i);
    shown.insert(shown.end(), {x.x(), x.y(), x.z()});
  }
  out.shown = n ? static_cast<double>(shownIndex.size()) / static_cast<double>(n) : 0;
  if (shownIndex.empty()) throw std::invalid_argument("parts from masks: no pixel of any mask shows a Gaussian");
  for (size_t i : shownIndex)
    if (!partOfId.count(id[i])) partOfId[id[i]] = 0;
  for (auto& [maskId, part] : partOfId) {
    part = out.parts++;
    out.maskIdOfPart.push_back(maskId);
  }
  out.labels.assign(n, -1);
  for (size_t i : shownIndex) out.labels[i] = partOfId[id[i]];
  // The unshown take their nearest shown Gaussian's label.
  std::vector<float> queries;
  std::vector<size_t> unshown;
  for (size_t i = 0; i < n; ++i)
    if (id[i] < 0) {
      const Vec3f x = c.position(i);
      queries.insert(queries.end(), {x.x(), x.y(), x.z()});
      unshown.push_back(i);
    }
  const std::vector<uint32_t> nearest = cluster::nearestPoints(shown.data(), shownIndex.size(), queries.data(), unshown.size(), 3);
  for (size_t k = 0; k < unshown.size(); ++k) out.labels[unshown[k]] = out.labels[shownIndex[nearest[k]]];
  return out;
}

}  // namespace mhg::train
