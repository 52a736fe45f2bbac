#include "mhg/train/image_tensor.h"

namespace mhg::train {

torch::Tensor imageTensor(const splat::RenderedImage& img) {
  return torch::from_blob(const_cast<float*>(img.color.data()), {img.height, img.width, 3}, torch::kFloat32).clone();
}

splat::RenderedImage toImage(const torch::Tensor& t) {
  const torch::Tensor c = t.detach().clamp(0, 1).to(torch::kFloat32).contiguous();
  splat::RenderedImage img;
  img.height = static_cast<int>(c.size(0));
  img.width = static_cast<int>(c.size(1));
  img.color.assign(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
  img.alpha.assign(static_cast<size_t>(img.width) * img.height, 1.0f);
  return img;
}

}  // namespace mhg::train
