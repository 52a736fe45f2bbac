#include "mhg/train/curve_plot.h"

#include <stb_easy_font.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "mhg/imaging/png.h"

namespace mhg::train {
namespace {

struct Canvas {
  Image img;
  Canvas(int w, int h) {
    img.width = w;
    img.height = h;
    img.color.assign(3 * static_cast<size_t>(w) * h, 1.0f);
    img.alpha.assign(static_cast<size_t>(w) * h, 1.0f);
  }
  void dot(int x, int y, const Vec3f& c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    for (int k = 0; k < 3; ++k) img.color[3 * (static_cast<size_t>(y) * img.width + x) + k] = c[k];
  }
  void rect(int x0, int y0, int x1, int y1, const Vec3f& c) {
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) dot(x, y, c);
  }
  void line(double x0, double y0, double x1, double y1, const Vec3f& c, int thick = 2) {
    const int steps = static_cast<int>(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
    for (int s = 0; s <= steps; ++s) {
      const double t = static_cast<double>(s) / steps;
      const int x = static_cast<int>(std::lround(x0 + t * (x1 - x0))), y = static_cast<int>(std::lround(y0 + t * (y1 - y0)));
      rect(x - thick / 2, y - thick / 2, x - thick / 2 + thick, y - thick / 2 + thick, c);
    }
  }
  // Text at 2x the easy-font size; returns its width in pixels.
  int text(int x, int y, const std::string& s, const Vec3f& c) {
    static char buffer[60000];
    const int quads = stb_easy_font_print(0, 0, const_cast<char*>(s.c_str()), nullptr, buffer, sizeof buffer);
    for (int q = 0; q < quads; ++q) {
      const float* v = reinterpret_cast<const float*>(buffer + q * 64);  // 4 vertices of 16 bytes
      rect(x + 2 * static_cast<int>(v[0]), y + 2 * static_cast<int>(v[1]), x + 2 * static_cast<int>(v[8]),
           y + 2 * static_cast<int>(v[9]), c);
    }
    return 2 * stb_easy_font_width(const_cast<char*>(s.c_str()));
  }
};

// An axis over [lo, hi] widened to whole multiples of a 1, 2 or 5 x 10^k step giving about
// five ticks, so the labels are round numbers.
struct Axis {
  double lo = 0, hi = 1, step = 1;
  Axis(double a, double b) {
    const double raw = (b - a) / 5, mag = std::pow(10.0, std::floor(std::log10(raw)));
    step = raw <= mag ? mag : raw <= 2 * mag ? 2 * mag : raw <= 5 * mag ? 5 * mag : 10 * mag;
    lo = std::floor(a / step + 1e-9) * step;
    hi = std::ceil(b / step - 1e-9) * step;
  }
  int ticks() const { return static_cast<int>(std::lround((hi - lo) / step)); }
  double tick(int k) const { return lo + k * step; }
  std::string label(int k) const {
    char b[32];
    const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
    std::snprintf(b, sizeof b, "%.*f", decimals, std::abs(tick(k)) < 0.5 * step ? 0.0 : tick(k));
    return b;
  }
};

}  // namespace

void writeCurvePlot(const std::string& path, const std::string& title, const std::vector<CurveSeries>& series,
                    int width, int height) {
  Canvas cv(width, height);
  const int left = 80, right = 80, top = 62, bottom = 50;
  const Vec3f ink(0.15f, 0.15f, 0.18f), grid(0.88f, 0.88f, 0.9f);
  double xmin = std::numeric_limits<double>::max(), xmax = -xmin;
  double lo[2] = {xmin, xmin}, hi[2] = {-xmin, -xmin};
  for (const CurveSeries& s : series)
    for (const auto& [x, y] : s.points) {
      if (!std::isfinite(y)) continue;
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
      lo[s.rightAxis] = std::min(lo[s.rightAxis], y);
      hi[s.rightAxis] = std::max(hi[s.rightAxis], y);
    }
  if (xmax <= xmin) xmax = xmin + 1;
  for (int a = 0; a < 2; ++a) {
    if (hi[a] < lo[a]) lo[a] = 0, hi[a] = 1;
    if (hi[a] - lo[a] < 1e-9) hi[a] = lo[a] + 1;
  }
  const Axis ax(xmin, xmax), ay[2] = {Axis(lo[0], hi[0]), Axis(lo[1], hi[1])};
  const int pw = width - left - right, ph = height - top - bottom;
  auto px = [&](double x) { return left + (x - ax.lo) / (ax.hi - ax.lo) * pw; };
  auto py = [&](double y, int a) { return top + ph - (y - ay[a].lo) / (ay[a].hi - ay[a].lo) * ph; };
  auto textWidth = [](const std::string& t) { return 2 * stb_easy_font_width(const_cast<char*>(t.c_str())); };
  const bool rightAxis = std::any_of(series.begin(), series.end(), [](const CurveSeries& s) { return s.rightAxis; });
  for (int k = 0; k <= ay[0].ticks(); ++k) {
    const double fy = py(ay[0].tick(k), 0);
    cv.line(left, fy, left + pw, fy, grid, 1);
    cv.text(left - 8 - textWidth(ay[0].label(k)), static_cast<int>(fy) - 6, ay[0].label(k), ink);
  }
  for (int k = 0; rightAxis && k <= ay[1].ticks(); ++k) {
    const double fy = py(ay[1].tick(k), 1);
    cv.line(left + pw, fy, left + pw + 5, fy, ink, 1);
    cv.text(left + pw + 8, static_cast<int>(fy) - 6, ay[1].label(k), ink);
  }
  for (int k = 0; k <= ax.ticks(); ++k) {
    const double fx = px(ax.tick(k));
    cv.line(fx, top, fx, top + ph, grid, 1);
    cv.text(static_cast<int>(fx) - textWidth(ax.label(k)) / 2, top + ph + 10, ax.label(k), ink);
  }
  cv.line(left, top, left, top + ph, ink, 1);
  cv.line(left, top + ph, left + pw, top + ph, ink, 1);
  cv.line(left + pw, top, left + pw, top + ph, ink, 1);
  cv.text(left, 12, title, ink);
  cv.text(left + pw / 2 - 40, height - 22, "iteration", ink);
  int legend = left + pw;
  for (auto it = series.rbegin(); it != series.rend(); ++it) {
    const std::string name = it->label + (it->rightAxis ? " (right)" : "");
    legend -= textWidth(name) + 34;
    cv.rect(legend, 40, legend + 18, 46, it->color);
    cv.text(legend + 24, 34, name, ink);
  }
  for (const CurveSeries& s : series) {
    for (const auto& [x, y] : s.points)  // markers, so single points show too
      if (std::isfinite(y) && s.points.size() < 60) {
        const int cx = static_cast<int>(px(x)), cy = static_cast<int>(py(y, s.rightAxis));
        cv.rect(cx - 3, cy - 3, cx + 4, cy + 4, s.color);
      }
    for (size_t k = 1; k < s.points.size(); ++k) {
      const auto& [x0, y0] = s.points[k - 1];
      const auto& [x1, y1] = s.points[k];
      if (std::isfinite(y0) && std::isfinite(y1))
        cv.line(px(x0), py(y0, s.rightAxis), px(x1), py(y1, s.rightAxis), s.color, 2);
    }
  }
  writePng(path, cv.img);
}

}  // namespace mhg::train
