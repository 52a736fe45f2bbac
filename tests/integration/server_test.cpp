// A real mhg-server on an ephemeral loopback port, driven over gRPC.
#include <google/protobuf/util/message_differencer.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <thread>

#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "health.grpc.pb.h"
#include "mhg/hierarchy/clock.h"
#include "mhg/math/so3.h"
#include "mhg/v1/motion.grpc.pb.h"
#include "mhg/wire/compact_frame.h"
#include "mhg/wire/convert.h"
#include "reflection.grpc.pb.h"

using namespace mhg;
using grpc::ClientContext;
using grpc::StatusCode;

namespace {

const std::vector<std::string> kSceneArgs = {"--scene",     "robot_arm", "--gaussians", "3000",
                                             "--sh-degree", "1",         "--fit-steps", "300"};

std::unique_ptr<v1::MotionService::Stub> connect(const std::string& address) {
  auto channel = grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  return v1::MotionService::NewStub(channel);
}

// A stub on a TCP connection of its own, as another client process would have (channels to
// one address otherwise share a connection inside a process).
std::unique_ptr<v1::MotionService::Stub> connectSeparately(const std::string& address) {
  grpc::ChannelArguments args;
  args.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
  return v1::MotionService::NewStub(grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(), args));
}

class Server : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<std::string> args = kSceneArgs;
    args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR});
    server_ = new test::ServerProcess(args);
  }
  static void TearDownTestSuite() {
    const test::ProcessResult r = server_->stop();
    EXPECT_EQ(r.exitCode, 0) << r.err;
    delete server_;
  }
  void SetUp() override {
    stub_ = connect(server_->address());
    ClientContext c;
    v1::CommandReply reply;
    ASSERT_TRUE(stub_->Reset(&c, v1::ResetRequest(), &reply).ok());
    v1::PlaybackRequest play;
    play.set_play(true);
    ClientContext c2;
    ASSERT_TRUE(stub_->Playback(&c2, play, &reply).ok());
  }

  v1::ControlState state() {
    ClientContext c;
    v1::ControlState s;
    EXPECT_TRUE(stub_->GetState(&c, v1::StateRequest(), &s).ok());
    return s;
  }
  MotionFrame frameAt(double t) {
    ClientContext c;
    v1::FrameRequest r;
    r.set_time(t);
    r.set_include_local(true);
    v1::MotionFrame f;
    EXPECT_TRUE(stub_->GetFrame(&c, r, &f).ok());
    MotionFrame out;
    EXPECT_TRUE(wire::decodeFrame(f, &out));
    return out;
  }

  static test::ServerProcess* server_;
  std::unique_ptr<v1::MotionService::Stub> stub_;
};
test::ServerProcess* Server::server_ = nullptr;

// A push subscription read on its own thread; remembers the first frame at or past a version.
class Subscription {
 public:
  Subscription(v1::MotionService::Stub& stub, double rate, bool includeLocal = true,
               v1::FrameEncoding encoding = v1::FRAME_ENCODING_FLOAT) {
    stream_ = stub.StreamMotion(&context_);
    v1::MotionRequest r;
    r.mutable_subscribe()->set_rate_hz(rate);
    r.mutable_subscribe()->set_include_local(includeLocal);
    r.mutable_subscribe()->set_encoding(encoding);
    stream_->Write(r);
    reader_ = std::thread([this] {
      v1::MotionFrame f;
      while (stream_->Read(&f)) {
        std::lock_guard<std::mutex> lock(mu_);
        frames_.push_back(f);
        cv_.notify_all();
      }
    });
  }
  ~Subscription() {
    context_.TryCancel();
    reader_.join();
    stream_->Finish();
  }
  // The first frame carrying version >= v, received after `from` frames; waits up to 2 s.
  std::optional<v1::MotionFrame> firstWithVersion(uint64_t v) {
    std::unique_lock<std::mutex> lock(mu_);
    for (;;) {
      for (const v1::MotionFrame& f : frames_)
        if (f.version() >= v) return f;
      if (cv_.wait_for(lock, std::chrono::seconds(2)) == std::cv_status::timeout) return std::nullopt;
    }
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(mu_);
    return frames_.size();
  }
  std::vector<v1::MotionFrame> frames() {
    std::lock_guard<std::mutex> lock(mu_);
    return frames_;
  }

 private:
  ClientContext context_;
  std::unique_ptr<grpc::ClientReaderWriter<v1::MotionRequest, v1::MotionFrame>> stream_;
  std::thread reader_;
  std::mutex mu_;
  std::condition_variable cv_;
  std::vector<v1::MotionFrame> frames_;
};

MotionFrame decode(const v1::MotionFrame& f) {
  MotionFrame out;
  EXPECT_TRUE(wire::decodeFrame(f, &out));
  return out;
}

}  // namespace

