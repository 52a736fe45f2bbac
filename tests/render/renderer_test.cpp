// The Vulkan splat renderer (on whatever device the loader offers: Mesa lavapipe in CI) against
// the CPU reference rasterizer, on both raster paths, with the Khronos validation layer on where
// it is installed.
#include <gtest/gtest.h>
#include <sys/resource.h>

#include <cmath>
#include <functional>
#include <memory>
#include <random>
#include <thread>

#include "mhg/imaging/orbit.h"
#include "mhg/imaging/png.h"
#include "mhg/math/so3.h"
#include "mhg/render/context.h"
#include "mhg/render/host_allocator.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/splat/rasterizer.h"
#include "mhg/synth/scenes.h"

using namespace mhg;

namespace {

class RendererTest : public ::testing::TestWithParam<render::RasterPath> {
 protected:
  static void SetUpTestSuite() {
    render::ContextOptions options;
    options.validation = true;
    context_ = std::make_unique<render::VulkanContext>(options);
  }
  static void TearDownTestSuite() { context_.reset(); }
  void SetUp() override { messagesBefore_ = context_->validationMessages(); }
  void TearDown() override {
    EXPECT_EQ(context_->validationMessages(), messagesBefore_) << "the validation layer reported problems";
  }

  // The graphics path blends in the target's half floats without the reference's stop rule;
  // the compute path has the rule and blends in float, so it is held closer.
  static double matchDb() { return GetParam() == render::RasterPath::Compute ? 50.0 : 35.0; }

  static std::unique_ptr<render::VulkanContext> context_;
  int messagesBefore_ = 0;
};
std::unique_ptr<render::VulkanContext> RendererTest::context_;

synth::SynthScene scene(const std::string& name, int shDegree = 3, size_t gaussians = 20000) {
  synth::SynthOptions o;
  o.gaussians = gaussians;
  o.shDegree = shDegree;
  o.nodes = 16;
  return synth::makeScene(name, o);
}

Camera sceneCamera(const synth::SynthScene& s, int w = 320, int h = 240, double azimuth = 0.6) {
  return OrbitView::framing(s.boundsMin, s.boundsMax, 0.8, w, h, azimuth).camera(w, h);
}

// Small random rigid motions per node, as a streamed frame would carry.
std::vector<Rigid> randomTransforms(size_t nodes, unsigned seed, double scale) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, scale);
  std::vector<Rigid> out(nodes);
  for (Rigid& r : out) {
    r.q = so3::exp(Vec3(n(rng), n(rng), n(rng)));
    r.t = Vec3(n(rng), n(rng), n(rng));
  }
  return out;
}

Image reference(const GaussianCloud& cloud, const Camera& cam, const Vec3f& bg,
                const std::vector<Rigid>* transforms = nullptr, bool nodeIds = false) {
  splat::RenderOptions o;
  o.background = bg;
  o.nodeIds = nodeIds;
  return splat::render(cloud, cam, o, transforms);
}

// One Gaussian as a test makes it (node 0).
struct TestSplat {
  Vec3f position, scale;
  Quatf rotation;
  float opacity;
  Vec3f color;
};
GaussianCloud cloudOf(size_t n, const std::function<TestSplat(size_t)>& make) {
  GaussianCloud c;
  c.resize(n, 0);
  for (size_t i = 0; i < n; ++i) {
    const TestSplat g = make(i);
    c.setPosition(i, g.position);
    c.setScale(i, g.scale);
    c.setRotation(i, g.rotation);
    c.setOpacity(i, g.opacity);
    c.setBaseColor(i, g.color);
    c.nodeIds[i] = 0;
  }
  return c;
}

// PSNR of a raster path's image of `cloud` against the reference's, over `background`.
double psnrAgainstReference(render::VulkanContext& context, render::RasterPath path, const GaussianCloud& cloud,
                            const Camera& cam, const Vec3f& background) {
  render::SplatRenderer r(context, path);
  r.setScene(cloud, {Vec3f(1, 0, 0)});
  return psnr(r.render(cam, {background}), reference(cloud, cam, background));
}

}  // namespace

