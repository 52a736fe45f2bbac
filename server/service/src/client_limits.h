#pragma once
// What one client may hold and send: streams at once, how many clients hold streams in all,
// and commands per second (a token bucket each, so a burst is allowed and a flood is not).
// A client is a token's holder with --auth, else a connection (its peer address). Past a
// limit the call gets RESOURCE_EXHAUSTED saying which limit, and others are not affected.
// Thread-safe (one mutex; nothing is called with it held).
#include <grpcpp/grpcpp.h>

#include <map>
#include <mutex>
#include <string>

#include "mhg/server/motion_server.h"

namespace mhg::server {

class Limits {
 public:
  explicit Limits(LimitOptions options = {}) : options_(options) {}
  void setOptions(const LimitOptions& options);

  // A stream `client` opens: OK (pair it with closeStream) or RESOURCE_EXHAUSTED.
  grpc::Status openStream(const std::string& client);
  void closeStream(const std::string& client);
  // A command from `client` at steady second `now`: OK or RESOURCE_EXHAUSTED.
  grpc::Status command(const std::string& client, double now);

 private:
  struct Bucket {
    double tokens;
    double last;
  };
  mutable std::mutex mu_;
  LimitOptions options_;
  std::map<std::string, int> streams_;  // clients with open streams
  std::map<std::string, Bucket> buckets_;
};

}  // namespace mhg::server
