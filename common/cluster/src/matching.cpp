#include "mhg/cluster/matching.h"

#include <algorithm>
#include <limits>
#include <map>
#include <stdexcept>

namespace mhg::cluster {

std::vector<int> minimumCostAssignment(const std::vector<double>& cost, size_t rows, size_t cols) {
  if (cost.size() != rows * cols) throw std::invalid_argument("assignment: cost is not rows x cols");
  // Shortest augmenting paths with potentials (Kuhn-Munkres) on a square matrix padded with
  // zeros: a padded row or column is "unassigned".
  const size_t n = std::max(rows, cols);
  auto c = [&](size_t i, size_t j) { return i < rows && j < cols ? cost[i * cols + j] : 0.0; };
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0), v(n + 1, 0);
  std::vector<size_t> p(n + 1, 0), way(n + 1, 0);  // p[j]: the row (1-based) holding column j
  for (size_t i = 1; i <= n; ++i) {
    p[0] = i;
    size_t j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const size_t i0 = p[j0];
      double delta = inf;
      size_t j1 = 0;
      for (size_t j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = c(i0 - 1, j - 1) - u[i0] - v[j];
        if (cur < minv[j]) minv[j] = cur, way[j] = j0;
        if (minv[j] < delta) delta = minv[j], j1 = j;
      }
      for (size_t j = 0; j <= n; ++j) {
        if (used[j]) u[p[j]] += delta, v[j] -= delta;
        else minv[j] -= delta;
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const size_t j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> out(rows, -1);
  for (size_t j = 1; j <= n; ++j)
    if (p[j] >= 1 && p[j] - 1 < rows && j - 1 < cols) out[p[j] - 1] = static_cast<int>(j - 1);
  return out;
}

PartMatch matchParts(const std::vector<int>& predicted, const std::vector<int>& truth) {
  if (predicted.size() != truth.size())
    throw std::invalid_argument("part matching: " + std::to_string(predicted.size()) + " predicted labels for " +
                                std::to_string(truth.size()) + " true ones");
  std::map<int, size_t> t, q;
  for (int l : truth)
    if (l >= 0) t.emplace(l, 0);
  for (int l : predicted)
    if (l >= 0) q.emplace(l, 0);
  size_t k = 0;
  for (auto& [l, i] : t) i = k++;
  k = 0;
  for (auto& [l, i] : q) i = k++;
  const size_t rows = t.size(), cols = q.size();
  std::vector<double> both(rows * cols, 0), sizeT(rows, 0), sizeQ(cols, 0);
  for (size_t e = 0; e < truth.size(); ++e) {
    const bool inT = truth[e] >= 0, inQ = predicted[e] >= 0;
    if (inT) ++sizeT[t[truth[e]]];
    if (inQ) ++sizeQ[q[predicted[e]]];
    if (inT && inQ) ++both[t[truth[e]] * cols + q[predicted[e]]];
  }
  std::vector<double> cost(rows * cols);
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < cols; ++j) {
      const double inter = both[i * cols + j];
      cost[i * cols + j] = -(inter / (sizeT[i] + sizeQ[j] - inter));
    }
  const std::vector<int> a = minimumCostAssignment(cost, rows, cols);
  PartMatch m;
  std::vector<int> predictedLabels(cols);
  for (auto& [l, j] : q) predictedLabels[j] = l;
  for (auto& [l, i] : t) {
    m.truthLabels.push_back(l);
    const int j = a[i];
    const double iou = j >= 0 ? -cost[i * cols + static_cast<size_t>(j)] : 0.0;
    m.matched.push_back(j >= 0 && iou > 0 ? predictedLabels[static_cast<size_t>(j)] : -1);
    m.iou.push_back(iou);
    m.meanIoU += iou;
  }
  if (rows > 0) m.meanIoU /= static_cast<double>(rows);
  return m;
}

}  // namespace mhg::cluster
