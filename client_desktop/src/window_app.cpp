#include "window_app.h"

#define GLFW_INCLUDE_VULKAN
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_vulkan.h>
#include <imgui.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

#include "mhg/imaging/png.h"
#include "mhg/render/presenter.h"
#include "mhg/render/vk_handle.h"
#include "mhg/viewer/viewer.h"
#include "panel.h"

namespace mhg::desktop {
namespace {

using Clock = std::chrono::steady_clock;

double scrolled = 0.0;  // wheel steps since the last frame (GLFW reports them by callback)
void onScroll(GLFWwindow*, double, double dy) { scrolled += dy; }

void checkImGuiVk(VkResult r) {
  if (r != VK_SUCCESS) spdlog::error("imgui vulkan backend: VkResult {}", static_cast<int>(r));
}

// Mouse and keys to camera moves and shortcuts, as in common 3D tools.
class Input {
 public:
  explicit Input(GLFWwindow* w) : window_(w) {}

  // Returns the pixel of a click (press and release without dragging), or (-1, -1).
  std::pair<int, int> update(OrbitView& view, bool uiHasMouse, float contentScale) {
    double x, y;
    glfwGetCursorPos(window_, &x, &y);
    const double dx = x - lastX_, dy = y - lastY_;
    lastX_ = x;
    lastY_ = y;
    const bool left = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_LEFT) == GLFW_PRESS;
    const bool right = glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_RIGHT) == GLFW_PRESS ||
                       glfwGetMouseButton(window_, GLFW_MOUSE_BUTTON_MIDDLE) == GLFW_PRESS;
    const bool shift = glfwGetKey(window_, GLFW_KEY_LEFT_SHIFT) == GLFW_PRESS ||
                       glfwGetKey(window_, GLFW_KEY_RIGHT_SHIFT) == GLFW_PRESS;
    std::pair<int, int> click{-1, -1};
    if ((left || right) && !dragging_ && !uiHasMouse) {
      // The pointer's travel before the press is not part of the drag.
      dragging_ = true;
      moved_ = 0.0;
      selecting_ = left && !right && !shift;  // a plain left click selects if it does not drag
    } else if (dragging_) {
      moved_ += std::abs(dx) + std::abs(dy);
      if (right || (left && shift)) {
        view.pan(-dx * 0.0015, dy * 0.0015);
      } else if (left) {
        view.orbit(-dx * 0.006, dy * 0.006);
      } else {
        dragging_ = false;
        if (selecting_ && moved_ < 3.0)
          click = {static_cast<int>(x * contentScale), static_cast<int>(y * contentScale)};
      }
    }
    if (!uiHasMouse && scrolled != 0.0) view.zoom(std::pow(0.88, scrolled));
    scrolled = 0.0;
    return click;
  }

 private:
  GLFWwindow* window_;
  double lastX_ = 0, lastY_ = 0, moved_ = 0;
  bool dragging_ = false, selecting_ = false;
};

// GLFW, a window and ImGui, each released by its owner on every path out of runWindow.
struct Glfw {
  Glfw() : ok(glfwInit() == GLFW_TRUE) {}
  ~Glfw() {
    if (ok) glfwTerminate();
  }
  Glfw(const Glfw&) = delete;
  Glfw& operator=(const Glfw&) = delete;
  bool ok;
};

struct WindowDeleter {
  void operator()(GLFWwindow* w) const { glfwDestroyWindow(w); }
};
using Window = std::unique_ptr<GLFWwindow, WindowDeleter>;

