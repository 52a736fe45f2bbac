#pragma once
// The runtime's settings, read from the environment when an instance is created.
#include <cstdint>
#include <stdexcept>
#include <string>

namespace mhg::xr {

struct Settings {
  double rateHz = 90.0;                          // MHG_XR_RATE_HZ: display refresh
  uint32_t viewWidth = 1440, viewHeight = 1584;  // MHG_XR_VIEW_SIZE: WxH per eye
  std::string scriptPath;                        // MHG_XR_SCRIPT: JSON timeline (empty: all still)
  std::string captureDir;                        // MHG_XR_CAPTURE_DIR: submitted eyes as PNG
  uint32_t captureEvery = 1;                     // MHG_XR_CAPTURE_EVERY: every Nth projection frame
  std::string statsPath;                         // MHG_XR_STATS: counters written at xrDestroyInstance
  bool mutableFormat = true;  // MHG_XR_MUTABLE_FORMAT=0: mutable-format swapchains refused, as a runtime may
};

// A setting that cannot be used; what() names the variable, its value and why.
struct SettingsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Reads the MHG_XR_* variables through `getenv` (injectable for tests). Throws SettingsError.
Settings readSettings(const char* (*getenv)(const char*) = nullptr);
// Checks that the capture folder and the stats file's folder exist and may be written, so
// a bad path stops the instance at creation, not frames later. Throws SettingsError.
void checkOutputs(const Settings& settings);

}  // namespace mhg::xr
