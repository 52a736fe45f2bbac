#pragma once
// Admits each call by its bearer token and the role its RPC needs, and ends the streams of a
// token that a reload of the auth file revokes (or demotes below what the stream needs).
// Without an auth table every caller is admitted as an admin named by its address: the
// loopback default, where whoever can reach the port is on this machine.
//
// Concurrency: one recursive mutex guards the table and the watched streams. A revocation
// ends streams with the lock held, and ending one may run its OnDone inline, which unwatches
// it (the same thread, hence recursive); a stream unwatched from another thread waits, so
// none is deleted while the revocation still holds it.
#include <grpcpp/grpcpp.h>

#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "mhg/auth/auth_file.h"

namespace mhg::server {

class Gatekeeper {
 public:
  // A stream a revocation can end; revoke() finishes it with `status` (any thread).
  class Revocable {
   public:
    virtual ~Revocable() = default;
    virtual void revoke(const grpc::Status& status) = 0;
  };

  // At start, and on every reload: the streams whose token is gone, or whose holder's role no
  // longer covers what the stream needs, are ended with UNAUTHENTICATED / PERMISSION_DENIED.
  // Returns how many.
  int setTable(std::optional<auth::AuthTable> table);
  bool enabled() const;

  // The caller of `rpc`, admitted when its token's role covers `need`; otherwise
  // UNAUTHENTICATED (no token, an unknown one) or PERMISSION_DENIED, naming what is missing.
  struct Admission {
    grpc::Status status;
    auth::Principal who;
    std::string token;  // as sent, to re-check on a reload (never logged)
  };
  Admission admit(const grpc::ServerContextBase& context, auth::Role need, const char* rpc) const;

  void watch(Revocable* stream, const Admission& admitted, auth::Role need);
  void unwatch(Revocable* stream);

 private:
  struct Watched {
    std::string token, name;
    auth::Role need;
  };
  mutable std::recursive_mutex mu_;
  std::optional<auth::AuthTable> table_;
  std::unordered_map<Revocable*, Watched> streams_;
};

}  // namespace mhg::server
