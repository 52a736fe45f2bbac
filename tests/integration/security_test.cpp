// A server on a network: TLS (server-only and mutual) between mhg-server and its clients,
// with certificates made by openssl at run time, and what each wrong set-up says.
#include <gtest/gtest.h>

#include <signal.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <thread>

#include "../support/certificates.h"
#include "../support/server_process.h"
#include "../support/temp_dir.h"
#include "mhg/net/rpc.h"
#include "mhg/net/session.h"
#include "mhg/v1/motion.grpc.pb.h"

using namespace mhg;

namespace {

const std::vector<std::string> kSceneArgs = {"--scene", "robot_arm", "--gaussians", "3000", "--sh-degree", "1",
                                             "--fit-steps", "300", "--cache", MHG_TEST_CACHE_DIR};

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

bool has(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

class Tls : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    certs_ = test::makeCertificates(*dir_);
    tls_ = new test::ServerProcess(with(kSceneArgs, {"--tls-cert", certs_.serverCert, "--tls-key", certs_.serverKey}));
    mutual_ = new test::ServerProcess(with(kSceneArgs, {"--tls-cert", certs_.serverCert, "--tls-key",
                                                        certs_.serverKey, "--tls-client-ca", certs_.ca}));
    plain_ = new test::ServerProcess(kSceneArgs);
  }
  static void TearDownTestSuite() {
    delete tls_;
    delete mutual_;
    delete plain_;
    delete dir_;
  }

  static test::ProcessResult ctl(const test::ServerProcess& s, const std::vector<std::string>& args) {
    return test::run(with({MHG_CTL_BIN, "--server", s.address(), "--timeout", "2"}, args), 60);
  }

  static test::TempDir* dir_;
  static test::Certificates certs_;
  static test::ServerProcess *tls_, *mutual_, *plain_;
};

test::TempDir* Tls::dir_ = nullptr;
test::Certificates Tls::certs_;
test::ServerProcess *Tls::tls_ = nullptr, *Tls::mutual_ = nullptr, *Tls::plain_ = nullptr;

TEST_F(Tls, EveryClientConnectsWithTheServersCa) {
  test::ProcessResult r = ctl(*tls_, {"info", "--tls-ca", certs_.ca});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "robot_arm")) << r.out;
  r = ctl(*tls_, {"freeze", "1", "--mode", "rest", "--tls-ca", certs_.ca});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  r = ctl(*tls_, {"reset", "--tls-ca", certs_.ca});
  EXPECT_EQ(r.exitCode, 0) << r.err;

  // The session every viewer uses (mhg-desktop, mhg-xr): download, frames, state.
  net::SessionOptions o;
  o.address = tls_->address();
  net::SecurityFlags flags;
  flags.tlsCa = certs_.ca;
  o.security = net::loadClientSecurity(flags);
  net::ClientSession session(o);
  ASSERT_TRUE(session.waitLive(30)) << session.status().message;
  EXPECT_TRUE(session.waitFrame(0, 10));
  EXPECT_EQ(session.scene()->name, "robot_arm");

  test::TempDir out;
  r = test::run({MHG_RENDER_BIN, "--server", tls_->address(), "--tls-ca", certs_.ca, "--frames", "1", "--width", "64",
                 "--height", "48", "--out", out.file("frames")},
                60);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(out.file("frames/frame_0000.png")));

  r = test::run({"/usr/bin/env", "PYTHONPATH=" MHG_PYTHON_STUBS, MHG_PYTHON, MHG_PYTHON_EXAMPLE, "--server",
                 tls_->address(), "--tls-ca", certs_.ca, "--frames", "2"},
                60);
  EXPECT_EQ(r.exitCode, 0) << r.err << r.out;
  EXPECT_TRUE(has(r.out, "scene robot_arm")) << r.out;
}

