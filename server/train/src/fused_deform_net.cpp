#include "fused_deform_net.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <stdexcept>
#include <string>
#include <utility>

#include "mhg/math/simd.h"

namespace mhg::train::detail {
namespace {

// Every matrix the kernels touch has its columns padded to a multiple of kStripColumns, so the
// kernels' vectors need no edge cases. The padding holds zeros in the weights and the
// encodings, so padded columns compute zeros and take no gradient.
constexpr int kStripColumns = 16;
constexpr int kHeadColumns = 16;  // dx (3), drotation (4), dscale (3), padding
constexpr int kHeadOutputs = 10;
constexpr int kBlock = 64;  // points per block: a block's activations stay in L2
int padded(int n) { return (n + kStripColumns - 1) / kStripColumns * kStripColumns; }

// One input of a layer: `k` padded columns of each activation row from `rowOffset`, multiplied
// by the rows of its forward weights from `weightOffset`; its weight gradient starts at column
// `gradOffset` of the layer's padded fan-in.
struct Piece {
  int k = 0, rowOffset = 0, weightOffset = 0, gradOffset = 0;
};

// A block's activation rows: [encoding (encPitch) | layer 0 | layer 1 | ...], each layer
// `width` (padded) wide. Weights are packed per layer: `forward` (fan-in x width, input-major,
// the pieces stacked), `backward` (width x width, output-major: the hidden input's part only).
struct BlockLayout {
  int layers = 0, width = 0, encPitch = 0, rowPitch = 0;
  std::vector<std::vector<Piece>> pieces;
  std::vector<const float*> forward, backward, bias;
  const float *headForward = nullptr, *headBackward = nullptr, *headBias = nullptr;
  int hidden(int l) const { return encPitch + l * width; }
};

// Offsets of each gradient in one flat buffer, weights output-major over the padded fan-in.
struct GradLayout {
  std::vector<int> weight, bias, fanIn;
  int headWeight = 0, headBias = 0, total = 0;
};

#define MHG_SIMD_KERNELS "deform_net_kernels.inc"
#include "mhg/math/simd_instances.inc"

struct Kernels {
  decltype(&portable::forwardBlock) forward;
  decltype(&portable::backwardBlock) backward;
};

Kernels kernels() {
#ifdef MHG_AVX2_KERNELS
  if (wideSimd()) return {&avx2::forwardBlock, &avx2::backwardBlock};
#endif
  return {&portable::forwardBlock, &portable::backwardBlock};
}

// The network's weights packed for the kernels, with the layout that goes with them.
class PackedNet {
 public:
  PackedNet(const DeformNetConfig& c, const std::vector<torch::Tensor>& params) : config_(c) {
    const int L = c.layers, W = padded(c.width), D = c.inputDim(), Dp = padded(D);
    layout_.layers = L;
    layout_.width = W;
    layout_.encPitch = Dp;
    layout_.rowPitch = Dp + L * W;
    forward_.resize(L);
    backward_.resize(L);
    bias_.resize(L);
    layout_.pieces.resize(L);
    for (int l = 0; l < L; ++l) {
      const torch::Tensor w = params[2 * l].detach().contiguous(), b = params[2 * l + 1].detach().contiguous();
      const float* wp = w.data_ptr<float>();
      const int fanIn = static_cast<int>(w.size(1));
      struct Input {
        int sourceColumn, columns;  // of the PyTorch weight
        Piece piece;
      };
      std::vector<Input> inputs;
      if (l == 0)
        inputs.push_back({0, D, {Dp, 0, 0, 0}});
      else
        inputs.push_back({0, c.width, {W, layout_.hidden(l - 1), 0, 0}});
      if (l == c.skipLayer()) inputs.push_back({c.width, D, {Dp, 0, W * W, W}});
      int rows = 0;
      for (const Input& in : inputs) rows += in.piece.k;
      forward_[l].assign(static_cast<size_t>(rows) * W, 0.f);
      for (const Input& in : inputs) {
        for (int k = 0; k < in.columns; ++k)
          for (int j = 0; j < c.width; ++j)
            forward_[l][static_cast<size_t>(in.piece.weightOffset) + k * W + j] = wp[j * fanIn + in.sourceColumn + k];
        layout_.pieces[l].push_back(in.piece);
      }
      if (l > 0) {
        backward_[l].assign(static_cast<size_t>(W) * W, 0.f);
        for (int j = 0; j < c.width; ++j)
          for (int k = 0; k < c.width; ++k) backward_[l][j * W + k] = wp[j * fanIn + k];
      }
      bias_[l].assign(W, 0.f);
      std::copy(b.data_ptr<float>(), b.data_ptr<float>() + c.width, bias_[l].begin());
      grads_.weight.push_back(grads_.total);
      grads_.fanIn.push_back(rows);
      grads_.total += W * rows;
      grads_.bias.push_back(grads_.total);
      grads_.total += W;
    }
    headForward_.assign(static_cast<size_t>(W) * kHeadColumns, 0.f);
    headBackward_.assign(static_cast<size_t>(kHeadColumns) * W, 0.f);
    headBias_.assign(kHeadColumns, 0.f);
    int j0 = 0;
    for (int h = 0; h < 3; ++h) {
      const torch::Tensor w = params[2 * L + 2 * h].detach().contiguous();
      const torch::Tensor b = params[2 * L + 2 * h + 1].detach().contiguous();
      const float *wp = w.data_ptr<float>(), *bp = b.data_ptr<float>();
      for (int j = 0; j < w.size(0); ++j, ++j0) {
        for (int k = 0; k < c.width; ++k) {
          headForward_[k * kHeadColumns + j0] = wp[j * c.width + k];
          headBackward_[j0 * W + k] = wp[j * c.width + k];
        }
        headBias_[j0] = bp[j];
      }
    }
    grads_.headWeight = grads_.total;
    grads_.total += kHeadColumns * W;
    grads_.headBias = grads_.total;
    grads_.total += kHeadColumns;
    for (int l = 0; l < L; ++l) {
      layout_.forward.push_back(forward_[l].data());
      layout_.backward.push_back(backward_[l].data());
      layout_.bias.push_back(bias_[l].data());
    }
    layout_.headForward = headForward_.data();
    layout_.headBackward = headBackward_.data();
    layout_.headBias = headBias_.data();
  }

