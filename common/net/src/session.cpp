#include "mhg/net/session.h"

#include <grpcpp/grpcpp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>

#include "mhg/hierarchy/clock.h"
#include "mhg/net/rpc.h"
#include "mhg/net/server_clock.h"
#include "mhg/wire/convert.h"

namespace mhg::net {
namespace {

using Clock = std::chrono::steady_clock;
constexpr int kClockProbes = 5;  // GetInfo round trips at each connection

// Each session its own connection: gRPC would share one between channels of equal
// arguments, and the server counts streams (and commands) per connection.
int nextSessionId() {
  static std::atomic<int> next{0};
  return ++next;
}

std::chrono::system_clock::time_point deadline(double seconds) {
  return std::chrono::system_clock::now() + std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
}

// Another scene than the one we hold: re-download.
bool sameScene(const RemoteScene& s, const v1::SceneInfo& info) {
  return s.name == info.name() && s.cloud.size() == info.gaussians() &&
         s.tree.size() == static_cast<int>(info.nodes()) && s.cloud.shDegree == static_cast<int>(info.sh_degree());
}

}  // namespace

const char* linkName(Link link) {
  switch (link) {
    case Link::Connecting:
      return "connecting";
    case Link::Downloading:
      return "downloading";
    case Link::Live:
      return "live";
    case Link::Offline:
      return "offline";
  }
  return "?";
}

struct ClientSession::Impl {
  explicit Impl(SessionOptions o) : options(std::move(o)), id(nextSessionId()) {}

  SessionOptions options;
  const int id;
  mutable std::mutex mutex;
  mutable std::condition_variable changed;
  bool stopping = false;
  SessionStatus status;
  std::string lastLogged;
  std::shared_ptr<const RemoteScene> scene;
  std::vector<Vec3> anchors;  // the scene's, for compact frames
  uint64_t generation = 0;
  std::shared_ptr<v1::MotionService::Stub> stub;  // set while Live
  grpc::ClientContext* motionContext = nullptr;   // the live streams, to cancel on stop
  grpc::ClientContext* stateContext = nullptr;
  MotionFrame frame;
  uint64_t frameCounter = 0, lastSeq = 0;
  uint64_t answeredPull = 0;  // request id of the newest pulled frame received
  MotionFrame pulled;
  double pulledArrival = 0.0;  // steady second it arrived
  int64_t pulledServerUs = 0;  // its server stamp
  ServerClock serverClock;     // from the pulls' round trips; reset per connection
  // Writes on the live motion stream (the session's subscribe, pull()'s requests) take
  // writeMutex, and the stream is retired under it, so that a pull never writes to a stream
  // being closed. Never taken with `mutex` held.
  std::mutex writeMutex;
  grpc::ClientReaderWriter<v1::MotionRequest, v1::MotionFrame>* motionWriter = nullptr;
  uint64_t nextPull = 0;
  std::optional<ControlState> state;  // playback anchored at its arrival
  double stateArrival = 0.0;
  int64_t stateServerUs = 0;  // when the server read its playback clock; 0 from an older server
  StreamStats stats;
  std::deque<std::pair<Clock::time_point, size_t>> window;  // arrivals of the last second
  std::thread worker;

  void setStatus(Link link, std::string message, double progress = 0.0) {
    std::lock_guard<std::mutex> lock(mutex);
    // Retries repeat the same failure: say it once, until something else happens.
    if (link == Link::Connecting) {
      spdlog::debug("session: {}", message);
    } else if (message != lastLogged) {
      spdlog::info("session: {}", message);
      lastLogged = message;
    }
    status.link = link;
    status.message = std::move(message);
    status.progress = progress;
    status.retryIn = 0.0;
    changed.notify_all();
  }