render::vk::DescriptorPool uiDescriptorPool(VkDevice device) {
  VkDescriptorPoolSize poolSize{VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER, 16};
  VkDescriptorPoolCreateInfo dpi{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  dpi.flags = VK_DESCRIPTOR_POOL_CREATE_FREE_DESCRIPTOR_SET_BIT;
  dpi.maxSets = 16;
  dpi.poolSizeCount = 1;
  dpi.pPoolSizes = &poolSize;
  render::vk::DescriptorPool pool;
  if (vkCreateDescriptorPool(device, &dpi, nullptr, pool.replace(device)) != VK_SUCCESS)
    throw render::VulkanError("cannot create the UI's descriptor pool");
  return pool;
}

struct ImGuiContextOwner {
  ImGuiContextOwner() {
    IMGUI_CHECKVERSION();
    ImGui::CreateContext();
    ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini files left in the working directory
    ImGui::StyleColorsDark();
  }
  ~ImGuiContextOwner() { ImGui::DestroyContext(); }
};

struct ImGuiGlfwBackend {
  explicit ImGuiGlfwBackend(GLFWwindow* window) { ImGui_ImplGlfw_InitForVulkan(window, true); }
  ~ImGuiGlfwBackend() { ImGui_ImplGlfw_Shutdown(); }
};

struct ImGuiVulkanBackend {
  ImGuiVulkanBackend(render::VulkanContext& context, render::Presenter& presenter, VkDescriptorPool pool)
      : device(context.device()) {
    ImGui_ImplVulkan_InitInfo info{};
    info.Instance = context.instance();
    info.PhysicalDevice = context.physicalDevice();
    info.Device = context.device();
    info.QueueFamily = context.queueFamily();
    info.Queue = context.queue();
    info.DescriptorPool = pool;
    info.MinImageCount = presenter.minImageCount();
    info.ImageCount = std::max(presenter.imageCount(), presenter.minImageCount());
    info.MSAASamples = VK_SAMPLE_COUNT_1_BIT;
    info.CheckVkResultFn = checkImGuiVk;
    ImGui_ImplVulkan_Init(&info, presenter.renderPass());
    context.submitAndWait([](VkCommandBuffer cmd) { ImGui_ImplVulkan_CreateFontsTexture(cmd); });
    ImGui_ImplVulkan_DestroyFontUploadObjects();
  }
  ~ImGuiVulkanBackend() {
    vkDeviceWaitIdle(device);
    ImGui_ImplVulkan_Shutdown();
  }
  VkDevice device;
};

// ImGui drawing into the presenter's pass; members are released in reverse.
struct ImGuiLayer {
  ImGuiLayer(GLFWwindow* window, render::VulkanContext& context, render::Presenter& presenter)
      : pool(uiDescriptorPool(context.device())), glfw(window), vulkan(context, presenter, pool) {}
  render::vk::DescriptorPool pool;
  ImGuiContextOwner imgui;
  ImGuiGlfwBackend glfw;
  ImGuiVulkanBackend vulkan;
};

// The keyboard shortcuts of the viewport (when the UI does not want the keys).
void shortcuts(Panel& panel, viewer::Viewer& viewer, UiState& ui) {
  const ImGuiIO& io = ImGui::GetIO();
  if (io.WantCaptureKeyboard) return;  // ImGui 1.86 indexes keys by the GLFW key codes
  using K = PlaybackCommand::Kind;
  if (ImGui::IsKeyPressed(GLFW_KEY_SPACE) && viewer.state())
    panel.send(viewer, PlaybackCommand{viewer.state()->playback.playing ? K::Pause : K::Play, 0.0});
  if (ImGui::IsKeyPressed(GLFW_KEY_C)) ui.colorByNode = !ui.colorByNode;
  if (ImGui::IsKeyPressed(GLFW_KEY_F)) ui.frameScene = true;
  if (ImGui::IsKeyPressed(GLFW_KEY_H)) ui.showPanel = !ui.showPanel;
  if (ImGui::IsKeyPressed(GLFW_KEY_S)) ui.screenshot = true;
  if (ImGui::IsKeyPressed(GLFW_KEY_ESCAPE)) panel.select(viewer, ui, -1);
  if (ImGui::IsKeyPressed(GLFW_KEY_R)) panel.send(viewer, ResetCommand{io.KeyShift ? -1 : viewer.selection().node});
}

Window openWindow(const WindowOptions& options, const std::string& title) {
  glfwWindowHint(GLFW_CLIENT_API, GLFW_NO_API);
  Window window(glfwCreateWindow(options.width, options.height, title.c_str(), nullptr, nullptr));
  if (!window) return window;
  glfwSetScrollCallback(window.get(), onScroll);
  // A click shorter than a frame (lavapipe draws ~15 a second) still counts.
  glfwSetInputMode(window.get(), GLFW_STICKY_MOUSE_BUTTONS, GLFW_TRUE);
  return window;
}

render::ContextOptions windowContext(GLFWwindow* window) {
  render::ContextOptions contextOptions;
  uint32_t extensionCount = 0;
  const char** extensions = glfwGetRequiredInstanceExtensions(&extensionCount);
  for (uint32_t i = 0; i < extensionCount; ++i) contextOptions.instanceExtensions.emplace_back(extensions[i]);
  contextOptions.createSurface = [window](VkInstance instance) {
    VkSurfaceKHR surface = VK_NULL_HANDLE;
    if (glfwCreateWindowSurface(instance, window, nullptr, &surface) != VK_SUCCESS)
      throw render::VulkanError("cannot create a Vulkan surface for the window");
    return surface;
  };
  return contextOptions;
}

}  // namespace

