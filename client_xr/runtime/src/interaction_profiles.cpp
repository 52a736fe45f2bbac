#include "mhg/xr_runtime/interaction_profiles.h"

namespace mhg::xr {
namespace {

constexpr int kLeft = 1, kRight = 2, kBoth = 3;
using K = SourceKind;

// The components every controller profile has.
void addPoses(std::vector<ProfileComponent>& c) {
  c.push_back({"input/grip/pose", K::Pose, kBoth});
  c.push_back({"input/aim/pose", K::Pose, kBoth});
  c.push_back({"output/haptic", K::Haptic, kBoth});
}

// An analogue stick or pad: the 2-D identifier, its axes and its extras.
void addStick(std::vector<ProfileComponent>& c, const std::string& id, std::vector<std::pair<std::string, K>> extras) {
  c.push_back({"input/" + id, K::Vector2, kBoth});
  c.push_back({"input/" + id + "/x", K::Float, kBoth});
  c.push_back({"input/" + id + "/y", K::Float, kBoth});
  for (auto& [name, kind] : extras) c.push_back({"input/" + id + "/" + name, kind, kBoth});
}

std::vector<InteractionProfile> buildProfiles() {
  std::vector<InteractionProfile> all;
  {
    InteractionProfile p{"/interaction_profiles/khr/simple_controller", "Khronos Simple Controller", {}};
    p.components = {{"input/select/click", K::Boolean, kBoth}, {"input/menu/click", K::Boolean, kBoth}};
    addPoses(p.components);
    all.push_back(std::move(p));
  }
  {
    InteractionProfile p{"/interaction_profiles/oculus/touch_controller", "Oculus Touch Controller", {}};
    p.components = {{"input/x/click", K::Boolean, kLeft},      {"input/x/touch", K::Boolean, kLeft},
                    {"input/y/click", K::Boolean, kLeft},      {"input/y/touch", K::Boolean, kLeft},
                    {"input/menu/click", K::Boolean, kLeft},   {"input/a/click", K::Boolean, kRight},
                    {"input/a/touch", K::Boolean, kRight},     {"input/b/click", K::Boolean, kRight},
                    {"input/b/touch", K::Boolean, kRight},     {"input/system/click", K::Boolean, kRight},
                    {"input/squeeze/value", K::Float, kBoth},  {"input/trigger/value", K::Float, kBoth},
                    {"input/trigger/touch", K::Boolean, kBoth}, {"input/thumbrest/touch", K::Boolean, kBoth}};
    addStick(p.components, "thumbstick", {{"click", K::Boolean}, {"touch", K::Boolean}});
    addPoses(p.components);
    all.push_back(std::move(p));
  }
  {
    InteractionProfile p{"/interaction_profiles/htc/vive_controller", "HTC Vive Controller", {}};
    p.components = {{"input/system/click", K::Boolean, kBoth}, {"input/squeeze/click", K::Boolean, kBoth},
                    {"input/menu/click", K::Boolean, kBoth},   {"input/trigger/click", K::Boolean, kBoth},
                    {"input/trigger/value", K::Float, kBoth}};
    addStick(p.components, "trackpad", {{"click", K::Boolean}, {"touch", K::Boolean}});
    addPoses(p.components);
    all.push_back(std::move(p));
  }
  {
    InteractionProfile p{"/interaction_profiles/valve/index_controller", "Valve Index Controller", {}};
    p.components = {{"input/system/click", K::Boolean, kBoth},  {"input/system/touch", K::Boolean, kBoth},
                    {"input/a/click", K::Boolean, kBoth},       {"input/a/touch", K::Boolean, kBoth},
                    {"input/b/click", K::Boolean, kBoth},       {"input/b/touch", K::Boolean, kBoth},
                    {"input/squeeze/value", K::Float, kBoth},   {"input/squeeze/force", K::Float, kBoth},
                    {"input/trigger/click", K::Boolean, kBoth}, {"input/trigger/value", K::Float, kBoth},
                    {"input/trigger/touch", K::Boolean, kBoth}};
    addStick(p.components, "thumbstick", {{"click", K::Boolean}, {"touch", K::Boolean}});
    addStick(p.components, "trackpad", {{"force", K::Float}, {"touch", K::Boolean}});
    addPoses(p.components);
    all.push_back(std::move(p));
  }
  {
    InteractionProfile p{"/interaction_profiles/microsoft/motion_controller", "Microsoft Mixed Reality Motion Controller", {}};
    p.components = {{"input/menu/click", K::Boolean, kBoth}, {"input/squeeze/click", K::Boolean, kBoth},
                    {"input/trigger/value", K::Float, kBoth}};
    addStick(p.components, "thumbstick", {{"click", K::Boolean}});
    addStick(p.components, "trackpad", {{"click", K::Boolean}, {"touch", K::Boolean}});
    addPoses(p.components);
    all.push_back(std::move(p));
  }
  return all;
}

const ProfileComponent* findComponent(const InteractionProfile& p, const std::string& below, int hand) {
  for (const auto& c : p.components)
    if (c.path == below && (c.hands & hand)) return &c;
  return nullptr;
}

}  // namespace

const std::vector<InteractionProfile>& interactionProfiles() {
  static const std::vector<InteractionProfile> profiles = buildProfiles();
  return profiles;
}

const InteractionProfile* findProfile(const std::string& path) {
  for (const auto& p : interactionProfiles())
    if (p.path == path) return &p;
  return nullptr;
}

std::optional<BoundSource> resolveBinding(const InteractionProfile& profile, const std::string& bindingPath) {
  static const std::string kLeftPath = "/user/hand/left", kRightPath = "/user/hand/right";
  int hand = 0;
  std::string user;
  if (bindingPath.rfind(kLeftPath + "/", 0) == 0) hand = kLeft, user = kLeftPath;
  else if (bindingPath.rfind(kRightPath + "/", 0) == 0) hand = kRight, user = kRightPath;
  else return std::nullopt;
  std::string below = bindingPath.substr(user.size() + 1);
  const ProfileComponent* c = findComponent(profile, below, hand);
  if (!c) {
    // An identifier named without its component.
    for (const char* component : {"/value", "/click"})
      if ((c = findComponent(profile, below + component, hand))) {
        below += component;
        break;
      }
  }
  if (!c) return std::nullopt;
  BoundSource s;
  s.bindingPath = bindingPath;
  s.userPath = user;
  s.kind = c->kind;
  s.sourcePath = user + "/" + below;
  // A stick's axes read its 2-D source.
  for (const auto& [suffix, axis] : {std::pair<const char*, int>{"/x", 0}, {"/y", 1}}) {
    const std::string sfx = suffix;
    if (below.size() > sfx.size() && below.compare(below.size() - sfx.size(), sfx.size(), sfx) == 0) {
      const std::string stick = below.substr(0, below.size() - sfx.size());
      if (findComponent(profile, stick, hand) && findComponent(profile, stick, hand)->kind == K::Vector2) {
        s.sourcePath = user + "/" + stick;
        s.axis = axis;
      }
    }
  }
  return s;
}

}  // namespace mhg::xr
