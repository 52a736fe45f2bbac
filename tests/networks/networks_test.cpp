// The LibTorch side of the node networks: the serving path gives the same outputs, the
// archive (torch.save's format) round-trips, reads the module archives of older bundles and
// rejects corrupt files, and built-in scenes fit their motion.
#include <caffe2/serialize/inline_container.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "../support/temp_dir.h"
#include "mhg/scene/format_error.h"
#include "mhg/networks/archive.h"
#include "mhg/networks/built_in.h"
#include "mhg/networks/network_stack.h"
#include "mhg/networks/state_dict.h"

using namespace mhg;
using namespace mhg::networks;

TEST(NetworkStack, EigenServingPathMatchesLibTorch) {
  torch::manual_seed(3);
  NetworkConfig config;
  const int nodes = 9;
  NetworkStack net(config, nodes);
  // Perturb the biases too, so every parameter is exercised.
  {
    torch::NoGradGuard g;
    for (auto& p : net->parameters()) p.add_(torch::randn_like(p) * 0.05);
  }
  const InputNormalization norm{Vec3(0.1, -0.2, 0.3), 0.7};
  const NetworkBank bank = net->toBank(norm);
  ASSERT_EQ(bank.validate(), "");
  const int batch = 17;
  torch::Tensor x = torch::randn({nodes, batch, config.inputDim()});
  const torch::Tensor y = net->forward(x).detach();
  float out[NetworkConfig::kOutputDim];
  double worst = 0.0;
  for (int n = 0; n < nodes; ++n)
    for (int b = 0; b < batch; ++b) {
      torch::Tensor in = x[n][b].contiguous();
      bank.forward(n, in.data_ptr<float>(), out);
      for (int k = 0; k < NetworkConfig::kOutputDim; ++k)
        worst = std::max(worst, static_cast<double>(std::abs(out[k] - y[n][b][k].item<float>())));
    }
  EXPECT_LT(worst, 1e-5);
  // And back: loading the bank into a fresh stack reproduces the outputs.
  NetworkStack other(config, nodes);
  other->load(bank);
  EXPECT_LT((other->forward(x) - y).abs().max().item<float>(), 1e-6);
}