TEST_P(RendererTest, SingleGaussianMatchesReferencePixels) {
  GaussianCloud c;
  c.resize(1, 0);
  c.setPosition(0, Vec3f::Zero());
  c.setScale(0, Vec3f(0.1f, 0.2f, 0.05f));
  c.setRotation(0, Quatf(Eigen::AngleAxisf(0.7f, Vec3f(1, 2, 3).normalized())));
  c.setOpacity(0, 0.8f);
  c.setBaseColor(0, Vec3f(1.0f, 0.5f, 0.25f));
  c.nodeIds[0] = 0;
  const Camera cam = Camera::lookAt(Vec3(0, -3, 1), Vec3::Zero(), Vec3::UnitZ(), 0.8, 96, 64);
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(c, {Vec3f(1, 0, 0)});
  const Vec3f bg(0.1f, 0.2f, 0.3f);
  const Image gpu = r.render(cam, {bg});
  const Image ref = reference(c, cam, bg);
  double maxDiff = 0;
  for (size_t i = 0; i < ref.color.size(); ++i)
    maxDiff = std::max(maxDiff, double(std::abs(gpu.color[i] - ref.color[i])));
  EXPECT_LT(maxDiff, 2e-3);  // half-float target
  EXPECT_GT(ref.alpha[32 * 96 + 48], 0.5f);
}

TEST_P(RendererTest, BuiltInScenesMatchReference) {
  for (const std::string& name : synth::sceneNames()) {
    const synth::SynthScene s = scene(name);
    render::SplatRenderer r(*context_, GetParam());
    r.setScene(s.cloud, s.tree.colors());
    for (double az : {0.6, 2.5}) {
      const Camera cam = sceneCamera(s, 320, 240, az);
      const Vec3f bg(1, 1, 1);
      const double db = psnr(r.render(cam, {bg}), reference(s.cloud, cam, bg));
      EXPECT_GE(db, matchDb()) << name << " azimuth " << az;
      std::printf("%s, %s azimuth %.1f: %.1f dB\n", render::rasterPathName(GetParam()), name.c_str(), az, db);
      RecordProperty(
          std::string(render::rasterPathName(GetParam())) + "_" + name + "_psnr_az" + std::to_string(int(az * 10)),
          std::to_string(db));
    }
  }
}

TEST_P(RendererTest, ShDegreeZeroAndThreeMatchReference) {
  for (int degree : {0, 3}) {
    const synth::SynthScene s = scene("robot_arm", degree);
    render::SplatRenderer r(*context_, GetParam());
    r.setScene(s.cloud, s.tree.colors());
    const Camera cam = sceneCamera(s);
    EXPECT_GE(psnr(r.render(cam, {}), reference(s.cloud, cam, Vec3f::Zero())), matchDb()) << "degree " << degree;
  }
}

// Splats as small and as thin as the projection's low-pass lets them be, at every angle and
// sub-pixel offset: where a splat's profile is steepest, so the compute raster's exponentials by
// products (raster.comp) are tested where they could lose a pixel to underflow.
TEST_P(RendererTest, NeedlesAndSubpixelSplatsMatchTheReference) {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const GaussianCloud c = cloudOf(3000, [&](size_t i) {
    const Vec3f needle(0.3f, 1e-4f, 1e-4f), dot(1e-4f, 1e-4f, 1e-4f);
    return TestSplat{Vec3f(u(rng), 0.3f * u(rng), u(rng)), i % 2 == 0 ? needle : dot,
                     Quatf(Eigen::AngleAxisf(3.2f * u(rng), Vec3f(u(rng), u(rng), u(rng)).normalized())),
                     0.5f + 0.49f * u(rng), Vec3f(0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng), 0.5f)};
  });
  const Camera cam = Camera::lookAt(Vec3(0, -4, 0), Vec3::Zero(), Vec3::UnitZ(), 0.8, 256, 256);
  const double db = psnrAgainstReference(*context_, GetParam(), c, cam, Vec3f(0.1f, 0.2f, 0.3f));
  EXPECT_GE(db, matchDb());
  std::printf("%s: %.1f dB\n", render::rasterPathName(GetParam()), db);
}

