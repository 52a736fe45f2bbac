// The runtime's timing, run alone (RUN_SERIAL): xrWaitFrame's pacing, and a scripted press
// arriving at its time. Other tests' load on a 2-core machine would move these clocks.
#include <gtest/gtest.h>

#include <chrono>
#include <fstream>
#include <thread>

#include "../support/temp_dir.h"
#include "xr_app.h"

namespace mhg::test {
namespace {

std::string writeFile(const TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir.file(name)) << text;
  return dir.file(name);
}

// ---- pacing ----

// Display times of `frames` frames when the application works `work` after each xrBeginFrame.
std::vector<XrTime> displayTimes(XrApp& app, int frames, std::chrono::nanoseconds work) {
  std::vector<XrTime> times;
  for (int i = 0; i < frames; ++i) {
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    xrCheck(xrWaitFrame(app.session, nullptr, &fs), "xrWaitFrame");
    xrCheck(xrBeginFrame(app.session, nullptr), "xrBeginFrame");
    std::this_thread::sleep_for(work);
    XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
    end.displayTime = fs.predictedDisplayTime;
    end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    xrCheck(xrEndFrame(app.session, &end), "xrEndFrame");
    times.push_back(fs.predictedDisplayTime);
  }
  return times;
}

// How many successive display times are `periods` periods apart.
int stepsOf(const std::vector<XrTime>& t, int64_t period, int periods) {
  int n = 0;
  for (size_t i = 1; i < t.size(); ++i) n += (t[i] - t[i - 1]) == periods * period;
  return n;
}

TEST(XrRuntime, FramesArePacedToASteadyPeriod) {
  XrApp app(withEnv({{"MHG_XR_RATE_HZ", "50"}}));
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  const int64_t period = 20000000;
  const auto t0 = std::chrono::steady_clock::now();
  const auto quick = displayTimes(app, 25, std::chrono::milliseconds(1));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_GE(stepsOf(quick, period, 1), 20) << "a quick application sees every tick";
  EXPECT_GT(seconds, 24 * 0.02 * 0.95) << "xrWaitFrame blocks to the period";
  // 1.5 periods of work a frame: every second tick.
  const auto slow = displayTimes(app, 16, std::chrono::milliseconds(30));
  EXPECT_GE(stepsOf(slow, period, 2), 12) << "an application taking 1.5 periods sees display times step by 2";
}

TEST(XrRuntime, AScriptedTriggerPressArrivesAtItsTime) {
  TempDir dir;
  const std::string script = writeFile(dir, "s.json", R"({
    "interaction_profile": "/interaction_profiles/oculus/touch_controller",
    "inputs": [{"t": 0.5, "path": "/user/hand/right/input/trigger/value", "value": 1.0}]})");
  timespec ts;
  clock_gettime(CLOCK_MONOTONIC, &ts);
  const XrTime before = XrTime(ts.tv_sec) * 1000000000 + ts.tv_nsec;
  XrApp app(withEnv({{"MHG_XR_SCRIPT", script}}));
  const XrTime after = app.now();
  ASSERT_EQ(app.sessionResult, XR_SUCCESS);
  const Controller c = touchController(app);
  bool profileChanged = false;
  for (XrEventDataBuffer e{XR_TYPE_EVENT_DATA_BUFFER}; xrPollEvent(app.instance, &e) == XR_SUCCESS;
       e = {XR_TYPE_EVENT_DATA_BUFFER})
    profileChanged |= e.type == XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED;
  EXPECT_TRUE(profileChanged) << "attach announces the profile";
  XrInteractionProfileState profile{XR_TYPE_INTERACTION_PROFILE_STATE};
  ASSERT_EQ(xrGetCurrentInteractionProfile(app.session, c.right, &profile), XR_SUCCESS);
  EXPECT_EQ(profile.interactionProfile, app.path("/interaction_profiles/oculus/touch_controller"));
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  XrActionStateBoolean state{XR_TYPE_ACTION_STATE_BOOLEAN};
  XrTime seenAt = 0;
  for (int frame = 0; frame < 200 && !seenAt; ++frame) {
    app.emptyFrame();
    XrActiveActionSet active{c.set, XR_NULL_PATH};
    XrActionsSyncInfo sync{XR_TYPE_ACTIONS_SYNC_INFO};
    sync.countActiveActionSets = 1;
    sync.activeActionSets = &active;
    if (xrSyncActions(app.session, &sync) != XR_SUCCESS) continue;  // not focused yet
    XrActionStateGetInfo get{XR_TYPE_ACTION_STATE_GET_INFO};
    get.action = c.trigger;
    get.subactionPath = c.right;
    ASSERT_EQ(xrGetActionStateBoolean(app.session, &get, &state), XR_SUCCESS);
    ASSERT_TRUE(state.isActive);
    if (state.currentState) seenAt = app.now();
    get.subactionPath = app.path("/user/hand/left");
    XrActionStateBoolean left{XR_TYPE_ACTION_STATE_BOOLEAN};
    ASSERT_EQ(xrGetActionStateBoolean(app.session, &get, &left), XR_SUCCESS);
    EXPECT_FALSE(left.currentState) << "the left trigger is not pressed";
  }
  ASSERT_NE(seenAt, 0) << "the press never arrived";
  EXPECT_TRUE(state.changedSinceLastSync);
  // The press is stamped with its scripted time, and seen within two frames of it.
  EXPECT_GE(state.lastChangeTime, before + 500000000);
  EXPECT_LE(state.lastChangeTime, after + 500000000);
  EXPECT_GE(seenAt, state.lastChangeTime);
  EXPECT_LT(seenAt - state.lastChangeTime, 2 * 11111111 + 20000000);
}

}  // namespace
}  // namespace mhg::test
