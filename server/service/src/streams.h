#pragma once
// The streaming reactors of the service.
#include "latest_writer.h"
#include "mhg/v1/motion.grpc.pb.h"
#include "service_context.h"

namespace mhg::server {

// StreamMotion: Subscribe sets the push rate and the frames' format, Pull asks for one frame
// at a time. Raw bytes on the wire both ways: pushed frames are the round's shared body after
// this stream's seq (RoundFrame), so a round serialises each format once for all its streams.
using RawBidiReactor = grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>;
class MotionStream final : public LatestWriter<RawBidiReactor, grpc::ByteBuffer>,
                           public FrameSink,
                           public Gatekeeper::Revocable {
 public:
  // Holds one of the client's streams (Limits::openStream), given back when it is done.
  MotionStream(ServiceContext& ctx, std::string peer, const Gatekeeper::Admission& admitted);
  void pushFrame(RoundFrame& frame) override;
  bool congested() const override { return backedUp(); }
  void skipped() override { ++seq_; }
  void revoke(const grpc::Status& status) override { finishWhenIdle(status); }

 private:
  void OnReadDone(bool ok) override;
  void OnDone() override;
  void handle(const v1::MotionRequest& request);
  // Ends the stream with INVALID_ARGUMENT and `message`.
  void reject(const std::string& message);

  ServiceContext& ctx_;
  std::string peer_;
  std::string client_;
  grpc::ByteBuffer request_;
  // Set by read reactions, read by the scheduler's pushes.
  std::atomic<int> encoding_{v1::FRAME_ENCODING_FLOAT};
  std::atomic<bool> includeLocal_{false};
  bool subscribed_ = false;  // touched by read reactions only, which never overlap
  std::atomic<uint64_t> seq_{0};
};

// WatchState: the current state, then every change (latest wins).
class StateWatch final : public LatestWriter<grpc::ServerWriteReactor<v1::ControlState>, v1::ControlState>,
                         public StateSink,
                         public Gatekeeper::Revocable {
 public:
  StateWatch(ServiceContext& ctx, const Gatekeeper::Admission& admitted);
  void pushState(const std::shared_ptr<const ControlState>& state) override;
  void revoke(const grpc::Status& status) override { finishWhenIdle(status); }

 private:
  void OnDone() override;
  ServiceContext& ctx_;
  std::string client_;
};

// DownloadScene: the hierarchy, then the Gaussians in blocks, one write at a time.
class SceneDownload final : public grpc::ServerWriteReactor<v1::SceneChunk> {
 public:
  SceneDownload(ServiceContext& ctx, size_t blockGaussians, std::string client);

 private:
  void OnWriteDone(bool ok) override;
  void OnDone() override;
  void next();

  ServiceContext& ctx_;
  std::string client_;
  size_t block_;
  size_t sent_ = 0;
  v1::SceneChunk chunk_;
};

// A stream refused before it began: it ends at once with the refusal.
template <class Base>
class Refused final : public Base {
 public:
  explicit Refused(const grpc::Status& status) { this->Finish(status); }

 private:
  void OnDone() override { delete this; }
};

void fillInfo(const ServiceContext& ctx, v1::SceneInfo* info);

}  // namespace mhg::server
