// The renderer seams a VR client needs, with the headless runtime: a VulkanContext whose
// instance and device XR_KHR_vulkan_enable2 makes, the splat renderer drawn per eye through
// the public Compositor into the runtime's swapchain images, and the eyes the runtime
// captured against the desktop path (SplatRenderer::render) for the same cameras.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>

#include "../support/temp_dir.h"
#include "mhg/imaging/orbit.h"
#include "mhg/imaging/png.h"
#include "mhg/render/compositor.h"
#include "mhg/render/context.h"
#include "mhg/render/splat_renderer.h"
#include "mhg/synth/scenes.h"
#include "xr_app.h"

namespace mhg::test {
namespace {

constexpr int kWidth = 240, kHeight = 200;

// The script's head where an orbit camera frames the scene: that camera's pose in OpenGL
// axes is an OpenXR pose.
std::string headScript(const Camera& framing) {
  const Eigen::Matrix4d c2w = framing.toBlender();
  const Quat q(Mat3(c2w.block<3, 3>(0, 0)));
  char text[512];
  std::snprintf(text, sizeof text, R"({"head": {"position": [%.9f, %.9f, %.9f], "orientation": [%.9f, %.9f, %.9f, %.9f]}})",
                c2w(0, 3), c2w(1, 3), c2w(2, 3), q.x(), q.y(), q.z(), q.w());
  return text;
}

struct EyeImages {
  VkImage image[2];
  render::vk::ImageView view[2];
  render::vk::Framebuffer framebuffer[2];
};

struct SeamsRun {
  Camera cameras[2];
  double transformMs[2] = {0, 0}, projectMs[2] = {0, 0};
  int validationMessages = 0;
  std::vector<Image> rendered;  // SplatRenderer::render for each eye's camera
};

// One stereo frame drawn into swapchains of `format` and submitted; the runtime captures it.
SeamsRun drawOneFrame(const TempDir& dir, int64_t format, const std::string& captureDir) {
  synth::SynthOptions so;
  so.gaussians = 4000;
  so.shDegree = 3;
  const synth::SynthScene scene = synth::makeScene("robot_arm", so);
  const Camera framing = OrbitView::framing(scene.boundsMin, scene.boundsMax, 0.8, kWidth, kHeight, 0.6).camera(kWidth, kHeight);
  std::ofstream(dir.file("head.json")) << headScript(framing);
  XrAppOptions options = withEnv({{"MHG_XR_SCRIPT", dir.file("head.json")},
                                  {"MHG_XR_VIEW_SIZE", std::to_string(kWidth) + "x" + std::to_string(kHeight)},
                                  {"MHG_XR_CAPTURE_DIR", captureDir}});
  options.makeVulkan = false;
  XrApp app(options);
  xrCheck(app.createResult, "xrCreateInstance");

  // The context's hooks: OpenXR makes the instance and device, and names the physical device.
  render::ContextOptions co;
  co.validation = true;
  co.createInstance = [&](const VkInstanceCreateInfo& ci) {
    XrVulkanInstanceCreateInfoKHR info{XR_TYPE_VULKAN_INSTANCE_CREATE_INFO_KHR};
    info.systemId = app.system;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanCreateInfo = &ci;
    VkInstance out = VK_NULL_HANDLE;
    VkResult vr = VK_ERROR_UNKNOWN;
    xrCheck(xrFunction<PFN_xrCreateVulkanInstanceKHR>(app.instance, "xrCreateVulkanInstanceKHR")(app.instance, &info, &out, &vr),
            "xrCreateVulkanInstanceKHR");
    return vr == VK_SUCCESS ? out : VK_NULL_HANDLE;
  };
  co.pickPhysicalDevice = [&](VkInstance vi) {
    XrVulkanGraphicsDeviceGetInfoKHR info{XR_TYPE_VULKAN_GRAPHICS_DEVICE_GET_INFO_KHR};
    info.systemId = app.system;
    info.vulkanInstance = vi;
    VkPhysicalDevice out = VK_NULL_HANDLE;
    xrCheck(xrFunction<PFN_xrGetVulkanGraphicsDevice2KHR>(app.instance, "xrGetVulkanGraphicsDevice2KHR")(app.instance, &info, &out),
            "xrGetVulkanGraphicsDevice2KHR");
    return out;
  };
  co.createDevice = [&](VkPhysicalDevice physical, const VkDeviceCreateInfo& ci) {
    XrVulkanDeviceCreateInfoKHR info{XR_TYPE_VULKAN_DEVICE_CREATE_INFO_KHR};
    info.systemId = app.system;
    info.pfnGetInstanceProcAddr = &vkGetInstanceProcAddr;
    info.vulkanPhysicalDevice = physical;
    info.vulkanCreateInfo = &ci;
    VkDevice out = VK_NULL_HANDLE;
    VkResult vr = VK_ERROR_UNKNOWN;
    xrCheck(xrFunction<PFN_xrCreateVulkanDeviceKHR>(app.instance, "xrCreateVulkanDeviceKHR")(app.instance, &info, &out, &vr),
            "xrCreateVulkanDeviceKHR");
    return vr == VK_SUCCESS ? out : VK_NULL_HANDLE;
  };
  SeamsRun run;
  {
    render::VulkanContext context(co);
    app.vkInstance = context.instance();
    app.physical = context.physicalDevice();
    app.device = context.device();
    app.queueFamily = context.queueFamily();
    xrCheck(app.createSession(), "xrCreateSession");
    xrCheck(app.begin(), "xrBeginSession");
    const XrSpace stage = app.referenceSpace(XR_REFERENCE_SPACE_TYPE_STAGE);

    render::SplatRenderer renderer(context);
    renderer.setScene(scene.cloud, scene.tree.colors());
    render::Compositor compositor(context, static_cast<VkFormat>(format), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
    XrSwapchain swapchains[2];
    EyeImages eyes;
    for (int e = 0; e < 2; ++e) swapchains[e] = makeSwapchain(app.session, format, kWidth, kHeight);
    render::SplatTarget targets[2] = {{renderer, kWidth, kHeight}, {renderer, kWidth, kHeight}};
    const Vec3f background(0.1f, 0.2f, 0.3f);

    // Frames until the session shows them (the first ones are not rendered).
    for (int frame = 0; frame < 10; ++frame) {
      XrFrameState fs{XR_TYPE_FRAME_STATE};
      xrCheck(xrWaitFrame(app.session, nullptr, &fs), "xrWaitFrame");
      xrCheck(xrBeginFrame(app.session, nullptr), "xrBeginFrame");
      XrFrameEndInfo end{XR_TYPE_FRAME_END_INFO};
      end.displayTime = fs.predictedDisplayTime;
      end.environmentBlendMode = XR_ENVIRONMENT_BLEND_MODE_OPAQUE;
      if (!fs.shouldRender) {
        xrCheck(xrEndFrame(app.session, &end), "xrEndFrame");
        continue;
      }
      XrViewLocateInfo li{XR_TYPE_VIEW_LOCATE_INFO};
      li.viewConfigurationType = XR_VIEW_CONFIGURATION_TYPE_PRIMARY_STEREO;
      li.displayTime = fs.predictedDisplayTime;
      li.space = stage;
      XrViewState vs{XR_TYPE_VIEW_STATE};
      XrView views[2] = {{XR_TYPE_VIEW}, {XR_TYPE_VIEW}};
      uint32_t n = 0;
      xrCheck(xrLocateViews(app.session, &li, &vs, 2, &n, views), "xrLocateViews");
      XrCompositionLayerProjectionView pv[2] = {{XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW},
                                                {XR_TYPE_COMPOSITION_LAYER_PROJECTION_VIEW}};
      context.submitAndWait([&](VkCommandBuffer cmd) {
        for (int e = 0; e < 2; ++e) {
          const XrPosef& p = views[e].pose;
          run.cameras[e] = Camera::fromOpenXr(Quat(p.orientation.w, p.orientation.x, p.orientation.y, p.orientation.z),
                                              Vec3(p.position.x, p.position.y, p.position.z), views[e].fov.angleLeft,
                                              views[e].fov.angleRight, views[e].fov.angleUp, views[e].fov.angleDown,
                                              kWidth, kHeight);
          renderer.record(cmd, targets[e], run.cameras[e], {background}, e);
        }
      });
      for (int e = 0; e < 2; ++e) {
        uint32_t index = 0;
        xrCheck(xrAcquireSwapchainImage(swapchains[e], nullptr, &index), "xrAcquireSwapchainImage");
        XrSwapchainImageWaitInfo wi{XR_TYPE_SWAPCHAIN_IMAGE_WAIT_INFO};
        wi.timeout = XR_INFINITE_DURATION;
        xrCheck(xrWaitSwapchainImage(swapchains[e], &wi), "xrWaitSwapchainImage");
        uint32_t count = 0;
        xrCheck(xrEnumerateSwapchainImages(swapchains[e], 0, &count, nullptr), "xrEnumerateSwapchainImages");
        std::vector<XrSwapchainImageVulkan2KHR> images(count, {XR_TYPE_SWAPCHAIN_IMAGE_VULKAN2_KHR});
        xrCheck(xrEnumerateSwapchainImages(swapchains[e], count, &count,
                                           reinterpret_cast<XrSwapchainImageBaseHeader*>(images.data())),
                "xrEnumerateSwapchainImages");
        VkImageViewCreateInfo vci{VK_STRUCTURE_TYPE_IMAGE_VIEW_CREATE_INFO};
        vci.image = images[index].image;
        vci.viewType = VK_IMAGE_VIEW_TYPE_2D;
        vci.format = static_cast<VkFormat>(format);
        vci.subresourceRange = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
        if (vkCreateImageView(context.device(), &vci, nullptr, eyes.view[e].replace(context.device())) != VK_SUCCESS)
          throw std::runtime_error("vkCreateImageView failed");
        eyes.framebuffer[e] = compositor.framebuffer(eyes.view[e], {kWidth, kHeight});
        context.submitAndWait([&](VkCommandBuffer cmd) {
          compositor.begin(cmd, eyes.framebuffer[e], {kWidth, kHeight}, targets[e], background, e);
          compositor.end(cmd);
        });
        XrSwapchainImageReleaseInfo ri{XR_TYPE_SWAPCHAIN_IMAGE_RELEASE_INFO};
        xrCheck(xrReleaseSwapchainImage(swapchains[e], &ri), "xrReleaseSwapchainImage");
        pv[e].pose = views[e].pose;
        pv[e].fov = views[e].fov;
        pv[e].subImage.swapchain = swapchains[e];
        pv[e].subImage.imageRect.extent = {kWidth, kHeight};
      }
      for (int e = 0; e < 2; ++e) {
        const render::FrameTimings t = renderer.timings(e);
        run.transformMs[e] = t.transform;
        run.projectMs[e] = t.project;
      }
      XrCompositionLayerProjection layer{XR_TYPE_COMPOSITION_LAYER_PROJECTION};
      layer.space = stage;
      layer.viewCount = 2;
      layer.views = pv;
      const XrCompositionLayerBaseHeader* layers[] = {reinterpret_cast<XrCompositionLayerBaseHeader*>(&layer)};
      end.layerCount = 1;
      end.layers = layers;
      xrCheck(xrEndFrame(app.session, &end), "xrEndFrame");
      break;  // one frame shown and captured
    }
    for (int e = 0; e < 2; ++e) run.rendered.push_back(renderer.render(run.cameras[e], {background}));
    for (int e = 0; e < 2; ++e) {
      eyes.framebuffer[e].reset();
      eyes.view[e].reset();
    }
    for (XrSwapchain sc : swapchains) xrDestroySwapchain(sc);
    app.destroySession();
    run.validationMessages = context.validationMessages();
  }
  app.vkInstance = VK_NULL_HANDLE;
  app.device = VK_NULL_HANDLE;
  return run;
}

// The runtime's capture of the first shown frame.
std::string capturePathOf(const std::string& dir, int eye) { return dir + "/frame000000_view" + std::to_string(eye) + ".png"; }

TEST(XrRendererSeams, EyesDrawnThroughTheCompositorEqualTheDesktopPath) {
  TempDir dir;
  std::filesystem::create_directories(dir.file("srgb"));
  std::filesystem::create_directories(dir.file("unorm"));
  const SeamsRun srgb = drawOneFrame(dir, VK_FORMAT_R8G8B8A8_SRGB, dir.file("srgb"));
  EXPECT_EQ(srgb.validationMessages, 0) << "the validation layer saw the renderer's and the runtime's calls";
  for (int e = 0; e < 2; ++e) {
    const Image eye = readPng(capturePathOf(dir.file("srgb"), e));
    const double db = psnr(eye, srgb.rendered[e]);
    std::printf("eye %d through the compositor (sRGB swapchain): %.1f dB against the desktop path\n", e, db);
    EXPECT_GE(db, 50.0) << "eye " << e;
  }
  EXPECT_LT(psnr(readPng(capturePathOf(dir.file("srgb"), 0)), readPng(capturePathOf(dir.file("srgb"), 1))), 40.0)
      << "the eyes differ";
  // A UNORM swapchain stores the same bytes: the sRGB one was decoded before its encoding.
  const SeamsRun unorm = drawOneFrame(dir, VK_FORMAT_R8G8B8A8_UNORM, dir.file("unorm"));
  EXPECT_GE(psnr(readPng(capturePathOf(dir.file("srgb"), 0)), readPng(capturePathOf(dir.file("unorm"), 0))), 50.0);
  // Each eye's timings are its own; the node transforms ran once, in the first.
  EXPECT_GT(srgb.projectMs[0], 0.0);
  EXPECT_GT(srgb.projectMs[1], 0.0);
  EXPECT_GT(srgb.transformMs[0], 0.0);
  EXPECT_LT(srgb.transformMs[1], srgb.transformMs[0]);
}

}  // namespace
}  // namespace mhg::test
