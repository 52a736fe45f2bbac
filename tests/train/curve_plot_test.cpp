// The training-curve plot: both series are drawn, at the requested size, and an unwritable
// path is named.
#include <gtest/gtest.h>

#include <cmath>

#include "../support/temp_dir.h"
#include "mhg/scene/format_error.h"
#include "mhg/imaging/png.h"
#include "mhg/train/curve_plot.h"

using namespace mhg;

namespace {

int pixelsOf(const Image& img, const Vec3f& c) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) n += (img.pixel(x, y) - c).cwiseAbs().maxCoeff() < 0.02f;
  return n;
}

}  // namespace

TEST(CurvePlot, DrawsEverySeries) {
  test::TempDir dir;
  train::CurveSeries psnr{"psnr", Vec3f(0.2f, 0.4f, 0.9f), {}, false}, loss{"loss", Vec3f(0.85f, 0.3f, 0.2f), {}, true};
  for (int it = 10; it <= 3000; it += 10) {
    psnr.points.emplace_back(it, 30 - 20 * std::exp(-it / 500.0));
    loss.points.emplace_back(it, 0.3 * std::exp(-it / 400.0));
  }
  const std::string path = (dir.path() / "curve.png").string();
  train::writeCurvePlot(path, "a test", {psnr, loss}, 640, 360);
  const Image img = readPng(path);
  EXPECT_EQ(img.width, 640);
  EXPECT_EQ(img.height, 360);
  // Each curve is a 2-pixel line across most of the 540-pixel-wide plot (plus its legend).
  EXPECT_GT(pixelsOf(img, psnr.color), 600);
  EXPECT_GT(pixelsOf(img, loss.color), 600);
}

TEST(CurvePlot, UnwritablePathIsNamed) {
  test::TempDir dir;
  const std::string path = (dir.path() / "missing" / "curve.png").string();
  try {
    train::writeCurvePlot(path, "t", {{"x", Vec3f(1, 0, 0), {{0, 1}, {1, 2}}, false}});
    FAIL() << "expected a FormatError";
  } catch (const FormatError& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
  }
}
