// mhg-synth: renders a built-in scene as a D-NeRF dataset with full ground truth, so the
// reconstruction pipeline can be measured where the answer is known. Like D-NeRF, a monocular
// capture: one camera pose per time step, cameras scattered over the upper hemisphere.
//
//   DIR/transforms_{train,val,test}.json, DIR/{train,val,test}/r_NNN.png (RGBA)
//   DIR/masks/<split>/<level>/r_NNN.png   instance ids per pixel, level 1 (coarse) .. L (fine)
//   DIR/gt/parts/<split>/<level>/r_NNN.png  node id + 1 of the part drawn at each pixel
//   DIR/gt/hierarchy.json, DIR/gt/bundle.json + gaussians.ply (canonical Gaussians, node_id)
//   DIR/gt/trajectories.json + trajectories.f32  per-Gaussian positions and rotations over time
#include <CLI/CLI.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "mhg/bundle/model_bundle.h"
#include "mhg/cli/progress_bar.h"
#include "mhg/dataset/dnerf.h"
#include "mhg/scene/format_error.h"
#include "mhg/imaging/orbit.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/synth/scenes.h"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace mhg;

namespace {


// The ancestor of `node` on `layer` (the node itself when it is shallower).
int ancestorOn(const MotionTree& tree, int node, int layer) {
  while (node >= 0 && tree.node(node).layer > layer) node = tree.node(node).parent;
  return node;
}

struct Settings {
  int width = 200, height = 200;
  double cameraAngleX = 0.6911;  // D-NeRF's
  std::map<std::string, int> views{{"train", 50}, {"val", 10}, {"test", 20}};
  int trajectorySteps = 51;
};

dataset::Split renderSplit(const synth::SynthScene& scene, const std::string& name, int count, std::mt19937& rng,
                           const Settings& s, const fs::path& gtDir) {
  dataset::Split split;
  split.name = name;
  split.cameraAngleX = s.cameraAngleX;
  std::uniform_real_distribution<double> azimuth(-M_PI, M_PI), elevation(0.1, 1.0);
  const int levels = std::max(1, scene.tree.layerCount() - 1);
  cli::ProgressBar bar(name, count, "views");
  for (int k = 0; k < count; ++k) {
    dataset::View v;
    char file[32];
    std::snprintf(file, sizeof file, "r_%03d", k);
    v.name = "./" + name + "/" + file;
    v.time = count > 1 ? static_cast<double>(k) / (count - 1) : 0.0;
    v.camera = OrbitView::framing(scene.boundsMin, scene.boundsMax, s.cameraAngleX, s.width, s.height,
                                         azimuth(rng), elevation(rng))
                   .camera(s.width, s.height);
    splat::RenderOptions o;
    o.nodeIds = true;
    Image img = splat::render(scene.posedCloud(v.time), v.camera, o);
    for (int level = 1; level <= levels; ++level) {
      std::vector<int32_t> ids(img.nodeId.size());
      for (size_t p = 0; p < ids.size(); ++p)
        ids[p] = img.nodeId[p] < 0 || img.alpha[p] < 0.5f ? 0 : ancestorOn(scene.tree, img.nodeId[p], level) + 1;
      v.masks.push_back(std::move(ids));
    }
    img.nodeId.clear();
    v.image = std::move(img);
    split.views.push_back(std::move(v));
    bar.update(k + 1);
  }
  bar.finish();
  // The part ids are the ground truth; the masks a segmenter would give are the same labels.
  dataset::Split parts = split;
  for (dataset::View& v : parts.views) v.name = "./" + name + "/" + fs::path(v.name).filename().string();
  dataset::writeSplit((gtDir / "parts_tmp").string(), parts);
  std::error_code ec;
  fs::create_directories(gtDir / "parts", ec);
  fs::remove_all(gtDir / "parts" / name, ec);
  fs::rename(gtDir / "parts_tmp" / "masks" / name, gtDir / "parts" / name);
  fs::remove_all(gtDir / "parts_tmp", ec);
  return split;
}

void writeHierarchy(const synth::SynthScene& scene, const fs::path& path) {
  json nodes = json::array();
  std::vector<size_t> counts(scene.tree.size(), 0);
  for (int32_t id : scene.cloud.nodeIds) counts[id]++;
  for (const MotionNode& n : scene.tree.nodes())
    nodes.push_back({{"id", n.id}, {"parent", n.parent}, {"layer", n.layer}, {"edge", edgeTypeName(n.edge)}, {"name", n.name},
                     {"color", {n.color[0], n.color[1], n.color[2]}}, {"gaussians", counts[n.id]}});
  const json j = {{"scene", scene.name},
                  {"levels", std::max(1, scene.tree.layerCount() - 1)},
                  {"mask_ids", "node id + 1 of the level's ancestor of the part drawn; 0 is background"},
                  {"nodes", nodes}};
  std::ofstream(path) << j.dump(2) << "\n";
}

void writeTrajectories(const synth::SynthScene& scene, int steps, const fs::path& dir) {
  std::ofstream data(dir / "trajectories.f32", std::ios::binary);
  json times = json::array();
  for (int k = 0; k < steps; ++k) {
    const double t = steps > 1 ? static_cast<double>(k) / (steps - 1) : 0.0;
    times.push_back(t);
    const GaussianCloud posed = scene.posedCloud(t);
    std::vector<float> rows(7 * posed.size());
    for (size_t i = 0; i < posed.size(); ++i) {
      const Vec3f x = posed.position(i);
      std::copy_n(x.data(), 3, &rows[7 * i]);
      std::copy_n(&posed.rotations[4 * i], 4, &rows[7 * i + 3]);
    }
    data.write(reinterpret_cast<const char*>(rows.data()), static_cast<std::streamsize>(rows.size() * sizeof(float)));
  }
  const json j = {{"gaussians", scene.cloud.size()},
                  {"times", times},
                  {"file", "trajectories.f32"},
                  {"channels", {"x", "y", "z", "qw", "qx", "qy", "qz"}},
                  {"layout", "float32 little-endian [time][gaussian][channel], Gaussians in gaussians.ply order; "
                             "the rotation is the Gaussian's own, unit, w first"}};
  std::ofstream(dir / "trajectories.json") << j.dump(2) << "\n";
  if (!data) throw FormatError((dir / "trajectories.f32").string(), "cannot write");
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"mhg-synth: render a built-in scene as a D-NeRF dataset with ground truth"};
  std::string sceneName = "robot_arm", out;
  synth::SynthOptions options;
  Settings s;
  app.add_option("--scene", sceneName, "built-in scene: robot_arm, pendulum, branching")->capture_default_str();
  app.add_option("--seed", options.seed, "random seed (scene and cameras)")->capture_default_str();
  app.add_option("--out", out, "output folder")->required();
  app.add_option("--width", s.width, "image width")->check(CLI::Range(16, 4096))->capture_default_str();
  app.add_option("--height", s.height, "image height")->check(CLI::Range(16, 4096))->capture_default_str();
  app.add_option("--gaussians", options.gaussians, "Gaussians in the scene")->check(CLI::Range(1000, 500000))->capture_default_str();
  app.add_option("--sh-degree", options.shDegree, "SH degree of the scene")->check(CLI::Range(0, 3))->capture_default_str();
  app.add_option("--nodes", options.nodes, "nodes (branching only)")->check(CLI::Range(2, 256))->capture_default_str();
  app.add_option("--train", s.views["train"], "train views")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--val", s.views["val"], "val views")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--test", s.views["test"], "test views")->check(CLI::Range(1, 10000))->capture_default_str();
  app.add_option("--trajectory-steps", s.trajectorySteps, "times the ground-truth trajectories are written at")
      ->check(CLI::Range(2, 100000))->capture_default_str();
  app.add_option("--fov", s.cameraAngleX, "horizontal field of view, radians")->check(CLI::Range(0.1, 2.5))->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  try {
    const synth::SynthScene scene = synth::makeScene(sceneName, options);
    const fs::path dir(out), gt = fs::path(out) / "gt";
    std::error_code ec;
    fs::create_directories(gt, ec);
    if (ec) throw FormatError(gt.string(), "cannot create folder: " + ec.message());
    std::mt19937 rng(options.seed * 7919u + 17u);
    for (const char* split : {"train", "val", "test"})
      dataset::writeSplit(dir.string(), renderSplit(scene, split, s.views[split], rng, s, gt));
    writeHierarchy(scene, gt / "hierarchy.json");
    writeBundle(gt.string(), synth::toBundle(scene));
    writeTrajectories(scene, s.trajectorySteps, gt);
    std::printf("%s: scene %s, %zu Gaussians, %d nodes; %d/%d/%d views of %dx%d; ground truth in %s\n", out.c_str(),
                scene.name.c_str(), scene.cloud.size(), scene.tree.size(), s.views["train"], s.views["val"],
                s.views["test"], s.width, s.height, gt.c_str());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mhg-synth: %s\n", e.what());
    return 1;
  }
  return 0;
}
