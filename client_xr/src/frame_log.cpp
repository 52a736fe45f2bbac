#include "frame_log.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace mhg::xr {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  const size_t k = std::min(values.size() - 1, static_cast<size_t>(std::ceil(q * values.size())) - (q > 0 ? 1 : 0));
  std::nth_element(values.begin(), values.begin() + k, values.end());
  return values[k];
}

FrameLog::FrameLog(const std::string& path) {
  if (path.empty()) return;
  out_.open(path, std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write the frame log " + path);
}

void FrameLog::add(const FrameRecord& r) {
  if (r.rendered) {
    const std::pair<const char*, double> stages[] = {
        {"wait", r.wait},  {"pull", r.pull}, {"upload", r.upload},     {"pick", r.pick},
        {"record", r.record}, {"composite", r.composite}, {"gpu", r.gpu}, {"end", r.endFrame},
        {"wait_to_end", r.waitToEnd}, {"gpu_composite", r.gpuComposite}};
    for (const auto& [name, ms] : stages) samples_[name].push_back(ms);
    auto add = [&](const std::string& prefix, const render::FrameTimings& t) {
      samples_[prefix + "transform"].push_back(t.transform);
      samples_[prefix + "project"].push_back(t.project);
      samples_[prefix + "sort"].push_back(t.sort);
      samples_[prefix + "raster"].push_back(t.raster);
    };
    add("gpu_pick_", r.pickView);
    for (size_t e = 0; e < r.eyes.size(); ++e) add("gpu_eye" + std::to_string(e) + "_", r.eyes[e]);
  }
  if (!out_.is_open()) return;
  char line[1024];
  std::snprintf(line, sizeof line,
                "{\"frame\":%llu,\"display_time\":%lld,\"display_steady\":%.9f,\"scene_time\":%.9f,\"pulled\":%s,"
                "\"frame_time\":%.9f,\"version\":%llu,\"rendered\":%s,\"wait_ms\":%.4f,\"pull_ms\":%.4f,"
                "\"upload_ms\":%.4f,\"pick_ms\":%.4f,\"record_ms\":%.4f,\"composite_ms\":%.4f,\"gpu_ms\":%.4f,"
                "\"end_ms\":%.4f,\"wait_to_end_ms\":%.4f,\"gpu_composite_ms\":%.4f,\"gpu\":[",
                static_cast<unsigned long long>(r.frame), static_cast<long long>(r.displayTime), r.displaySteady,
                r.sceneTime, r.pulled ? "true" : "false", r.frameTime, static_cast<unsigned long long>(r.version),
                r.rendered ? "true" : "false", r.wait, r.pull, r.upload, r.pick, r.record, r.composite, r.gpu,
                r.endFrame, r.waitToEnd, r.gpuComposite);
  out_ << line;
  for (size_t e = 0; e < r.eyes.size(); ++e) {
    const render::FrameTimings& t = r.eyes[e];
    std::snprintf(line, sizeof line, "%s{\"transform\":%.4f,\"project\":%.4f,\"sort\":%.4f,\"raster\":%.4f}",
                  e ? "," : "", t.transform, t.project, t.sort, t.raster);
    out_ << line;
  }
  out_ << "],\"link\":\"" << r.link << "\",\"edits\":[";
  for (size_t i = 0; i < r.edits.size(); ++i) {
    std::string quoted;
    for (char ch : r.edits[i]) quoted += ch == '"' || ch == '\\' ? std::string("\\") + ch : std::string(1, ch);
    out_ << (i ? ",\"" : "\"") << quoted << "\"";
  }
  out_ << "]";
  if (r.rendered) {
    // fx fy cx cy, then R (row-major) and t: world (scene) to camera, as mhg::Camera.
    out_ << ",\"cameras\":[";
    for (size_t e = 0; e < r.cameras.size(); ++e) {
      const Camera& c = r.cameras[e];
      std::snprintf(line, sizeof line, "%s[%d,%d,%.9g,%.9g,%.9g,%.9g", e ? "," : "", c.width, c.height, c.fx, c.fy,
                    c.cx, c.cy);
      out_ << line;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) {
          std::snprintf(line, sizeof line, ",%.12g", c.R(i, j));
          out_ << line;
        }
      for (int i = 0; i < 3; ++i) {
        std::snprintf(line, sizeof line, ",%.12g", c.t(i));
        out_ << line;
      }
      out_ << "]";
    }
    out_ << "]";
  }
  out_ << "}\n";
  out_.flush();
}

std::string FrameLog::summary() const {
  std::string s;
  std::vector<std::string> order = {"wait", "pull", "upload", "pick", "record", "composite", "gpu", "end", "wait_to_end",
                                    "gpu_composite"};
  for (const char* view : {"gpu_pick_", "gpu_eye0_", "gpu_eye1_"})
    for (const char* stage : {"transform", "project", "sort", "raster"}) order.push_back(std::string(view) + stage);
  for (const std::string& name : order) {
    const auto it = samples_.find(name);
    if (it == samples_.end()) continue;
    char part[96];
    std::snprintf(part, sizeof part, "%s%s %.2f/%.2f", s.empty() ? "" : ", ", name.c_str(), quantile(it->second, 0.5),
                  quantile(it->second, 0.99));
    s += part;
  }
  return s.empty() ? "no frames rendered" : "ms p50/p99 over " + std::to_string(rendered()) + " frames: " + s;
}

}  // namespace mhg::xr