TEST_F(Server, InfoHierarchyHealthAndReflection) {
  ClientContext c;
  v1::SceneInfo info;
  ASSERT_TRUE(stub_->GetInfo(&c, v1::InfoRequest(), &info).ok());
  EXPECT_EQ(info.name(), "robot_arm");
  EXPECT_EQ(info.gaussians(), 3000u);
  EXPECT_EQ(info.nodes(), 7u);
  EXPECT_EQ(info.layers(), 6u);

  auto channel = grpc::CreateChannel(server_->address(), grpc::InsecureChannelCredentials());
  auto health = grpc::health::v1::Health::NewStub(channel);
  ClientContext hc;
  grpc::health::v1::HealthCheckResponse hr;
  ASSERT_TRUE(health->Check(&hc, grpc::health::v1::HealthCheckRequest(), &hr).ok());
  EXPECT_EQ(hr.status(), grpc::health::v1::HealthCheckResponse::SERVING);

  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub(channel);
  ClientContext rc;
  auto stream = reflection->ServerReflectionInfo(&rc);
  grpc::reflection::v1alpha::ServerReflectionRequest req;
  req.set_list_services("");
  ASSERT_TRUE(stream->Write(req));
  grpc::reflection::v1alpha::ServerReflectionResponse resp;
  ASSERT_TRUE(stream->Read(&resp));
  std::vector<std::string> names;
  for (const auto& s : resp.list_services_response().service()) names.push_back(s.name());
  EXPECT_NE(std::find(names.begin(), names.end(), "mhg.v1.MotionService"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "grpc.health.v1.Health"), names.end());
  stream->WritesDone();
  stream->Finish();
}

TEST_F(Server, SceneDownloadIsChunkedAndComplete) {
  ClientContext c;
  v1::DownloadRequest r;
  r.set_max_block_gaussians(1000);
  auto reader = stub_->DownloadScene(&c, r);
  v1::SceneChunk chunk;
  ASSERT_TRUE(reader->Read(&chunk));
  ASSERT_TRUE(chunk.has_hierarchy());
  const v1::Hierarchy hierarchy = chunk.hierarchy();
  ASSERT_EQ(hierarchy.nodes_size(), 7);
  GaussianCloud cloud;
  cloud.resize(hierarchy.info().gaussians(), hierarchy.info().sh_degree());
  int blocks = 0;
  size_t received = 0;
  while (reader->Read(&chunk)) {
    ASSERT_TRUE(chunk.has_gaussians());
    EXPECT_LE(chunk.gaussians().count(), 1000u);
    std::string err;
    ASSERT_TRUE(wire::decodeGaussians(chunk.gaussians(), &cloud, &err)) << err;
    received += chunk.gaussians().count();
    ++blocks;
  }
  ASSERT_TRUE(reader->Finish().ok());
  EXPECT_EQ(received, 3000u);
  EXPECT_EQ(blocks, 3);
  EXPECT_EQ(cloud.validate(), "");
  std::vector<size_t> perNode(7, 0);
  for (int32_t id : cloud.nodeIds) ++perNode[id];
  for (int n = 0; n < 7; ++n) EXPECT_EQ(perNode[n], hierarchy.nodes(n).gaussians());
}

