#pragma once
// What the VR client draws over the splats in each eye: the controllers' aim rays (to the
// part they point at), the name of that part, and a head-locked readout of the selection and
// the connection. ImGui draws it, one context per eye (each eye sees the ray from its own
// place), inside the compositor's pass.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "mhg/imaging/camera.h"
#include "mhg/render/compositor.h"

struct ImGuiContext;

namespace mhg::xr {

struct OverlayRay {
  Vec3 from, to;       // in the scene, where the eye cameras are
  bool onPart = false;  // ends on a part (else it fades out into the room)
  std::string label;   // the part's name at its end
};

struct OverlayContent {
  std::vector<OverlayRay> rays;
  std::vector<std::string> readout;  // lines, the first as a title
  bool warning = false;              // the readout says something is wrong (offline)
  Vec3 readoutAt = Vec3::Zero();     // head-locked point the readout is centred on, in the scene
};

class Overlay {
 public:
  Overlay(render::VulkanContext& context, const render::Compositor& compositor, int eyes, int width, int height);
  ~Overlay();
  Overlay(const Overlay&) = delete;
  Overlay& operator=(const Overlay&) = delete;

  // Records `content` seen by `camera` into eye `eye`'s pass (between compositor begin and end).
  void record(VkCommandBuffer cmd, int eye, const Camera& camera, const OverlayContent& content, double dt);

 private:
  struct Eye;
  VkDevice device_;
  render::vk::DescriptorPool pool_;
  std::vector<std::unique_ptr<Eye>> eyes_;
  int width_, height_;
  float scale_;
};

}  // namespace mhg::xr