TEST_F(Tls, AWrongCaAPlainTextClientAndAWrongNameAreSaidAsSuch) {
  test::ProcessResult r = ctl(*tls_, {"info", "--tls-ca", certs_.otherCa});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "not signed by the CA of --tls-ca")) << r.err;
  r = ctl(*tls_, {"info"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "--tls-ca")) << r.err;
  r = ctl(*plain_, {"info", "--tls-ca", certs_.ca});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "without TLS")) << r.err;
  r = ctl(*tls_, {"info", "--tls-ca", certs_.ca, "--tls-server-name", "mhg.example.org"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "not for this host name")) << r.err;
  // The session says the same, and keeps retrying.
  net::SessionOptions o;
  o.address = tls_->address();
  net::ClientSession session(o);
  EXPECT_FALSE(session.waitLive(3));
  EXPECT_TRUE(has(session.status().message, "cannot reach mhg-server at " + tls_->address()))
      << session.status().message;
}

TEST_F(Tls, MutualTlsWantsAClientCertificateFromItsCa) {
  test::ProcessResult r = ctl(*mutual_, {"info", "--tls-ca", certs_.ca});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "--tls-cert")) << r.err;
  r = ctl(*mutual_, {"info", "--tls-ca", certs_.ca, "--tls-cert", certs_.otherClientCert, "--tls-key",
                     certs_.otherClientKey});
  EXPECT_EQ(r.exitCode, 1) << r.out;
  r = ctl(*mutual_, {"info", "--tls-ca", certs_.ca, "--tls-cert", certs_.clientCert, "--tls-key", certs_.clientKey});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "robot_arm")) << r.out;
}

TEST_F(Tls, BadFilesAreNamedBeforeListening) {
  std::ofstream(dir_->file("garbage.pem")) << "not a certificate\n";
  const std::string missing = dir_->file("missing.pem");
  struct Case {
    std::vector<std::string> args;
    std::string named, problem;
  };
  const std::vector<Case> server = {
      {{"--tls-cert", missing, "--tls-key", certs_.serverKey}, missing, "cannot read"},
      {{"--tls-cert", dir_->file("garbage.pem"), "--tls-key", certs_.serverKey}, "garbage.pem", "no PEM certificate"},
      {{"--tls-cert", certs_.serverCert, "--tls-key", dir_->file("garbage.pem")}, "garbage.pem", "no unencrypted PEM private key"},
      {{"--tls-cert", certs_.serverCert, "--tls-key", certs_.clientKey}, certs_.clientKey, "does not belong"},
      {{"--tls-cert", certs_.expiredCert, "--tls-key", certs_.expiredKey}, certs_.expiredCert, "expired on"},
      {{"--tls-cert", certs_.serverCert}, certs_.serverCert, "needs its private key"},
      {{"--tls-client-ca", certs_.ca}, certs_.ca, "needs the server's own certificate"},
  };
  for (const Case& c : server) {
    const test::ProcessResult r = test::run(with({MHG_SERVER_BIN, "--listen", "127.0.0.1:0"}, c.args), 60);
    EXPECT_EQ(r.exitCode, 2) << c.problem << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.named + ": ")) << r.err;
    EXPECT_TRUE(has(r.err, c.problem)) << r.err;
    EXPECT_FALSE(has(r.out, "listening on")) << r.out;
  }
  const std::vector<Case> client = {
      {{"--tls-ca", missing}, missing, "cannot read the CA"},
      {{"--tls-ca", certs_.ca, "--tls-cert", certs_.expiredCert, "--tls-key", certs_.expiredKey}, certs_.expiredCert,
       "expired on"},
      {{"--tls-cert", certs_.clientCert, "--tls-key", certs_.clientKey}, certs_.clientCert, "needs the server's CA"},
      {{"--token-file", missing}, missing, "cannot read the token file"},
  };
  for (const Case& c : client) {
    const test::ProcessResult r = ctl(*tls_, with({"info"}, c.args));
    EXPECT_EQ(r.exitCode, 1) << c.problem << ": " << r.err;
    EXPECT_TRUE(has(r.err, c.named + ": ")) << r.err;
    EXPECT_TRUE(has(r.err, c.problem)) << r.err;
  }
}

TEST_F(Tls, ANetworkAddressWithTlsStillNeedsTokens) {
  const test::ProcessResult r = test::run(
      {MHG_SERVER_BIN, "--listen", "0.0.0.0:0", "--tls-cert", certs_.serverCert, "--tls-key", certs_.serverKey}, 60);
  EXPECT_EQ(r.exitCode, 3);
  EXPECT_TRUE(has(r.err, "refusing to listen on 0.0.0.0:0 without tokens")) << r.err;
}