TEST_F(Server, EachCommandShowsInTheFirstFrameWithItsVersion) {
  Subscription sub(*stub_, 90.0);
  ASSERT_TRUE(sub.firstWithVersion(0).has_value());
  v1::CommandReply reply;

  // freeze rest: node 2's local motion is identity.
  {
    ClientContext c;
    v1::FreezeRequest r;
    r.set_node(2);
    r.set_mode(v1::FREEZE_MODE_REST);
    ASSERT_TRUE(stub_->Freeze(&c, r, &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    const MotionFrame m = decode(*f);
    EXPECT_LT(so3::angleBetween(m.nodes[2].local.R, Quat::Identity()), 1e-6);
    EXPECT_LT(m.nodes[2].local.T.norm(), 1e-6);
    // The frame before it still had the node moving.
    EXPECT_EQ(state().nodes(2).freeze(), v1::FREEZE_MODE_REST);
  }
  // offset: translation adds exactly (as float32 on the wire).
  {
    const MotionFrame before = frameAt(0.4);
    ClientContext c;
    v1::OffsetRequest r;
    r.set_node(3);
    r.mutable_trans()->set_x(0.25);
    ASSERT_TRUE(stub_->Offset(&c, r, &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    EXPECT_EQ(f->version(), reply.version());
    const MotionFrame after = frameAt(0.4);
    EXPECT_NEAR(after.nodes[3].local.T.x() - before.nodes[3].local.T.x(), 0.25, 1e-6);
  }
  // scale 0: the node's local map is the identity.
  {
    ClientContext c;
    v1::ScaleRequest r;
    r.set_node(4);
    r.set_rot(0.0);
    r.set_trans(0.0);
    ASSERT_TRUE(stub_->Scale(&c, r, &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    const MotionFrame m = decode(*f);
    EXPECT_LT(so3::angleBetween(m.nodes[4].local.R, Quat::Identity()), 1e-6);
  }
  // time-warp hold: node 1's local motion equals its motion at the hold time.
  {
    ClientContext c;
    v1::TimeWarpRequest r;
    r.set_node(1);
    r.set_hold(0.25);
    ASSERT_TRUE(stub_->TimeWarp(&c, r, &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    const MotionFrame m = decode(*f);
    const MotionFrame ref = frameAt(0.25);
    EXPECT_LT(so3::angleBetween(m.nodes[1].local.R, ref.nodes[1].local.R), 1e-5);
  }
  // pause + seek: frames stand at the seek time.
  {
    ClientContext c, c2;
    v1::PlaybackRequest pause, seek;
    pause.set_pause(true);
    seek.set_seek(0.75);
    ASSERT_TRUE(stub_->Playback(&c, pause, &reply).ok());
    ASSERT_TRUE(stub_->Playback(&c2, seek, &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    EXPECT_DOUBLE_EQ(f->time(), 0.75);
  }
  // reset: back to the learned motion.
  {
    ClientContext c;
    ASSERT_TRUE(stub_->Reset(&c, v1::ResetRequest(), &reply).ok());
    auto f = sub.firstWithVersion(reply.version());
    ASSERT_TRUE(f);
    const MotionFrame m = decode(*f);
    EXPECT_GT(so3::angleBetween(m.nodes[4].local.R, Quat::Identity()), 1e-4);
  }
}

TEST_F(Server, BadCommandsAreInvalidArgumentAndChangeNothing) {
  {
    ClientContext c;
    v1::OffsetRequest r;
    r.set_node(1);
    r.mutable_rot()->set_z(0.3);
    v1::CommandReply reply;
    ASSERT_TRUE(stub_->Offset(&c, r, &reply).ok());
  }
  const v1::ControlState before = state();
  const double nan = std::numeric_limits<double>::quiet_NaN(), inf = std::numeric_limits<double>::infinity();
  auto expectInvalid = [&](auto call, const std::string& needle) {
    ClientContext c;
    v1::CommandReply reply;
    const grpc::Status s = call(&c, &reply);
    EXPECT_EQ(s.error_code(), StatusCode::INVALID_ARGUMENT) << needle;
    EXPECT_NE(s.error_message().find(needle), std::string::npos) << s.error_message();
  };
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::FreezeRequest r;
        r.set_node(42);
        r.set_mode(v1::FREEZE_MODE_REST);
        return stub_->Freeze(c, r, o);
      },
      "unknown node 42");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::FreezeRequest r;
        r.set_node(1);
        return stub_->Freeze(c, r, o);
      },
      "freeze mode");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::OffsetRequest r;
        r.set_node(1);
        r.mutable_rot()->set_x(nan);  // and a valid trans that must not be applied either
        r.mutable_trans()->set_x(0.1);
        return stub_->Offset(c, r, o);
      },
      "finite");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::ScaleRequest r;
        r.set_node(1);
        r.set_rot(inf);
        return stub_->Scale(c, r, o);
      },
      "finite");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::ScaleRequest r;
        r.set_node(1);
        r.set_trans(1e3);
        return stub_->Scale(c, r, o);
      },
      "outside");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::TimeWarpRequest r;
        r.set_node(-3);
        r.set_speed(1.0);
        return stub_->TimeWarp(c, r, o);
      },
      "unknown node");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::TimeWarpRequest r;
        r.set_node(2);
        r.set_hold(2.0);
        return stub_->TimeWarp(c, r, o);
      },
      "hold");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::PlaybackRequest r;
        r.set_seek(nan);
        return stub_->Playback(c, r, o);
      },
      "seek");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::SelectRequest r;
        r.set_client("t");
        r.set_layer(9);
        return stub_->Select(c, r, o);
      },
      "unknown layer");
  expectInvalid(
      [&](ClientContext* c, v1::CommandReply* o) {
        v1::ResetRequest r;
        r.set_node(7);
        return stub_->Reset(c, r, o);
      },
      "unknown node");
  const int64_t asked = wallMicros();
  v1::ControlState after = state();
  // The state says when the server read its playback clock (its wall clock, this host's).
  EXPECT_GE(after.playback().server_time_us(), asked);
  EXPECT_LE(after.playback().server_time_us(), wallMicros());
  after.mutable_playback()->set_time(before.playback().time());  // the clock runs
  after.mutable_playback()->set_server_time_us(before.playback().server_time_us());
  EXPECT_TRUE(google::protobuf::util::MessageDifferencer::Equals(before, after)) << before.DebugString() << "\nvs\n"
                                                                                 << after.DebugString();

  // Frame requests out of range are rejected too.
  ClientContext c;
  v1::FrameRequest fr;
  fr.set_time(1.5);
  v1::MotionFrame f;
  EXPECT_EQ(stub_->GetFrame(&c, fr, &f).error_code(), StatusCode::INVALID_ARGUMENT);
}

