// The D-NeRF/Blender dataset reader and writer, on the real Lego data and on written datasets,
// including every kind of broken dataset a user may hand it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "../support/data_dir.h"
#include "../support/temp_dir.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/dataset/orbit_path.h"
#include "mhg/imaging/orbit.h"
#include "mhg/scene/format_error.h"

using namespace mhg;
namespace fs = std::filesystem;

namespace {

const fs::path kLego = test::dataDir() / "dnerf_lego_100";

std::string errorOf(const std::string& dir, const std::string& split, const dataset::ReadOptions& o = {}) {
  try {
    dataset::readSplit(dir, split, o);
  } catch (const FormatError& e) {
    return e.what();
  }
  return "";
}

// A small split with transparent pixels and two mask levels.
dataset::Split smallSplit() {
  dataset::Split s;
  s.name = "train";
  s.cameraAngleX = 0.7;
  for (int k = 0; k < 3; ++k) {
    dataset::View v;
    v.name = "./train/r_" + std::to_string(k);
    v.time = k / 2.0;
    const double az = 0.5 * k;
    v.camera = Camera::lookAt(Vec3(4 * std::cos(az), 4 * std::sin(az), 1), Vec3::Zero(), Vec3::UnitZ(), 0.7, 8, 6);
    v.image.width = 8;
    v.image.height = 6;
    for (int p = 0; p < 48; ++p) {
      const float a = (p % 5) / 4.0f;
      v.image.alpha.push_back(a);
      for (int c = 0; c < 3; ++c) v.image.color.push_back(a * ((p * (c + 1)) % 7) / 6.0f);  // premultiplied
    }
    v.masks = {std::vector<int32_t>(48, 1), std::vector<int32_t>(48, 0)};
    for (int p = 0; p < 48; ++p) v.masks[1][p] = p % 3;
    s.views.push_back(v);
  }
  return s;
}

}  // namespace

TEST(Dataset, ReadsTheLegoScene) {
  if (!fs::exists(kLego)) GTEST_SKIP() << kLego << " is not there";
  const dataset::Split val = dataset::readSplit(kLego.string(), "val");
  ASSERT_EQ(val.views.size(), 11u);
  EXPECT_EQ(val.width(), 100);
  EXPECT_EQ(val.height(), 100);
  EXPECT_NEAR(val.cameraAngleX, 0.6911, 1e-3);
  EXPECT_EQ(val.maskLevels(), 0);
  EXPECT_DOUBLE_EQ(val.views.front().time, 0.0);
  EXPECT_DOUBLE_EQ(val.views.back().time, 1.0);
  for (size_t k = 1; k < val.views.size(); ++k) EXPECT_GT(val.views[k].time, val.views[k - 1].time);
  for (const dataset::View& v : val.views) {
    EXPECT_NEAR(v.camera.position().norm(), 4.03, 0.1);  // D-NeRF's cameras sit on a sphere
    // The camera looks at the object: the world origin projects near the image centre.
    const Vec3 c = v.camera.toCamera(Vec3::Zero());
    EXPECT_GT(c.z(), 0);
    EXPECT_NEAR(v.camera.fx * c.x() / c.z() + v.camera.cx, 50, 15);
  }
  double sum = 0;
  for (float c : val.views[0].image.color) sum += c;
  EXPECT_GT(sum / val.views[0].image.color.size(), 0.02);  // a bulldozer on black

  const dataset::Split half = dataset::readSplit(kLego.string(), "val", {Vec3f::Zero(), 2, true});
  EXPECT_EQ(half.width(), 50);
  const auto& full = val.views[3].image;
  const auto& small = half.views[3].image;
  const float box = (full.color[3 * (20 * 100 + 30)] + full.color[3 * (20 * 100 + 31)] + full.color[3 * (21 * 100 + 30)] +
                     full.color[3 * (21 * 100 + 31)]) / 4;
  EXPECT_NEAR(small.color[3 * (10 * 50 + 15)], box, 1e-5);
  EXPECT_DOUBLE_EQ(half.views[3].camera.fx, val.views[3].camera.fx / 2);
}