// ---- tokens and roles ----

namespace v1 = mhg::v1;
using grpc::StatusCode;

// The server's --add-token, as an operator would run it.
std::string addToken(const test::TempDir& dir, const std::string& name, const std::string& role) {
  const std::string out = dir.file(name + ".token");
  const test::ProcessResult r = test::run({MHG_SERVER_BIN, "--auth", dir.file("auth"), "--add-token", name, "--role",
                                           role, "--token-out", out});
  if (r.exitCode != 0) throw std::runtime_error("--add-token " + name + ": " + r.err);
  return out;
}

std::unique_ptr<v1::MotionService::Stub> stubWith(const std::string& address, const std::string& token) {
  net::ClientSecurity s;
  s.token = token;
  return v1::MotionService::NewStub(net::openChannel(address, s));
}

std::unique_ptr<grpc::ClientContext> call() {
  auto c = std::make_unique<grpc::ClientContext>();
  c->set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(10));
  return c;
}

// Every RPC of mhg.v1 once, by name, with what it answered.
std::vector<std::pair<std::string, StatusCode>> everyRpc(v1::MotionService::Stub& stub) {
  std::vector<std::pair<std::string, StatusCode>> out;
  const auto note = [&](const char* rpc, const grpc::Status& s) { out.emplace_back(rpc, s.error_code()); };
  v1::SceneInfo info;
  note("GetInfo", stub.GetInfo(call().get(), v1::InfoRequest(), &info));
  v1::Hierarchy h;
  note("GetHierarchy", stub.GetHierarchy(call().get(), v1::HierarchyRequest(), &h));
  {
    auto c = call();
    auto reader = stub.DownloadScene(c.get(), v1::DownloadRequest());
    v1::SceneChunk chunk;
    while (reader->Read(&chunk)) {
    }
    note("DownloadScene", reader->Finish());
  }
  {
    auto c = call();
    auto stream = stub.StreamMotion(c.get());
    v1::MotionRequest pull;
    pull.mutable_pull()->set_time(0.5);
    pull.mutable_pull()->set_request_id(1);
    v1::MotionFrame f;
    const bool answered = stream->Write(pull) && stream->Read(&f);
    stream->WritesDone();
    if (answered) c->TryCancel();
    const grpc::Status s = stream->Finish();
    note("StreamMotion", answered ? grpc::Status::OK : s);
  }
  v1::MotionFrame frame;
  note("GetFrame", stub.GetFrame(call().get(), v1::FrameRequest(), &frame));
  v1::ControlState state;
  note("GetState", stub.GetState(call().get(), v1::StateRequest(), &state));
  {
    auto c = call();
    auto reader = stub.WatchState(c.get(), v1::StateRequest());
    v1::ControlState first;
    const bool got = reader->Read(&first);
    if (got) c->TryCancel();
    const grpc::Status s = reader->Finish();
    note("WatchState", got ? grpc::Status::OK : s);
  }
  v1::CommandReply reply;
  v1::SelectRequest select;
  select.set_client("table");
  select.set_layer(1);
  select.set_node(1);
  note("Select", stub.Select(call().get(), select, &reply));
  v1::FreezeRequest freeze;
  freeze.set_node(1);
  freeze.set_mode(v1::FREEZE_MODE_REST);
  note("Freeze", stub.Freeze(call().get(), freeze, &reply));
  v1::OffsetRequest offset;
  offset.set_node(2);
  offset.mutable_trans()->set_x(0.01);
  note("Offset", stub.Offset(call().get(), offset, &reply));
  v1::ScaleRequest scale;
  scale.set_node(2);
  scale.set_rot(0.5);
  note("Scale", stub.Scale(call().get(), scale, &reply));
  v1::TimeWarpRequest warp;
  warp.set_node(3);
  warp.set_speed(0.5);
  note("TimeWarp", stub.TimeWarp(call().get(), warp, &reply));
  v1::ResetRequest resetOne;
  resetOne.set_node(3);
  note("Reset(node)", stub.Reset(call().get(), resetOne, &reply));
  v1::PlaybackRequest playback;
  playback.set_speed(1.0);
  note("Playback", stub.Playback(call().get(), playback, &reply));
  note("Reset(all)", stub.Reset(call().get(), v1::ResetRequest(), &reply));
  return out;
}