  const BlockLayout& layout() const { return layout_; }
  const GradLayout& grads() const { return grads_; }

  // The flat gradient buffer as the parameters' gradients, in their order and shapes.
  std::vector<torch::Tensor> unpack(const float* g) const {
    const DeformNetConfig& c = config_;
    const int L = c.layers, W = layout_.width, D = c.inputDim();
    std::vector<torch::Tensor> out;
    for (int l = 0; l < L; ++l) {
      const int fanIn = c.fanIn(l);
      torch::Tensor w = torch::empty({c.width, fanIn});
      float* wp = w.data_ptr<float>();
      const Piece& first = layout_.pieces[l][0];
      const int firstReal = l == 0 ? D : c.width;
      for (int j = 0; j < c.width; ++j) {
        const float* row = g + grads_.weight[l] + static_cast<size_t>(j) * grads_.fanIn[l];
        for (int k = 0; k < firstReal; ++k) wp[j * fanIn + k] = row[first.gradOffset + k];
        if (layout_.pieces[l].size() > 1)
          for (int k = 0; k < D; ++k) wp[j * fanIn + c.width + k] = row[layout_.pieces[l][1].gradOffset + k];
      }
      out.push_back(w);
      out.push_back(torch::from_blob(const_cast<float*>(g + grads_.bias[l]), {c.width}).clone());
    }
    int j0 = 0;
    for (int rows : {3, 4, 3}) {
      torch::Tensor w = torch::empty({rows, c.width}), b = torch::empty({rows});
      for (int j = 0; j < rows; ++j, ++j0) {
        for (int k = 0; k < c.width; ++k)
          w.data_ptr<float>()[j * c.width + k] = g[grads_.headWeight + static_cast<size_t>(j0) * W + k];
        b.data_ptr<float>()[j] = g[grads_.headBias + j0];
      }
      out.push_back(w);
      out.push_back(b);
    }
    return out;
  }

