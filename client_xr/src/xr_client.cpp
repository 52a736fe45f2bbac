#include "xr_client.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstdio>
#include <memory>
#include <optional>
#include <thread>

#include "controllers.h"
#include "edit_sender.h"
#include "eye_swapchain.h"
#include "frame_log.h"
#include "interaction.h"
#include "mhg/control/command_text.h"
#include "mhg/hierarchy/clock.h"
#include "mhg/net/session.h"
#include "mhg/render/compositor.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/viewer/viewer.h"
#include "overlay.h"
#include "xr_instance.h"

namespace mhg::xr {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

const char* stateName(XrSessionState s) {
  switch (s) {
    case XR_SESSION_STATE_IDLE:
      return "IDLE";
    case XR_SESSION_STATE_READY:
      return "READY";
    case XR_SESSION_STATE_SYNCHRONIZED:
      return "SYNCHRONIZED";
    case XR_SESSION_STATE_VISIBLE:
      return "VISIBLE";
    case XR_SESSION_STATE_FOCUSED:
      return "FOCUSED";
    case XR_SESSION_STATE_STOPPING:
      return "STOPPING";
    case XR_SESSION_STATE_LOSS_PENDING:
      return "LOSS_PENDING";
    case XR_SESSION_STATE_EXITING:
      return "EXITING";
    default:
      return "UNKNOWN";
  }
}

// The session and its reference spaces, destroyed before the Vulkan device.
class Session {
 public:
  Session(const Instance& instance, const render::VulkanContext& context) {
    XrGraphicsBindingVulkan2KHR binding{XR_TYPE_GRAPHICS_BINDING_VULKAN2_KHR};
    binding.instance = context.instance();
    binding.physicalDevice = context.physicalDevice();
    binding.device = context.device();
    binding.queueFamilyIndex = context.queueFamily();
    binding.queueIndex = 0;
    XrSessionCreateInfo sci{XR_TYPE_SESSION_CREATE_INFO};
    sci.next = &binding;
    sci.systemId = instance.system();
    check(xrCreateSession(instance.handle(), &sci, &session), "xrCreateSession");
    uint32_t n = 0;
    check(xrEnumerateReferenceSpaces(session, 0, &n, nullptr), "xrEnumerateReferenceSpaces");
    std::vector<XrReferenceSpaceType> types(n);
    check(xrEnumerateReferenceSpaces(session, n, &n, types.data()), "xrEnumerateReferenceSpaces");
    // STAGE puts the scene in the room; a seated runtime's LOCAL space does too, near the head.
    const bool hasStage = std::find(types.begin(), types.end(), XR_REFERENCE_SPACE_TYPE_STAGE) != types.end();
    world = space(hasStage ? XR_REFERENCE_SPACE_TYPE_STAGE : XR_REFERENCE_SPACE_TYPE_LOCAL);
    worldName = hasStage ? "STAGE" : "LOCAL";
    head = space(XR_REFERENCE_SPACE_TYPE_VIEW);
  }
  ~Session() {
    if (head) xrDestroySpace(head);
    if (world) xrDestroySpace(world);
    xrDestroySession(session);
  }
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  XrSpace space(XrReferenceSpaceType type) {
    XrReferenceSpaceCreateInfo info{XR_TYPE_REFERENCE_SPACE_CREATE_INFO};
    info.referenceSpaceType = type;
    info.poseInReferenceSpace.orientation.w = 1;
    XrSpace s = XR_NULL_HANDLE;
    check(xrCreateReferenceSpace(session, &info, &s), "xrCreateReferenceSpace");
    return s;
  }