const std::vector<std::string> kViewerRpcs = {"GetInfo",  "GetHierarchy", "DownloadScene", "StreamMotion",
                                              "GetFrame", "GetState",     "WatchState"};

class Tokens : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir;
    for (const char* who : {"vera:viewer", "ed:editor", "ada:admin", "gone:editor"}) {
      const std::string s(who);
      const std::string name = s.substr(0, s.find(':'));
      tokens_[name] = net::readTokenFile(addToken(*dir_, name, s.substr(s.find(':') + 1)));
    }
    server_ = new test::ServerProcess(with(kSceneArgs, {"--auth", dir_->file("auth")}));
  }
  static void TearDownTestSuite() {
    delete server_;
    delete dir_;
  }
  static test::TempDir* dir_;
  static std::map<std::string, std::string> tokens_;
  static test::ServerProcess* server_;
};

test::TempDir* Tokens::dir_ = nullptr;
std::map<std::string, std::string> Tokens::tokens_;
test::ServerProcess* Tokens::server_ = nullptr;

TEST_F(Tokens, EachRoleMayDoWhatItsRoleAllowsAndNoMore) {
  v1::ControlState before;
  ASSERT_TRUE(stubWith(server_->address(), tokens_["ada"])->GetState(call().get(), v1::StateRequest(), &before).ok());
  struct Caller {
    std::string name, token;
  };
  const std::vector<Caller> callers = {{"no token", ""},         {"a wrong token", "not-a-token"},
                                       {"vera", tokens_["vera"]}, {"ed", tokens_["ed"]},
                                       {"ada", tokens_["ada"]}};
  for (const Caller& c : callers) {
    auto stub = stubWith(server_->address(), c.token);
    for (const auto& [rpc, code] : everyRpc(*stub)) {
      const bool viewing = std::find(kViewerRpcs.begin(), kViewerRpcs.end(), rpc) != kViewerRpcs.end();
      StatusCode expected = StatusCode::OK;
      if (c.name == "no token" || c.name == "a wrong token") expected = StatusCode::UNAUTHENTICATED;
      else if (c.name == "vera" && !viewing) expected = StatusCode::PERMISSION_DENIED;
      else if (c.name == "ed" && rpc == "Reset(all)") expected = StatusCode::PERMISSION_DENIED;
      EXPECT_EQ(code, expected) << c.name << " calling " << rpc;
    }
    // The refused callers changed nothing.
    if (c.name == "vera") {
      v1::ControlState after;
      ASSERT_TRUE(stubWith(server_->address(), tokens_["ada"])->GetState(call().get(), v1::StateRequest(), &after).ok());
      EXPECT_EQ(after.version(), before.version()) << "refused commands changed the state";
    }
  }
  // A refusal says what is missing.
  v1::CommandReply reply;
  v1::FreezeRequest freeze;
  freeze.set_node(1);
  grpc::Status s = stubWith(server_->address(), tokens_["vera"])->Freeze(call().get(), freeze, &reply);
  EXPECT_EQ(s.error_message(), "Freeze needs the editor role; 'vera' is a viewer");
  s = stubWith(server_->address(), "")->Freeze(call().get(), freeze, &reply);
  EXPECT_TRUE(has(s.error_message(), "needs a token")) << s.error_message();
}