 private:
  DeformNetConfig config_;
  BlockLayout layout_;
  GradLayout grads_;
  std::vector<std::vector<float>> forward_, backward_, bias_;
  std::vector<float> headForward_, headBackward_, headBias_;
};

// [v, sin(2^k v), cos(2^k v)] for k < bands, written at `out` as positionalEncoding orders them
// (the `dims` values, then their sines and cosines band by band). The sines and cosines of the higher bands come by the
// double-angle formulas in double, exact to float precision.
void encode(const float* v, int dims, int bands, float* out) {
  for (int d = 0; d < dims; ++d) {
    out[d] = v[d];
    double s = std::sin(static_cast<double>(v[d])), co = std::cos(static_cast<double>(v[d]));
    for (int k = 0; k < bands; ++k) {
      out[dims + 2 * dims * k + d] = static_cast<float>(s);
      out[dims + 2 * dims * k + dims + d] = static_cast<float>(co);
      const double s2 = 2 * s * co, c2 = (co - s) * (co + s);
      s = s2;
      co = c2;
    }
  }
}

// The activations' buffer, reused while no autograd graph still holds it. A fresh one each
// iteration would be mapped and faulted in anew (glibc maps blocks over 32 MiB, the size of
// 27K points' activations): the process keeps one buffer, and only a forward whose previous
// buffer is still saved for a backward gets a new one of its own.
torch::Tensor activationBuffer(int64_t rows, int64_t pitch) {
  static std::mutex mutex;
  static torch::Tensor kept;
  std::lock_guard<std::mutex> lock(mutex);
  const int64_t need = rows * pitch;
  if (kept.defined() && kept.storage().use_count() > 1) return torch::empty({rows, pitch});
  if (!kept.defined() || kept.numel() < need) kept = torch::empty({need + need / 4});  // room to grow
  return kept.narrow(0, 0, need).view({rows, pitch});
}

int threadsFor(int64_t blocks) {
  return static_cast<int>(std::max<int64_t>(1, std::min<int64_t>(blocks, at::get_num_threads())));
}

struct FusedDeformFn : torch::autograd::Function<FusedDeformFn> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& x, double t, int64_t layers,
                               int64_t width, int64_t positionBands, int64_t timeBands,
                               at::TensorList params) {  // a TensorList, so autograd sees each one
    const DeformNetConfig c{static_cast<int>(layers), static_cast<int>(width), static_cast<int>(positionBands),
                            static_cast<int>(timeBands)};
    const PackedNet net(c, params.vec());
    const BlockLayout& L = net.layout();
    const int64_t n = x.size(0);
    // Every row's encoding columns are written below, padding included; the layers' columns
    // are all written by the forward.
    torch::Tensor act = activationBuffer(n, L.rowPitch);
    torch::Tensor out = torch::empty({n, kHeadOutputs});
    const torch::Tensor xc = x.contiguous();
    const float* xp = xc.data_ptr<float>();
    float* ap = act.data_ptr<float>();
    float* op = out.data_ptr<float>();
    const int timeOffset = 3 * (1 + 2 * c.positionBands);
    const int timeDims = 1 + 2 * c.timeBands;
    std::vector<float> timeCode(timeDims);
    const float tf = static_cast<float>(t);
    encode(&tf, 1, c.timeBands, timeCode.data());
    const int encoded = c.inputDim();
    const Kernels k = kernels();
    const int64_t blocks = (n + kBlock - 1) / kBlock;
#pragma omp parallel for schedule(static) num_threads(threadsFor(blocks))
    for (int64_t b = 0; b < blocks; ++b) {
      const int64_t r0 = b * kBlock;
      const int rows = static_cast<int>(std::min<int64_t>(kBlock, n - r0));
      float* blockAct = ap + r0 * L.rowPitch;
      for (int r = 0; r < rows; ++r) {
        float* row = blockAct + static_cast<size_t>(r) * L.rowPitch;
        encode(xp + (r0 + r) * 3, 3, c.positionBands, row);
        std::memcpy(row + timeOffset, timeCode.data(), sizeof(float) * timeDims);
        std::memset(row + encoded, 0, sizeof(float) * (L.encPitch - encoded));
      }
      float head[kBlock * kHeadColumns];
      k.forward(L, rows, blockAct, head);
      for (int r = 0; r < rows; ++r)
        std::memcpy(op + (r0 + r) * kHeadOutputs, head + r * kHeadColumns, sizeof(float) * kHeadOutputs);
    }
    ctx->save_for_backward(params.vec());
    ctx->saved_data["act"] = act;
    ctx->saved_data["config"] = std::vector<int64_t>{layers, width, positionBands, timeBands};
    return out;
  }

