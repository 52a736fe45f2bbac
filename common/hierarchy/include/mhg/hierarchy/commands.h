#pragma once
// The editing commands of paper Sec. 3.5 plus playback, as plain values.
#include <optional>
#include <string>
#include <variant>

#include "mhg/hierarchy/controls.h"

namespace mhg {

struct SelectCommand {
  std::string client;
  int layer = 0;
  int node = -1;
};
struct FreezeCommand {
  int node = 0;
  FreezeMode mode = FreezeMode::Rest;  // None unfreezes
};
struct OffsetCommand {
  int node = 0;
  std::optional<Vec3> rot, pivot, trans;  // unset fields keep their value
};
struct ScaleCommand {
  int node = 0;
  std::optional<double> rot, trans;
};
struct TimeWarpCommand {
  int node = 0;
  std::optional<double> speed, delay, hold;
  bool releaseHold = false;
};
struct ResetCommand {
  int node = -1;  // -1: every node
};
struct PlaybackCommand {
  enum class Kind { Play, Pause, Seek, Speed, Loop } kind = Kind::Play;
  double value = 0.0;  // seek time, speed, or loop (non-zero) / once (zero)
};

using Command = std::variant<SelectCommand, FreezeCommand, OffsetCommand, ScaleCommand, TimeWarpCommand,
                             ResetCommand, PlaybackCommand>;

// Accepted ranges; anything outside (or non-finite) is rejected whole.
struct ControlLimits {
  static constexpr double kMaxRotation = 6.283185307179586;  // |offset rot| <= 2 pi
  static constexpr double kMaxScale = 10.0;                   // |scale| <= 10
  static constexpr double kMaxSpeed = 10.0;                   // |speed| <= 10 (node and playback)
  static constexpr double kMaxDelay = 10.0;                   // |delay| <= 10 scene durations
  static constexpr double kMaxExtentFactor = 100.0;           // |pivot|, |trans| <= 100 scene extents
  static constexpr size_t kMaxClientName = 128;
};

}  // namespace mhg
