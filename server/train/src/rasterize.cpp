#include "mhg/train/rasterize.h"

#include <ATen/Parallel.h>
#include <omp.h>

#include <cmath>
#include <mutex>
#include <stdexcept>

#include "mhg/splat/differentiable.h"

namespace mhg::train {
namespace {

using torch::autograd::AutogradContext;
using torch::autograd::tensor_list;

// The one backend so far; a CUDA one would sit beside it, picked by device.
template <typename T>
struct CpuBackend {
  torch::Tensor means, scales, rotations, opacities, sh;  // contiguous copies kept alive for backward
  int degree = 0;
  explicit CpuBackend(int threads)
      : workers(threads > 0 ? threads : at::get_num_threads()), rasterizer(workers, openMpPool) {}
  int workers;
  splat::DifferentiableRasterizer<T> rasterizer;

  // A backend no pending graph holds, so its buffers are reused instead of reallocated
  // (and page-faulted in) every iteration.
  static std::shared_ptr<CpuBackend> acquire(int threads) {
    static std::mutex mutex;
    static std::vector<std::shared_ptr<CpuBackend>> pool;
    std::lock_guard<std::mutex> lock(mutex);
    const int want = threads > 0 ? threads : at::get_num_threads();
    for (const auto& b : pool)
      if (b.use_count() == 1 && b->workers == want) return b;
    auto b = std::make_shared<CpuBackend>(threads);
    if (pool.size() < 8) pool.push_back(b);
    return b;
  }

  // LibTorch's own OpenMP threads: with a second pool of std::threads, OpenMP's waiting
  // workers would spin against the rasterizer's on the same cores.
  static void openMpPool(int workers, const std::function<void(int)>& body) {
#pragma omp parallel num_threads(workers)
    body(omp_get_thread_num());
  }
};

template <typename T>
torch::Tensor fromVector(const std::vector<T>& v, std::initializer_list<int64_t> shape) {
  const auto dtype = std::is_same_v<T, double> ? torch::kFloat64 : torch::kFloat32;
  return torch::from_blob(const_cast<T*>(v.data()), torch::IntArrayRef(shape), dtype).clone();
}

template <typename T>
struct Rasterize : torch::autograd::Function<Rasterize<T>> {
  static tensor_list forward(AutogradContext* ctx, torch::Tensor means, torch::Tensor scales, torch::Tensor rotations,
                             torch::Tensor opacities, torch::Tensor sh, torch::Tensor /*means2D: only its gradient*/,
                             const Camera* camera, const RasterOptions* options) {
    auto backend = CpuBackend<T>::acquire(options->threads);
    backend->means = means.contiguous();
    backend->scales = scales.contiguous();
    backend->rotations = rotations.contiguous();
    backend->opacities = opacities.contiguous();
    backend->sh = sh.contiguous();
    const int64_t n = means.size(0), K = sh.size(1);
    backend->degree = static_cast<int>(std::lround(std::sqrt(static_cast<double>(K)))) - 1;
    splat::SplatInputs<T> in{static_cast<size_t>(n),          backend->degree,
                             backend->means.template data_ptr<T>(),     backend->scales.template data_ptr<T>(),
                             backend->rotations.template data_ptr<T>(), backend->opacities.template data_ptr<T>(),
                             backend->sh.template data_ptr<T>()};
    const Vec3f& b = options->background;
    const T bg[3] = {T(b[0]), T(b[1]), T(b[2])};
    const std::vector<T>& image = backend->rasterizer.forward(in, *camera, bg, T(options->lowPass));
    const std::vector<uint8_t>& visible = backend->rasterizer.visible();
    ctx->saved_data["backend"] = c10::IValue::make_capsule(c10::make_intrusive<Holder>(backend));
    ctx->saved_data["n"] = n;
    ctx->saved_data["K"] = K;
    auto vis = torch::from_blob(const_cast<uint8_t*>(visible.data()), {n}, torch::kUInt8).clone().to(torch::kBool);
    auto alpha = fromVector(backend->rasterizer.alpha(), {camera->height, camera->width});
    ctx->mark_non_differentiable({vis, alpha});
    return {fromVector(image, {camera->height, camera->width, 3}), vis, alpha};
  }