  static torch::autograd::variable_list backward(torch::autograd::AutogradContext* ctx,
                                                 torch::autograd::variable_list gradOutputs) {
    const std::vector<int64_t> cv = ctx->saved_data["config"].toIntVector();
    const DeformNetConfig c{static_cast<int>(cv[0]), static_cast<int>(cv[1]), static_cast<int>(cv[2]),
                            static_cast<int>(cv[3])};
    const PackedNet net(c, ctx->get_saved_variables());
    const BlockLayout& L = net.layout();
    const GradLayout& G = net.grads();
    // Taken out of the node, so the buffer is free for the next forward as soon as this
    // backward ends, however long the graph itself lives.
    const auto saved = ctx->saved_data.find("act");
    if (saved == ctx->saved_data.end())
      throw std::runtime_error("the fused deformation network's backward runs once per forward (no retain_graph)");
    const torch::Tensor act = saved->second.toTensor();
    ctx->saved_data.erase(saved);
    const torch::Tensor dOut = gradOutputs[0].contiguous();
    const int64_t n = dOut.size(0);
    const float* ap = act.data_ptr<float>();
    const float* gp = dOut.data_ptr<float>();
    const int64_t blocks = (n + kBlock - 1) / kBlock;
    const int threads = threadsFor(blocks);
    std::vector<float> partial(static_cast<size_t>(threads) * G.total, 0.f);
    const Kernels k = kernels();
#pragma omp parallel num_threads(threads)
    {
      const int id = omp_get_thread_num();
      float* grads = partial.data() + static_cast<size_t>(id) * G.total;
      std::vector<float> scratch(2 * kBlock * static_cast<size_t>(L.width));
      float dHead[kBlock * kHeadColumns];
#pragma omp for schedule(static)
      for (int64_t b = 0; b < blocks; ++b) {
        const int64_t r0 = b * kBlock;
        const int rows = static_cast<int>(std::min<int64_t>(kBlock, n - r0));
        for (int r = 0; r < rows; ++r) {
          float* row = dHead + r * kHeadColumns;
          std::memcpy(row, gp + (r0 + r) * kHeadOutputs, sizeof(float) * kHeadOutputs);
          std::fill(row + kHeadOutputs, row + kHeadColumns, 0.f);
        }
        k.backward(L, rows, ap + r0 * L.rowPitch, dHead, scratch.data(), G, grads);
      }
    }
    for (int id = 1; id < threads; ++id)
      for (int i = 0; i < G.total; ++i) partial[i] += partial[static_cast<size_t>(id) * G.total + i];
    torch::autograd::variable_list grads{torch::Tensor(), torch::Tensor(), torch::Tensor(),
                                         torch::Tensor(), torch::Tensor(), torch::Tensor()};
    for (torch::Tensor& g : net.unpack(partial.data())) grads.push_back(g);
    return grads;
  }
};

}  // namespace

bool fusedDeformApplies(const torch::Tensor& x) {
  return x.device().is_cpu() && x.scalar_type() == torch::kFloat32 && !x.requires_grad() && x.dim() == 2 &&
         x.size(1) == 3;
}

torch::Tensor fusedDeformForward(const torch::Tensor& x, double t, const DeformNetConfig& c,
                                 const std::vector<torch::Tensor>& params) {
  return FusedDeformFn::apply(x, t, c.layers, c.width, c.positionBands, c.timeBands, at::TensorList(params));
}

}  // namespace mhg::train::detail