// A few large half-transparent splats over one another, each a colour of its own, so every
// one's place in the depth order shows; 35 of them, so a CPU device's sort (runs of whole
// quads of keys) also reads the remainder of its last run one key at a time.
TEST_P(RendererTest, OverlappingSplatsInEveryDepthOrderMatchTheReference) {
  std::mt19937 rng(23);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  const GaussianCloud c = cloudOf(35, [&](size_t) {
    return TestSplat{Vec3f(0.3f * u(rng), 2.0f * u(rng), 0.3f * u(rng)), Vec3f(0.6f, 0.6f, 0.6f), Quatf::Identity(),
                     0.5f, Vec3f(0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng))};
  });
  const Camera cam = Camera::lookAt(Vec3(0, -5, 0), Vec3::Zero(), Vec3::UnitZ(), 0.8, 128, 128);
  EXPECT_GE(psnrAgainstReference(*context_, GetParam(), c, cam, Vec3f::Zero()), matchDb());
}

// One renderer and its target through scenes of every SH degree (each Gaussian's coefficients
// padded to whole texels) and of growing size (the compute raster's depth-ordered copy of the
// splats grows with them), read back into one reused image (its size changing too).
TEST_P(RendererTest, ScenesOfEverySizeAndDegreeInTurnMatchTheReference) {
  render::SplatRenderer r(*context_, GetParam());
  Image frame;
  for (auto [degree, gaussians] : {std::pair{1, 2000}, {2, 20000}, {0, 1000}, {3, 30000}}) {
    const synth::SynthScene s = scene("robot_arm", degree, gaussians);
    r.setScene(s.cloud, s.tree.colors());
    const Camera cam = degree == 0 ? sceneCamera(s, 160, 120) : sceneCamera(s);
    r.render(cam, {}, frame);
    ASSERT_EQ(frame.width, cam.width);
    ASSERT_EQ(frame.color.size(), 3u * cam.width * cam.height);
    EXPECT_GE(psnr(frame, reference(s.cloud, cam, Vec3f::Zero())), matchDb())
        << "degree " << degree << ", " << gaussians << " Gaussians";
  }
}

// The sort and projection a GPU gets (the workgroup radix sort, storage-buffer reads), run on
// whatever device this is: on lavapipe they are otherwise never run.
TEST_P(RendererTest, AGpusSortAndProjectionMatchTheReferenceHereToo) {
  struct Strategy {
    explicit Strategy(const char* value) { setenv("MHG_RENDER_STRATEGY", value, 1); }
    ~Strategy() { unsetenv("MHG_RENDER_STRATEGY"); }
  };
  {
    Strategy gpu("gpu");
    render::SplatRenderer r(*context_, GetParam());
    for (int degree : {2, 3}) {
      const synth::SynthScene s = scene("robot_arm", degree, 30000);
      r.setScene(s.cloud, s.tree.colors());
      const Camera cam = sceneCamera(s);
      EXPECT_GE(psnr(r.render(cam, {}), reference(s.cloud, cam, Vec3f::Zero())), matchDb()) << "degree " << degree;
    }
  }
  Strategy bad("fast");
  try {
    render::SplatRenderer r(*context_, GetParam());
    ADD_FAILURE() << "an unknown strategy was taken";
  } catch (const render::VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("MHG_RENDER_STRATEGY is 'fast'; it takes gpu or cpu"), std::string::npos)
        << e.what();
  }
}

