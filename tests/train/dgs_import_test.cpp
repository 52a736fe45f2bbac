// DGS checkpoints (tests/fixtures/dgs, written by make_dgs_fixtures.py with python3-torch):
// imported Gaussians move as DGS's renderer moves them, to 1e-5, for both of DGS's layouts and
// a checkpoint saved from a GPU; broken or foreign checkpoints are refused with the file and
// what is wrong; the pickle reader survives every truncation and random corruption.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <caffe2/serialize/inline_container.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "mhg/scene/format_error.h"
#include "mhg/train/deformation_source.h"
#include "mhg/train/dgs_import.h"
#include "../support/synth_data.h"
#include "../support/temp_dir.h"
#include "torch_pickle.h"

using namespace mhg;
namespace fs = std::filesystem;

namespace {

const fs::path kFixtures = fs::path(MHG_FIXTURES_DIR) / "dgs";

std::vector<float> floats(const nlohmann::json& j) { return j.get<std::vector<float>>(); }

double maxDifference(const torch::Tensor& got, const std::vector<float>& want) {
  const torch::Tensor w = torch::tensor(want).reshape(got.sizes());
  return (got.detach().to(torch::kFloat32) - w).abs().max().item<double>();
}

// Every Gaussian of the fixture at each expected time, through the model and through the
// saved OUT/deform as the hierarchy stages read it.
void expectMovesAsDgs(const std::string& name) {
  const train::DgsCheckpoint c = train::readDgsCheckpoint((kFixtures / name).string());
  const nlohmann::json e = nlohmann::json::parse(std::ifstream(kFixtures / name / "expected.json"));
  test::TempDir dir;
  train::TrainOptions o;
  o.data = dir.path().string();
  o.out = dir.file("out");
  train::importDgs((kFixtures / name).string(), -1, o);
  const auto source = train::openLearnedSource(o.out);
  ASSERT_EQ(source->canonical().size(), static_cast<size_t>(c.model.gaussians.size()));
  for (size_t k = 0; k < e["times"].size(); ++k) {
    const double t = e["times"][k];
    torch::NoGradGuard guard;
    const train::GaussianTensors g = c.model.at(t);
    const torch::Tensor q = g.rotations / g.rotations.norm(2, 1, true);
    EXPECT_LT(maxDifference(g.means, floats(e["positions"][k])), 1e-5) << name << " t=" << t;
    EXPECT_LT(maxDifference(q, floats(e["rotations"][k])), 1e-5) << name << " t=" << t;
    EXPECT_LT(maxDifference(g.scales, floats(e["scales"][k])), 1e-5) << name << " t=" << t;
    const train::DeformedState s = source->at(t);
    std::vector<float> p, r;
    for (size_t i = 0; i < s.positions.size(); ++i) {
      for (int a = 0; a < 3; ++a) p.push_back(s.positions[i][a]);
      for (float v : {s.rotations[i].w(), s.rotations[i].x(), s.rotations[i].y(), s.rotations[i].z()}) r.push_back(v);
    }
    EXPECT_LT(maxDifference(torch::tensor(p), floats(e["positions"][k])), 1e-5) << name << " t=" << t;
    EXPECT_LT(maxDifference(torch::tensor(r), floats(e["rotations"][k])), 1e-5) << name << " t=" << t;
  }
  // The network moves them: a reader that dropped it would fail above, but say so plainly.
  const torch::Tensor still = c.model.gaussians.means;
  EXPECT_GT(maxDifference(still, floats(e["positions"][1])), 1e-3) << name;
}

std::string error(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

std::string readFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void writeFile(const fs::path& p, const std::string& bytes) {
  fs::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << bytes;
}

// A copy of a fixture whose deform.pth is `bytes`.
fs::path withDeform(const test::TempDir& dir, const std::string& bytes) {
  const fs::path copy = dir.path() / "model";
  fs::remove_all(copy);
  fs::copy(kFixtures / "blender", copy, fs::copy_options::recursive);
  writeFile(copy / "deform" / "iteration_7000" / "deform.pth", bytes);
  return copy;
}

}  // namespace

TEST(DgsImport, TheBlenderLayoutSavedOnAGpuMovesGaussiansAsDgs) {
  const train::DgsCheckpoint c = train::readDgsCheckpoint((kFixtures / "blender").string());
  EXPECT_EQ(c.iteration, 7000) << "the latest iteration with both files (3000's deform.pth is not a checkpoint)";
  EXPECT_TRUE(c.whiteBackground);
  const train::DeformNetConfig& n = c.model.profile.network;
  EXPECT_EQ(n.layers, 8);
  EXPECT_EQ(n.width, 64);
  EXPECT_EQ(n.timeBands, 6);
  EXPECT_EQ(n.timeNetWidth, 256);
  EXPECT_EQ(n.timeNetOutputs, 30);
  EXPECT_EQ(c.model.profile.shDegree, 3);
  expectMovesAsDgs("blender");
}

TEST(DgsImport, TheOtherDatasetsLayoutMovesGaussiansAsDgs) {
  const train::DgsCheckpoint c = train::readDgsCheckpoint((kFixtures / "dynamic").string());
  EXPECT_EQ(c.iteration, 40000);
  EXPECT_EQ(c.model.profile.network.timeNetWidth, 0);
  EXPECT_EQ(c.model.profile.network.timeBands, 10);
  EXPECT_EQ(c.model.profile.shDegree, 1);
  expectMovesAsDgs("dynamic");
}

TEST(DgsImport, ForeignNetworksAndMissingIterationsAreRefusedByName) {
  std::string e = error([] { train::readDgsCheckpoint((kFixtures / "six_dof").string()); });
  EXPECT_NE(e.find("deform.pth"), std::string::npos) << e;
  EXPECT_NE(e.find("6-DoF"), std::string::npos) << e;
  e = error([] { train::readDgsCheckpoint((kFixtures / "bad_shape").string()); });
  EXPECT_NE(e.find("'gaussian_rotation."), std::string::npos) << e;
  EXPECT_NE(e.find("has 4"), std::string::npos) << e;
  e = error([] { train::readDgsCheckpoint((kFixtures / "blender").string(), 3000); });
  EXPECT_NE(e.find("no iteration 3000"), std::string::npos) << e;
  e = error([] { train::readDgsCheckpoint(kFixtures.string()); });
  EXPECT_NE(e.find("DGS model folder"), std::string::npos) << e;
}

TEST(DgsImport, BrokenArchivesAreRefusedNamingTheFile) {
  test::TempDir dir;
  const std::string good = readFile(kFixtures / "blender" / "deform" / "iteration_7000" / "deform.pth");
  ASSERT_GT(good.size(), 10000u);
  for (const size_t keep : {size_t{0}, size_t{100}, good.size() / 3, good.size() / 2, good.size() - 30, good.size() - 1}) {
    const fs::path model = withDeform(dir, good.substr(0, keep));
    const std::string e = error([&] { train::readDgsCheckpoint(model.string()); });
    EXPECT_NE(e.find("deform.pth"), std::string::npos) << "kept " << keep << " bytes: " << e;
  }
  const fs::path model = withDeform(dir, "PK\x03\x04 but no archive");
  EXPECT_NE(error([&] { train::readDgsCheckpoint(model.string()); }).find("not a PyTorch zip archive"), std::string::npos);
}

TEST(DgsImport, ThePickleReaderSurvivesTruncationAndCorruption) {
  caffe2::serialize::PyTorchStreamReader reader(
      (kFixtures / "blender" / "deform" / "iteration_7000" / "deform.pth").string());
  auto [data, size] = reader.getRecord("data.pkl");
  const std::string pickle(static_cast<const char*>(data.get()), size);
  const auto whole = mhg::networks::detail::unpickleStateDict(pickle);
  ASSERT_EQ(whole.size(), 2u * (2 + 8 + 3)) << "the time network's, eight layers' and three heads' weights and biases";
  EXPECT_EQ(whole.front().first, "timenet.0.weight");
  EXPECT_EQ(whole.front().second.sizes, (std::vector<int64_t>{256, 13}));
  for (size_t keep = 0; keep < pickle.size(); ++keep)
    EXPECT_THROW(mhg::networks::detail::unpickleStateDict(pickle.substr(0, keep)), std::runtime_error) << keep;
  std::mt19937 rng(5);
  int refused = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::string bad = pickle;
    for (int k = 1 + trial % 3; k-- > 0;) bad[rng() % bad.size()] = static_cast<char>(rng());
    try {
      mhg::networks::detail::unpickleStateDict(bad);  // a corrupted name or number may still parse
    } catch (const std::runtime_error&) {
      ++refused;
    }
  }
  EXPECT_GT(refused, 100);
}