  XrSession session = XR_NULL_HANDLE;
  XrSpace world = XR_NULL_HANDLE, head = XR_NULL_HANDLE;
  std::string worldName;
  XrSessionState state = XR_SESSION_STATE_UNKNOWN;
  bool running = false, exitRequested = false;
};

// A command buffer and fence of the frame loop's own, so that recording and waiting are
// timed apart, and two timestamps around the compositing (its GPU time).
class FrameSubmit {
 public:
  explicit FrameSubmit(const render::VulkanContext& context)
      : context_(context), cmd_(context.device(), context.commandPool()) {
    VkFenceCreateInfo fci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
    if (vkCreateFence(context.device(), &fci, nullptr, fence_.replace(context.device())) != VK_SUCCESS)
      throw render::VulkanError("cannot create the frame fence");
    timestamps_ = context.properties().limits.timestampComputeAndGraphics;
    if (!timestamps_) return;
    VkQueryPoolCreateInfo qi{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    qi.queryType = VK_QUERY_TYPE_TIMESTAMP;
    qi.queryCount = 2;
    if (vkCreateQueryPool(context.device(), &qi, nullptr, queries_.replace(context.device())) != VK_SUCCESS)
      throw render::VulkanError("cannot create the frame's timestamp queries");
  }
  VkCommandBuffer begin() {
    vkResetCommandBuffer(cmd_, 0);
    VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkBeginCommandBuffer(cmd_, &bi);
    stamped_ = false;
    if (timestamps_) vkCmdResetQueryPool(cmd_, queries_, 0, 2);
    return cmd_;
  }
  // Around the compositing: stamp(0) before it, stamp(1) after.
  void stamp(uint32_t which) {
    if (!timestamps_) return;
    vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, queries_, which);
    stamped_ = which == 1;
  }
  void submitAndWait() {
    vkEndCommandBuffer(cmd_);
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = cmd_.ptr();
    vkResetFences(context_.device(), 1, fence_.ptr());
    if (vkQueueSubmit(context_.queue(), 1, &si, fence_) != VK_SUCCESS)
      throw render::VulkanError("vkQueueSubmit failed");
    vkWaitForFences(context_.device(), 1, fence_.ptr(), VK_TRUE, UINT64_MAX);
  }
  // GPU milliseconds between the stamps of the last frame (0 without timestamps).
  double stampedMs() const {
    uint64_t t[2] = {0, 0};
    if (!stamped_ || vkGetQueryPoolResults(context_.device(), queries_, 0, 2, sizeof t, t, sizeof(uint64_t),
                                           VK_QUERY_RESULT_64_BIT) != VK_SUCCESS)
      return 0.0;
    return (t[1] - t[0]) * context_.properties().limits.timestampPeriod * 1e-6;
  }