// A headset's eye: an OpenXR field of view, wider outward than inward. The image is the crop of
// a centred camera with the same focal length, and the GPU draws it as the reference does.
TEST_P(RendererTest, AnAsymmetricFrustumRendersAsTheReferenceDoes) {
  const synth::SynthScene s = scene("robot_arm");
  const Camera base = sceneCamera(s, 200, 160);
  const Eigen::Matrix4d pose = base.toBlender();
  const Quat orientation(Mat3(pose.block<3, 3>(0, 0)));
  const Vec3 position = pose.block<3, 1>(0, 3);
  const double left = -std::atan(1.0), right = std::atan(0.6);  // tan spans 1.0 and 0.6
  const double up = std::atan(0.56), down = -std::atan(0.72);   // 70 and 90 rows of 125 px per unit
  const Camera eye = Camera::fromOpenXr(orientation, position, left, right, up, down, 200, 160);
  EXPECT_NEAR(eye.fx, 200 / 1.6, 1e-9);
  EXPECT_NEAR(eye.cx, 125.0, 1e-9);
  EXPECT_NEAR(eye.cy, 70.0, 1e-9);
  EXPECT_NEAR(eye.frustumCentreX(), -0.2, 1e-9);  // it leans left of the view axis: (-1 + 0.6) / 2
  // The centred camera covering both sides: 2 x 125 columns (the eye's are its first 200) and
  // 2 x 90 rows (the eye's start 20 down).
  Camera wide = eye;
  wide.width = 250;
  wide.height = 180;
  wide.cy = 90;
  const Vec3f bg(0.2f, 0.3f, 0.4f);
  const Image eyeRef = reference(s.cloud, eye, bg);
  const Image wideRef = reference(s.cloud, wide, bg);
  auto eyeCrop = [](const Image& w) {
    Image crop;
    crop.width = 200;
    crop.height = 160;
    for (int y = 0; y < 160; ++y)
      for (int x = 0; x < 200; ++x)
        for (int c = 0; c < 3; ++c) crop.color.push_back(w.color[3 * (size_t(y + 20) * w.width + x) + c]);
    return crop;
  };
  const Image crop = eyeCrop(wideRef);
  // And the frustum clamp follows the frustum: a large Gaussian just off the wide left edge
  // (x/z = -1.22, inside 1.3x the eye's half-width about its centre, -0.2 -+ 1.04, though
  // outside 1.3x about the view axis) reaches into the eye as into the centred camera.
  GaussianCloud one;
  one.resize(1, 0);
  one.setPosition(0, (eye.R.transpose() * (Vec3(-1.22 * 3.0, 0.0, 3.0) - eye.t)).cast<float>());
  one.setScale(0, Vec3f(0.6f, 0.3f, 0.6f));
  one.setOpacity(0, 0.9f);
  one.setBaseColor(0, Vec3f(1.0f, 0.8f, 0.1f));
  const Image oneEye = reference(one, eye, bg), oneWide = reference(one, wide, bg);
  const Image oneCrop = eyeCrop(oneWide);
  const double clampDb = psnr(oneEye, oneCrop);
  std::printf("a Gaussian off the wide edge: %.1f dB against the centred crop\n", clampDb);
  EXPECT_GE(clampDb, 60.0) << "the clamp is about the frustum's centre (about the view axis: 40.8 dB)";
  EXPECT_LT(psnr(oneEye, reference(GaussianCloud(), eye, bg)), 40.0) << "the Gaussian does reach into the eye";

  const double cropDb = psnr(eyeRef, crop);
  EXPECT_GE(cropDb, 40.0) << "the eye's image is the centred camera's, cropped";
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(s.cloud, s.tree.colors());
  const double gpuDb = psnr(r.render(eye, {bg}), eyeRef);
  EXPECT_GE(gpuDb, 35.0);
  std::printf("asymmetric eye: %.1f dB against the centred crop, GPU %.1f dB against the reference\n", cropDb, gpuDb);
}