TEST_F(Server, TwoClientsSeeEachOthersEdits) {
  auto other = connect(server_->address());
  ClientContext watchContext;
  auto watch = other->WatchState(&watchContext, v1::StateRequest());
  v1::ControlState s;
  ASSERT_TRUE(watch->Read(&s));  // the current state first
  Subscription otherFrames(*other, 60.0);

  v1::CommandReply reply;
  ClientContext c;
  v1::SelectRequest sel;
  sel.set_client("alice");
  sel.set_layer(5);
  sel.set_node(6);
  ASSERT_TRUE(stub_->Select(&c, sel, &reply).ok());
  ClientContext c2;
  v1::FreezeRequest fr;
  fr.set_node(5);
  fr.set_mode(v1::FREEZE_MODE_HOLD);
  ASSERT_TRUE(stub_->Freeze(&c2, fr, &reply).ok());

  bool sawSelection = false;
  while (s.version() < reply.version()) {
    ASSERT_TRUE(watch->Read(&s));
    for (const v1::Selection& x : s.selections()) sawSelection |= x.client() == "alice" && x.node() == 6;
  }
  EXPECT_TRUE(sawSelection);
  EXPECT_EQ(s.nodes(5).freeze(), v1::FREEZE_MODE_HOLD);
  auto f = otherFrames.firstWithVersion(reply.version());
  ASSERT_TRUE(f);
  EXPECT_GE(f->version(), reply.version());
  watchContext.TryCancel();
  watch->Finish();
}

TEST_F(Server, PullModeAnswersAtTheAskedTime) {
  ClientContext c;
  auto stream = stub_->StreamMotion(&c);
  for (uint64_t id = 1; id <= 5; ++id) {
    v1::MotionRequest r;
    r.mutable_pull()->set_time(0.1 * static_cast<double>(id));
    r.mutable_pull()->set_request_id(id);
    r.mutable_pull()->set_include_local(true);
    ASSERT_TRUE(stream->Write(r));
    v1::MotionFrame f;
    ASSERT_TRUE(stream->Read(&f));
    EXPECT_EQ(f.request_id(), id);
    EXPECT_DOUBLE_EQ(f.time(), 0.1 * static_cast<double>(id));
    const MotionFrame ref = frameAt(0.1 * static_cast<double>(id));
    const MotionFrame got = decode(f);
    for (int n = 0; n < 7; ++n) EXPECT_LT((got.nodes[n].global.t - ref.nodes[n].global.t).norm(), 1e-6);
  }
  v1::MotionRequest bad;
  bad.mutable_pull()->set_time(-1.0);
  ASSERT_TRUE(stream->Write(bad));
  v1::MotionFrame f;
  EXPECT_FALSE(stream->Read(&f));
  EXPECT_EQ(stream->Finish().error_code(), StatusCode::INVALID_ARGUMENT);
}

TEST_F(Server, CompactFramesCarryTheSameMotionWithinTheirBounds) {
  ClientContext hc;
  v1::Hierarchy h;
  ASSERT_TRUE(stub_->GetHierarchy(&hc, v1::HierarchyRequest(), &h).ok());
  std::vector<Vec3> anchors;
  for (const v1::Node& n : h.nodes()) anchors.push_back(wire::fromProto(n.anchor()));
  Subscription sub(*stub_, 60.0, false, v1::FRAME_ENCODING_COMPACT);
  ASSERT_TRUE(sub.firstWithVersion(0).has_value());
  // Pulls too, at a fixed time, so that the float frame is of the same motion.
  ClientContext c;
  auto stream = stub_->StreamMotion(&c);
  v1::MotionRequest r;
  r.mutable_pull()->set_time(0.37);
  r.mutable_pull()->set_request_id(1);
  r.mutable_pull()->set_encoding(v1::FRAME_ENCODING_COMPACT);
  ASSERT_TRUE(stream->Write(r));
  v1::MotionFrame pulled;
  ASSERT_TRUE(stream->Read(&pulled));
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  for (const v1::MotionFrame& f : {*sub.firstWithVersion(0), pulled}) {
    EXPECT_TRUE(f.global().empty());
    ASSERT_EQ(f.compact().size(), 24u + 10u * 7u);
    MotionFrame compactFrame;
    ASSERT_TRUE(wire::decodeFrame(f, anchors, &compactFrame));
    EXPECT_FALSE(wire::decodeFrame(f, &compactFrame)) << "decoded without the anchors";
    ASSERT_TRUE(wire::decodeFrame(f, anchors, &compactFrame));
    const MotionFrame ref = frameAt(f.time());
    for (int n = 0; n < 7; ++n) {
      EXPECT_LE(so3::angleBetween(compactFrame.nodes[n].global.q, ref.nodes[n].global.q),
                wire::compact::rotationErrorBound() + 1e-6);
      EXPECT_LE((compactFrame.nodes[n].global.apply(anchors[n]) - ref.nodes[n].global.apply(anchors[n])).norm(),
                std::sqrt(3.0) * wire::compact::translationErrorBound(f.compact()) + 1e-5);
    }
  }
  EXPECT_DOUBLE_EQ(pulled.time(), 0.37);
}

