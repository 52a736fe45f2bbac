#include "mhg/train/image_tensor.h"

namespace mhg::train {

torch::Tensor imageTensor(const Image& img) {
  return torch::from_blob(const_cast<float*>(img.color.data()), {img.height, img.width, 3}, torch::kFloat32).clone();
}

Image toImage(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().clamp(0, 1).to(torch::kFloat32).contiguous();
  Image img;
  img.height = static_cast<int>(c.size(0));
  img.width = static_cast<int>(c.size(1));
  img.color.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  img.alpha.assign(static_cast<size_t>(img.width) * img.height, 1.0f);
  return img;
}

torch::Tensor errorHeatmap(const torch::Tensor& a, const torch::Tensor& b) {
  const torch::Tensor e = (a.detach() - b.detach()).abs().mean(2, true) * 4;  // 0..1 over a difference of 0..0.25
  return torch::cat({(2 * e).clamp(0, 1), (2 * e - 1).clamp(0, 1), torch::zeros_like(e)}, 2);
}

torch::Tensor tile(const std::vector<torch::Tensor>& images, int64_t dim, int64_t gap) {
  std::vector<torch::Tensor> parts;
  for (const torch::Tensor& image : images) {
    if (!parts.empty()) {
      std::vector<int64_t> size = image.sizes().vec();
      size[dim] = gap;
      parts.push_back(torch::ones(size));
    }
    parts.push_back(image.detach());
  }
  return torch::cat(parts, dim);
}

}  // namespace mhg::train