TEST(NetworkArchive, RoundTripAndCorruptFiles) {
  test::TempDir dir;
  const NetworkConfig config;
  const InputNormalization norm;
  const NetworkBank bank = NetworkBank::random(config, norm, 5, 11);
  const std::string path = dir.file("networks.pt");
  writeNetworks(path, bank);
  const NetworkBank back = readNetworks(path, config, norm, 5);
  for (int n = 0; n < 5; ++n)
    for (size_t l = 0; l < bank.networks()[n].layers.size(); ++l) {
      EXPECT_EQ(back.networks()[n].layers[l].weight, bank.networks()[n].layers[l].weight);
      EXPECT_EQ(back.networks()[n].layers[l].bias, bank.networks()[n].layers[l].bias);
    }
  auto expectRejected = [&](const std::string& p, int nodes, const NetworkConfig& c, const std::string& needle) {
    try {
      readNetworks(p, c, norm, nodes);
      FAIL() << "accepted, expected " << needle;
    } catch (const FormatError& e) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expectRejected(path, 6, config, "has shape");  // a hierarchy of another size
  NetworkConfig wide = config;
  wide.width = 32;
  expectRejected(path, 5, wide, "has shape");
  expectRejected(dir.file("absent.pt"), 5, config, "missing");
  std::filesystem::copy_file(path, dir.file("cut.pt"));
  std::filesystem::resize_file(dir.file("cut.pt"), std::filesystem::file_size(path) / 2);
  expectRejected(dir.file("cut.pt"), 5, config, "not a PyTorch zip archive");
  {
    std::ofstream out(dir.file("text.pt"));
    out << "not a zip archive at all";
  }
  expectRejected(dir.file("text.pt"), 5, config, "not a PyTorch zip archive");
}

TEST(NetworkArchive, IsTorchSaveOfADictAndStillReadsModuleArchives) {
  test::TempDir dir;
  NetworkConfig config;
  config.width = 8;
  config.hiddenLayers = 2;
  const InputNormalization norm;
  const NetworkBank bank = NetworkBank::random(config, norm, 3, 5);
  const std::string path = dir.file("networks.pt");
  writeNetworks(path, bank);
  {
    // torch.save's layout (a dict pickled in data.pkl, storages in data/N), no TorchScript.
    caffe2::serialize::PyTorchStreamReader reader(path);
    EXPECT_TRUE(reader.hasRecord("data.pkl"));
    EXPECT_FALSE(reader.hasRecord("constants.pkl"));
  }
  const auto tensors = readStateDict(path);
  ASSERT_EQ(tensors.size(), 6u);
  EXPECT_EQ(tensors[0].first, "layer0.weight");
  EXPECT_EQ(tensors[0].second.sizes(), torch::IntArrayRef({3, 8, config.inputDim()}));

  // A module archive, as bundles were written before: the same networks come back.
  {
    torch::serialize::OutputArchive archive;
    for (const auto& [name, t] : tensors) archive.write(name, t);
    archive.save_to(dir.file("module.pt"));
  }
  const NetworkBank old = readNetworks(dir.file("module.pt"), config, norm, 3);
  for (int n = 0; n < 3; ++n)
    for (size_t l = 0; l < bank.networks()[n].layers.size(); ++l)
      EXPECT_EQ(old.networks()[n].layers[l].weight, bank.networks()[n].layers[l].weight);

  // Found by fuzz/networks_fuzz: a module archive (of float64 tensors) whose compressed code
  // decodes to garbage made LibTorch's module loader throw std::runtime_error, which escaped
  // the reader as no FormatError. The code is not compiled now: the tensors are read, and
  // refused for their type.
  NetworkConfig small;
  small.positionBands = 1;
  small.timeBands = 1;
  small.width = 4;
  small.hiddenLayers = 1;
  const std::string damaged = std::string(MHG_FIXTURES_DIR) + "/networks/module_code_damaged.pt";
  try {
    readNetworks(damaged, small, norm, 2);
    FAIL() << "accepted a damaged module archive";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("layer 0 is not float32"), std::string::npos) << e.what();
  }
}

TEST(BuiltInModel, FitsTheAnalyticMotionAndCachesIt) {
  test::TempDir dir;
  BuiltInOptions o;
  o.scene = "robot_arm";
  o.gaussians = 2000;
  o.shDegree = 0;
  o.cacheDir = dir.file("cache");
  std::vector<std::string> log;
  FitReport report;
  const Model first = builtInModel(o, [&](const std::string& m) { log.push_back(m); }, &report);
  // The served networks reproduce the analytic motion closely along the whole chain.
  EXPECT_LT(report.meanRotationErrorDeg, 0.5);
  EXPECT_LT(report.maxRotationErrorDeg, 3.0);
  EXPECT_LT(report.meanPositionError, 0.005);
  EXPECT_LT(report.maxPositionError, 0.03);
  EXPECT_LT(report.seconds, 60.0);
  EXPECT_NE(first.bundle.provenance.find("rotation_error_deg_max"), std::string::npos);

  log.clear();
  const Model second = builtInModel(o, [&](const std::string& m) { log.push_back(m); });
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("loaded fitted built-in scene from cache"), std::string::npos) << log.front();
  EXPECT_EQ(second.networks->networks()[3].layers[2].weight, first.networks->networks()[3].layers[2].weight);
  EXPECT_EQ(second.bundle.cloud.positions, first.bundle.cloud.positions);

  // A damaged cache entry is refitted, not served.
  for (const auto& e : std::filesystem::directory_iterator(o.cacheDir))
    std::filesystem::resize_file(e.path() / "networks.pt", 10);
  log.clear();
  o.fitSteps = 1500;
  builtInModel(o, [&](const std::string& m) { log.push_back(m); });
  ASSERT_FALSE(log.empty());
  EXPECT_NE(log.front().find("cache entry unusable"), std::string::npos) << log.front();
}