TEST_F(Server, DeltaFramesCarryTheSameMotionAgainstTheFrameBefore) {
  ClientContext hc;
  v1::Hierarchy h;
  ASSERT_TRUE(stub_->GetHierarchy(&hc, v1::HierarchyRequest(), &h).ok());
  std::vector<Vec3> anchors;
  for (const v1::Node& n : h.nodes()) anchors.push_back(wire::fromProto(n.anchor()));
  Subscription sub(*stub_, 90.0, true, v1::FRAME_ENCODING_COMPACT_DELTA);
  wire::FrameDecoder decoder(anchors);
  size_t checked = 0;
  // Every frame so far decodes on the one before it, within the bounds of the float frame
  // of its time made with the state as it is now.
  auto checkFrames = [&](uint64_t version) {
    const std::vector<v1::MotionFrame> frames = sub.frames();
    for (; checked < frames.size(); ++checked) {
      const size_t i = checked;
      const v1::MotionFrame& f = frames[i];
      EXPECT_TRUE(f.global().empty() && f.compact().empty());
      EXPECT_EQ(f.local().size(), 7u * 40u) << "local motion asked for and missing";
      EXPECT_GT(f.frame_id(), i ? frames[i - 1].frame_id() : 0u);
      EXPECT_EQ(f.base_frame_id(), i ? frames[i - 1].frame_id() : 0u) << "frame " << i << " not against the one before";
      EXPECT_EQ(f.prior_frame_id(), i > 1 ? frames[i - 2].frame_id() : 0u) << "frame " << i;
      MotionFrame decoded;
      std::string error;
      ASSERT_TRUE(decoder.decode(f, &decoded, &error)) << "frame " << i << ": " << error;
      if (f.version() != version) continue;  // made before the edit that is now in the state
      const MotionFrame ref = frameAt(f.time());
      for (int n = 0; n < 7; ++n) {
        EXPECT_LE(so3::angleBetween(decoded.nodes[n].global.q, ref.nodes[n].global.q),
                  wire::compact::rotationErrorBound() + 1e-6);
        EXPECT_LE((decoded.nodes[n].global.apply(anchors[n]) - ref.nodes[n].global.apply(anchors[n])).norm(), 1e-4)
            << "frame " << i << " node " << n;
      }
    }
  };
  ASSERT_TRUE(sub.firstWithVersion(0).has_value());
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ClientContext sc;
  v1::ControlState state;
  ASSERT_TRUE(stub_->GetState(&sc, v1::StateRequest(), &state).ok());
  checkFrames(state.version());
  // An edit's pushed round is a delta too.
  auto offset = [&](double y) {
    ClientContext c;
    v1::OffsetRequest r;
    r.set_node(2);
    r.mutable_trans()->set_y(y);
    v1::CommandReply reply;
    EXPECT_TRUE(stub_->Offset(&c, r, &reply).ok());
    return reply.version();
  };
  const uint64_t edited = offset(0.05);
  ASSERT_TRUE(sub.firstWithVersion(edited).has_value());
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  checkFrames(edited);
  EXPECT_GE(checked, 20u);
  offset(0.0);
}

TEST_F(Server, AnEditIsPushedAtOnceNotAtTheNextSlot) {
  // At 0.1 Hz the next slot is up to 10 s away; the edit's frame must not wait for it. (The
  // first frame comes at once: then the server has the subscription when the edit comes.)
  Subscription sub(*stub_, 0.1);
  const auto subscribed = steadySeconds();
  ASSERT_TRUE(sub.firstWithVersion(0).has_value());
  EXPECT_LT(steadySeconds() - subscribed, 0.5) << "a new subscriber waited for its first frame";
  ClientContext c;
  v1::OffsetRequest r;
  r.set_node(3);
  r.mutable_trans()->set_x(0.1);
  v1::CommandReply reply;
  const double sent = steadySeconds();
  ASSERT_TRUE(stub_->Offset(&c, r, &reply).ok());
  const auto f = sub.firstWithVersion(reply.version());
  ASSERT_TRUE(f.has_value()) << "no frame with the edit within 2 s";
  EXPECT_LT(steadySeconds() - sent, 0.5);
  EXPECT_EQ(f->version(), reply.version());
}