  // Waits out the backoff; false when the session is stopping.
  bool backOff(double seconds) {
    std::unique_lock<std::mutex> lock(mutex);
    const auto until = Clock::now() + std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6));
    while (!stopping && Clock::now() < until) {
      status.retryIn = std::chrono::duration<double>(until - Clock::now()).count();
      changed.wait_until(lock, std::min(until, Clock::now() + std::chrono::milliseconds(100)));
    }
    status.retryIn = 0.0;
    return !stopping;
  }

  bool isStopping() {
    std::lock_guard<std::mutex> lock(mutex);
    return stopping;
  }

  void run() {
    double backoff = options.backoffInitial;
    while (!isStopping()) {
      {
        std::lock_guard<std::mutex> lock(mutex);
        status.attempts++;
      }
      setStatus(Link::Connecting, "connecting to mhg-server at " + options.address);
      const std::string failure = connectOnce(&backoff);
      if (isStopping()) break;
      setStatus(Link::Offline, failure);
      if (!backOff(backoff)) break;
      backoff = std::min(2.0 * backoff, options.backoffMax);
    }
  }

  // One connection: info, download if needed, then the streams until they end. Returns why
  // it ended.
  std::string connectOnce(double* backoff) {
    grpc::ChannelArguments args;
    args.SetInt(GRPC_ARG_MAX_RECEIVE_MESSAGE_LENGTH, 64 << 20);
    args.SetInt("mhg.session", id);
    // A server that stops answering pings (a dropped Wi-Fi link) is noticed within 30 s, not
    // when the kernel gives up on the connection.
    args.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, 20000);
    args.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, 10000);
    args.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
    // (Not GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA 0: pings without data past the server's
    // limit earn a GOAWAY for too many pings; the streams carry data anyway.)
    auto channel = openChannel(options.address, options.security, args);
    auto stubNow = std::shared_ptr<v1::MotionService::Stub>(v1::MotionService::NewStub(channel));

    v1::SceneInfo info;
    {
      std::lock_guard<std::mutex> lock(mutex);
      serverClock.reset();
    }
    // The first answer says whether the server is there; a few more time its clock (each a
    // round trip), so that even the first state is anchored where the server read it.
    for (int probe = 0; probe < kClockProbes; ++probe) {
      grpc::ClientContext ctx;
      ctx.set_deadline(deadline(2.0));
      const double sent = steadySeconds();
      const grpc::Status s = stubNow->GetInfo(&ctx, v1::InfoRequest(), &info);
      const double received = steadySeconds();
      if (!s.ok()) {
        const bool refused = s.error_code() == grpc::StatusCode::UNAUTHENTICATED ||
                             s.error_code() == grpc::StatusCode::PERMISSION_DENIED;
        if (probe == 0 && refused)
          return "mhg-server at " + options.address + " refused this client: " + s.error_message() + "; retrying";
        if (probe == 0)
          return "cannot reach mhg-server at " + options.address + " (" + describeFailure(s, options.security) +
                 "); retrying";
        break;
      }
      if (info.server_time_us() == 0) break;  // an older server: states anchor on arrival
      std::lock_guard<std::mutex> lock(mutex);
      serverClock.addRoundTrip(sent, received, info.server_time_us());
    }
    std::shared_ptr<const RemoteScene> current;
    {
      std::lock_guard<std::mutex> lock(mutex);
      current = scene;
    }
    if (!current || !sameScene(*current, info)) {
      setStatus(Link::Downloading, "downloading scene '" + info.name() + "' (" + std::to_string(info.gaussians()) +
                                       " Gaussians, " + std::to_string(info.nodes()) + " nodes)");
      auto next = std::make_shared<RemoteScene>();
      grpc::ClientContext ctx;
      {
        std::lock_guard<std::mutex> lock(mutex);
        if (stopping) return "stopped";
        motionContext = &ctx;  // so that stopping cancels a long download
      }
      const grpc::Status s = downloadScene(*stubNow, &ctx, next.get(), [&](size_t got, size_t total) {
        std::lock_guard<std::mutex> lock(mutex);
        status.progress = total ? static_cast<double>(got) / total : 1.0;
        changed.notify_all();
      });
      {
        std::lock_guard<std::mutex> lock(mutex);
        motionContext = nullptr;
      }
      if (!s.ok()) return "scene download from " + options.address + " failed: " + s.error_message() + "; retrying";
      std::lock_guard<std::mutex> lock(mutex);
      scene = next;
      anchors = wire::anchorsOf(next->tree);
      generation++;
    }

    {
      std::lock_guard<std::mutex> lock(mutex);
      stub = stubNow;
      status.attempts = 0;
    }
    *backoff = options.backoffInitial;
    setStatus(Link::Live, "scene '" + info.name() + "' from " + options.address, 1.0);
    std::thread watcher([this, stubNow] { watchState(*stubNow); });
    const std::string why = streamMotion(*stubNow);
    {
      std::lock_guard<std::mutex> lock(mutex);
      stub.reset();
      if (stateContext) stateContext->TryCancel();
    }
    watcher.join();
    return why;
  }

  v1::FrameEncoding encoding() const {
    return options.deltaFrames     ? v1::FRAME_ENCODING_COMPACT_DELTA
           : options.compactFrames ? v1::FRAME_ENCODING_COMPACT
                                   : v1::FRAME_ENCODING_FLOAT;
  }

  std::string streamMotion(v1::MotionService::Stub& s) {
    grpc::ClientContext ctx;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopping) return "stopped";
      motionContext = &ctx;
    }
    auto stream = s.StreamMotion(&ctx);
    v1::MotionRequest request;
    request.mutable_subscribe()->set_rate_hz(options.rateHz);
    request.mutable_subscribe()->set_include_local(options.includeLocal);
    request.mutable_subscribe()->set_encoding(encoding());
    v1::MotionFrame msg;
    bool open = false;
    {
      std::lock_guard<std::mutex> w(writeMutex);
      open = stream->Write(request);
      if (open) motionWriter = stream.get();
    }
    if (open) {
      // The anchors change only with a new scene, which is downloaded before any stream opens;
      // a delta frame is against the one before it on this stream.
      wire::FrameDecoder decoder(anchors);
      while (stream->Read(&msg))
        if (!onFrame(msg, decoder) && !msg.compact_delta().empty()) {
          // Every later delta would miss its base too: a new stream starts from a key frame.
          ctx.TryCancel();
          break;
        }
    }
    {
      std::lock_guard<std::mutex> w(writeMutex);
      motionWriter = nullptr;
    }
    stream->WritesDone();
    const grpc::Status status = stream->Finish();
    std::lock_guard<std::mutex> lock(mutex);
    motionContext = nullptr;
    return "lost the connection to mhg-server at " + options.address + ": " +
           (status.ok() ? std::string("the stream ended") : describeFailure(status, options.security)) +
           "; reconnecting";
  }

  // False for a frame dropped as malformed.
  bool onFrame(const v1::MotionFrame& msg, wire::FrameDecoder& decoder) {
    const double arrival = steadySeconds();
    MotionFrame decoded;
    std::string error;
    if (!decoder.decode(msg, &decoded, &error)) {
      spdlog::warn("session: dropped a malformed frame (seq {}): {}", msg.seq(), error);
      return false;
    }
    const auto now = Clock::now();
    std::lock_guard<std::mutex> lock(mutex);
    if (lastSeq && msg.seq() > lastSeq + 1) stats.dropped += msg.seq() - lastSeq - 1;
    lastSeq = msg.seq();
    if (msg.request_id() != 0) {
      answeredPull = std::max(answeredPull, msg.request_id());
      if (msg.request_id() == answeredPull) {
        pulled = decoded;
        pulledArrival = arrival;
        pulledServerUs = msg.server_time_us();
      }
    }
    frame = std::move(decoded);
    frameCounter++;
    stats.frames++;
    stats.latencyMs = (wallMicros() - msg.server_time_us()) * 1e-3;
    window.emplace_back(now, msg.ByteSizeLong());
    while (!window.empty() && now - window.front().first > std::chrono::seconds(1)) window.pop_front();
    size_t bytes = 0;
    for (const auto& w : window) bytes += w.second;
    stats.fps = static_cast<double>(window.size());
    stats.bytesPerSecond = static_cast<double>(bytes);
    changed.notify_all();
    return true;
  }

  void watchState(v1::MotionService::Stub& s) {
    grpc::ClientContext ctx;
    {
      std::lock_guard<std::mutex> lock(mutex);
      if (stopping || !stub) return;
      stateContext = &ctx;
    }
    auto reader = s.WatchState(&ctx, v1::StateRequest());
    v1::ControlState msg;
    while (reader->Read(&msg)) {
      const double arrival = steadySeconds();
      ControlState decoded = wire::decodeState(msg, arrival);
      std::lock_guard<std::mutex> lock(mutex);
      state = std::move(decoded);
      stateArrival = arrival;
      stateServerUs = msg.playback().server_time_us();
      changed.notify_all();
    }
    reader->Finish();
    std::lock_guard<std::mutex> lock(mutex);
    stateContext = nullptr;
  }

  // Under `mutex`: the newest state, its playback clock anchored where the server read it,
  // as well as the round trips so far tell.
  std::optional<ControlState> anchoredState() const {
    std::optional<ControlState> s = state;
    if (s && stateServerUs != 0) s->playback.anchorWall = serverClock.toSteady(stateServerUs, stateArrival);
    return s;
  }
};