TEST_P(RendererTest, GpuNodeTransformsMatchCpuComposition) {
  const synth::SynthScene s = scene("branching");
  const std::vector<Rigid> transforms = randomTransforms(s.tree.size(), 7, 0.05);
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(s.cloud, s.tree.colors());
  r.setNodeTransforms(transforms);
  const Camera cam = sceneCamera(s);
  const Image gpu = r.render(cam, {});
  EXPECT_GE(psnr(gpu, reference(s.cloud, cam, Vec3f::Zero(), &transforms)), matchDb());
  // The transforms really moved the picture.
  EXPECT_LT(psnr(gpu, reference(s.cloud, cam, Vec3f::Zero())), 30.0);

  // Applying the transforms on the CPU first gives the same image as applying them on the GPU.
  GaussianCloud moved = s.cloud;
  for (size_t i = 0; i < moved.size(); ++i) {
    const Rigid& g = transforms[moved.nodeIds[i]];
    moved.setPosition(i, g.apply(moved.position(i).cast<double>()).cast<float>());
    const float* q = &moved.rotations[4 * i];
    moved.setRotation(i, (g.q.cast<float>() * Quatf(q[0], q[1], q[2], q[3]).normalized()));
  }
  render::SplatRenderer still(*context_, GetParam());
  still.setScene(moved, s.tree.colors());
  EXPECT_GE(psnr(gpu, still.render(cam, {})), 50.0);
}

TEST_P(RendererTest, PickReturnsTheNodeDrawnAtThePixel) {
  const synth::SynthScene s = scene("robot_arm");
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(s.cloud, s.tree.colors());
  const Camera cam = sceneCamera(s, 160, 120);
  r.render(cam, {});
  const Image ref = reference(s.cloud, cam, Vec3f::Zero(), nullptr, true);
  int agree = 0, total = 0, covered = 0;
  for (int y = 1; y < cam.height; y += 3)
    for (int x = 2; x < cam.width; x += 3) {
      const render::PickResult p = r.pick(x, y);
      const int expected = ref.nodeId[y * cam.width + x];
      ++total;
      agree += p.node == expected;
      if (expected >= 0) {
        ++covered;
        EXPECT_NEAR(p.alpha, ref.alpha[y * cam.width + x], 2e-3);
      }
    }
  EXPECT_GT(covered, total / 20) << "the view should show the arm";
  EXPECT_GE(agree, total - total / 100) << agree << " of " << total;
  EXPECT_EQ(r.pick(-1, 0).node, -1);
  EXPECT_EQ(r.pick(cam.width, 0).node, -1);
}

