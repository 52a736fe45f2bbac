// The headless runtime through the real OpenXR loader: the lifecycle, the misuse codes the
// specification names, pacing, scripted input and poses, views, and the library's exports.
#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "../support/temp_dir.h"
#include "xr_app.h"

namespace mhg::test {
namespace {

using States = std::vector<XrSessionState>;

std::string writeFile(const TempDir& dir, const std::string& name, const std::string& text) {
  std::ofstream(dir.file(name)) << text;
  return dir.file(name);
}

TEST(XrRuntime, SessionStatesFollowTheSpecification) {
  XrApp app;
  ASSERT_EQ(app.sessionResult, XR_SUCCESS);
  EXPECT_EQ(app.pollStates(), (States{XR_SESSION_STATE_IDLE, XR_SESSION_STATE_READY}));
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  app.emptyFrame();
  app.emptyFrame();
  EXPECT_EQ(app.pollStates(), (States{XR_SESSION_STATE_SYNCHRONIZED, XR_SESSION_STATE_VISIBLE, XR_SESSION_STATE_FOCUSED}));
  ASSERT_EQ(xrRequestExitSession(app.session), XR_SUCCESS);
  EXPECT_EQ(app.pollStates(), (States{XR_SESSION_STATE_VISIBLE, XR_SESSION_STATE_SYNCHRONIZED, XR_SESSION_STATE_STOPPING}));
  ASSERT_EQ(xrEndSession(app.session), XR_SUCCESS);
  EXPECT_EQ(app.pollStates(), (States{XR_SESSION_STATE_IDLE, XR_SESSION_STATE_EXITING}));
  XrInstanceProperties props{XR_TYPE_INSTANCE_PROPERTIES};
  ASSERT_EQ(xrGetInstanceProperties(app.instance, &props), XR_SUCCESS);
  EXPECT_STREQ(props.runtimeName, "mhg-xr-headless");
}

// The exit request comes late enough that the app has reached FOCUSED under any load (at 0.2 s
// a CI machine busy with other tests had not yet, and the session went SYNCHRONIZED ->
// STOPPING, which is right but not the sequence this test walks).
TEST(XrRuntime, TheScriptStopsTheSessionAndLosesIt) {
  TempDir dir;
  const std::string script =
      writeFile(dir, "s.json", R"({"events": [{"t": 1.5, "type": "exit_request"}, {"t": 1.8, "type": "loss_pending"}]})");
  XrApp app(withEnv({{"MHG_XR_SCRIPT", script}}));
  ASSERT_EQ(app.sessionResult, XR_SUCCESS);
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  States states;
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < end &&
         std::find(states.begin(), states.end(), XR_SESSION_STATE_LOSS_PENDING) == states.end()) {
    if (std::find(states.begin(), states.end(), XR_SESSION_STATE_STOPPING) == states.end()) app.emptyFrame();
    else std::this_thread::sleep_for(std::chrono::milliseconds(20));
    for (XrSessionState s : app.pollStates()) states.push_back(s);
  }
  EXPECT_EQ(states, (States{XR_SESSION_STATE_IDLE, XR_SESSION_STATE_READY, XR_SESSION_STATE_SYNCHRONIZED,
                            XR_SESSION_STATE_VISIBLE, XR_SESSION_STATE_FOCUSED, XR_SESSION_STATE_VISIBLE,
                            XR_SESSION_STATE_SYNCHRONIZED, XR_SESSION_STATE_STOPPING, XR_SESSION_STATE_LOSS_PENDING}));
}

// ---- misuse: one case per code ----

TEST(XrRuntimeMisuse, SessionNotReady) {
  XrApp app;
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  ASSERT_EQ(xrRequestExitSession(app.session), XR_SUCCESS);
  ASSERT_EQ(xrEndSession(app.session), XR_SUCCESS);
  EXPECT_EQ(app.begin(), XR_ERROR_SESSION_NOT_READY);  // IDLE, then EXITING: never READY again
}

TEST(XrRuntimeMisuse, SessionRunning) {
  XrApp app;
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  EXPECT_EQ(app.begin(), XR_ERROR_SESSION_RUNNING);
}

TEST(XrRuntimeMisuse, CallOrderInvalid) {
  XrApp app;
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  EXPECT_EQ(xrBeginFrame(app.session, nullptr), XR_ERROR_CALL_ORDER_INVALID);  // no xrWaitFrame before
  XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
  end.displayTime = app.now();
  end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
  EXPECT_EQ(xrEndFrame(app.session, &end), XR_ERROR_CALL_ORDER_INVALID);  // no xrBeginFrame
  const XrSwapchain sc = makeSwapchain(app.session, VK_FORMAT_R8G8B8A8_SRGB, 64, 64);
  XrSwapchainImageReleaseInfo release{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
  EXPECT_EQ(xrReleaseSwapchainImage(sc, &release), XR_ERROR_CALL_ORDER_INVALID);  // nothing acquired
  uint32_t index = 0;
  ASSERT_EQ(xrAcquireSwapchainImage(sc, nullptr, &index), XR_SUCCESS);
  EXPECT_EQ(xrReleaseSwapchainImage(sc, &release), XR_ERROR_CALL_ORDER_INVALID);  // not waited for
  xrDestroySwapchain(sc);
}

TEST(XrRuntimeMisuse, SwapchainFormatUnsupported) {
  XrApp app;
  uint32_t n = 0;
  ASSERT_EQ(xrEnumerateSwapchainFormats(app.session, 0, &n, nullptr), XR_SUCCESS);
  std::vector<int64_t> formats(n);
  ASSERT_EQ(xrEnumerateSwapchainFormats(app.session, n, &n, formats.data()), XR_SUCCESS);
  ASSERT_FALSE(formats.empty());
  EXPECT_EQ(formats.front(), VK_FORMAT_R8G8B8A8_SRGB);  // sRGB preferred
  XrSwapchainCreateInfo info{XR_TYPE_SWAPCHAIN_CREATE_INFO};
  info.usageFlags = XR_SWAPCHAIN_USAGE_COLOR_ATTACHMENT_BIT;
  info.format = VK_FORMAT_R5G6B5_UNORM_PACK16;
  info.sampleCount = 1;
  info.width = info.height = 64;
  info.faceCount = info.arraySize = info.mipCount = 1;
  XrSwapchain sc = XR_NULL_HANDLE;
  EXPECT_EQ(xrCreateSwapchain(app.session, &info, &sc), XR_ERROR_SWAPCHAIN_FORMAT_UNSUPPORTED);
}

TEST(XrRuntimeMisuse, GraphicsRequirementsCallMissing) {
  XrAppOptions options;
  options.queryGraphicsRequirements = false;
  XrApp app(options);
  EXPECT_EQ(app.sessionResult, XR_ERROR_GRAPHICS_REQUIREMENTS_CALL_MISSING);
}

TEST(XrRuntimeMisuse, PathUnsupported) {
  XrApp app;
  XrActionSetCreateInfo setInfo{XR_TYPE_ACTION_SET_CREATE_INFO};
  std::strcpy(setInfo.actionSetName, "main");
  std::strcpy(setInfo.localizedActionSetName, "Main");
  XrActionSet set = XR_NULL_HANDLE;
  ASSERT_EQ(xrCreateActionSet(app.instance, &setInfo, &set), XR_SUCCESS);
  XrActionCreateInfo ai{XR_TYPE_ACTION_CREATE_INFO};
  ai.actionType = XR_ACTION_TYPE_BOOLEAN_INPUT;
  std::strcpy(ai.actionName, "select");
  std::strcpy(ai.localizedActionName, "Select");
  XrAction action = XR_NULL_HANDLE;
  ASSERT_EQ(xrCreateAction(set, &ai, &action), XR_SUCCESS);
  XrActionSuggestedBinding b{action, app.path("/user/hand/right/input/select/click")};
  XrInteractionProfileSuggestedBinding s{XR_TYPE_INTERACTION_PROFILE_SUGGESTED_BINDING};
  s.countSuggestedBindings = 1;
  s.suggestedBindings = &b;
  s.interactionProfile = app.path("/interaction_profiles/acme/unheard_of_controller");
  EXPECT_EQ(xrSuggestInteractionProfileBindings(app.instance, &s), XR_ERROR_PATH_UNSUPPORTED);  // unknown profile
  s.interactionProfile = app.path("/interaction_profiles/oculus/touch_controller");
  EXPECT_EQ(xrSuggestInteractionProfileBindings(app.instance, &s), XR_ERROR_PATH_UNSUPPORTED);  // Touch has no select
  s.interactionProfile = app.path("/interaction_profiles/khr/simple_controller");
  EXPECT_EQ(xrSuggestInteractionProfileBindings(app.instance, &s), XR_SUCCESS);
}

TEST(XrRuntimeMisuse, LayerInvalid) {
  XrApp app;
  ASSERT_EQ(app.begin(), XR_SUCCESS);
  const XrSpace local = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_LOCAL);
  const XrSwapchain sc = makeSwapchain(app.session, VK_FORMAT_R8G8B8A8_SRGB, 64, 64);
  XrFrameState fs{XR_TYPE_FRAME_STATE};
  ASSERT_EQ(xrWaitFrame(app.session, nullptr, &fs), XR_SUCCESS);
  ASSERT_EQ(xrBeginFrame(app.session, nullptr), XR_SUCCESS);
  XrCompositionLayerProjectionView views[2] = {{XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW},
                                               {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW}};
  for (auto& v : views) {
    v.pose.orientation.w = 1;
    v.subImage.swapchain = sc;  // never acquired nor released: nothing to show
    v.subImage.imageRect.extent = {64, 64};
  }
  XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
  layer.space = local;
  layer.viewCount = 2;
  layer.views = views;
  const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<XrCompositionLayerBaseHeader*>(&layer)};
  XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
  end.displayTime = fs.predictedDisplayTime;
  end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
  end.layerCount = 1;
  end.layers = layers;
  EXPECT_EQ(xrEndFrame(app.session, &end), XR_ERROR_LAYER_INVALID);
}

