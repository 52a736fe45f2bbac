#include "mhg/server/motion_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/grpcpp.h>
#include <grpcpp/health_check_service_interface.h>

#include <chrono>

#include "mhg/wire/convert.h"
#include "motion_service.h"

namespace mhg::server {

struct MotionServer::Impl {
  Impl(networks::Model m, Logger l)
      : model(std::move(m)),
        log(std::move(l)),
        engine(std::make_shared<MotionEngine>(std::make_shared<const MotionTree>(model.bundle.tree), model.networks)),
        controller(engine, model.bundle.duration, model.bundle.extent()),
        scheduler(controller, wire::anchorsOf(model.bundle.tree),
                  wire::delta::gridFor(model.bundle.boundsMin, model.bundle.boundsMax)),
        context{model, controller, scheduler, states, gate, limits, log},
        service(context) {
    listener = controller.addListener([this](const std::shared_ptr<const ControlState>& s) {
      states.publish(s);
      scheduler.kick();  // push on change: every subscriber sees the edit one evaluation later
    });
  }

  // Declared in dependency order: the gRPC server goes first on destruction, while the
  // scheduler and broadcaster its streams unregister from still exist.
  networks::Model model;
  Logger log;
  std::shared_ptr<MotionEngine> engine;
  MotionController controller;
  FrameScheduler scheduler;
  StateBroadcaster states;
  Gatekeeper gate;
  Limits limits;
  ServiceContext context;
  MotionService service;
  int listener = -1;
  int port = 0;
  bool tls = false;
  bool stopped = false;
  std::unique_ptr<grpc::Server> server;
};

MotionServer::MotionServer(networks::Model model, Logger log)
    : impl_(std::make_unique<Impl>(std::move(model), std::move(log))) {}

MotionServer::~MotionServer() { shutdown(); }

bool MotionServer::checkListenAddress(const std::string& listen, std::string* error) {
  const size_t colon = listen.rfind(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == listen.size()) {
    *error = "listen address '" + listen + "' is not HOST:PORT";
    return false;
  }
  const std::string portText = listen.substr(colon + 1);
  if (portText.find_first_not_of("0123456789") != std::string::npos || portText.size() > 5 ||
      std::stoi(portText) > 65535) {
    *error = "listen address '" + listen + "' has an invalid port";
    return false;
  }
  return true;
}

bool MotionServer::isLoopback(const std::string& listen) {
  std::string host = listen.substr(0, listen.rfind(':'));
  if (host.size() >= 2 && host.front() == '[' && host.back() == ']') host = host.substr(1, host.size() - 2);
  return host == "localhost" || host == "::1" || host.rfind("127.", 0) == 0;
}

namespace {

// The largest message the server sends: a scene block is at most 3 MB.
constexpr int kMaxSendBytes = 16 << 20;

std::shared_ptr<grpc::ServerCredentials> credentials(const tls::ServerFiles& tls) {
  if (tls.identity.empty()) return grpc::InsecureServerCredentials();
  grpc::SslServerCredentialsOptions o(tls.clientCaPem.empty()
                                          ? GRPC_SSL_DONT_REQUEST_CLIENT_CERTIFICATE
                                          : GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY);
  o.pem_root_certs = tls.clientCaPem;
  o.pem_key_cert_pairs.push_back({tls.identity.keyPem, tls.identity.certPem});
  return grpc::SslServerCredentials(o);
}

}  // namespace

bool MotionServer::usesTls() const { return impl_->tls; }

bool MotionServer::start(const ServeOptions& options, std::string* error) {
  const std::string& listen = options.listen;
  if (!checkListenAddress(listen, error)) return false;
  impl_->tls = !options.tls.identity.empty();
  impl_->gate.setTable(options.auth);
  impl_->limits.setOptions(options.limits);
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();
  grpc::ServerBuilder builder;
  // gRPC enables SO_REUSEPORT by default, which would let a second server share a busy port.
  builder.AddChannelArgument(GRPC_ARG_ALLOW_REUSEPORT, 0);
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // A peer that stops answering pings (a headset switched off mid-stream) is dropped.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, static_cast<int>(options.keepaliveSeconds * 1000));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, static_cast<int>(options.keepaliveTimeoutSeconds * 1000));
  builder.SetMaxReceiveMessageSize(options.maxRequestBytes);
  builder.SetMaxSendMessageSize(kMaxSendBytes);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS, 5000);
  builder.AddListeningPort(listen, credentials(options.tls), &impl_->port);
  builder.RegisterService(&impl_->service);
  impl_->server = builder.BuildAndStart();
  if (!impl_->server || impl_->port == 0) {
    impl_->server.reset();
    *error = "cannot listen on " + listen + " (address in use or not available)";
    return false;
  }
  impl_->server->GetHealthCheckService()->SetServingStatus(true);
  return true;
}

int MotionServer::port() const { return impl_->port; }

int MotionServer::reloadAuth(auth::AuthTable table) { return impl_->gate.setTable(std::move(table)); }

void MotionServer::shutdown() {
  if (impl_->stopped) return;
  impl_->stopped = true;
  // Probes see it first: a load balancer stops sending clients while the streams end.
  if (impl_->server) impl_->server->GetHealthCheckService()->SetServingStatus(false);
  impl_->controller.removeListener(impl_->listener);
  impl_->scheduler.stop();
  if (impl_->server) {
    impl_->server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    impl_->server->Wait();
  }
}

MotionController& MotionServer::controller() { return impl_->controller; }
const networks::Model& MotionServer::model() const { return impl_->model; }

}  // namespace mhg::server
