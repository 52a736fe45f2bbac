#pragma once
// The node motion networks MLP_uc, MLP_rc, MLP_nc (paper Sec. 3.3) as plain weights, and a
// lean evaluator for serving: at batch size one, per-operation overhead of a tensor library
// dominates, so the server evaluates the same weights on its own kernels (AVX2 + FMA where
// the CPU has them, a portable copy elsewhere), over a layout that streams every node's
// weights in one pass; tested equal to Eigen's products and to LibTorch.
#include <algorithm>
#include <memory>
#include <string>
#include <vector>

#include "mhg/hierarchy/motion_model.h"

namespace mhg {

struct NetworkConfig {
  int positionBands = 4;  // frequencies 2^0..2^(L-1) of the normalised input point
  int timeBands = 6;      // frequencies of the node time
  int width = 64;
  int hiddenLayers = 4;

  // Output layout: rotation as an axis-angle vector (3; R = Exp of it, smooth through any
  // angle, zero is identity), centre (3), translation (3), dP (3).
  static constexpr int kOutputDim = 12;
  int pointInputs() const { return 3 + 6 * positionBands; }  // the encoded point, first in the input
  int inputDim() const { return pointInputs() + 1 + 2 * timeBands; }
  std::string validate() const;
};

// What the serving kernels read the weights as: the trained float32, or binary16 (half the
// bytes to stream, so about twice the nodes a core evaluates in the same time; each weight
// off by at most 2^-11 of itself). Training and the reference path are always float32.
enum class WeightPrecision { Float32, Float16 };

// y = W x + b with W stored row-major (out x in).
struct DenseLayer {
  int in = 0, out = 0;
  std::vector<float> weight;
  std::vector<float> bias;
};

// hiddenLayers ReLU layers of `width`, then a linear head of kOutputDim.
struct NodeNetwork {
  std::vector<DenseLayer> layers;
};

// Positions enter the networks normalised to the scene: (x - center) / scale.
struct InputNormalization {
  Vec3 center = Vec3::Zero();
  double scale = 1.0;

  // The box's centre and half its diagonal: the scene spans about [-1, 1].
  static InputNormalization forBox(const Vec3& boxMin, const Vec3& boxMax) {
    return {0.5 * (boxMin + boxMax), std::max(1e-6, 0.5 * (boxMax - boxMin).norm())};
  }
};

// Positional encoding [u, sin(2^k u), cos(2^k u)]_k of the normalised point, then of tau.
void encodeInput(const NetworkConfig& config, const InputNormalization& norm, const Vec3& x, double tau, float* out);
// Turns a raw network output into a prediction (inverse of the normalisation).
MotionPrediction decodeOutput(const InputNormalization& norm, const float* out);

class PackedNetworks;

class NetworkBank : public LocalMotionModel {
 public:
  NetworkBank() = default;
  NetworkBank(NetworkConfig config, InputNormalization norm, std::vector<NodeNetwork> networks,
              WeightPrecision precision = WeightPrecision::Float32);

  // The same networks served in `precision`; throws std::invalid_argument when a weight
  // cannot be held in it (beyond float16's range). A bank's kernels run on the instruction
  // set mhg::simdLevel() names when it is built (MHG_SIMD is read then).
  NetworkBank withPrecision(WeightPrecision precision) const;
  WeightPrecision precision() const;

  const NetworkConfig& config() const { return config_; }
  const InputNormalization& normalization() const { return norm_; }
  const std::vector<NodeNetwork>& networks() const { return networks_; }
  int size() const { return static_cast<int>(networks_.size()); }

  MotionPrediction predict(int node, const Vec3& x, double tau) const override;
  // Raw outputs (kOutputDim floats) for an already encoded input, on the serving kernels.
  void forward(int node, const float* encoded, float* out) const;
  // The same with Eigen's matrix-vector products: the reference the kernels are tested against.
  void forwardReference(int node, const float* encoded, float* out) const;

  // Empty when every network has the configured shape and finite weights.
  std::string validate() const;

  // Networks of the configured shape with small random weights (He initialisation), so an
  // untrained bank predicts motion near identity.
  static NetworkBank random(const NetworkConfig& config, const InputNormalization& norm, int nodes, unsigned seed);

 private:
  NetworkConfig config_;
  InputNormalization norm_;
  std::vector<NodeNetwork> networks_;
  std::shared_ptr<const PackedNetworks> packed_;  // networks_ laid out for the kernels
};

}  // namespace mhg
