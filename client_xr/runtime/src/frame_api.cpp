// The frame loop: xrWaitFrame paces to the display grid (FrameClock), xrBeginFrame and
// xrEndFrame check the order and the submitted layers, and xrEndFrame captures the eyes.
// The first waited frame makes a begun session SYNCHRONIZED; the first ended frame VISIBLE
// and FOCUSED.
#include <thread>

#include "api.h"
#include "capture.h"

namespace mhg::xr {
namespace {

constexpr uint32_t kMaxLayers = XR_MIN_COMPOSITION_LAYERS_SUPPORTED;

// Checks one projection layer against the specification; XR_SUCCESS when it may be shown.
XrResult checkProjection(XrSession session, const XrCompositionLayerProjection& layer) {
  const Space* space = runtime().spaces.get(layer.space);
  if (!space) return XR_ERROR_HANDLE_INVALID;
  if (space->session != session) return XR_ERROR_VALIDATION_FAILURE;
  if (layer.viewCount != 2 || !layer.views) return XR_ERROR_VALIDATION_FAILURE;
  for (uint32_t v = 0; v < layer.viewCount; ++v) {
    const XrCompositionLayerProjectionView& view = layer.views[v];
    if (view.type != XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW) return XR_ERROR_VALIDATION_FAILURE;
    const Swapchain* sc = runtime().swapchains.get(view.subImage.swapchain);
    if (!sc) return XR_ERROR_HANDLE_INVALID;
    if (sc->session != session || sc->lastReleased < 0 || !sc->images->isColor()) return XR_ERROR_LAYER_INVALID;
    const XrRect2Di& r = view.subImage.imageRect;
    if (r.offset.x < 0 || r.offset.y < 0 || r.extent.width <= 0 || r.extent.height <= 0 ||
        uint64_t(r.offset.x) + r.extent.width > sc->info.width || uint64_t(r.offset.y) + r.extent.height > sc->info.height)
      return XR_ERROR_SWAPCHAIN_RECT_INVALID;
    if (view.subImage.imageArrayIndex >= sc->info.arraySize) return XR_ERROR_VALIDATION_FAILURE;
    const XrQuaternionf& q = view.pose.orientation;
    if (std::abs(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w - 1.0f) > 1e-2f) return XR_ERROR_POSE_INVALID;
  }
  return XR_SUCCESS;
}

void capture(Instance& in, const XrCompositionLayerProjection& layer, uint64_t frame) {
  for (uint32_t v = 0; v < layer.viewCount; ++v) {
    const XrSwapchainSubImage& sub = layer.views[v].subImage;
    Swapchain& sc = *runtime().swapchains.get(sub.swapchain);
    const std::string path = capturePath(in.settings.captureDir, frame, v);
    try {
      auto rgb = sc.images->readRgb(uint32_t(sc.lastReleased), sub.imageArrayIndex, sub.imageRect.offset.x,
                                    sub.imageRect.offset.y, uint32_t(sub.imageRect.extent.width),
                                    uint32_t(sub.imageRect.extent.height));
      if (!in.capture) in.capture = std::make_unique<CaptureWriter>();
      in.capture->write(path, uint32_t(sub.imageRect.extent.width), uint32_t(sub.imageRect.extent.height),
                        std::move(rgb));
    } catch (const std::exception& e) {
      logError(std::string("capture: ") + path + ": " + e.what());
    }
  }
}

}  // namespace

XrResult api::WaitFrame(XrSession handle, const XrFrameWaitInfo* info, XrFrameState* state) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if ((info && info->type != XR_TYPE_FRAME_WAIT_INFO) || !typed(state, XR_TYPE_FRAME_STATE))
    return XR_ERROR_VALIDATION_FAILURE;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  const FrameClock::Slot slot = s->clock->next(monotonicNs());
  const int64_t period = s->clock->period();
  lock.unlock();
  std::this_thread::sleep_until(std::chrono::steady_clock::time_point(std::chrono::nanoseconds(slot.wakeNs)));
  lock.lock();
  s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  Instance& in = *findInstance(s->instance);
  ++in.stats.framesWaited;
  s->waited.push_back(slot.displayNs);
  if (s->state == XR_SESSION_STATE_READY) setState(in, handle, *s, XR_SESSION_STATE_SYNCHRONIZED);
  runScriptEvents(in, handle, *s);
  state->predictedDisplayTime = slot.displayNs;
  state->predictedDisplayPeriod = period;
  state->shouldRender = s->state == XR_SESSION_STATE_VISIBLE || s->state == XR_SESSION_STATE_FOCUSED;
  return XR_SUCCESS;
}

XrResult api::BeginFrame(XrSession handle, const XrFrameBeginInfo* info) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (info && info->type != XR_TYPE_FRAME_BEGIN_INFO) return XR_ERROR_VALIDATION_FAILURE;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  if (s->waited.empty()) return XR_ERROR_CALL_ORDER_INVALID;
  Instance& in = *findInstance(s->instance);
  const bool discarded = s->begun.has_value();
  s->begun = s->waited.front();
  s->waited.pop_front();
  ++in.stats.framesBegun;
  if (discarded) ++in.stats.framesDiscarded;
  return discarded ? XR_FRAME_DISCARDED : XR_SUCCESS;
}

XrResult api::EndFrame(XrSession handle, const XrFrameEndInfo* info) {
  auto lock = lockApi();
  Session* s = findSession(handle);
  if (!s) return XR_ERROR_HANDLE_INVALID;
  if (!typed(info, XR_TYPE_FRAME_END_INFO)) return XR_ERROR_VALIDATION_FAILURE;
  if (!s->running) return XR_ERROR_SESSION_NOT_RUNNING;
  if (!s->begun) return XR_ERROR_CALL_ORDER_INVALID;
  if (info->displayTime != *s->begun) return XR_ERROR_TIME_INVALID;
  if (info->environmentBlendMode != XR_ENVIRONMENT_BLEND_MODE_OPAQUE) return XR_ERROR_ENVIRONMENT_BLEND_MODE_UNSUPPORTED;
  if (info->layerCount > kMaxLayers) return XR_ERROR_LAYER_LIMIT_EXCEEDED;
  if (info->layerCount > 0 && !info->layers) return XR_ERROR_LAYER_INVALID;
  // Every layer is checked before anything is shown: a bad frame changes nothing.
  std::vector<const XrCompositionLayerProjection*> projections;
  for (uint32_t i = 0; i < info->layerCount; ++i) {
    const XrCompositionLayerBaseHeader* layer = info->layers[i];
    if (!layer || layer->type != XR_TYPE_COMPOSITION_LAYER_PROJECTION) return XR_ERROR_LAYER_INVALID;
    const auto* projection = reinterpret_cast<const XrCompositionLayerProjection*>(layer);
    if (const XrResult r = checkProjection(handle, *projection); XR_FAILED(r)) return r;
    projections.push_back(projection);
  }
  Instance& in = *findInstance(s->instance);
  ++in.stats.framesEnded;
  if (!projections.empty()) {
    const uint64_t frame = in.stats.projectionFrames++;
    if (!in.settings.captureDir.empty() && frame % in.settings.captureEvery == 0) capture(in, *projections.front(), frame);
  }
  s->begun.reset();
  if (s->state == XR_SESSION_STATE_SYNCHRONIZED && !s->exitRequested) {
    setState(in, handle, *s, XR_SESSION_STATE_VISIBLE);
    setState(in, handle, *s, XR_SESSION_STATE_FOCUSED);
  }
  return XR_SUCCESS;
}

}  // namespace mhg::xr