  static tensor_list backward(AutogradContext* ctx, tensor_list grads) {
    const auto capsule = ctx->saved_data["backend"].toCapsule();
    auto backend = std::static_pointer_cast<CpuBackend<T>>(static_cast<Holder*>(capsule.get())->backend);
    const int64_t n = ctx->saved_data["n"].toInt(), K = ctx->saved_data["K"].toInt();
    const torch::Tensor dImage = grads[0].contiguous();
    std::vector<T> dColor(dImage.template data_ptr<T>(), dImage.template data_ptr<T>() + dImage.numel());
    const splat::SplatGradients<T>& g = backend->rasterizer.backward(dColor);
    return {fromVector(g.means, {n, 3}),
            fromVector(g.scales, {n, 3}),
            fromVector(g.rotations, {n, 4}),
            fromVector(g.opacities, {n, 1}),
            fromVector(g.sh, {n, K, 3}),
            fromVector(g.means2D, {n, 2}),
            torch::Tensor(),
            torch::Tensor()};
  }

  // Keeps the backend (and its saved state) alive between forward and backward.
  struct Holder : torch::CustomClassHolder {
    explicit Holder(std::shared_ptr<void> b) : backend(std::move(b)) {}
    std::shared_ptr<void> backend;
  };
};

void checkInputs(const GaussianTensors& g) {
  const int64_t n = g.means.size(0);
  auto expect = [&](const torch::Tensor& t, std::initializer_list<int64_t> shape, const char* name) {
    if (!t.defined() || t.sizes() != torch::IntArrayRef(shape))
      throw std::invalid_argument(std::string("rasterize: ") + name + " has the wrong shape");
    if (t.scalar_type() != g.means.scalar_type() || t.device() != g.means.device())
      throw std::invalid_argument(std::string("rasterize: ") + name + " differs in dtype or device");
  };
  if (g.means.dim() != 2 || g.means.size(1) != 3) throw std::invalid_argument("rasterize: means must be (N, 3)");
  expect(g.scales, {n, 3}, "scales");
  expect(g.rotations, {n, 4}, "rotations");
  expect(g.opacities, {n, 1}, "opacities");
  if (g.sh.dim() != 3 || g.sh.size(0) != n || g.sh.size(2) != 3)
    throw std::invalid_argument("rasterize: sh must be (N, K, 3)");
  const int64_t K = g.sh.size(1);
  if (K != 1 && K != 4 && K != 9 && K != 16) throw std::invalid_argument("rasterize: sh must have 1, 4, 9 or 16 coefficients");
  expect(g.sh, {n, K, 3}, "sh");
  if (!g.means.device().is_cpu())
    throw std::invalid_argument("rasterize: no rasterizer backend for device " + g.means.device().str());
}

}  // namespace

torch::Tensor rasterize(const GaussianTensors& g, const Camera& camera, const RasterOptions& options,
                        RenderAux* aux) {
  checkInputs(g);
  if (!(options.lowPass >= 0 && std::isfinite(options.lowPass)))
    throw std::invalid_argument("rasterize: the low-pass must be a finite number >= 0");
  const int64_t n = g.means.size(0);
  torch::Tensor means2D = torch::zeros({n, 2}, g.means.options().requires_grad(true));
  tensor_list out;
  if (g.means.scalar_type() == torch::kFloat64)
    out = Rasterize<double>::apply(g.means, g.scales, g.rotations, g.opacities, g.sh, means2D, &camera, &options);
  else if (g.means.scalar_type() == torch::kFloat32)
    out = Rasterize<float>::apply(g.means, g.scales, g.rotations, g.opacities, g.sh, means2D, &camera, &options);
  else
    throw std::invalid_argument("rasterize: tensors must be float32 or float64");
  if (aux) {
    aux->means2D = means2D;
    aux->visible = out[1];
    aux->alpha = out[2];
  }
  return out[0];
}

}  // namespace mhg::train