ClientSession::ClientSession(SessionOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {
  impl_->worker = std::thread([this] { impl_->run(); });
}

ClientSession::~ClientSession() {
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    impl_->stopping = true;
    if (impl_->motionContext) impl_->motionContext->TryCancel();
    if (impl_->stateContext) impl_->stateContext->TryCancel();
    impl_->changed.notify_all();
  }
  impl_->worker.join();
}

const SessionOptions& ClientSession::options() const { return impl_->options; }

SessionStatus ClientSession::status() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->status;
}

std::shared_ptr<const RemoteScene> ClientSession::scene() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->scene;
}

uint64_t ClientSession::sceneGeneration() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->generation;
}

bool ClientSession::latestFrame(MotionFrame* frame, uint64_t* counter) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  if (impl_->frameCounter == 0) return false;
  if (frame) *frame = impl_->frame;
  if (counter) *counter = impl_->frameCounter;
  return true;
}

std::optional<ControlState> ClientSession::state() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->anchoredState();
}

std::optional<double> ClientSession::sceneTimeAt(double steady) const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  const std::optional<ControlState> s = impl_->anchoredState();
  if (!s || !impl_->scene) return std::nullopt;
  return playbackTime(s->playback, steady, impl_->scene->duration);
}

bool ClientSession::pull(double sceneTime, double timeout, MotionFrame* frame) {
  uint64_t id = 0;
  double sent = 0.0;
  {
    std::lock_guard<std::mutex> w(impl_->writeMutex);
    if (!impl_->motionWriter) return false;
    id = ++impl_->nextPull;
    sent = steadySeconds();
    v1::MotionRequest request;
    request.mutable_pull()->set_time(std::clamp(sceneTime, 0.0, 1.0));
    request.mutable_pull()->set_include_local(impl_->options.includeLocal);
    request.mutable_pull()->set_request_id(id);
    request.mutable_pull()->set_encoding(impl_->encoding());
    if (!impl_->motionWriter->Write(request)) return false;
  }
  std::unique_lock<std::mutex> lock(impl_->mutex);
  const bool answered = impl_->changed.wait_for(lock, std::chrono::microseconds(static_cast<int64_t>(timeout * 1e6)),
                                                [&] { return impl_->answeredPull >= id || impl_->stopping; });
  if (!answered || impl_->answeredPull != id) return false;
  impl_->serverClock.addRoundTrip(sent, impl_->pulledArrival, impl_->pulledServerUs);
  if (frame) *frame = impl_->pulled;
  return true;
}