TEST_F(Server, StreamsAtOneRateReceiveTheSameBytes) {
  auto other = connectSeparately(server_->address());
  Subscription a(*stub_, 30.0, false), b(*other, 30.0, false);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  std::map<int64_t, std::string> bodiesOfA;
  for (v1::MotionFrame f : a.frames()) {
    f.clear_seq();
    bodiesOfA[f.server_time_us()] = f.SerializeAsString();
  }
  int same = 0;
  for (v1::MotionFrame f : b.frames()) {
    f.clear_seq();
    const auto it = bodiesOfA.find(f.server_time_us());
    if (it == bodiesOfA.end()) continue;
    EXPECT_EQ(it->second, f.SerializeAsString());
    ++same;
  }
  EXPECT_GE(same, 10) << "the two streams shared too few rounds";
}

// ---- process-level behaviour ----

TEST(ServerProcess, BadModelIsAClearError) {
  test::TempDir dir;
  const test::ProcessResult r = test::run({MHG_SERVER_BIN, "--model", dir.file("nope"), "--listen", "127.0.0.1:0"});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE(r.err.find(dir.file("nope")), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("listening"), std::string::npos);
}

TEST(ServerProcess, ExportedBundleServesAndCorruptNetworksAreNamed) {
  test::TempDir dir;
  const std::vector<std::string> args = {MHG_SERVER_BIN, "--scene",          "pendulum", "--gaussians",
                                         "2000",         "--fit-steps",      "200",      "--no-cache",
                                         "--export",     dir.file("bundle"), "--listen", "127.0.0.1:0"};
  {
    test::ChildProcess p(args);
    p.waitForLine("listening on ", 240);
    EXPECT_EQ(p.stop().exitCode, 0);
  }
  {
    test::ServerProcess s({"--model", dir.file("bundle")});
    auto stub = connect(s.address());
    ClientContext c;
    v1::SceneInfo info;
    ASSERT_TRUE(stub->GetInfo(&c, v1::InfoRequest(), &info).ok());
    EXPECT_EQ(info.name(), "pendulum");
    EXPECT_EQ(s.stop().exitCode, 0);
  }
  const std::string nets = dir.file("bundle") + "/networks.pt";
  std::filesystem::resize_file(nets, std::filesystem::file_size(nets) / 3);
  const test::ProcessResult r = test::run({MHG_SERVER_BIN, "--model", dir.file("bundle"), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("networks.pt"), std::string::npos) << r.err;
}

// The default, float16 weights, serves the same scene as --weights float32, each pulled frame
// within the bound the server held the networks to at load (0.25 degrees of local rotation;
// positions well inside 1e-3 of the arm's size), and the server's log says which precision it
// chose.
TEST(ServerProcess, Float16WeightsServeTheSameMotionWithinTheirBound) {
  std::vector<std::string> halfArgs = kSceneArgs;
  halfArgs.insert(halfArgs.end(), {"--cache", MHG_TEST_CACHE_DIR});
  std::vector<std::string> args = halfArgs;
  args.insert(args.end(), {"--weights", "float32"});
  test::ServerProcess floats(args), halves(halfArgs);
  auto a = connect(floats.address()), b = connect(halves.address());
  ClientContext ca, cb;
  auto sa = a->StreamMotion(&ca), sb = b->StreamMotion(&cb);
  double worstDeg = 0.0, worstT = 0.0;
  for (double t : {0.05, 0.3, 0.55, 0.8}) {
    v1::MotionRequest r;
    r.mutable_pull()->set_time(t);
    r.mutable_pull()->set_include_local(true);
    ASSERT_TRUE(sa->Write(r) && sb->Write(r));
    v1::MotionFrame fa, fb;
    ASSERT_TRUE(sa->Read(&fa) && sb->Read(&fb));
    const MotionFrame ga = decode(fa), gb = decode(fb);
    ASSERT_EQ(ga.nodes.size(), gb.nodes.size());
    for (size_t n = 0; n < ga.nodes.size(); ++n) {
      worstDeg = std::max(worstDeg, so3::angleBetween(ga.nodes[n].local.R, gb.nodes[n].local.R) * 180.0 / M_PI);
      worstT = std::max(worstT, (ga.nodes[n].global.t - gb.nodes[n].global.t).norm());
    }
  }
  EXPECT_LE(worstDeg, 0.25);
  EXPECT_GT(worstDeg, 0.0) << "float16 changed nothing: was it served?";
  EXPECT_LT(worstT, 1e-2);  // the arm is about 1 across
  sa->WritesDone();
  sb->WritesDone();
  sa->Finish();
  sb->Finish();
  const test::ProcessResult fr = floats.stop(), hr = halves.stop();
  EXPECT_NE(fr.err.find("node networks served in float32"), std::string::npos) << fr.err;
  EXPECT_NE(hr.err.find("node networks served in float16: motion within"), std::string::npos) << hr.err;
}

TEST(ServerProcess, PortInUseIsAClearError) {
  std::vector<std::string> args = kSceneArgs;
  args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR});
  test::ServerProcess first(args);
  std::vector<std::string> second = {MHG_SERVER_BIN};
  second.insert(second.end(), args.begin(), args.end());
  second.insert(second.end(), {"--listen", first.address()});
  const test::ProcessResult r = test::run(second, 240);
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_NE(r.err.find("cannot listen on " + first.address()), std::string::npos) << r.err;
  EXPECT_EQ(first.stop().exitCode, 0);
}