TEST(XrRuntimeMisuse, HandleInvalid) {
  XrApp app;
  const XrSpace a = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_LOCAL);
  const XrSpace b = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_STAGE);
  ASSERT_EQ(xrDestroySpace(a), XR_SUCCESS);
  XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
  EXPECT_EQ(xrLocateSpace(a, b, app.now(), &loc), XR_ERROR_HANDLE_INVALID);  // destroyed
  EXPECT_EQ(xrLocateSpace(reinterpret_cast<XrSpace>(app.session), b, app.now(), &loc), XR_ERROR_HANDLE_INVALID);  // a session
}

// ---- scripted input and poses ----

TEST(XrRuntime, AScriptedControllerPoseComesBackFromItsActionSpace) {
  TempDir dir;
  // The right grip turned 90 degrees about y (x y z w), held.
  const std::string script = writeFile(dir, "s.json", R"({
    "interaction_profile": "/interaction_profiles/oculus/touch_controller",
    "right": {"grip": {"position": [0.3, 1.2, -0.5], "orientation": [0, 0.70710678, 0, 0.70710678]}}})");
  XrApp app(withEnv({{"MHG_XR_SCRIPT", script}}));
  const Controller c = touchController(app);
  const XrSpace stage = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_STAGE);
  XrSpaceLocation loc{XR_TYPE_SPACE_LOCATION};
  ASSERT_EQ(xrLocateSpace(c.gripSpace, stage, app.now(), &loc), XR_SUCCESS);
  const XrSpaceLocationFlags tracked = XR_SPACE_LOCATION_POSITION_VALID_BIT | XR_SPACE_LOCATION_ORIENTATION_VALID_BIT;
  EXPECT_EQ(loc.locationFlags & tracked, tracked);
  EXPECT_NEAR(loc.pose.position.x, 0.3f, 1e-5f);
  EXPECT_NEAR(loc.pose.position.y, 1.2f, 1e-5f);
  EXPECT_NEAR(loc.pose.position.z, -0.5f, 1e-5f);
  EXPECT_NEAR(loc.pose.orientation.y, 0.70710678f, 1e-5f);
  EXPECT_NEAR(loc.pose.orientation.w, 0.70710678f, 1e-5f);
  // In the head's space: the head is at 1.6 m, looking down -z.
  const XrSpace view = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_VIEW);
  ASSERT_EQ(xrLocateSpace(c.gripSpace, view, app.now(), &loc), XR_SUCCESS);
  EXPECT_NEAR(loc.pose.position.y, 1.2f - 1.6f, 1e-5f);
}

