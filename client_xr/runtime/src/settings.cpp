#include "mhg/xr_runtime/settings.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <sstream>

namespace mhg::xr {
namespace {

[[noreturn]] void fail(const char* name, const std::string& value, const char* why) {
  throw SettingsError(std::string(name) + "=" + value + ": " + why);
}

// A whole positive number with nothing after it.
uint32_t positive(const char* name, const std::string& text, uint32_t most) {
  std::istringstream in(text);
  long long v = 0;
  if (!(in >> v) || !in.eof() || v <= 0 || v > most) fail(name, text, "expected a whole number from 1 to its limit");
  return static_cast<uint32_t>(v);
}

}  // namespace

Settings readSettings(const char* (*getenv)(const char*)) {
  if (!getenv) getenv = [](const char* n) -> const char* { return std::getenv(n); };
  Settings s;
  if (const char* v = getenv("MHG_XR_RATE_HZ")) {
    std::istringstream in(v);
    double hz = 0;
    if (!(in >> hz) || !in.eof() || !(hz >= 1.0 && hz <= 1000.0))
      fail("MHG_XR_RATE_HZ", v, "expected a rate in Hz from 1 to 1000");
    s.rateHz = hz;
  }
  if (const char* v = getenv("MHG_XR_VIEW_SIZE")) {
    const std::string text(v);
    const auto x = text.find('x');
    if (x == std::string::npos) fail("MHG_XR_VIEW_SIZE", text, "expected WIDTHxHEIGHT, e.g. 1440x1584");
    s.viewWidth = positive("MHG_XR_VIEW_SIZE", text.substr(0, x), 8192);
    s.viewHeight = positive("MHG_XR_VIEW_SIZE", text.substr(x + 1), 8192);
  }
  if (const char* v = getenv("MHG_XR_SCRIPT")) s.scriptPath = v;
  if (const char* v = getenv("MHG_XR_CAPTURE_DIR")) s.captureDir = v;
  if (const char* v = getenv("MHG_XR_CAPTURE_EVERY")) s.captureEvery = positive("MHG_XR_CAPTURE_EVERY", v, 1u << 30);
  if (const char* v = getenv("MHG_XR_STATS")) s.statsPath = v;
  if (const char* v = getenv("MHG_XR_MUTABLE_FORMAT")) {
    if (std::string(v) != "0" && std::string(v) != "1") fail("MHG_XR_MUTABLE_FORMAT", v, "expected 0 or 1");
    s.mutableFormat = std::string(v) == "1";
  }
  return s;
}

void checkOutputs(const Settings& s) {
  namespace fs = std::filesystem;
  auto writableDir = [](const fs::path& dir) {
    std::error_code ec;
    return fs::is_directory(dir, ec) && access(dir.c_str(), W_OK) == 0;
  };
  if (!s.captureDir.empty() && !writableDir(s.captureDir))
    fail("MHG_XR_CAPTURE_DIR", s.captureDir, "not a folder this process may write");
  if (!s.statsPath.empty()) {
    const fs::path parent = fs::path(s.statsPath).parent_path();
    if (!writableDir(parent.empty() ? fs::path(".") : parent))
      fail("MHG_XR_STATS", s.statsPath, "its folder does not exist or may not be written");
  }
}

}  // namespace mhg::xr