 private:
  const render::VulkanContext& context_;
  render::vk::CommandBuffer cmd_;
  render::vk::Fence fence_;
  render::vk::QueryPool queries_;
  bool timestamps_ = false, stamped_ = false;
};

Camera eyeCamera(const StageView& view, const XrView& v, int width, int height) {
  const XrPosef& p = v.pose;
  const Rigid pose = view.poseToScene(Quat(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z),
                                      Vec3(p.position.x, p.position.y, p.position.z));
  return Camera::fromOpenXr(pose.q, pose.t, v.fov.angleLeft, v.fov.angleRight, v.fov.angleUp, v.fov.angleDown, width,
                            height);
}

std::string readoutTitle(const net::ClientSession& session, const net::RemoteScene* scene, bool* warning) {
  const net::SessionStatus st = session.status();
  *warning = st.link != net::Link::Live;
  char text[256];
  if (st.link == net::Link::Offline)
    std::snprintf(text, sizeof text, "offline: %s (retry in %.1f s)", st.message.c_str(), st.retryIn);
  else if (st.link == net::Link::Live && scene)
    std::snprintf(text, sizeof text, "live: %s at %s", scene->name.c_str(), session.options().address.c_str());
  else
    std::snprintf(text, sizeof text, "%s: %s", net::linkName(st.link), st.message.c_str());
  return text;
}

std::vector<std::string> readoutLines(const Interaction& interaction, const net::RemoteScene& scene,
                                      const ControlState* state, const std::string& error) {
  std::vector<std::string> lines;
  char text[256];
  const int node = interaction.selected();
  std::snprintf(text, sizeof text, "layer %d of %d", interaction.layer(), std::max(1, scene.layers));
  std::string layer = text;
  if (node < 0) {
    lines.push_back(layer + ": nothing selected (trigger selects)");
  } else {
    lines.push_back(layer + ": " + scene.tree.node(node).name + " (node " + std::to_string(node) + ")");
    if (state && node < static_cast<int>(state->nodes.size())) {
      const NodeControls& c = state->nodes[node];
      const char* freeze = c.freeze == FreezeMode::None   ? "moving"
                           : c.freeze == FreezeMode::Hold ? "frozen (hold)"
                                                          : "frozen (rest)";
      std::snprintf(text, sizeof text, "%s, speed %.2f, scale %.2f", freeze, c.warp.speed, c.scaleRot);
      lines.push_back(text);
    }
  }
  if (interaction.grabbing())
    lines.push_back("moving the scene");
  else if (interaction.dragging())
    lines.push_back("dragging");
  if (!error.empty()) lines.push_back("refused: " + error);
  return lines;
}

// What outlives a session: the server connection, the edits on their way, the controls'
// state and the view's placement, the actions, the frame log.
struct Lasting {
  const ClientOptions& options;
  Controllers& controllers;
  net::ClientSession& session;
  EditSender& sender;
  Interaction& interaction;
  FrameLog& log;
  uint64_t sceneGeneration = 0, frameIndex = 0, renderedFrames = 0;
};

enum class SessionEnd { Exited, Lost, InstanceLost };

// One OpenXR session, from its Vulkan device to EXITING (or a loss).
SessionEnd runSession(Instance& instance, Lasting& l, const std::atomic<bool>& stop) {
  const ClientOptions& options = l.options;
  // Declared in the order OpenXR and Vulkan need them made; they go in reverse (the
  // session's children, the session, then the device).
  render::VulkanContext context(instance.vulkanOptions(options.validation));
  spdlog::info("Vulkan device: {}", context.deviceName());
  Session xs(instance, context);
  Controllers& controllers = l.controllers;
  const ControllersAttached attached(controllers, xs.session);

  uint32_t viewCount = 0;
  check(xrEnumerateViewConfigurationViews(instance.handle(), instance.system(),
                                          XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO, 0, &viewCount, nullptr),
        "xrEnumerateViewConfigurationViews");
  if (viewCount != 2)
    throw XrFailure(XR_ERROR_VIEW_CONFIGURATION_TYPE_UNSUPPORTED,
                    "the stereo view configuration has " + std::to_string(viewCount) + " views");
  std::vector<XrViewConfigurationView> configs(viewCount, {XR_TYPE_VIEW_CONFIGURATION_VIEW});
  check(
      xrEnumerateViewConfigurationViews(instance.handle(), instance.system(), XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO,
                                        viewCount, &viewCount, configs.data()),
      "xrEnumerateViewConfigurationViews");
  const int width = static_cast<int>(configs[0].recommendedImageRectWidth);
  const int height = static_cast<int>(configs[0].recommendedImageRectHeight);

  const int64_t format = chooseSwapchainFormat(xs.session);
  render::SplatRenderer renderer(context, options.raster);
  spdlog::info("raster: {}", render::rasterPathName(renderer.rasterPath()));
  // The eyes written through a UNORM view of an sRGB swapchain where the runtime allows it,
  // else through the sRGB format (the compositor then decodes for the store to encode).
  std::unique_ptr<render::Compositor> compositorOwner;
  std::vector<std::unique_ptr<EyeSwapchain>> swapchains;
  for (const VkFormat viewFormat : {unormViewFormat(format), static_cast<VkFormat>(format)}) {
    swapchains.clear();
    compositorOwner.reset();
    compositorOwner =
        std::make_unique<render::Compositor>(context, viewFormat, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    try {
      for (int e = 0; e < 2; ++e)
        swapchains.push_back(
            std::make_unique<EyeSwapchain>(xs.session, context, *compositorOwner, format, width, height));
      break;
    } catch (const XrFailure& e) {
      if (viewFormat == static_cast<VkFormat>(format)) throw;
      spdlog::warn("the runtime refuses a mutable-format swapchain ({}); writing the eyes through sRGB", e.what());
    }
  }
  render::Compositor& compositor = *compositorOwner;
  std::vector<std::unique_ptr<render::SplatTarget>> targets;
  for (int e = 0; e < 2; ++e) targets.push_back(std::make_unique<render::SplatTarget>(renderer, width, height));
  constexpr int kPickSize = 9;  // the small view along a ray; its centre is what the ray hits
  render::SplatTarget pickTarget(renderer, kPickSize, kPickSize);
  Overlay overlay(context, compositor, 2, width, height);
  FrameSubmit submit(context);
  FrameLog& log = l.log;
  spdlog::info("session on {} space, two {}x{} eyes, swapchain format {} written as {}", xs.worldName, width, height,
               format, static_cast<int>(compositor.format()));

  net::ClientSession& session = l.session;
  viewer::Viewer viewer(renderer, session);
  EditSender& sender = l.sender;
  Interaction& interaction = l.interaction;

  SessionEnd ending = SessionEnd::Exited;
  bool quit = false;
  std::string profiles[kHands];
  int picked[kHands] = {-1, -1};
  float pickDepth[kHands] = {0, 0};
  auto lastFrame = Clock::now();

  auto requestExit = [&](const char* why) {
    if (xs.exitRequested) return;
    xs.exitRequested = true;
    spdlog::info("{}: asking the runtime to end the session", why);
    if (xs.running) check(xrRequestExitSession(xs.session), "xrRequestExitSession");
  };

  while (!quit) {
    if (stop.load()) {
      if (!xs.running) break;  // nothing shown yet: nothing to run down
      requestExit("stopping");
    }
    // Events: session states, interaction profiles, an instance about to go.
    for (;;) {
      XrEventDataBuffer ev{XR_TYPE_EVENT_DATA_BUFFER};
      const XrResult r = xrPollEvent(instance.handle(), &ev);
      if (r == XR_EVENT_UNAVAILABLE) break;
      check(r, "xrPollEvent");
      if (ev.type == XR_TYPE_EVENT_DATA_SESSION_STATE_CHANGED) {
        const auto& e = reinterpret_cast<const XrEventDataSessionStateChanged&>(ev);
        xs.state = e.state;
        spdlog::info("session state {}", stateName(e.state));
        switch (e.state) {
          case XR_SESSION_STATE_READY: {
            XrSessionBeginInfo bi{XR_TYPE_SESSION_BEGIN_INFO};
            bi.primaryViewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
            check(xrBeginSession(xs.session, &bi), "xrBeginSession");
            xs.running = true;
            if (xs.exitRequested || stop.load()) {
              xs.exitRequested = false;
              requestExit("stopping");
            }
            break;
          }
          case XR_SESSION_STATE_STOPPING:
            check(xrEndSession(xs.session), "xrEndSession");
            xs.running = false;
            break;
          case XR_SESSION_STATE_EXITING:
            quit = true;
            break;
          case XR_SESSION_STATE_LOSS_PENDING:
            spdlog::warn("the runtime is losing the session (the headset went away?)");
            ending = SessionEnd::Lost;
            quit = true;
            break;
          default:
            break;
        }
      } else if (ev.type == XR_TYPE_EVENT_DATA_INSTANCE_LOSS_PENDING) {
        spdlog::error("the OpenXR runtime is going away; exiting");
        ending = SessionEnd::InstanceLost;
        quit = true;
      } else if (ev.type == XR_TYPE_EVENT_DATA_INTERACTION_PROFILE_CHANGED) {
        for (int h = 0; h < kHands; ++h) {
          const std::string p = controllers.currentProfile(xs.session, h);
          if (p != profiles[h]) spdlog::info("{} hand: {}", handName(h), p.empty() ? "no controller" : p);
          profiles[h] = p;
        }
      } else if (ev.type == XR_TYPE_EVENT_DATA_EVENTS_LOST) {
        spdlog::warn("the runtime dropped {} events",
                     reinterpret_cast<const XrEventDataEventsLost&>(ev).lostEventCount);
      }
    }
    if (quit) break;
    if (!xs.running) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      continue;
    }

    FrameRecord rec;
    rec.frame = l.frameIndex++;
    auto t = Clock::now();
    XrFrameState fs{XR_TYPE_FRAME_STATE};
    check(xrWaitFrame(xs.session, nullptr, &fs), "xrWaitFrame");
    rec.wait = msSince(t);
    const auto waited = Clock::now();
    const double dt = std::chrono::duration<double>(waited - lastFrame).count();
    lastFrame = waited;
    check(xrBeginFrame(xs.session, nullptr), "xrBeginFrame");
    rec.displayTime = fs.predictedDisplayTime;
    rec.displaySteady = instance.toSteady(fs.predictedDisplayTime);
    rec.link = net::linkName(session.status().link);

    // The motion at the display time, on the playback clock of the newest control state.
    t = Clock::now();
    MotionFrame pulledFrame;
    if (const auto sceneTime = session.sceneTimeAt(rec.displaySteady)) {
      rec.sceneTime = *sceneTime;
      rec.pulled = session.pull(*sceneTime, options.pullTimeout, &pulledFrame);
    }
    rec.pull = msSince(t);
    t = Clock::now();
    viewer.update(rec.pulled ? &pulledFrame : nullptr);
    rec.upload = msSince(t);
    const auto scene = viewer.scene();
    if (scene && session.sceneGeneration() != l.sceneGeneration) {
      l.sceneGeneration = session.sceneGeneration();
      interaction.setView(StageView::fitting(scene->boundsMin, scene->boundsMax, options.sceneSize));
    }
    if (viewer.hasFrame()) {
      rec.frameTime = viewer.frame().time;
      rec.version = viewer.frame().version;
    }

    // Where the eyes, the head and the hands are at the display time.
    XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO};
    li.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
    li.displayTime = fs.predictedDisplayTime;
    li.space = xs.world;
    XrViewState vs{XR_TYPE_VIEW_STATE};
    XrView views[2] = {{XR_TYPE_VIEW}, {XR_TYPE_VIEW}};
    uint32_t located = 0;
    check(xrLocateViews(xs.session, &li, &vs, 2, &located, views), "xrLocateViews");
    const bool viewsValid = (vs.viewStateFlags & XR_VIEW_STATE_ORIENTATION_VALID_BIT) &&
                            (vs.viewStateFlags & XR_VIEW_STATE_POSITION_VALID_BIT);
    XrSpaceLocation headLoc{XR_TYPE_SPACE_LOCATION};
    check(xrLocateSpace(xs.head, xs.world, fs.predictedDisplayTime, &headLoc), "xrLocateSpace (head)");
    HandInput hands[kHands];
    controllers.sync(xs.session, xs.world, fs.predictedDisplayTime, xs.state == XR_SESSION_STATE_FOCUSED, hands);

    OverlayContent overlayContent;
    const bool render = fs.shouldRender && viewsValid && scene && viewer.hasFrame();
    if (scene) {
      // What each ray points at: a small view along it (one hand a frame), its centre picked.
      t = Clock::now();
      const int h = static_cast<int>(rec.frame % kHands);
      if (hands[h].aim.valid && render) {
        const Rigid aim = interaction.view().poseToScene(hands[h].aim.orientation, hands[h].aim.position);
        const double a = 0.004;
        const Camera pickCamera = Camera::fromOpenXr(aim.q, aim.t, -a, a, a, -a, kPickSize, kPickSize);
        VkCommandBuffer cmd = submit.begin();
        renderer.record(cmd, pickTarget, pickCamera, {options.background, false, false}, 2);
        submit.submitAndWait();
        const render::PickResult p = renderer.pick(kPickSize / 2, kPickSize / 2);
        rec.pickView = renderer.timings(2);
        picked[h] = p.alpha > 0.3f ? p.node : -1;
        pickDepth[h] = p.depth;
      } else if (!hands[h].aim.valid) {
        picked[h] = -1;
      }
      rec.pick = msSince(t);
      // The part a ray is on, as the trigger would select it (the right hand's first).
      int pointed = -1;
      for (int hh : {kRight, kLeft})
        if (pointed < 0 && hands[hh].aim.valid)
          pointed = viewer::nodeOnLayer(scene->tree, picked[hh], interaction.layer());
      viewer.setPointed(options.overlay ? pointed : -1);  // a clean capture has no pointer tint
      const std::optional<ControlState> state = viewer.state();
      const std::vector<Edit> edits = interaction.update(hands, picked, *scene, state ? &*state : nullptr, dt);
      SceneLimits limits{scene->tree.size(), std::max(1, scene->layers), (scene->boundsMax - scene->boundsMin).norm()};
      for (const Edit& e : edits) {
        sender.post(e, limits);
        rec.edits.push_back(commandText(e.command));
      }

      for (int hh = 0; hh < kHands; ++hh) {
        if (!hands[hh].aim.valid) continue;
        const Rigid aim = interaction.view().poseToScene(hands[hh].aim.orientation, hands[hh].aim.position);
        const Vec3 dir = aim.q * Vec3(0, 0, -1);
        OverlayRay ray;
        ray.from = aim.t;
        ray.onPart = picked[hh] >= 0;
        ray.to = aim.t + dir * (ray.onPart ? pickDepth[hh] : 2.0 / interaction.view().scale);
        if (ray.onPart) ray.label = scene->tree.node(picked[hh]).name;
        overlayContent.rays.push_back(ray);
      }
      overlayContent.readout.push_back(readoutTitle(session, scene.get(), &overlayContent.warning));
      for (const std::string& line : readoutLines(interaction, *scene, state ? &*state : nullptr, sender.lastError()))
        overlayContent.readout.push_back(line);
    } else {
      overlayContent.readout.push_back(readoutTitle(session, nullptr, &overlayContent.warning));
    }
    if (headLoc.locationFlags & XR_SPACE_LOCATION_POSITION_VALID_BIT) {
      const XrPosef& hp = headLoc.pose;
      const Quat hq(hp.orientation.w, hp.orientation.x, hp.orientation.y, hp.orientation.z);
      const Vec3 at = Vec3(hp.position.x, hp.position.y, hp.position.z) + hq * Vec3(0.0, -0.62, -1.0);
      overlayContent.readoutAt = interaction.view().toScene(at);
    }

    XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
    end.displayTime = fs.predictedDisplayTime;
    end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
    XrCompositionLayerProjectionView pv[2] = {{XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW},
                                              {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW}};
    XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
    const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<XrCompositionLayerBaseHeader*>(&layer)};
    if (render) {
      t = Clock::now();
      const render::ViewSettings settings{options.background, options.colorByNode, true};
      Camera cameras[2];
      VkCommandBuffer cmd = submit.begin();
      for (int e = 0; e < 2; ++e) {
        cameras[e] = eyeCamera(interaction.view(), views[e], width, height);
        renderer.record(cmd, *targets[e], cameras[e], settings, e);
      }
      rec.record = msSince(t);
      t = Clock::now();
      submit.stamp(0);
      for (int e = 0; e < 2; ++e) {
        compositor.begin(cmd, swapchains[e]->acquire(), swapchains[e]->extent(), *targets[e], options.background, e);
        if (options.overlay) overlay.record(cmd, e, cameras[e], overlayContent, dt);
        compositor.end(cmd);
        pv[e].pose = views[e].pose;
        pv[e].fov = views[e].fov;
        pv[e].subImage.swapchain = swapchains[e]->handle();
        pv[e].subImage.imageRect.extent = {width, height};
      }
      submit.stamp(1);
      rec.composite = msSince(t);
      t = Clock::now();
      submit.submitAndWait();
      for (int e = 0; e < 2; ++e) swapchains[e]->release();
      rec.gpu = msSince(t);
      rec.gpuComposite = submit.stampedMs();
      for (int e = 0; e < 2; ++e) {
        rec.eyes[e] = renderer.timings(e);
        rec.cameras[e] = cameras[e];
      }
      layer.space = xs.world;
      layer.viewCount = 2;
      layer.views = pv;
      end.layerCount = 1;
      end.layers = layers;
      rec.rendered = true;
    }
    t = Clock::now();
    check(xrEndFrame(xs.session, &end), "xrEndFrame");
    rec.endFrame = msSince(t);
    rec.waitToEnd = msSince(waited);
    log.add(rec);
    if (rec.rendered && options.frames && ++l.renderedFrames == options.frames)
      requestExit("rendered the frames asked for");
  }
  vkDeviceWaitIdle(context.device());
  return ending;
}

}  // namespace

int runClient(const ClientOptions& options, const std::atomic<bool>& stop) {
  Instance instance("mhg-xr");
  Controllers controllers(instance.handle());
  FrameLog log(options.frameLog);
  net::SessionOptions so;
  so.address = options.server;
  so.security = options.security;
  so.client = options.client;
  so.rateHz = 0.0;  // pull only: each frame asks for its display time
  so.compactFrames = options.compactFrames;
  net::ClientSession session(so);
  EditSender sender(session);
  Interaction interaction(options.client);
  Lasting lasting{options, controllers, session, sender, interaction, log};
  int exitCode = 0;
  for (;;) {
    const SessionEnd end = runSession(instance, lasting, stop);
    if (end == SessionEnd::InstanceLost) exitCode = 1;
    if (end != SessionEnd::Lost) break;
    // A lost session is made again once the runtime has the headset back.
    spdlog::info("waiting for the headset to come back");
    while (!stop.load() && !instance.findSystem()) std::this_thread::sleep_for(std::chrono::milliseconds(250));
    if (stop.load()) break;
    spdlog::info("the headset is back: starting a new session");
  }
  spdlog::info("frames: {}", log.summary());
  return exitCode;
}

}  // namespace mhg::xr