TEST_F(Tokens, TheStateSaysWhoMadeEachEditAndMhgCtlShowsIt) {
  const std::string ed = dir_->file("ed.token");
  test::ProcessResult r = test::run({MHG_CTL_BIN, "--server", server_->address(), "--token-file", ed, "offset", "4",
                                     "--trans", "0.02,0,0"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  test::ChildOptions o;
  o.env = {"MHG_TOKEN=" + tokens_["ada"]};
  test::ChildProcess p({MHG_CTL_BIN, "--server", server_->address(), "speed", "1"}, o);
  r = p.wait(60);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  test::ChildProcess q({MHG_CTL_BIN, "--server", server_->address(), "state"}, o);
  r = q.wait(60);
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_TRUE(has(r.out, "node 4 (edited by ed)")) << r.out;
  EXPECT_TRUE(has(r.out, "set by ada")) << r.out;
  // Without a token mhg-ctl says how to give one.
  r = test::run({MHG_CTL_BIN, "--server", server_->address(), "state"});
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_TRUE(has(r.err, "UNAUTHENTICATED")) << r.err;
  EXPECT_TRUE(has(r.err, "--token-file")) << r.err;
}

TEST_F(Tokens, ARevokedTokenLosesItsStreamsOnSighup) {
  auto stub = stubWith(server_->address(), tokens_["gone"]);
  grpc::ClientContext c;
  auto reader = stub->WatchState(&c, v1::StateRequest());
  v1::ControlState first;
  ASSERT_TRUE(reader->Read(&first));
  // The operator takes the line out and tells the server.
  std::ifstream in(dir_->file("auth"));
  std::string line, kept;
  while (std::getline(in, line))
    if (line.rfind("gone ", 0) != 0) kept += line + "\n";
  in.close();
  std::ofstream(dir_->file("auth")) << kept;
  kill(server_->process().pid(), SIGHUP);
  v1::ControlState next;
  while (reader->Read(&next)) {
  }
  const grpc::Status s = reader->Finish();
  EXPECT_EQ(s.error_code(), StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(s.error_message(), "the token of 'gone' was revoked");
  v1::SceneInfo info;
  EXPECT_EQ(stub->GetInfo(call().get(), v1::InfoRequest(), &info).error_code(), StatusCode::UNAUTHENTICATED);
  // The others go on.
  EXPECT_TRUE(stubWith(server_->address(), tokens_["vera"])->GetInfo(call().get(), v1::InfoRequest(), &info).ok());
}

TEST_F(Tokens, AddTokenRefusesWhatTheFileCannotHold) {
  test::ProcessResult r = test::run({MHG_SERVER_BIN, "--auth", dir_->file("auth"), "--add-token", "vera",
                                     "--token-out", dir_->file("vera2.token")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "'vera' has a token already")) << r.err;
  r = test::run({MHG_SERVER_BIN, "--auth", dir_->file("auth"), "--add-token", "no spaces", "--token-out",
                 dir_->file("x.token")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "bad name")) << r.err;
  r = test::run({MHG_SERVER_BIN, "--add-token", "x", "--token-out", dir_->file("x.token")});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, "needs --auth")) << r.err;
  // A damaged auth file stops the server before it listens, naming the line.
  std::ofstream(dir_->file("bad-auth")) << "# ok\nvera viewer 1234\n";
  r = test::run({MHG_SERVER_BIN, "--auth", dir_->file("bad-auth"), "--listen", "127.0.0.1:0"});
  EXPECT_EQ(r.exitCode, 2);
  EXPECT_TRUE(has(r.err, dir_->file("bad-auth") + ":2: the hash of 'vera' is not 64 hex digits")) << r.err;
}

TEST(NetworkServer, TlsAndTokensTogetherMayListenOnANetworkAddress) {
  test::TempDir dir;
  const test::Certificates certs = test::makeCertificates(dir);
  addToken(dir, "ada", "admin");
  test::ServerProcess s(with(kSceneArgs, {"--tls-cert", certs.serverCert, "--tls-key", certs.serverKey, "--auth",
                                          dir.file("auth")}),
                        240.0, "0.0.0.0:0");
  const std::string port = s.address().substr(s.address().rfind(':') + 1);
  test::ProcessResult r = test::run({MHG_CTL_BIN, "--server", "127.0.0.1:" + port, "--tls-ca", certs.ca,
                                     "--token-file", dir.file("ada.token"), "info"});
  EXPECT_EQ(r.exitCode, 0) << r.err;
  r = s.stop();
  EXPECT_EQ(r.exitCode, 0);
  EXPECT_FALSE(has(r.err, "--insecure")) << r.err;
  EXPECT_TRUE(has(r.err, "with TLS")) << r.err;
}

}  // namespace

// ---- limits ----