TEST(DgsImport, AnImportIsKeptReplacedOrRefusedAndCannotBeResumedAsTraining) {
  test::TempDir dir;
  train::TrainOptions o;
  o.data = dir.path().string();
  o.out = dir.file("out");
  const std::string blender = (kFixtures / "blender").string(), dynamic = (kFixtures / "dynamic").string();
  EXPECT_FALSE(train::importDgs(blender, -1, o).kept);
  EXPECT_NE(error([&] { train::importDgs(blender, -1, o); }).find("already holds a model"), std::string::npos);
  o.resume = true;
  EXPECT_TRUE(train::importDgs(blender, -1, o).kept);
  EXPECT_NE(error([&] { train::importDgs(dynamic, -1, o); }).find("another import"), std::string::npos);
  o.resume = false;
  o.overwrite = true;
  EXPECT_FALSE(train::importDgs(dynamic, -1, o).kept);
  EXPECT_EQ(train::loadDeformModel(o.out).gaussians.size(), 32);
  // Training cannot continue a model that has no training state.
  o.data = test::synthGroundTruth(dir, "pendulum", 1);
  o.overwrite = false;
  o.resume = true;
  o.profile = train::TrainProfile::paper();
  const std::string e = error([&] { train::trainDeform(o); });
  EXPECT_NE(e.find("was imported"), std::string::npos) << e;
}