int runWindow(net::ClientSession& session, const ViewOptions& viewOptions, const WindowOptions& options) {
  const Glfw glfw;
  if (!glfw.ok || !glfwVulkanSupported()) {
    std::fprintf(stderr,
                 "mhg-desktop: cannot open a window (no display or no Vulkan window support); "
                 "use --headless to render frames to files\n");
    return 1;
  }
  const Window window = openWindow(options, "mhg-desktop - " + session.options().address);
  if (!window) {
    std::fprintf(stderr, "mhg-desktop: cannot create a window\n");
    return 1;
  }
  render::VulkanContext context(windowContext(window.get()));
  render::SplatRenderer renderer(context, viewOptions.raster);
  spdlog::info("raster: {} ({})", render::rasterPathName(renderer.rasterPath()), context.deviceName());
  int fbWidth = 0, fbHeight = 0;
  glfwGetFramebufferSize(window.get(), &fbWidth, &fbHeight);
  render::Presenter presenter(context, fbWidth, fbHeight, options.vsync);
  std::unique_ptr<render::SplatTarget> target;
  viewer::Viewer viewer(renderer, session);
  Panel panel;
  UiState ui;
  ui.colorByNode = viewOptions.colorByNode;
  ui.background = viewOptions.background;
  const ImGuiLayer imgui(window.get(), context, presenter);

  Input input(window.get());
  OrbitView view;
  bool framed = false;
  size_t nextScript = 0;
  int frameIndex = 0, shots = 0;
  double fps = 0.0;
  auto last = Clock::now();
  bool lastFrameSeen = false;
  while (!glfwWindowShouldClose(window.get())) {
    glfwPollEvents();
    int w = 0, h = 0;
    glfwGetFramebufferSize(window.get(), &w, &h);
    if (w == 0 || h == 0) {  // minimised
      glfwWaitEventsTimeout(0.1);
      continue;
    }
    if (static_cast<uint32_t>(w) != presenter.extent().width || static_cast<uint32_t>(h) != presenter.extent().height) {
      presenter.resize(w, h);
      ImGui_ImplVulkan_SetMinImageCount(presenter.minImageCount());
    }
    VkCommandBuffer cmd = presenter.beginFrame();
    if (!cmd) {
      presenter.resize(w, h);
      continue;
    }
    if (!target || target->width() != w || target->height() != h)
      target = std::make_unique<render::SplatTarget>(renderer, w, h);

    // The previous frame is done: its pick data and timings are final.
    viewer.update();
    const auto scene = viewer.scene();
    if (scene && (!framed || ui.frameScene)) {
      view = viewOptions.orbit(scene->boundsMin, scene->boundsMax, w, h);
      framed = true;
      ui.frameScene = false;
    }
    for (; nextScript < options.script.size() && options.script[nextScript].frame <= frameIndex; ++nextScript) {
      const ScriptEntry& e = options.script[nextScript];
      panel.send(viewer, e.command);
      std::printf("frame %d: %s\n", frameIndex, e.text.c_str());
    }

    ImGui_ImplVulkan_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    int winW = 1, winH = 1;
    glfwGetWindowSize(window.get(), &winW, &winH);
    const auto click = input.update(view, ImGui::GetIO().WantCaptureMouse, static_cast<float>(w) / std::max(winW, 1));
    if (click.first >= 0 && scene) {
      const render::PickResult picked = renderer.pick(click.first, click.second);
      spdlog::debug("click at {},{}: node {} (alpha {:.2f}, depth {:.3f})", click.first, click.second, picked.node,
                    picked.alpha, picked.depth);
      panel.select(viewer, ui, picked.node);
    }
    shortcuts(panel, viewer, ui);
    PanelStats stats;
    stats.fps = fps;
    stats.gpu = renderer.timings();
    stats.device = context.deviceName();
    panel.draw(viewer, ui, stats);
    ImGui::Render();

    render::ViewSettings settings;
    settings.background = ui.background;
    settings.colorByNode = ui.colorByNode;
    settings.highlight = ui.highlight;
    renderer.record(cmd, *target, view.camera(w, h), settings);
    presenter.composite(cmd, *target, ui.background);
    ImGui_ImplVulkan_RenderDrawData(ImGui::GetDrawData(), cmd);

    ++frameIndex;
    const bool finalFrame = options.quitAfter > 0 && frameIndex >= options.quitAfter;
    const bool shoot = ui.screenshot || (finalFrame && !options.screenshot.empty());
    Image shot;
    presenter.endFrame(cmd, shoot ? &shot : nullptr);
    if (shoot) {
      const std::string path = finalFrame && !options.screenshot.empty()
                                   ? options.screenshot
                                   : "mhg-screenshot-" + std::to_string(++shots) + ".png";
      writePng(path, shot);
      std::printf("screenshot %s (%dx%d)\n", path.c_str(), shot.width, shot.height);
      ui.screenshot = false;
    }
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    fps = fps == 0.0 ? 1.0 / std::max(dt, 1e-6) : 0.9 * fps + 0.1 / std::max(dt, 1e-6);
    lastFrameSeen = viewer.hasFrame();
    if (finalFrame) break;
  }
  if (options.quitAfter > 0 && !lastFrameSeen) {
    std::fprintf(stderr, "mhg-desktop: no motion frame arrived: %s\n", session.status().message.c_str());
    return 1;
  }
  return 0;
}

}  // namespace mhg::desktop