TEST_P(RendererTest, ColorByNodeAndHighlight) {
  const synth::SynthScene s = scene("robot_arm");
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(s.cloud, s.tree.colors());
  const Camera cam = sceneCamera(s, 160, 120);

  // Colour by node equals the reference on a cloud painted in node colours.
  const std::vector<Vec3f> colors = s.tree.colors();
  GaussianCloud painted = s.cloud;
  painted.paintByNode(colors);
  render::ViewSettings byNode;
  byNode.colorByNode = true;
  EXPECT_GE(psnr(r.render(cam, byNode), reference(painted, cam, Vec3f::Zero())), matchDb());

  // Highlighting one node changes exactly the pixels that node contributes to.
  const int node = static_cast<int>(s.tree.size()) - 1;
  const Image plain = r.render(cam, {});
  std::vector<bool> flags(s.tree.size(), false);
  flags[node] = true;
  r.setHighlight(flags);
  const Image lit = r.render(cam, {});
  GaussianCloud only;
  std::vector<size_t> keep;
  for (size_t i = 0; i < s.cloud.size(); ++i)
    if (s.cloud.nodeIds[i] == node) keep.push_back(i);
  only.resize(keep.size(), s.cloud.shDegree);
  for (size_t k = 0; k < keep.size(); ++k) {
    const size_t i = keep[k];
    const int rest = s.cloud.restPerGaussian();
    std::copy_n(&s.cloud.positions[3 * i], 3, &only.positions[3 * k]);
    std::copy_n(&s.cloud.fDc[3 * i], 3, &only.fDc[3 * k]);
    std::copy_n(&s.cloud.fRest[rest * i], rest, &only.fRest[rest * k]);
    std::copy_n(&s.cloud.scales[3 * i], 3, &only.scales[3 * k]);
    std::copy_n(&s.cloud.rotations[4 * i], 4, &only.rotations[4 * k]);
    only.opacity[k] = s.cloud.opacity[i];
    only.nodeIds[k] = node;
  }
  const Image coverage = reference(only, cam, Vec3f::Zero());
  int changed = 0, stray = 0;
  for (size_t p = 0; p < coverage.alpha.size(); ++p) {
    float d = 0;
    for (int c = 0; c < 3; ++c) d = std::max(d, std::abs(lit.color[3 * p + c] - plain.color[3 * p + c]));
    if (d > 2e-3f) {
      ++changed;
      stray += coverage.alpha[p] == 0.0f;
    }
  }
  EXPECT_GT(changed, 20);
  EXPECT_EQ(stray, 0);

  // A pointed-at node is tinted lighter (towards white), and only where it is; where it is
  // also selected the selection's tint wins.
  r.setHighlight({});
  r.setPointed(flags);
  const Image pointed = r.render(cam, {});
  int lighter = 0, elsewhere = 0;
  for (size_t p = 0; p < coverage.alpha.size(); ++p) {
    const double before = plain.color[3 * p] + plain.color[3 * p + 1] + plain.color[3 * p + 2];
    const double after = pointed.color[3 * p] + pointed.color[3 * p + 1] + pointed.color[3 * p + 2];
    if (std::abs(after - before) > 6e-3) (coverage.alpha[p] > 0.0f ? lighter : elsewhere) += after > before;
  }
  EXPECT_GT(lighter, 20);
  EXPECT_EQ(elsewhere, 0);
  r.setHighlight(flags);
  EXPECT_GE(psnr(r.render(cam, {}), lit), 60.0) << "selected and pointed at: the selection's tint";
  r.setHighlight({});
  r.setPointed({});
  EXPECT_GE(psnr(r.render(cam, {}), plain), 60.0) << "cleared";
}

TEST_P(RendererTest, EmptySceneAndBadInput) {
  render::SplatRenderer r(*context_, GetParam());
  const Camera cam = Camera::lookAt(Vec3(0, -3, 0), Vec3::Zero(), Vec3::UnitZ(), 0.8, 32, 16);
  const Image img = r.render(cam, {Vec3f(0.25f, 0.5f, 1.0f)});
  EXPECT_FLOAT_EQ(img.pixel(5, 5).y(), 0.5f);
  EXPECT_EQ(r.pick(4, 4).node, -1);

  GaussianCloud bad;
  bad.resize(3, 0);
  bad.opacity.pop_back();
  EXPECT_THROW(r.setScene(bad, {}), render::VulkanError);
  render::SplatTarget small(r, 8, 8);
  EXPECT_THROW(context_->submitAndWait([&](VkCommandBuffer cmd) { r.record(cmd, small, cam, {}); }),
               render::VulkanError);
}