StreamStats ClientSession::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  StreamStats s = impl_->stats;
  const double clock = impl_->serverClock.uncertainty();
  s.clockErrorMs = clock < 0.0 ? -1.0 : clock * 1e3;
  // A stalled stream shows no rate rather than the last second it had.
  if (!impl_->window.empty() && Clock::now() - impl_->window.back().first > std::chrono::seconds(1)) {
    s.fps = 0.0;
    s.bytesPerSecond = 0.0;
  }
  return s;
}

CommandResult ClientSession::send(const Command& command) {
  std::shared_ptr<v1::MotionService::Stub> stub;
  {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    stub = impl_->stub;
  }
  CommandResult result;
  if (!stub) {
    result.error = "not connected to mhg-server at " + impl_->options.address;
    return result;
  }
  grpc::ClientContext ctx;
  ctx.set_deadline(deadline(impl_->options.commandTimeout));
  const grpc::Status s = sendCommand(*stub, &ctx, command, &result.version);
  result.ok = s.ok();
  if (!s.ok()) result.error = s.error_message();
  return result;
}

bool ClientSession::waitLive(double seconds) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->changed.wait_for(lock, std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)),
                                 [&] { return impl_->status.link == Link::Live && impl_->scene; });
}

bool ClientSession::waitFrame(uint64_t counter, double seconds) const {
  std::unique_lock<std::mutex> lock(impl_->mutex);
  return impl_->changed.wait_for(lock, std::chrono::microseconds(static_cast<int64_t>(seconds * 1e6)),
                                 [&] { return impl_->frameCounter > counter; });
}

}  // namespace mhg::net
