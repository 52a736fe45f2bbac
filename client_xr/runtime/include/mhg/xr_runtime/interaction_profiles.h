#pragma once
// The interaction profiles the runtime offers, with every input and output path of each (the
// OpenXR 1.0 specification, "Interaction Profile Paths"), and how a binding path resolves to
// a scripted source.
#include <optional>
#include <string>
#include <vector>

namespace mhg::xr {

enum class SourceKind { Boolean, Float, Vector2, Pose, Haptic };

struct ProfileComponent {
  std::string path;  // below the hand: "input/trigger/value"
  SourceKind kind;
  int hands;         // bit 0 left, bit 1 right
};

struct InteractionProfile {
  std::string path;   // "/interaction_profiles/khr/simple_controller"
  std::string name;   // "Khronos Simple Controller", for localized names
  std::vector<ProfileComponent> components;
};

const std::vector<InteractionProfile>& interactionProfiles();
const InteractionProfile* findProfile(const std::string& path);

// A binding path resolved: the scripted path that feeds it (a thumbstick's x and y are one
// 2-D source), the axis read from it (-1: both), and what it yields.
struct BoundSource {
  std::string bindingPath;  // as suggested, e.g. /user/hand/left/input/trigger
  std::string sourcePath;   // as scripted, e.g. /user/hand/left/input/trigger/value
  std::string userPath;     // /user/hand/left
  int axis = -1;
  SourceKind kind = SourceKind::Float;
};
// Resolves `bindingPath` in `profile`; a path that names an identifier without its component
// ("input/trigger") takes its value, else its click, as the specification allows. nullopt when
// the profile has no such path.
std::optional<BoundSource> resolveBinding(const InteractionProfile& profile, const std::string& bindingPath);

}  // namespace mhg::xr