// Two eyes recorded in one command buffer share one transform pass; each is the image its
// camera gives alone.
TEST_P(RendererTest, StereoViewsInOneCommandBufferMatchSingleViews) {
  const synth::SynthScene s = scene("robot_arm");
  render::SplatRenderer r(*context_, GetParam());
  r.setScene(s.cloud, s.tree.colors());
  r.setNodeTransforms(randomTransforms(s.tree.size(), 3, 0.03));
  const Camera left = sceneCamera(s, 200, 150, 0.55), right = sceneCamera(s, 200, 150, 0.65);
  render::SplatTarget eyes[2] = {{r, 200, 150}, {r, 200, 150}};
  const Vec3f bg(0.1f, 0.2f, 0.3f);
  context_->submitAndWait([&](VkCommandBuffer cmd) {
    r.record(cmd, eyes[0], left, {bg}, 0);
    r.record(cmd, eyes[1], right, {bg}, 1);
  });
  const Image both[2] = {r.readBack(eyes[0], bg), r.readBack(eyes[1], bg)};
  EXPECT_GE(psnr(both[0], r.render(left, {bg})), 60.0);
  EXPECT_GE(psnr(both[1], r.render(right, {bg})), 60.0);
  EXPECT_LT(psnr(both[0], both[1]), 40.0) << "the eyes see different images";
}

INSTANTIATE_TEST_SUITE_P(Paths, RendererTest,
                         ::testing::Values(render::RasterPath::Graphics, render::RasterPath::Compute),
                         [](const ::testing::TestParamInfo<render::RasterPath>& info) {
                           return std::string(render::rasterPathName(info.param));
                         });

// The compute path against the graphics path: colour by node, highlight and pick agree.
render::ContextOptions validated() {
  render::ContextOptions options;
  options.validation = true;
  return options;
}

TEST(RasterPaths, ComputeAndGraphicsAgreeOnColourHighlightAndPick) {
  render::VulkanContext context(validated());
  const synth::SynthScene s = scene("branching");
  render::SplatRenderer graphics(context, render::RasterPath::Graphics), compute(context, render::RasterPath::Compute);
  std::vector<bool> flags(s.tree.size(), false);
  flags[3] = true;
  for (render::SplatRenderer* r : {&graphics, &compute}) {
    r->setScene(s.cloud, s.tree.colors());
    r->setHighlight(flags);
  }
  const Camera cam = sceneCamera(s, 160, 120);
  render::ViewSettings byNode;
  byNode.colorByNode = true;
  EXPECT_GE(psnr(graphics.render(cam, byNode), compute.render(cam, byNode)), 35.0);
  const Image g = graphics.render(cam, {}), c = compute.render(cam, {});
  EXPECT_GE(psnr(g, c), 35.0);
  int same = 0, total = 0;
  for (int y = 2; y < cam.height; y += 5)
    for (int x = 2; x < cam.width; x += 5, ++total) same += graphics.pick(x, y).node == compute.pick(x, y).node;
  EXPECT_EQ(same, total);
  EXPECT_EQ(context.validationMessages(), 0);
}

// A few large splats together in depth order make one chunk of the binning walk far longer
// than the rest; on a CPU device (lavapipe ends a shader's loops after 65535 iterations) the
// walk reports it and is cut into more chunks, so the image is still the reference's.
TEST(RasterPaths, AnUnevenWalkIsCutIntoMoreChunks) {
  render::VulkanContext context(validated());
  render::SplatRenderer r(context, render::RasterPath::Compute);
  const size_t small = 1500, large = 120;
  GaussianCloud cloud;
  cloud.resize(small + large, 0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-0.5f, 0.5f);
  for (size_t i = 0; i < cloud.size(); ++i) {
    const bool big = i >= small;
    // Small splats in front, large ones behind them (so last in depth order, in few chunks).
    cloud.setPosition(i, Vec3f(u(rng), big ? 1.0f + 0.01f * u(rng) : -0.5f + 0.2f * u(rng), u(rng)));
    const float s = big ? 2.0f : 0.01f;
    cloud.setScale(i, Vec3f(s, s, s));
    cloud.setRotation(i, Quatf::Identity());
    cloud.setOpacity(i, big ? 0.02f : 0.8f);
    cloud.setBaseColor(i, Vec3f(0.2f + 0.6f * (u(rng) + 0.5f), 0.5f, big ? 0.9f : 0.1f));
    cloud.nodeIds[i] = 0;
  }
  r.setScene(cloud, {Vec3f(1, 0, 0)});
  const Camera cam = Camera::lookAt(Vec3(0, -3, 0), Vec3::Zero(), Vec3::UnitZ(), 0.9, 512, 512);
  splat::RenderOptions o;
  EXPECT_GE(psnr(r.render(cam, {}), splat::render(cloud, cam, o)), 50.0);
  EXPECT_EQ(context.validationMessages(), 0);
}