TEST(XrRuntime, ViewsAreTrackedWithAnAsymmetricFieldOfView) {
  XrApp app(withEnv({{"MHG_XR_VIEW_SIZE", "640x720"}}));
  uint32_t n = 0;
  XrViewConfigurationView cv[2] = {{XR_TYPE_VIEW_CONFIGURATION_VIEW}, {XR_TYPE_VIEW_CONFIGURATION_VIEW}};
  ASSERT_EQ(xrEnumerateViewConfigurationViews(app.instance, app.system, XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 2, &n, cv),
            XR_SUCCESS);
  EXPECT_EQ(cv[0].recommendedImageRectWidth, 640u);
  EXPECT_EQ(cv[0].recommendedImageRectHeight, 720u);
  const XrSpace local = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_LOCAL);
  XrViewLocateInfo info{XR_TYPE_VIEW_LOCATE_INFO};
  info.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
  info.displayTime = app.now();
  info.space = local;
  XrViewState vs{XR_TYPE_VIEW_STATE};
  XrView views[2] = {{XR_TYPE_VIEW}, {XR_TYPE_VIEW}};
  ASSERT_EQ(xrLocateViews(app.session, &info, &vs, 2, &n, views), XR_SUCCESS);
  ASSERT_EQ(n, 2u);
  const XrViewStateFlags valid = XR_VIEW_STATE_POSITION_VALID_BIT | XR_VIEW_STATE_ORIENTATION_VALID_BIT;
  EXPECT_EQ(vs.viewStateFlags & valid, valid);
  EXPECT_NEAR(views[1].pose.position.x - views[0].pose.position.x, 0.063f, 1e-5f);
  EXPECT_GT(-views[0].fov.angleLeft, views[0].fov.angleRight) << "wider outward than inward";
  EXPECT_NEAR(views[0].fov.angleLeft, -views[1].fov.angleRight, 1e-6f) << "mirrored eyes";
  // Square pixels: the tangent spans keep the image's aspect.
  const float spanX = std::tan(views[0].fov.angleRight) - std::tan(views[0].fov.angleLeft);
  const float spanY = std::tan(views[0].fov.angleUp) - std::tan(views[0].fov.angleDown);
  EXPECT_NEAR(spanY / spanX, 720.0f / 640.0f, 1e-4f);
}