TEST(Dataset, WrittenSplitsReadBackWithBackgroundAndMasks) {
  test::TempDir dir;
  const dataset::Split s = smallSplit();
  dataset::writeSplit(dir.path().string(), s);
  EXPECT_TRUE(fs::exists(dir.path() / "train" / "r_1.png"));
  EXPECT_TRUE(fs::exists(dir.path() / "masks" / "train" / "2" / "r_1.png"));
  const Vec3f bg(0.2f, 0.5f, 1.0f);
  const dataset::Split back = dataset::readSplit(dir.path().string(), "train", {bg, 1, true});
  ASSERT_EQ(back.views.size(), 3u);
  ASSERT_EQ(back.maskLevels(), 2);
  for (size_t k = 0; k < 3; ++k) {
    const dataset::View& a = s.views[k];
    const dataset::View& b = back.views[k];
    EXPECT_EQ(b.name, a.name);
    EXPECT_DOUBLE_EQ(b.time, a.time);
    EXPECT_LT((b.camera.R - a.camera.R).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LT((b.camera.t - a.camera.t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(b.masks, a.masks);
    for (int p = 0; p < 48; ++p) {
      EXPECT_NEAR(b.image.alpha[p], a.image.alpha[p], 1.0f / 255);
      for (int c = 0; c < 3; ++c)  // stored straight, read back over the background
        EXPECT_NEAR(b.image.color[3 * p + c], a.image.color[3 * p + c] + (1 - a.image.alpha[p]) * bg[c], 2.5f / 255);
    }
  }
  EXPECT_EQ(dataset::readSplit(dir.path().string(), "train", {bg, 1, false}).maskLevels(), 0);
}

TEST(Dataset, BrokenDatasetsAreNamed) {
  test::TempDir dir;
  const std::string d = dir.path().string();
  EXPECT_NE(errorOf(d, "train").find("transforms_train.json: missing"), std::string::npos);
  dataset::writeSplit(d, smallSplit());
  const fs::path json = dir.path() / "transforms_train.json";
  const std::string good = [&] {
    std::ifstream in(json);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  auto put = [&](const std::string& text) { std::ofstream(json) << text; };

  put("{\"camera_angle_x\": 0.7, \"frames\": [");
  EXPECT_NE(errorOf(d, "train").find("bad JSON"), std::string::npos);
  put("{\"frames\": []}");
  EXPECT_NE(errorOf(d, "train").find("camera_angle_x"), std::string::npos);
  put("{\"camera_angle_x\": 0.7, \"frames\": []}");
  EXPECT_NE(errorOf(d, "train").find("non-empty frames"), std::string::npos);
  put("{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"./train/r_0\", \"time\": 2, \"transform_matrix\": "
      "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
  EXPECT_NE(errorOf(d, "train").find("frames[0].time must be in [0, 1]"), std::string::npos);
  put("{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"./train/r_0\", \"transform_matrix\": "
      "[[2,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
  EXPECT_NE(errorOf(d, "train").find("does not have a rotation"), std::string::npos);
  put("{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"./train/nope\", \"transform_matrix\": "
      "[[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
  EXPECT_NE(errorOf(d, "train").find("nope.png: missing image"), std::string::npos);
  // Found by fuzz/dnerf_json_fuzz: a frame name too long for a path made the file system throw
  // past the reader (std::filesystem::filesystem_error, not a FormatError).
  put("{\"camera_angle_x\": 0.7, \"frames\": [{\"file_path\": \"./train/" + std::string(5000, 'a') +
      "\", \"transform_matrix\": [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]]}]}");
  EXPECT_NE(errorOf(d, "train").find("cannot be looked up: File name too long"), std::string::npos);

  put(good);
  fs::remove(dir.path() / "masks" / "train" / "1" / "r_2.png");
  EXPECT_NE(errorOf(d, "train").find("r_2.png: missing mask"), std::string::npos);
  EXPECT_EQ(errorOf(d, "train", {Vec3f::Zero(), 1, false}), "");
  // An image of another size than the rest of the split.
  dataset::Split other = smallSplit();
  other.views.resize(1);
  other.views[0].name = "./train/r_1";
  other.views[0].image.width = 6;
  other.views[0].image.height = 8;
  other.views[0].masks.clear();
  dataset::writeSplit((dir.path() / "tmp").string(), other);
  fs::copy_file(dir.path() / "tmp" / "train" / "r_1.png", dir.path() / "train" / "r_1.png",
                fs::copy_options::overwrite_existing);
  EXPECT_NE(errorOf(d, "train", {Vec3f::Zero(), 1, false}).find("r_1.png: is 6x8, the split's first image 8x6"),
            std::string::npos);
  std::ofstream(dir.path() / "train" / "r_1.png") << "not a png";
  EXPECT_NE(errorOf(d, "train", {Vec3f::Zero(), 1, false}).find("not a readable image"), std::string::npos);
  EXPECT_NE(errorOf(d, "train", {Vec3f::Zero(), 0, false}).find("downscale"), std::string::npos);
}

TEST(Dataset, AnOrbitPathCirclesWhatTheCamerasLookAt) {
  const Vec3 target(0.2, -0.1, 0.3);
  dataset::Split split;
  split.name = "val";
  split.cameraAngleX = 0.7;
  const double azimuths[] = {0.3, 1.9, -2.5, 2.8, -0.9}, elevations[] = {0.2, 0.5, 0.35, 0.1, 0.6};
  for (int k = 0; k < 5; ++k) {
    OrbitView o;
    o.target = target;
    o.distance = 4.0 + 0.2 * k;
    o.azimuth = azimuths[k];
    o.elevation = elevations[k];
    o.fovX = split.cameraAngleX;
    dataset::View v;
    v.camera = o.camera(40, 30);
    v.image.width = 40;
    v.image.height = 30;
    split.views.push_back(v);
  }
  EXPECT_LT((dataset::lookAtPoint(split) - target).norm(), 1e-9);

  const std::vector<Camera> path = dataset::orbitPath(split, 4);
  ASSERT_EQ(path.size(), 4u);
  const Vec3 first = split.views.front().camera.position() - target;
  for (size_t k = 0; k < path.size(); ++k) {
    const Vec3 d = path[k].position() - target;
    EXPECT_NEAR(d.norm(), 4.4, 1e-9) << "the mean distance";
    EXPECT_NEAR(std::asin(d.z() / d.norm()), 0.35, 1e-9) << "the mean elevation";
    EXPECT_NEAR(std::remainder(std::atan2(d.y(), d.x()) - std::atan2(first.y(), first.x()) - k * M_PI / 2, 2 * M_PI), 0,
                1e-9)
        << "a quarter turn apart, from the first view's azimuth";
    EXPECT_LT((path[k].toCamera(target).head<2>()).norm(), 1e-9) << "looking at the target";
    EXPECT_EQ(path[k].width, 40);
    EXPECT_EQ(path[k].height, 30);
  }

  // One camera (as Lego's val split, eleven views from one place): its axis's point nearest the origin.
  split.views.resize(1);
  const Vec3 p = dataset::lookAtPoint(split);
  EXPECT_LT(split.views[0].camera.toCamera(p).head<2>().norm(), 1e-6) << "on the axis";
  const Vec3 axis = split.views[0].camera.R.row(2).transpose();
  EXPECT_NEAR(p.dot(axis), 0.0, 1e-6) << "nearest the origin";
  split.views.clear();
  EXPECT_THROW(dataset::orbitPath(split, 4), std::invalid_argument);
}