namespace {

// A stub on a connection of its own (gRPC shares one between channels of equal arguments).
std::unique_ptr<v1::MotionService::Stub> ownConnection(const std::string& address, int id) {
  grpc::ChannelArguments args;
  args.SetInt("mhg.test.connection", id);
  return v1::MotionService::NewStub(net::openChannel(address, {}, args));
}

struct Watch {
  Watch(v1::MotionService::Stub& stub) : reader(stub.WatchState(&context, v1::StateRequest())) {
    open = reader->Read(&first);
  }
  ~Watch() {
    context.TryCancel();
    if (!finished) reader->Finish();
  }
  grpc::Status refusal() {
    finished = true;
    return reader->Finish();
  }
  grpc::ClientContext context;
  std::unique_ptr<grpc::ClientReader<v1::ControlState>> reader;
  v1::ControlState first;
  bool open = false, finished = false;
};

TEST(Limits, EachLimitIsTrippedSaidAndLeavesOthersAlone) {
  test::ServerProcess server(with(kSceneArgs, {"--max-streams-per-client", "2", "--max-clients", "3", "--command-rate",
                                               "20", "--command-burst", "20", "--max-request-bytes", "1024"}));
  const std::string address = server.address();
  // Streams per client: a third on one connection is refused.
  auto one = ownConnection(address, 1);
  {
    Watch a(*one), b(*one);
    ASSERT_TRUE(a.open && b.open);
    grpc::ClientContext c;
    auto reader = one->WatchState(&c, v1::StateRequest());
    v1::ControlState s;
    EXPECT_FALSE(reader->Read(&s));
    const grpc::Status refused = reader->Finish();
    EXPECT_EQ(refused.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_TRUE(has(refused.error_message(), "--max-streams-per-client")) << refused.error_message();

    // Clients in all: the fourth connection holding a stream is one too many.
    auto two = ownConnection(address, 2), three = ownConnection(address, 3), four = ownConnection(address, 4);
    Watch w2(*two), w3(*three);
    EXPECT_TRUE(w2.open && w3.open);
    Watch w4(*four);
    EXPECT_FALSE(w4.open);
    const grpc::Status full = w4.refusal();
    EXPECT_EQ(full.error_code(), StatusCode::RESOURCE_EXHAUSTED);
    EXPECT_TRUE(has(full.error_message(), "--max-clients")) << full.error_message();
  }
  // When they close, room comes back.
  auto five = ownConnection(address, 5);
  bool reopened = false;
  for (int i = 0; i < 50 && !reopened; ++i) {
    Watch again(*five);
    reopened = again.open;
    if (!reopened) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  EXPECT_TRUE(reopened);

  // A command flood: the flooder is held to its rate, another client is not affected.
  auto flooder = ownConnection(address, 6), calm = ownConnection(address, 7);
  int accepted = 0, limited = 0;
  std::string message;
  for (int i = 0; i < 60; ++i) {
    v1::OffsetRequest r;
    r.set_node(1);
    r.mutable_trans()->set_x(0.001 * i);
    v1::CommandReply reply;
    const grpc::Status s = flooder->Offset(call().get(), r, &reply);
    if (s.ok()) ++accepted;
    if (s.error_code() == StatusCode::RESOURCE_EXHAUSTED) ++limited, message = s.error_message();
  }
  EXPECT_GE(accepted, 20);
  EXPECT_LE(accepted, 40) << "a burst of 20, then 20 a second";
  EXPECT_GT(limited, 0);
  EXPECT_TRUE(has(message, "--command-rate")) << message;
  v1::FreezeRequest freeze;
  freeze.set_node(2);
  freeze.set_mode(v1::FREEZE_MODE_REST);
  v1::CommandReply reply;
  const grpc::Status calmFreeze = calm->Freeze(call().get(), freeze, &reply);
  EXPECT_TRUE(calmFreeze.ok()) << calmFreeze.error_message();

  // A request larger than --max-request-bytes.
  v1::SelectRequest big;
  big.set_client(std::string(4000, 'x'));
  big.set_layer(1);
  big.set_node(1);
  const grpc::Status s = calm->Select(call().get(), big, &reply);
  EXPECT_EQ(s.error_code(), StatusCode::RESOURCE_EXHAUSTED) << s.error_message();
  // Bad limits are refused by the flag's name.
  const test::ProcessResult r = test::run({MHG_SERVER_BIN, "--max-clients", "0"});
  EXPECT_NE(r.exitCode, 0);
  EXPECT_TRUE(has(r.err, "--max-clients")) << r.err;
}

}  // namespace