// A view whose tile lists cannot fit the device's largest buffer is refused with a message
// naming the limit, and the renderer goes on drawing views that fit.
TEST(RasterPaths, AViewBeyondTheTileListLimitIsRefused) {
  render::VulkanContext context(validated());
  render::SplatRenderer r(context, render::RasterPath::Compute);
  GaussianCloud huge;
  const size_t n = 40000;
  huge.resize(n, 0);
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.2f, 0.2f);
  for (size_t i = 0; i < n; ++i) {
    huge.setPosition(i, Vec3f(u(rng), u(rng), u(rng)));
    huge.setScale(i, Vec3f(3.0f, 3.0f, 3.0f));  // each splat covers the whole view
    huge.setRotation(i, Quatf::Identity());
    huge.setOpacity(i, 0.9f);
    huge.setBaseColor(i, Vec3f(0.5f, 0.5f, 0.5f));
    huge.nodeIds[i] = 0;
  }
  r.setScene(huge, {Vec3f(1, 0, 0)});
  const Camera cam = Camera::lookAt(Vec3(0, -4, 0), Vec3::Zero(), Vec3::UnitZ(), 0.8, 2048, 2048);
  try {
    r.render(cam, {});
    ADD_FAILURE() << "40000 full-view splats at 2048x2048 should not fit";
  } catch (const render::VulkanError& e) {
    EXPECT_NE(std::string(e.what()).find("maxStorageBufferRange"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("tile entries"), std::string::npos) << e.what();
  }
  const Camera small = Camera::lookAt(Vec3(0, -4, 0), Vec3::Zero(), Vec3::UnitZ(), 0.8, 64, 64);
  EXPECT_GT(r.render(small, {}).alpha[32 * 64 + 32], 0.5f);
  EXPECT_EQ(context.validationMessages(), 0);
}

// What llvmpipe's threads do each frame: allocate many blocks of scene data, fill them, free
// them all. Once the heap keeps what was freed, doing it again does not fault the pages in
// again (with glibc's default thresholds every frame refaults most of them: the freed top of
// the thread's heap is given back to the system).
TEST(HostAllocator, FreedFrameDataIsReusedWithoutFaultingItsPagesAgain) {
#ifndef __GLIBC__
  GTEST_SKIP() << "retainLargeAllocations tunes glibc's heap only";
#endif
  render::retainLargeAllocations();
  const auto faults = [] {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return usage.ru_minflt;
  };
  constexpr size_t kBlock = 64u << 10, kBlocks = 256, kPage = 4096;  // 16 MiB a frame
  long refaulted = 0;
  std::thread([&] {
    std::vector<char*> blocks(kBlocks);
    const auto frame = [&] {
      for (char*& b : blocks) {
        b = static_cast<char*>(std::malloc(kBlock));
        for (size_t i = 0; i < kBlock; i += kPage) b[i] = 1;
      }
      for (char* b : blocks) std::free(b);
    };
    frame();
    const long before = faults();
    for (int f = 0; f < 8; ++f) frame();
    refaulted = faults() - before;
  }).join();
  EXPECT_LT(refaulted, static_cast<long>(kBlock * kBlocks / kPage) / 4)
      << "8 frames of 16 MiB faulted their pages in again";
}
