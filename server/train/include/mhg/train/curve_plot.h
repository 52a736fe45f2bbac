#pragma once
// Training curves as a PNG: series over iterations on a left and a right axis, with a title,
// tick labels and a legend (stb_easy_font), so a run can be judged at a glance.
#include <string>
#include <utility>
#include <vector>

#include "mhg/math/types.h"

namespace mhg::train {

struct CurveSeries {
  std::string label;
  Vec3f color = Vec3f(0.2f, 0.4f, 0.9f);
  std::vector<std::pair<double, double>> points;  // (iteration, value)
  bool rightAxis = false;
};

// Throws FormatError if the file cannot be written.
void writeCurvePlot(const std::string& path, const std::string& title, const std::vector<CurveSeries>& series,
                    int width = 800, int height = 420);

}  // namespace mhg::train