TEST(ServerProcess, SigintShutsDownCleanlyWithClientsConnected) {
  std::vector<std::string> args = kSceneArgs;
  args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR});
  test::ServerProcess s(args);
  auto stub = connect(s.address());
  auto sub = std::make_unique<Subscription>(*stub, 90.0);
  ASSERT_TRUE(sub->firstWithVersion(0));
  const test::ProcessResult r = s.stop(SIGINT);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("shutting down"), std::string::npos);
  sub.reset();
}

TEST(ServerProcess, ASlowClientDoesNotSlowTheOthers) {
  // 256 nodes with local motion make ~17 KB frames, so a stalled reader fills the transport.
  test::ServerProcess s({"--scene", "branching", "--nodes", "256", "--gaussians", "3000", "--sh-degree", "0",
                         "--fit-steps", "30", "--cache", MHG_TEST_CACHE_DIR});
  auto slowStub = connectSeparately(s.address());
  ClientContext slowContext;
  auto slow = slowStub->StreamMotion(&slowContext);
  v1::MotionRequest r;
  r.mutable_subscribe()->set_rate_hz(1000.0);
  r.mutable_subscribe()->set_include_local(true);
  ASSERT_TRUE(slow->Write(r));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));

  auto stub = connect(s.address());
  {
    Subscription fast(*stub, 90.0, false);
    // The rate is counted from the first frame: connecting is not what is measured (a clean
    // CI run once lost half a second there, twice at the same 223 frames).
    const auto opened = std::chrono::steady_clock::now();
    ASSERT_TRUE(fast.firstWithVersion(0).has_value()) << "no frame within 2 s beside a stalled client";
    const double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - opened).count();
    const size_t first = fast.count();
    std::this_thread::sleep_for(std::chrono::seconds(3));
    const size_t got = fast.count() - first;
    EXPECT_GE(got, 0.9 * 270) << "a 90 Hz client got " << got
                              << " frames in 3 s beside a stalled one (first frame after " << setup << " s)";
    // Increasing sequence numbers; a rare skip when this 2-core machine is loaded is allowed,
    // the rate above is what shows the stalled client did not slow this one.
    const auto frames = fast.frames();
    for (size_t i = 1; i < frames.size(); ++i) EXPECT_GT(frames[i].seq(), frames[i - 1].seq());
  }
  // When the slow client reads at last, it does not get a backlog of every frame: sequence
  // numbers skip the ones replaced while its stream was full.
  v1::MotionFrame f;
  uint64_t last = 0, reads = 0;
  bool gap = false;
  while (!gap && reads < 20000 && slow->Read(&f)) {
    gap = last && f.seq() > last + 1;
    last = f.seq();
    ++reads;
  }
  EXPECT_TRUE(gap) << "read " << reads << " frames in sequence";
  slowContext.TryCancel();
  slow->Finish();
  EXPECT_EQ(s.stop().exitCode, 0);
}

