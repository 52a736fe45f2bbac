// Channels and what their failures mean.
#include <grpcpp/support/client_interceptor.h>

#include "mhg/net/rpc.h"

namespace mhg::net {
namespace {

// Adds the bearer token to every call's metadata. Call credentials would do the same but gRPC
// sends them over TLS only, and a token on a loopback server without TLS is a real set-up.
class TokenInterceptor : public grpc::experimental::Interceptor {
 public:
  explicit TokenInterceptor(const std::string* header) : header_(header) {}
  void Intercept(grpc::experimental::InterceptorBatchMethods* methods) override {
    if (methods->QueryInterceptionHookPoint(grpc::experimental::InterceptionHookPoints::PRE_SEND_INITIAL_METADATA))
      methods->GetSendInitialMetadata()->emplace("authorization", *header_);
    methods->Proceed();
  }

 private:
  const std::string* header_;
};

class TokenInterceptorFactory : public grpc::experimental::ClientInterceptorFactoryInterface {
 public:
  explicit TokenInterceptorFactory(const std::string& token) : header_("Bearer " + token) {}
  grpc::experimental::Interceptor* CreateClientInterceptor(grpc::experimental::ClientRpcInfo*) override {
    return new TokenInterceptor(&header_);
  }

 private:
  std::string header_;  // lives as long as the channel, which owns the factory
};

bool contains(const std::string& s, const char* part) { return s.find(part) != std::string::npos; }

// gRPC's connection errors carry the whole resolver story; the last clause says what happened.
std::string lastClause(const std::string& m) {
  const size_t cut = m.rfind(": ");
  return cut == std::string::npos ? m : m.substr(cut + 2);
}

}  // namespace

std::shared_ptr<grpc::Channel> openChannel(const std::string& address, const ClientSecurity& security,
                                           grpc::ChannelArguments args) {
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (security.usesTls()) {
    grpc::SslCredentialsOptions o;
    o.pem_root_certs = security.tls.caPem;
    o.pem_private_key = security.tls.identity.keyPem;
    o.pem_cert_chain = security.tls.identity.certPem;
    credentials = grpc::SslCredentials(o);
    if (!security.serverName.empty()) args.SetSslTargetNameOverride(security.serverName);
  } else {
    credentials = grpc::InsecureChannelCredentials();
  }
  if (security.token.empty()) return grpc::CreateCustomChannel(address, credentials, args);
  std::vector<std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>> interceptors;
  interceptors.push_back(std::make_unique<TokenInterceptorFactory>(security.token));
  return grpc::experimental::CreateCustomChannelWithInterceptors(address, credentials, args, std::move(interceptors));
}

std::string describeFailure(const grpc::Status& status, const ClientSecurity& security) {
  const std::string& m = status.error_message();
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    if (contains(m, "CERTIFICATE_VERIFY_FAILED") || contains(m, "certificate verify failed"))
      return "the server's TLS certificate was not signed by the CA of --tls-ca, or is expired";
    if (contains(m, "Peer name") || contains(m, "hostname") || contains(m, "subject alt"))
      return "the server's TLS certificate is not for this host name (see --tls-server-name)";
    const bool closed = contains(m, "Socket closed") || contains(m, "Connection reset") || contains(m, "GOAWAY");
    if (security.usesTls() && (contains(m, "WRONG_VERSION_NUMBER") || contains(m, "andshake")))
      return "the TLS handshake failed: a server without TLS (leave out --tls-ca)";
    if (security.usesTls() && closed)
      return "the server closed the connection in the TLS handshake: it wants a client certificate its CA signed "
             "(--tls-cert, --tls-key)";
    if (!security.usesTls() && closed)
      return "the server closed the connection (" + lastClause(m) + "; if it serves TLS, give --tls-ca)";
    return lastClause(m);
  }
  return m;
}

bool waitConnected(const std::shared_ptr<grpc::Channel>& channel, double seconds, const ClientSecurity& security,
                   std::string* why) {
  const auto until = [](double s) {
    return std::chrono::system_clock::now() + std::chrono::microseconds(static_cast<int64_t>(s * 1e6));
  };
  if (channel->WaitForConnected(until(seconds))) return true;
  grpc::ClientContext probe;
  probe.set_deadline(until(0.5));
  v1::SceneInfo info;
  const grpc::Status s = v1::MotionService::NewStub(channel)->GetInfo(&probe, v1::InfoRequest(), &info);
  *why = s.ok() ? "it did not answer in time" : describeFailure(s, security);
  return s.ok();
}

const char* statusCodeName(grpc::StatusCode code) {
  switch (code) {
    case grpc::StatusCode::OK: return "OK";
    case grpc::StatusCode::CANCELLED: return "CANCELLED";
    case grpc::StatusCode::UNKNOWN: return "UNKNOWN";
    case grpc::StatusCode::INVALID_ARGUMENT: return "INVALID_ARGUMENT";
    case grpc::StatusCode::DEADLINE_EXCEEDED: return "DEADLINE_EXCEEDED";
    case grpc::StatusCode::NOT_FOUND: return "NOT_FOUND";
    case grpc::StatusCode::ALREADY_EXISTS: return "ALREADY_EXISTS";
    case grpc::StatusCode::PERMISSION_DENIED: return "PERMISSION_DENIED";
    case grpc::StatusCode::RESOURCE_EXHAUSTED: return "RESOURCE_EXHAUSTED";
    case grpc::StatusCode::FAILED_PRECONDITION: return "FAILED_PRECONDITION";
    case grpc::StatusCode::ABORTED: return "ABORTED";
    case grpc::StatusCode::OUT_OF_RANGE: return "OUT_OF_RANGE";
    case grpc::StatusCode::UNIMPLEMENTED: return "UNIMPLEMENTED";
    case grpc::StatusCode::INTERNAL: return "INTERNAL";
    case grpc::StatusCode::UNAVAILABLE: return "UNAVAILABLE";
    case grpc::StatusCode::DATA_LOSS: return "DATA_LOSS";
    case grpc::StatusCode::UNAUTHENTICATED: return "UNAUTHENTICATED";
    default: return "ERROR";
  }
}

}  // namespace mhg::net
