#include "training_log.h"

#include <sstream>

#include "mhg/train/curve_plot.h"
#include "staged_files.h"

namespace mhg::train {
namespace fs = std::filesystem;
namespace {

// The rows of a CSV log up to `iteration`; the file is cut back to them.
std::vector<std::vector<double>> rowsUpTo(const fs::path& file, int iteration) {
  std::ifstream in(file);
  std::string line;
  std::getline(in, line);
  std::string kept = line + "\n";
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) {
      char* end = nullptr;
      row.push_back(std::strtod(cell.c_str(), &end));
      if (end == cell.c_str()) row.clear();
    }
    if (row.size() < 2 || row[0] > iteration) continue;
    rows.push_back(row);
    kept += line + "\n";
  }
  in.close();
  StagedFiles cut(file.parent_path());
  std::ofstream(cut.path(file.filename().string())) << kept;
  cut.commit();
  return rows;
}

}  // namespace

void TrainingLog::start() {
  std::ofstream(folder_ / "log.csv") << "iteration,loss,psnr,gaussians,seconds\n";
  std::ofstream(folder_ / "val.csv") << "iteration,psnr,ssim\n";
}

void TrainingLog::resumeAt(int iteration) {
  for (const auto& row : rowsUpTo(folder_ / "log.csv", iteration)) {
    if (row.size() < 3) continue;
    curveLoss_.emplace_back(row[0], row[1]);
    curvePsnr_.emplace_back(row[0], row[2]);
    lastPsnr_ = row[2];
  }
  for (const auto& row : rowsUpTo(folder_ / "val.csv", iteration)) curveVal_.emplace_back(row[0], row[1]);
}

void TrainingLog::record(int it, double loss, double psnr, int64_t gaussians, double seconds) {
  if (!log_.is_open()) log_.open(folder_ / "log.csv", std::ios::app);
  log_ << it << "," << loss << "," << psnr << "," << gaussians << "," << seconds << "\n";
  log_.flush();
  curveLoss_.emplace_back(it, loss);
  curvePsnr_.emplace_back(it, psnr);
  lastPsnr_ = psnr;
}

void TrainingLog::recordVal(int it, double psnr, double ssim) {
  curveVal_.emplace_back(it, psnr);
  std::ofstream(folder_ / "val.csv", std::ios::app) << it << "," << psnr << "," << ssim << "\n";
}

void TrainingLog::plot(const std::string& title) const {
  writeCurvePlot((folder_ / "curve.png").string(), title,
                 {{"val PSNR dB", Vec3f(0.1f, 0.6f, 0.2f), curveVal_, false},
                  {"train PSNR dB", Vec3f(0.2f, 0.4f, 0.9f), curvePsnr_, false},
                  {"loss", Vec3f(0.85f, 0.3f, 0.2f), curveLoss_, true}});
}

}  // namespace mhg::train
