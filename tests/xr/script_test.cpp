// The runtime's pure parts: the script's format and errors, pose interpolation, the frame
// clock, settings, and binding resolution.
#include "mhg/xr_runtime/script.h"

#include <gtest/gtest.h>

#include "mhg/xr_runtime/frame_clock.h"
#include "mhg/xr_runtime/interaction_profiles.h"
#include "mhg/xr_runtime/settings.h"

namespace mhg::xr {
namespace {

std::string errorOf(const std::string& json) {
  try {
    parseScript(json, "s.json");
  } catch (const ScriptError& e) {
    return e.what();
  }
  return "";
}

TEST(XrScript, PosesInterpolateBetweenKeysAndHoldOutside) {
  const Script s = parseScript(R"({"head": [
      {"t": 1, "position": [0, 1, 0], "orientation": [0, 0, 0, 1]},
      {"t": 3, "position": [2, 1, 0], "orientation": [0, 1, 0, 0]}]})",
                               "s.json");
  EXPECT_TRUE(s.head.at(0).position.isApprox(Vec3f(0, 1, 0)));
  EXPECT_TRUE(s.head.at(2).position.isApprox(Vec3f(1, 1, 0)));
  EXPECT_TRUE(s.head.at(9).position.isApprox(Vec3f(2, 1, 0)));
  // Halfway between identity and 180 degrees about y: 90 degrees.
  EXPECT_NEAR(s.head.at(2).orientation.angularDistance(Quatf(Eigen::AngleAxisf(float(M_PI / 2), Vec3f::UnitY()))), 0,
              1e-4);
  // Hands default to still, 0.2 m either side.
  EXPECT_TRUE(s.grip[1].at(5).position.isApprox(Vec3f(0.2f, 1.4f, -0.4f)));
}

TEST(XrScript, AKeyKeepsWhatItLeavesOutFromTheKeyBefore) {
  const Script s = parseScript(R"({"right": {"grip": [
      {"t": 0, "position": [0, 1, 0], "orientation": [0, 0.7071068, 0, 0.7071068]},
      {"t": 2, "position": [1, 1, 0]},
      {"t": 4, "orientation": [0, 0, 0, 1]}]}})",
                               "s.json");
  const Quatf turned(Eigen::AngleAxisf(float(M_PI / 2), Vec3f::UnitY()));
  EXPECT_NEAR(s.grip[1].at(1).orientation.angularDistance(turned), 0, 1e-4) << "the orientation held while moving";
  EXPECT_NEAR(s.grip[1].at(2).orientation.angularDistance(turned), 0, 1e-4);
  EXPECT_TRUE(s.grip[1].at(4).position.isApprox(Vec3f(1, 1, 0))) << "the position held while turning";
}

TEST(XrScript, AnAimDefaultsToItsGrip) {
  const Script s = parseScript(R"({"left": {"grip": {"position": [-0.3, 1.0, -0.2]}}})", "s.json");
  EXPECT_TRUE(s.aim[0].at(0).position.isApprox(Vec3f(-0.3f, 1.0f, -0.2f)));
}

TEST(XrScript, InputsHoldTheirLastValueAndRecordWhenTheyChanged) {
  const Script s = parseScript(R"({"interaction_profile": "/interaction_profiles/valve/index_controller",
      "inputs": [{"t": 2, "path": "/user/hand/left/input/thumbstick", "value": [0.5, -1]},
                 {"t": 1, "path": "/user/hand/left/input/a/click", "value": true},
                 {"t": 4, "path": "/user/hand/left/input/a/click", "value": false}]})",
                               "s.json");
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 0.5).x, 0.0f);
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 0.5).changedAt, -1);
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 3).x, 1.0f);
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 3).changedAt, 1);
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 5).x, 0.0f);
  EXPECT_EQ(s.input("/user/hand/left/input/a/click", 5).changedAt, 4);
  EXPECT_EQ(s.input("/user/hand/left/input/thumbstick", 3).y, -1.0f);
}