// ---- settings, script and stats ----

TEST(XrRuntime, ABadScriptFailsInstanceCreationNamingTheProblem) {
  TempDir dir;
  const std::string script =
      writeFile(dir, "bad.json", R"({"inputs": [{"t": 1, "path": "/user/hand/right/input/trigger/value", "value": 1}]})");
  // stderr into a file for the call.
  std::fflush(stderr);
  const int saved = dup(2);
  FILE* capture = std::fopen(dir.file("stderr").c_str(), "w");
  dup2(fileno(capture), 2);
  XrApp app(withEnv({{"MHG_XR_SCRIPT", script}}));
  std::fflush(stderr);
  dup2(saved, 2);
  close(saved);
  std::fclose(capture);
  EXPECT_EQ(app.createResult, XR_ERROR_INITIALIZATION_FAILED);
  std::ifstream in(dir.file("stderr"));
  const std::string err((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(err.find(script), std::string::npos) << err;
  EXPECT_NE(err.find("inputs[0].path"), std::string::npos) << err;  // the simple controller has no trigger
  EXPECT_NE(err.find("khr/simple_controller"), std::string::npos) << err;
}

TEST(XrRuntime, ABadSettingFailsInstanceCreation) {
  EXPECT_EQ(XrApp(withEnv({{"MHG_XR_VIEW_SIZE", "640by720"}})).createResult, XR_ERROR_INITIALIZATION_FAILED);
  EXPECT_EQ(XrApp(withEnv({{"MHG_XR_CAPTURE_DIR", "/nonexistent/eyes"}})).createResult, XR_ERROR_INITIALIZATION_FAILED);
  EXPECT_EQ(XrApp(withEnv({{"MHG_XR_STATS", "/nonexistent/stats.json"}})).createResult, XR_ERROR_INITIALIZATION_FAILED);
}

TEST(XrRuntime, StatsAndCapturesAreWritten) {
  TempDir dir;
  {
    XrApp app(withEnv({{"MHG_XR_STATS", dir.file("stats.json")}, {"MHG_XR_CAPTURE_DIR", dir.path().string()}}));
    ASSERT_EQ(app.begin(), XR_SUCCESS);
    for (int i = 0; i < 3; ++i) app.emptyFrame();
    EXPECT_EQ(xrBeginFrame(app.session, nullptr), XR_ERROR_CALL_ORDER_INVALID);
  }
  std::ifstream in(dir.file("stats.json"));
  ASSERT_TRUE(in.good());
  const auto stats = nlohmann::json::parse(in);
  EXPECT_EQ(stats["frames_waited"], 3);
  EXPECT_EQ(stats["frames_ended"], 3);
  EXPECT_EQ(stats["projection_frames"], 0);
  EXPECT_EQ(stats["errors_returned"], 1);
}

// ---- the library itself ----

TEST(XrRuntime, NegotiationHandsOverOnlyTheGlobalFunctionsWithoutAnInstance) {
  void* lib = dlopen(MHG_XR_RUNTIME_LIB, RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(lib, nullptr) << dlerror();
  EXPECT_EQ(dlsym(lib, "xrCreateInstance"), nullptr) << "only the negotiation is exported";
  struct LoaderInfo {
    int structType;
    uint32_t structVersion;
    size_t structSize;
    uint32_t minInterfaceVersion, maxInterfaceVersion;
    XrVersion minApiVersion, maxApiVersion;
  } info{1, 1, sizeof(LoaderInfo), 1, 1, XR_MAKE_VERSION(1, 0, 0), XR_MAKE_VERSION(1, 0x3ff, 0xfff)};
  struct RuntimeRequest {
    int structType;
    uint32_t structVersion;
    size_t structSize;
    uint32_t runtimeInterfaceVersion;
    XrVersion runtimeApiVersion;
    PFN_xrGetInstanceProcAddr getInstanceProcAddr;
  } request{3, 1, sizeof(RuntimeRequest), 0, 0, nullptr};
  using Negotiate = XrResult (*)(const LoaderInfo*, RuntimeRequest*);
  auto negotiate = reinterpret_cast<Negotiate>(dlsym(lib, "xrNegotiateLoaderRuntimeInterface"));
  ASSERT_NE(negotiate, nullptr);
  LoaderInfo wrong = info;
  wrong.minInterfaceVersion = wrong.maxInterfaceVersion = 7;
  EXPECT_EQ(negotiate(&wrong, &request), XR_ERROR_INITIALIZATION_FAILED);
  ASSERT_EQ(negotiate(&info, &request), XR_SUCCESS);
  EXPECT_EQ(request.runtimeInterfaceVersion, 1u);
  PFN_xrGetInstanceProcAddr gipa = request.getInstanceProcAddr;
  ASSERT_NE(gipa, nullptr);
  PFN_xrVoidFunction f = nullptr;
  EXPECT_EQ(gipa(XR_NULL_HANDLE, "xrCreateInstance", &f), XR_SUCCESS);
  EXPECT_NE(f, nullptr);
  EXPECT_EQ(gipa(XR_NULL_HANDLE, "xrEnumerateInstanceExtensionProperties", &f), XR_SUCCESS);
  EXPECT_EQ(gipa(XR_NULL_HANDLE, "xrCreateSession", &f), XR_ERROR_FUNCTION_UNSUPPORTED);
  EXPECT_EQ(f, nullptr);
  EXPECT_EQ(gipa(XR_NULL_HANDLE, "xrNoSuchFunction", &f), XR_ERROR_FUNCTION_UNSUPPORTED);
  EXPECT_EQ(f, nullptr);
  dlclose(lib);
}

TEST(XrRuntime, AnInstanceResolvesItsEnabledExtensionsOnly) {
  XrApp app;
  PFN_xrVoidFunction f = nullptr;
  EXPECT_EQ(xrGetInstanceProcAddr(app.instance, "xrCreateVulkanDeviceKHR", &f), XR_SUCCESS);
  EXPECT_EQ(xrGetInstanceProcAddr(app.instance, "xrGetVulkanGraphicsDeviceKHR", &f), XR_ERROR_FUNCTION_UNSUPPORTED)
      << "XR_KHR_vulkan_enable (1) is not offered";
  char name[XR_MAX_RESULT_STRING_SIZE];
  ASSERT_EQ(xrResultToString(app.instance, XR_ERROR_LAYER_INVALID, name), XR_SUCCESS);
  EXPECT_STREQ(name, "XR_ERROR_LAYER_INVALID");
}

std::string command(const std::string& cmd) {
  std::string out;
  FILE* p = popen(cmd.c_str(), "r");
  char buf[512];
  while (p && std::fgets(buf, sizeof buf, p)) out += buf;
  if (p) pclose(p);
  return out;
}

TEST(XrRuntime, TheLibraryExportsOneSymbolAndLinksNoLoader) {
  const std::string lib = MHG_XR_RUNTIME_LIB;
  const std::string exported = command("nm -D --defined-only " + lib);
  EXPECT_EQ(exported.find("xrNegotiateLoaderRuntimeInterface"), exported.rfind("xrNegotiateLoaderRuntimeInterface"));
  EXPECT_EQ(std::count(exported.begin(), exported.end(), '\n'), 1) << exported;
  const std::string needed = command("readelf -d " + lib);
  EXPECT_NE(needed.find("NEEDED"), std::string::npos);
  EXPECT_EQ(needed.find("openxr_loader"), std::string::npos) << needed;
  EXPECT_EQ(needed.find("libvulkan"), std::string::npos) << needed;
}

}  // namespace
}  // namespace mhg::test
