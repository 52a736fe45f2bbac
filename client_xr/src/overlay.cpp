#include "overlay.h"

#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>

namespace mhg::xr {
namespace {

void checkVk(VkResult r) {
  if (r != VK_SUCCESS) spdlog::error("overlay: VkResult {}", static_cast<int>(r));
}

// The part of segment a-b in front of the camera's near plane, in pixels; false when none.
bool projectSegment(const Camera& c, Vec3 a, Vec3 b, ImVec2* pa, ImVec2* pb) {
  constexpr double kNear = 0.01;
  Vec3 ca = c.toCamera(a), cb = c.toCamera(b);
  if (ca.z() < kNear && cb.z() < kNear) return false;
  if (ca.z() < kNear) ca = ca + (cb - ca) * ((kNear - ca.z()) / (cb.z() - ca.z()));
  if (cb.z() < kNear) cb = cb + (ca - cb) * ((kNear - cb.z()) / (ca.z() - cb.z()));
  auto pixel = [&](const Vec3& p) {
    return ImVec2(static_cast<float>(c.fx * p.x() / p.z() + c.cx), static_cast<float>(c.fy * p.y() / p.z() + c.cy));
  };
  *pa = pixel(ca);
  *pb = pixel(cb);
  return true;
}

}  // namespace

struct Overlay::Eye {
  ImGuiContext* context = nullptr;
  bool backend = false;
};

Overlay::Overlay(render::VulkanContext& context, const render::Compositor& compositor, int eyes, int width, int height)
    : device_(context.device()), width_(width), height_(height) {
  // Text about 1/60 of the eye's height, as a desktop panel's is of a window's.
  scale_ = std::max(1.0f, static_cast<float>(height) / 800.0f);
  ImFontConfig font;
  font.SizePixels = std::round(13.0f * scale_);
  VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, static_cast<uint32_t>(4 * eyes)};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dpi.maxSets = static_cast<uint32_t>(4 * eyes);
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &size;
  if (vkCreateDescriptorPool(device_, &dpi, nullptr, pool_.replace(device_)) != VK_SUCCESS)
    throw render::VulkanError("cannot create the overlay's descriptor pool");
  ImGuiContext* previous = ImGui::GetCurrentContext();
  for (int e = 0; e < eyes; ++e) {
    auto& eye = eyes_.emplace_back(std::make_unique<Eye>());
    eye->context = ImGui::CreateContext();
    ImGui::SetCurrentContext(eye->context);
    ImGuiIO& io = ImGui::GetIO();
    io.Fonts->AddFontDefault(&font);
    io.IniFilename = nullptr;
    io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
    ImGui::StyleColorsDark();
    ImGui::GetStyle().ScaleAllSizes(scale_);
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = context.instance();
    info.PhysicalDevice = context.physicalDevice();
    info.Device = context.device();
    info.QueueFamily = context.queueFamily();
    info.Queue = context.queue();
    info.DescriptorPool = pool_;
    // Each eye draws once a frame and frames are waited for, so two buffers never overlap.
    info.MinImageCount = 2;
    info.ImageCount = 2;
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkVk;
    ImGui_ImplVulkan_Init(&info, compositor.renderPass());
    eye->backend = true;
    context.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
  }
  ImGui::SetCurrentContext(previous);
}

Overlay::~Overlay() {
  vkDeviceWaitIdle(device_);
  for (auto& eye : eyes_) {
    ImGui::SetCurrentContext(eye->context);
    if (eye->backend) ImGui_ImplVulkan_Shutdown();
    ImGui::DestroyContext(eye->context);
  }
  ImGui::SetCurrentContext(nullptr);
}

void Overlay::record(VkCommandBuffer cmd, int eye, const Camera& camera, const OverlayContent& content, double dt) {
  ImGui::SetCurrentContext(eyes_.at(eye)->context);
  ImGuiIO& io = ImGui::GetIO();
  io.DeltaTime = static_cast<float>(std::max(dt, 1e-4));
  ImGui_ImplVulkan_NewFrame();
  ImGui::NewFrame();
  ImDrawList* draw = ImGui::GetBackgroundDrawList();
  const float thick = 2.0f * scale_;
  for (const OverlayRay& ray : content.rays) {
    ImVec2 a, b;
    if (!projectSegment(camera, ray.from, ray.to, &a, &b)) continue;
    const ImU32 colour = ray.onPart ? IM_COL32(255, 190, 60, 230) : IM_COL32(200, 220, 255, 150);
    draw->AddLine(a, b, colour, thick);
    if (ray.onPart) draw->AddCircleFilled(b, 3.0f * thick, colour);
    if (!ray.label.empty() && camera.toCamera(ray.to).z() > 0.01)
      draw->AddText(ImVec2(b.x + 4 * thick, b.y - 8 * thick), IM_COL32(255, 255, 255, 240), ray.label.c_str());
  }
  const Vec3 at = camera.toCamera(content.readoutAt);
  if (!content.readout.empty() && at.z() > 0.01) {
    const ImVec2 centre(static_cast<float>(camera.fx * at.x() / at.z() + camera.cx),
                        static_cast<float>(camera.fy * at.y() / at.z() + camera.cy));
    ImGui::SetNextWindowPos(centre, ImGuiCond_Always, ImVec2(0.5f, 0.5f));
    ImGui::SetNextWindowBgAlpha(0.65f);
    ImGui::Begin("readout", nullptr,
                 ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoInputs |
                     ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoFocusOnAppearing | ImGuiWindowFlags_NoNav);
    for (size_t i = 0; i < content.readout.size(); ++i) {
      const bool alert = content.warning && i == 0;
      if (alert) ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(255, 120, 90, 255));
      ImGui::TextUnformatted(content.readout[i].c_str());
      if (alert) ImGui::PopStyleColor();
    }
    ImGui::End();
  }
  ImGui::Render();
  ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);
}

}  // namespace mhg::xr
