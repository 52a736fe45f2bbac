#include "mhg/imaging/image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace mhg {

double psnr(const Image& a, const Image& b) {
  if (a.width != b.width || a.height != b.height || a.color.size() != b.color.size())
    throw std::invalid_argument("psnr: images of different sizes");
  double sum = 0.0;
  for (size_t i = 0; i < a.color.size(); ++i) {
    const double d = std::clamp(a.color[i], 0.0f, 1.0f) - std::clamp(b.color[i], 0.0f, 1.0f);
    sum += d * d;
  }
  const double mse = sum / static_cast<double>(a.color.size());
  return mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
}

}  // namespace mhg
