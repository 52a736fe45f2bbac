#include "mhg/hierarchy/node_network.h"

#include <Eigen/Core>
#include <cmath>
#include <limits>
#include <random>

#include "mhg/math/so3.h"
#include "packed_networks.h"

namespace mhg {

std::string NetworkConfig::validate() const {
  if (positionBands < 0 || positionBands > 16) return "position_bands must be in 0..16";
  if (timeBands < 0 || timeBands > 16) return "time_bands must be in 0..16";
  if (width < 1 || width > 1024) return "width must be in 1..1024";
  if (hiddenLayers < 1 || hiddenLayers > 16) return "hidden_layers must be in 1..16";
  return {};
}

void encodeInput(const NetworkConfig& config, const InputNormalization& norm, const Vec3& x, double tau, float* out) {
  // Band b+1 from band b by the double-angle formulas: one sin and cos per value, not one per
  // band (they were a fifth of a serving step); the error grows 2x a band, 1e-13 at 10 bands.
  const Vec3 u = (x - norm.center) / norm.scale;
  int k = 0;
  for (int a = 0; a < 3; ++a) out[k++] = static_cast<float>(u[a]);
  double s[3], c[3];
  for (int a = 0; a < 3; ++a) {
    s[a] = std::sin(u[a]);
    c[a] = std::cos(u[a]);
  }
  for (int b = 0; b < config.positionBands; ++b) {
    for (int a = 0; a < 3; ++a) out[k++] = static_cast<float>(s[a]);
    for (int a = 0; a < 3; ++a) out[k++] = static_cast<float>(c[a]);
    for (int a = 0; a < 3; ++a) {
      const double s2 = 2.0 * s[a] * c[a];
      c[a] = (c[a] - s[a]) * (c[a] + s[a]);
      s[a] = s2;
    }
  }
  out[k++] = static_cast<float>(tau);
  // A frame's nodes share tau unless time-warped: its bands are made once, not once a node.
  thread_local double bandsTau = std::numeric_limits<double>::quiet_NaN();
  thread_local int bandsCount = -1;
  thread_local float bands[32];  // 2 x timeBands, at most 16 (NetworkConfig::validate)
  if (tau != bandsTau || config.timeBands != bandsCount) {
    double st = std::sin(tau), ct = std::cos(tau);
    for (int b = 0; b < config.timeBands; ++b) {
      bands[2 * b] = static_cast<float>(st);
      bands[2 * b + 1] = static_cast<float>(ct);
      const double s2 = 2.0 * st * ct;
      ct = (ct - st) * (ct + st);
      st = s2;
    }
    bandsTau = tau;
    bandsCount = config.timeBands;
  }
  std::copy(bands, bands + 2 * config.timeBands, out + k);
}

MotionPrediction decodeOutput(const InputNormalization& norm, const float* o) {
  MotionPrediction p;
  p.R = so3::exp(Vec3(o[0], o[1], o[2]));
  p.center = norm.center + norm.scale * Vec3(o[3], o[4], o[5]);
  p.T = norm.scale * Vec3(o[6], o[7], o[8]);
  p.perturbation = norm.scale * Vec3(o[9], o[10], o[11]);
  return p;
}

NetworkBank::NetworkBank(NetworkConfig config, InputNormalization norm, std::vector<NodeNetwork> networks,
                         WeightPrecision precision)
    : config_(config),
      norm_(norm),
      networks_(std::move(networks)),
      packed_(std::make_shared<const PackedNetworks>(networks_, precision)) {}

NetworkBank NetworkBank::withPrecision(WeightPrecision precision) const {
  return NetworkBank(config_, norm_, networks_, precision);
}

WeightPrecision NetworkBank::precision() const { return packed_ ? packed_->precision() : WeightPrecision::Float32; }

void NetworkBank::forward(int node, const float* encoded, float* out) const {
  forwardPacked(*packed_, node, encoded, config_.inputDim(), out);
}

void NetworkBank::forwardReference(int node, const float* encoded, float* out) const {
  using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  const NodeNetwork& net = networks_[node];
  // Two ping-pong buffers; thread_local so concurrent frames never share scratch.
  thread_local Eigen::VectorXf a, b;
  a = Eigen::Map<const Eigen::VectorXf>(encoded, config_.inputDim());
  const size_t last = net.layers.size() - 1;
  for (size_t l = 0; l < net.layers.size(); ++l) {
    const DenseLayer& layer = net.layers[l];
    Eigen::Map<const RowMajor> W(layer.weight.data(), layer.out, layer.in);
    Eigen::Map<const Eigen::VectorXf> bias(layer.bias.data(), layer.out);
    b.noalias() = W * a;
    b += bias;
    if (l != last) b = b.cwiseMax(0.0f);
    a.swap(b);
  }
  Eigen::Map<Eigen::VectorXf>(out, NetworkConfig::kOutputDim) = a;
}

MotionPrediction NetworkBank::predict(int node, const Vec3& x, double tau) const {
  float encoded[256];
  float out[NetworkConfig::kOutputDim];
  encodeInput(config_, norm_, x, tau, encoded);
  forward(node, encoded, out);
  return decodeOutput(norm_, out);
}

std::string NetworkBank::validate() const {
  if (std::string c = config_.validate(); !c.empty()) return c;
  if (!norm_.center.allFinite() || !(norm_.scale > 0.0) || !std::isfinite(norm_.scale))
    return "input normalisation must be finite with a positive scale";
  for (size_t n = 0; n < networks_.size(); ++n) {
    const NodeNetwork& net = networks_[n];
    const std::string where = "network of node " + std::to_string(n);
    if (static_cast<int>(net.layers.size()) != config_.hiddenLayers + 1)
      return where + " has " + std::to_string(net.layers.size()) + " layers, expected " +
             std::to_string(config_.hiddenLayers + 1);
    int in = config_.inputDim();
    for (size_t l = 0; l < net.layers.size(); ++l) {
      const DenseLayer& layer = net.layers[l];
      const int out = l + 1 == net.layers.size() ? NetworkConfig::kOutputDim : config_.width;
      if (layer.in != in || layer.out != out || layer.weight.size() != static_cast<size_t>(in) * out ||
          layer.bias.size() != static_cast<size_t>(out))
        return where + " layer " + std::to_string(l) + " has the wrong shape";
      for (float w : layer.weight)
        if (!std::isfinite(w)) return where + " has a non-finite weight";
      for (float w : layer.bias)
        if (!std::isfinite(w)) return where + " has a non-finite bias";
      in = out;
    }
  }
  return {};
}

NetworkBank NetworkBank::random(const NetworkConfig& config, const InputNormalization& norm, int nodes, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<NodeNetwork> nets(nodes);
  for (NodeNetwork& net : nets) {
    int in = config.inputDim();
    for (int l = 0; l <= config.hiddenLayers; ++l) {
      const bool head = l == config.hiddenLayers;
      DenseLayer layer;
      layer.in = in;
      layer.out = head ? NetworkConfig::kOutputDim : config.width;
      std::normal_distribution<float> dist(0.0f, (head ? 0.1f : 1.0f) * std::sqrt(2.0f / in));
      layer.weight.resize(static_cast<size_t>(layer.in) * layer.out);
      for (float& w : layer.weight) w = dist(rng);
      layer.bias.assign(layer.out, 0.0f);
      in = layer.out;
      net.layers.push_back(std::move(layer));
    }
  }
  return NetworkBank(config, norm, std::move(nets));
}

}  // namespace mhg
