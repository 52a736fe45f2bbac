#include "mhg/train/mask_parts.h"

#include <algorithm>
#include <map>
#include <stdexcept>

#include "mhg/cluster/nearest.h"
#include "mhg/train/deform_model.h"
#include "mhg/train/mask_term.h"
#include "mhg/train/rasterize.h"

namespace mhg::train {

MaskVotes maskVotes(const DeformationSource& source, const dataset::Split& split, int level, float lowPass) {
  if (level < 1 || level > split.maskLevels())
    throw std::invalid_argument("parts from masks: the split has no mask level " + std::to_string(level) + " (it has " +
                                std::to_string(split.maskLevels()) + ")");
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size();
  // The mask ids of the level, each a class.
  std::map<int, int> classOf;
  for (const dataset::View& v : split.views)
    for (int32_t id : v.masks[static_cast<size_t>(level - 1)])
      if (id > 0) classOf.emplace(id, 0);
  int classes = 0;
  for (auto& [id, k] : classOf) k = classes++;
  // votes[i * classes + k]: the weight Gaussian i has in the pixels of class k, summed over the
  // views. The render is linear in the Gaussians' colours, so that weight is the gradient of
  // the rendered image against a colour, read three classes at a time.
  std::vector<double> votes(n * static_cast<size_t>(std::max(classes, 1)), 0.0);
  torch::NoGradGuard outer;
  const GaussianTensors base = deformed(CanonicalGaussians::fromCloud(c), DeformNet(nullptr), 0.0);
  RasterOptions ro;
  ro.lowPass = lowPass;
  for (const dataset::View& v : split.views) {
    GaussianTensors g = posedAt(base, source.at(v.time));
    const std::vector<int32_t>& mask = v.masks[static_cast<size_t>(level - 1)];
    for (int first = 0; first < classes; first += 3) {
      torch::AutoGradMode grad(true);
      g.sh = torch::zeros({static_cast<int64_t>(n), 1, 3}, torch::kFloat32).requires_grad_(true);
      RenderAux aux;
      const torch::Tensor image = rasterize(g, v.camera, ro, &aux);
      // Pixels the object covers by half or more, as the masks are drawn.
      torch::Tensor target = torch::zeros_like(image);
      const auto covered = aux.alpha.accessor<float, 2>();
      auto t = target.accessor<float, 3>();
      const int w = static_cast<int>(image.size(1));
      for (size_t p = 0; p < mask.size(); ++p) {
        if (mask[p] <= 0) continue;
        const int k = classOf[mask[p]] - first, y = static_cast<int>(p) / w, x = static_cast<int>(p) % w;
        if (k >= 0 && k < 3 && covered[y][x] >= 0.5f) t[y][x][k] = 1;
      }
      (image * target).sum().backward();
      const auto d = g.sh.grad().accessor<float, 3>();
      for (size_t i = 0; i < n; ++i)
        for (int k = 0; k < 3 && first + k < classes; ++k)
          votes[i * static_cast<size_t>(classes) + static_cast<size_t>(first + k)] += d[static_cast<int64_t>(i)][0][k];
    }
  }
  MaskVotes out;
  out.id.assign(n, -1);
  out.share.assign(n, 0.0f);
  out.weight.assign(n, 0.0f);
  std::map<int, int> idOfClass;
  for (auto& [maskId, k] : classOf) idOfClass[k] = maskId;
  for (size_t i = 0; i < n && classes > 0; ++i) {
    const double* row = &votes[i * static_cast<size_t>(classes)];
    const int best = static_cast<int>(std::max_element(row, row + classes) - row);
    if (row[best] <= 0) continue;
    out.id[i] = idOfClass[best];
    double sum = 0;
    for (int k = 0; k < classes; ++k) sum += std::max(row[k], 0.0);
    out.share[i] = static_cast<float>(row[best] / sum);
    out.weight[i] = static_cast<float>(sum);
  }
  return out;
}

MaskParts partsFromMasks(const DeformationSource& source, const dataset::Split& split, int level, float lowPass) {
  const GaussianCloud& c = source.canonical();
  const size_t n = c.size();
  const std::vector<int> id = maskVotes(source, split, level, lowPass).id;
  std::vector<float> shown;
  std::vector<size_t> shownIndex;
  for (size_t i = 0; i < n; ++i) {
    if (id[i] < 0) continue;
    shownIndex.push_back(i);
    const Vec3f x = c.position(i);
    shown.insert(shown.end(), {x.x(), x.y(), x.z()});
  }
  MaskParts out;
  std::map<int, int> partOfId;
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