TEST(XrScript, ErrorsNameTheFileTheKeyAndTheProblem) {
  EXPECT_NE(errorOf("{").find("s.json: not JSON"), std::string::npos);
  EXPECT_NE(errorOf(R"({"hed": []})").find("unknown key \"hed\""), std::string::npos);
  EXPECT_NE(errorOf(R"({"interaction_profile": "/interaction_profiles/acme/x"})").find("unknown profile"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"head": [{"t": 2}, {"t": 1}]})").find("head[1].t: times must rise"), std::string::npos);
  EXPECT_NE(errorOf(R"({"head": {"orientation": [0, 0, 0, 0]}})").find("head[0].orientation: a quaternion of length 0"),
            std::string::npos);
  EXPECT_NE(errorOf(R"({"inputs": [{"t": 1, "path": "/user/hand/left/input/select/click"}]})")
                .find("inputs[0]: missing \"value\""),
            std::string::npos);
  EXPECT_NE(
      errorOf(R"({"inputs": [{"t": 1, "path": "/user/hand/left/input/select/click", "value": 2}]})").find("[0, 1]"),
      std::string::npos);
  EXPECT_NE(
      errorOf(R"({"inputs": [{"t": 1, "path": "/user/hand/left/input/grip/pose", "value": 1}]})").find("not an input"),
      std::string::npos);
  EXPECT_NE(errorOf(R"({"events": [{"t": -1, "type": "exit_request"}]})").find("events[0].t"), std::string::npos);
  EXPECT_NE(errorOf(R"({"events": [{"t": 1, "type": "explode"}]})").find("events[0].type"), std::string::npos);
}

TEST(XrScript, TheUserGuidesExampleLoads) {
  const Script s = loadScript(MHG_XR_EXAMPLE_SCRIPT);
  EXPECT_EQ(s.interactionProfile, "/interaction_profiles/oculus/touch_controller");
  EXPECT_EQ(s.head.keys.size(), 2u);
  EXPECT_EQ(s.input("/user/hand/right/input/squeeze/value", 2.1).x, 1.0f);
  ASSERT_EQ(s.events.size(), 1u);
  EXPECT_EQ(s.events[0].kind, ScriptEvent::ExitRequest);
}

TEST(XrFrameClock, AQuickAppSeesEveryTickASlowOneEverySecond) {
  FrameClock clock(10, 0);
  EXPECT_EQ(clock.next(0).wakeNs, 10);
  EXPECT_EQ(clock.next(0).displayNs, 30) << "never the same tick twice";
  EXPECT_EQ(clock.next(21).wakeNs, 30);
  // 1.5 periods of work after each wake: wakes at 30, 45 -> 50, 65 -> 70: every second tick.
  EXPECT_EQ(clock.next(45).wakeNs, 50);
  EXPECT_EQ(clock.next(65).wakeNs, 70);
}

TEST(XrSettings, DefaultsAndErrors) {
  const Settings d = readSettings([](const char*) -> const char* { return nullptr; });
  EXPECT_EQ(d.rateHz, 90.0);
  EXPECT_EQ(d.viewWidth, 1440u);
  EXPECT_EQ(d.viewHeight, 1584u);
  EXPECT_TRUE(d.mutableFormat);
  const Settings s = readSettings([](const char* n) -> const char* {
    return std::string(n) == "MHG_XR_VIEW_SIZE" ? "640x720" : std::string(n) == "MHG_XR_RATE_HZ" ? "30" : nullptr;
  });
  EXPECT_EQ(s.viewWidth, 640u);
  EXPECT_EQ(s.rateHz, 30.0);
  for (const char* bad : {"0", "fast", "2000"}) {
    static const char* value;
    value = bad;
    EXPECT_THROW(
        readSettings([](const char* n) -> const char* { return std::string(n) == "MHG_XR_RATE_HZ" ? value : nullptr; }),
        SettingsError);
  }
  EXPECT_FALSE(readSettings([](const char* n) -> const char* {
                 return std::string(n) == "MHG_XR_MUTABLE_FORMAT" ? "0" : nullptr;
               }).mutableFormat);
  EXPECT_THROW(readSettings([](const char* n) -> const char* {
                 return std::string(n) == "MHG_XR_MUTABLE_FORMAT" ? "no" : nullptr;
               }),
               SettingsError);
}

TEST(XrProfiles, BindingsResolveToTheirSources) {
  const InteractionProfile* touch = findProfile("/interaction_profiles/oculus/touch_controller");
  ASSERT_NE(touch, nullptr);
  auto trigger = resolveBinding(*touch, "/user/hand/right/input/trigger");
  ASSERT_TRUE(trigger);
  EXPECT_EQ(trigger->sourcePath, "/user/hand/right/input/trigger/value") << "an identifier takes its value";
  auto x = resolveBinding(*touch, "/user/hand/left/input/thumbstick/x");
  ASSERT_TRUE(x);
  EXPECT_EQ(x->sourcePath, "/user/hand/left/input/thumbstick");
  EXPECT_EQ(x->axis, 0);
  EXPECT_FALSE(resolveBinding(*touch, "/user/hand/left/input/a/click")) << "A is on the right controller";
  EXPECT_FALSE(resolveBinding(*touch, "/user/head/input/trigger/value"));
  EXPECT_EQ(interactionProfiles().size(), 5u);
}

}  // namespace
}  // namespace mhg::xr