TEST(ServerProcess, BadArgumentsFailFastWithAMessage) {
  struct Case {
    std::vector<std::string> args;
    int exitCode;
    std::string needle;
  };
  const std::vector<Case> cases = {
      {{"--listen", "nonsense"}, 3, "is not HOST:PORT"},
      {{"--listen", "127.0.0.1:99999"}, 3, "invalid port"},
      {{"--scene", "teapot", "--no-cache", "--listen", "127.0.0.1:0"}, 2, "unknown scene 'teapot'"},
      {{"--gaussians", "10", "--no-cache", "--listen", "127.0.0.1:0"}, 2, "outside 1000..500000"},
      {{"--weights", "half", "--listen", "127.0.0.1:0"}, 105, "--weights: half not in {float32,float16}"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> argv = {MHG_SERVER_BIN};
    argv.insert(argv.end(), c.args.begin(), c.args.end());
    const test::ProcessResult r = test::run(argv, 20);
    EXPECT_EQ(r.exitCode, c.exitCode) << c.needle << ": " << r.err;
    EXPECT_NE(r.err.find(c.needle), std::string::npos) << r.err;
  }
}

TEST(ServerProcess, AcknowledgedEditsSurviveKillDashNine) {
  test::TempDir dir;
  std::vector<std::string> args = kSceneArgs;
  // Compacting every 200 edits, so that the kill may land in a compaction too.
  args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR, "--state", dir.file("state"), "--journal-compact", "200",
                           "--command-rate", "1e6", "--command-burst", "1e6"});
  // A burst of edits, each a new speed for node 1 (the k-th is k / 1000), cut by kill -9.
  std::atomic<uint64_t> acknowledged{0};
  uint64_t first = 0;
  {
    test::ServerProcess server(args);
    auto stub = connect(server.address());
    std::atomic<bool> go{true};
    std::thread burst([&] {
      for (int k = 1; go.load(); ++k) {
        ClientContext c;
        c.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(2));
        v1::TimeWarpRequest r;
        r.set_node(1);
        r.set_speed(k / 1000.0);
        v1::CommandReply reply;
        if (!stub->TimeWarp(&c, r, &reply).ok()) break;
        if (k == 1) first = reply.version();
        acknowledged = reply.version();
      }
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    kill(server.process().pid(), SIGKILL);
    go = false;
    burst.join();
  }
  ASSERT_GT(acknowledged.load(), first + 10) << "the burst ran";
  std::printf("kill -9 after %llu acknowledged edits\n",
              static_cast<unsigned long long>(acknowledged.load() - first + 1));
  // Restarted on the same state folder: every acknowledged edit is back, and the state is
  // what replaying them gives (the last speed is the one of its version).
  test::ServerProcess again(args);
  const test::ProcessResult st = test::run({MHG_CTL_BIN, "--server", again.address(), "state", "--json"});
  ASSERT_EQ(st.exitCode, 0) << st.err;
  const nlohmann::json state = nlohmann::json::parse(st.out);
  const uint64_t version = state["version"];
  EXPECT_GE(version, acknowledged.load());
  EXPECT_LE(version, acknowledged.load() + 1) << "at most the one edit in flight";
  EXPECT_DOUBLE_EQ(state["nodes"][1]["timewarp"]["speed"].get<double>(), (version - first + 1) / 1000.0);
  EXPECT_NE(again.stop().err.find("replayed"), std::string::npos);
}

TEST(ServerProcess, AJournalOfAnotherModelIsRefused) {
  test::TempDir dir;
  std::vector<std::string> args = kSceneArgs;
  args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR, "--state", dir.file("state")});
  {
    test::ServerProcess server(args);
    auto stub = connect(server.address());
    ClientContext c;
    v1::FreezeRequest r;
    r.set_node(1);
    r.set_mode(v1::FREEZE_MODE_REST);
    v1::CommandReply reply;
    ASSERT_TRUE(stub->Freeze(&c, r, &reply).ok());
  }
  const test::ProcessResult r =
      test::run({MHG_SERVER_BIN, "--scene", "pendulum", "--gaussians", "1000", "--fit-steps", "50", "--cache",
                 MHG_TEST_CACHE_DIR, "--state", dir.file("state"), "--listen", "127.0.0.1:0"},
                240);
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_NE(r.err.find("belongs to another model: scene 'robot_arm'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(dir.file("state")), std::string::npos) << r.err;
}

TEST(ServerProcess, ANetworkAddressWithoutTlsAndTokensNeedsInsecure) {
  const test::ProcessResult refused = test::run({MHG_SERVER_BIN, "--scene", "robot_arm", "--listen", "0.0.0.0:0"});
  EXPECT_EQ(refused.exitCode, 3);
  EXPECT_NE(refused.err.find("refusing to listen on 0.0.0.0:0"), std::string::npos) << refused.err;
  EXPECT_NE(refused.err.find("--insecure"), std::string::npos) << refused.err;
  std::vector<std::string> args = kSceneArgs;
  args.insert(args.end(), {"--cache", MHG_TEST_CACHE_DIR, "--insecure"});
  test::ServerProcess open(args, 240.0, "0.0.0.0:0");
  const test::ProcessResult r = open.stop();
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.err.find("--insecure: serving 0.0.0.0:"), std::string::npos) << r.err;
  for (const char* network : {"[::]:0", "192.168.1.4:0", "example.org:0"}) {
    const test::ProcessResult r2 = test::run({MHG_SERVER_BIN, "--listen", network});
    EXPECT_EQ(r2.exitCode, 3) << network << ": " << r2.err;
    EXPECT_NE(r2.err.find("refusing to listen"), std::string::npos) << r2.err;
  }
}
