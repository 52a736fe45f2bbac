#pragma once
// A client's connection to mhg-server, shared by the desktop client, the VR client and the
// tools: downloads the scene (with progress), subscribes to the motion stream, watches the
// control state, sends commands, pulls frames at chosen times (an XR client's display times),
// and when the server goes away keeps retrying with
// exponential backoff, re-downloading only if the server comes back with another scene.
// Free of gRPC headers; everything runs on the session's own threads.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "mhg/control/commands.h"
#include "mhg/hierarchy/motion_engine.h"
#include "mhg/net/remote_scene.h"
#include "mhg/net/security.h"

namespace mhg::net {

struct SessionOptions {
  std::string address = "127.0.0.1:50051";
  ClientSecurity security;            // TLS and token; default: plain text, no token
  std::string client = "mhg-client";  // name used for selections
  double rateHz = 60.0;               // pushed frames per second; 0: none (pull only)
  bool includeLocal = false;          // also receive each node's local motion
  bool compactFrames = false;         // ask for the compact encoding (10 bytes a node, not 28)
  bool deltaFrames = false;           // pushed frames as deltas against the one before (pulls compact)
  double backoffInitial = 0.25;       // seconds before the first retry
  double backoffMax = 4.0;            // retries back off up to this
  double commandTimeout = 2.0;        // seconds per command
};

// The clients' --compact-frames flag.
constexpr const char* kCompactFramesHelp =
    "ask for compact motion frames (10 bytes a node, not 28; rotations within 0.28 degrees)";
// The clients' --delta-frames flag.
constexpr const char* kDeltaFramesHelp =
    "ask for pushed motion frames as deltas against the two before (a still node costs 2 bits, a moving one "
    "what its motion did not keep to; as exact as --compact-frames)";

enum class Link { Connecting, Downloading, Live, Offline };
const char* linkName(Link link);

struct SessionStatus {
  Link link = Link::Connecting;
  std::string message;    // what happened, for the user ("cannot reach mhg-server at ...")
  double progress = 0.0;  // scene download, 0..1
  double retryIn = 0.0;   // seconds until the next attempt while Offline
  int attempts = 0;       // connection attempts since the last success
};

struct StreamStats {
  uint64_t frames = 0;          // received since the session started
  uint64_t dropped = 0;         // frames the server skipped for this (slow) reader
  double fps = 0.0;             // over the last second
  double bytesPerSecond = 0.0;  // frame payload, over the last second
  double latencyMs = 0.0;       // server compute time to arrival, last frame (same-host clocks)
  double clockErrorMs = -1.0;   // how well the server's clock is known (half the tightest recent
                                // pull round trip); -1 before the first pull
};

class ClientSession {
 public:
  explicit ClientSession(SessionOptions options);
  ~ClientSession();  // stops the threads and closes the streams
  ClientSession(const ClientSession&) = delete;
  ClientSession& operator=(const ClientSession&) = delete;

  const SessionOptions& options() const;
  SessionStatus status() const;
  // The downloaded scene (null before the first download) and a counter that grows each
  // time a different scene replaces it.
  std::shared_ptr<const RemoteScene> scene() const;
  uint64_t sceneGeneration() const;
  // The newest frame received; false before the first. `counter` grows with every frame.
  bool latestFrame(MotionFrame* frame, uint64_t* counter = nullptr) const;
  // The newest control state from the state watch. Its playback clock is anchored on this
  // client's steady clock (steadySeconds) at the instant the server read it, as far as the
  // pulls' round trips tell the server's clock (see ServerClock); without pulls, when the state
  // arrived.
  std::optional<ControlState> state() const;
  // Scene time in [0, 1] of the playback clock at steady-clock second `steady` (past or
  // future), from the newest state; nullopt before the first state and scene.
  std::optional<double> sceneTimeAt(double steady) const;
  // Pull mode: asks the motion stream for the frame at scene time `sceneTime` and waits at
  // most `timeout` seconds for its answer. False when not Live or when the answer is later
  // than that (it then still becomes the latest frame when it comes).
  bool pull(double sceneTime, double timeout, MotionFrame* frame);
  StreamStats stats() const;
  // Sends a command and waits for the reply (at most options().commandTimeout).
  CommandResult send(const Command& command);
  // Blocks until the link is Live with a scene, or the timeout passes; true when Live.
  bool waitLive(double seconds) const;
  // Blocks until a frame newer than `counter` arrives, or the timeout passes.
  bool waitFrame(uint64_t counter, double seconds) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mhg::net
