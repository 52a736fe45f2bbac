// Khronos' own hello_xr on the headless runtime, through the real loader, plain and under
// the OpenXR core validation layer (Debian's hello_xr turns Vulkan validation on where the
// layers are installed): 10 s of frames at 30 Hz, 640x720 per eye, then its quit key.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/imaging/png.h"

namespace mhg::test {
namespace {

struct HelloXrRun {
  ProcessResult result;
  double seconds = 0;
  nlohmann::json stats;
};

HelloXrRun runHelloXr(const TempDir& dir, bool coreValidation) {
  std::filesystem::create_directories(dir.file("eyes"));
  ChildOptions options;
  options.stdinPipe = true;
  options.env = {"XR_RUNTIME_JSON=" MHG_XR_RUNTIME_JSON, "MHG_XR_RATE_HZ=30", "MHG_XR_VIEW_SIZE=640x720",
                 "MHG_XR_CAPTURE_DIR=" + dir.file("eyes"), "MHG_XR_CAPTURE_EVERY=60",
                 "MHG_XR_STATS=" + dir.file("stats.json"),
                 // Vulkan validation keeps a shader cache: here, not in $HOME.
                 "HOME=" + dir.path().string(), "XDG_CACHE_HOME=" + dir.file("cache")};
  if (coreValidation) options.env.push_back("XR_ENABLE_API_LAYERS=XR_APILAYER_LUNARG_core_validation");
#ifdef MHG_SANITIZER_PRELOAD
  options.env.push_back("LD_PRELOAD=" MHG_SANITIZER_PRELOAD);
#endif
  const auto start = std::chrono::steady_clock::now();
  HelloXrRun run;
  {
    ChildProcess p({MHG_HELLO_XR, "-g", "Vulkan2"}, options);
    std::this_thread::sleep_for(std::chrono::seconds(10));
    p.writeStdin("q\n");  // hello_xr quits on any key; at end of file it quits at once
    run.result = p.wait(60);
  }
  run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::ifstream in(dir.file("stats.json"));
  if (in) run.stats = nlohmann::json::parse(in);
  return run;
}

// The session states hello_xr logged, in order.
std::vector<std::string> states(const std::string& log) {
  std::vector<std::string> out;
  const std::regex changed("state XR_SESSION_STATE_[A-Z_]+->XR_SESSION_STATE_([A-Z_]+)");
  for (auto it = std::sregex_iterator(log.begin(), log.end(), changed); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1]);
  return out;
}

// Lines that report a problem: hello_xr's error and warning levels, Vulkan validation's and
// the loader's ERROR/WARNING messages, the OpenXR core validation layer's, and the runtime's.
std::vector<std::string> problemLines(const std::string& log) {
  std::vector<std::string> out;
  const std::regex bad(R"(\[(Error|Warning|Critical)|^(Error|Warning) \[|\b(ERROR|WARNING)\b|VUID-|Core Validation.*(Error|Warning)|\[mhg-xr-headless\])");
  std::istringstream in(log);
  for (std::string line; std::getline(in, line);)
    if (std::regex_search(line, bad)) out.push_back(line);
  return out;
}

// hello_xr clears to DarkSlateGray (linear 0.1843, 0.3098, 0.3098), stored sRGB-encoded.
uint8_t srgbByte(float linear) {
  const float e = linear <= 0.0031308f ? 12.92f * linear : 1.055f * std::pow(linear, 1.0f / 2.4f) - 0.055f;
  return static_cast<uint8_t>(std::lround(255.0f * e));
}

struct EyeStats {
  double slate = 0, saturated = 0;
};
EyeStats eyeStats(const Image& img) {
  const int slate[3] = {srgbByte(0.184313729f), srgbByte(0.309803933f), srgbByte(0.309803933f)};
  EyeStats s;
  const size_t n = size_t(img.width) * img.height;
  for (size_t p = 0; p < n; ++p) {
    int c[3];
    for (int k = 0; k < 3; ++k) c[k] = int(std::lround(255 * img.color[3 * p + k]));
    bool isSlate = true;
    for (int k = 0; k < 3; ++k) isSlate &= std::abs(c[k] - slate[k]) <= 2;
    s.slate += isSlate;
    s.saturated += std::max({c[0], c[1], c[2]}) - std::min({c[0], c[1], c[2]}) > 100;  // the cubes' faces
  }
  s.slate /= double(n);
  s.saturated /= double(n);
  return s;
}

double differingFraction(const Image& a, const Image& b) {
  size_t differ = 0;
  for (size_t i = 0; i < a.color.size(); i += 3)
    differ += std::abs(a.color[i] - b.color[i]) + std::abs(a.color[i + 1] - b.color[i + 1]) +
                  std::abs(a.color[i + 2] - b.color[i + 2]) > 0.1f;
  return double(differ) / double(a.color.size() / 3);
}

void expectAGoodRun(const TempDir& dir, const HelloXrRun& run, bool coreValidation) {
  const std::string log = run.result.out + run.result.err;
  ASSERT_EQ(run.result.exitCode, 0) << log;
  if (coreValidation) EXPECT_NE(log.find("Core Validation output type"), std::string::npos) << "the layer did not load";
  EXPECT_NE(log.find("RuntimeName=mhg-xr-headless"), std::string::npos);
  const auto seen = states(log);
  ASSERT_GE(seen.size(), 5u) << log;
  EXPECT_EQ(std::vector<std::string>(seen.begin(), seen.begin() + 5),
            (std::vector<std::string>{"IDLE", "READY", "SYNCHRONIZED", "VISIBLE", "FOCUSED"}));
  const auto problems = problemLines(log);
  EXPECT_TRUE(problems.empty()) << problems.size() << " problem lines, the first: " << problems.front();
  ASSERT_TRUE(run.stats.contains("projection_frames")) << "no stats written";
  const double frames = run.stats["projection_frames"];
  std::printf("hello_xr: %.0f projection frames in %.2f s\n", frames, run.seconds);
  EXPECT_GE(frames, 150) << "10 s at 30 Hz";
  EXPECT_LE(frames / run.seconds, 1.1 * 30) << frames << " frames in " << run.seconds << " s";
  EXPECT_EQ(run.stats["errors_returned"], 0);
  // The eyes: slate background, cubes, and two viewpoints.
  const Image left = readPng(dir.file("eyes/frame000060_view0.png"));
  const Image right = readPng(dir.file("eyes/frame000060_view1.png"));
  EXPECT_EQ(left.width, 640);
  EXPECT_EQ(left.height, 720);
  for (const Image* eye : {&left, &right}) {
    const EyeStats s = eyeStats(*eye);
    EXPECT_GT(s.slate, 0.5) << "hello_xr's background";
    EXPECT_GT(s.saturated, 0.01) << "hello_xr's cubes";
  }
  EXPECT_GT(differingFraction(left, right), 0.005) << "the eyes see from 63 mm apart";
}

TEST(HelloXr, RunsOnTheHeadlessRuntime) {
  TempDir dir;
  expectAGoodRun(dir, runHelloXr(dir, false), false);
}

TEST(HelloXr, RunsCleanUnderTheCoreValidationLayer) {
  TempDir dir;
  expectAGoodRun(dir, runHelloXr(dir, true), true);
}

}  // namespace
}  // namespace mhg::test
