#include "gatekeeper.h"

#include <vector>

namespace mhg::server {
namespace {

constexpr const char* kHowToSend = "send 'authorization: Bearer TOKEN' (mhg-ctl --token-file FILE, or $MHG_TOKEN)";

// The token of "authorization: Bearer TOKEN", or empty.
std::string bearer(const grpc::ServerContextBase& context) {
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  if (it == metadata.end()) return {};
  const std::string value(it->second.data(), it->second.size());
  static const std::string prefix = "Bearer ";
  return value.compare(0, prefix.size(), prefix) == 0 ? value.substr(prefix.size()) : std::string();
}

}  // namespace

int Gatekeeper::setTable(std::optional<auth::AuthTable> table) {
  std::lock_guard<std::recursive_mutex> lock(mu_);
  table_ = std::move(table);
  std::vector<std::pair<Revocable*, grpc::Status>> ending;
  for (const auto& [stream, w] : streams_) {
    if (!table_) continue;
    const auth::Principal* p = table_->find(w.token);
    if (!p)
      ending.emplace_back(stream, grpc::Status(grpc::StatusCode::UNAUTHENTICATED,
                                               "the token of '" + w.name + "' was revoked"));
    else if (p->role < w.need)
      ending.emplace_back(stream, grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                                               "'" + p->name + "' is now " + auth::roleName(p->role)));
  }
  // Each one still registered (an earlier one's OnDone cannot remove another).
  for (const auto& [stream, status] : ending)
    if (streams_.count(stream)) stream->revoke(status);
  return static_cast<int>(ending.size());
}

bool Gatekeeper::enabled() const {
  std::lock_guard<std::recursive_mutex> lock(mu_);
  return table_.has_value();
}

Gatekeeper::Admission Gatekeeper::admit(const grpc::ServerContextBase& context, auth::Role need, const char* rpc) const {
  Admission a;
  std::lock_guard<std::recursive_mutex> lock(mu_);
  if (!table_) {
    a.who = {context.peer(), auth::Role::Admin};
    return a;
  }
  a.token = bearer(context);
  if (a.token.empty()) {
    a.status = grpc::Status(grpc::StatusCode::UNAUTHENTICATED, std::string(rpc) + " needs a token: " + kHowToSend);
    return a;
  }
  const auth::Principal* p = table_->find(a.token);
  if (!p) {
    a.status = grpc::Status(grpc::StatusCode::UNAUTHENTICATED, std::string("unknown token for ") + rpc);
    return a;
  }
  a.who = *p;
  if (p->role < need)
    a.status = grpc::Status(grpc::StatusCode::PERMISSION_DENIED,
                            std::string(rpc) + " needs the " + auth::roleName(need) + " role; '" + p->name + "' is " +
                                (p->role == auth::Role::Viewer ? "a " : "an ") + auth::roleName(p->role));
  return a;
}

void Gatekeeper::watch(Revocable* stream, const Admission& admitted, auth::Role need) {
  std::lock_guard<std::recursive_mutex> lock(mu_);
  streams_[stream] = {admitted.token, admitted.who.name, need};
}

void Gatekeeper::unwatch(Revocable* stream) {
  std::lock_guard<std::recursive_mutex> lock(mu_);
  streams_.erase(stream);
}

}  // namespace mhg::server
