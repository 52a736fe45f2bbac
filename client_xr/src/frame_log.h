#pragma once
// What each frame of the VR client took, stage by stage, and what it showed: written as one
// JSON line per frame (--frame-log, for benchmarks and tests) and summarised (p50, p99) in
// the log at exit.
#include <array>
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/render/splat_renderer.h"

namespace mhg::xr {

struct FrameRecord {
  uint64_t frame = 0;
  int64_t displayTime = 0;     // predicted display time (XrTime, ns)
  double displaySteady = 0.0;  // the same on the steady clock (s)
  double sceneTime = -1.0;     // asked for (-1: no control state yet)
  bool pulled = false;         // the pull was answered in time (else the newest frame was drawn)
  double frameTime = -1.0;     // scene time of the frame drawn
  uint64_t version = 0;        // its control-state version
  bool rendered = false;
  // Milliseconds per stage on the CPU: record (the splats' commands), composite (the
  // compositor's and the overlay's), gpu (submit to done); waitToEnd from xrWaitFrame's
  // return to xrEndFrame's.
  double wait = 0, pull = 0, upload = 0, pick = 0, record = 0, composite = 0, gpu = 0, endFrame = 0, waitToEnd = 0;
  std::array<render::FrameTimings, 2> eyes;  // GPU time per stage and eye
  double gpuComposite = 0;                    // GPU time of both eyes' compositing
  render::FrameTimings pickView;              // the pick view's (where the node transforms run)
  std::array<Camera, 2> cameras;              // each eye's camera in the scene
  std::vector<std::string> edits;             // the controllers' edits this frame, as text
  std::string link;                           // the server connection, as the readout shows it
};

class FrameLog {
 public:
  // Lines go to `path` (none when empty). Throws std::runtime_error when it cannot be written.
  explicit FrameLog(const std::string& path);
  void add(const FrameRecord& r);
  // "wait p50 11.1 ms p99 11.4 ms, pull ...": the stages over the rendered frames so far.
  std::string summary() const;
  size_t rendered() const { return samples_.empty() ? 0 : samples_.begin()->second.size(); }

 private:
  std::ofstream out_;
  std::map<std::string, std::vector<double>> samples_;
};

// The q-quantile (0..1) of `values` (nearest rank); 0 for none.
double quantile(std::vector<double> values, double q);

}  // namespace mhg::xr
