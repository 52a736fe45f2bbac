#include "client_limits.h"

#include <algorithm>

namespace mhg::server {
namespace {

grpc::Status exhausted(const std::string& message) {
  return grpc::Status(grpc::StatusCode::RESOURCE_EXHAUSTED, message);
}

// Buckets kept before full (idle) ones are swept: clients without tokens are connections,
// and every mhg-ctl run is a new one.
constexpr size_t kSweepAbove = 4096;

}  // namespace

void Limits::setOptions(const LimitOptions& options) {
  std::lock_guard<std::mutex> lock(mu_);
  options_ = options;
}

grpc::Status Limits::openStream(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = streams_.find(client);
  if (it == streams_.end()) {
    if (static_cast<int>(streams_.size()) >= options_.maxClients)
      return exhausted("the server holds its most clients (" + std::to_string(options_.maxClients) +
                       ", --max-clients); try again later");
    streams_.emplace(client, 1);
    return grpc::Status::OK;
  }
  if (it->second >= options_.streamsPerClient)
    return exhausted("'" + client + "' holds " + std::to_string(it->second) + " streams already, the most one client may (" +
                     "--max-streams-per-client)");
  ++it->second;
  return grpc::Status::OK;
}

void Limits::closeStream(const std::string& client) {
  std::lock_guard<std::mutex> lock(mu_);
  const auto it = streams_.find(client);
  if (it != streams_.end() && --it->second <= 0) streams_.erase(it);
}

grpc::Status Limits::command(const std::string& client, double now) {
  std::lock_guard<std::mutex> lock(mu_);
  if (buckets_.size() > kSweepAbove)
    for (auto it = buckets_.begin(); it != buckets_.end();)
      it = it->second.tokens + (now - it->second.last) * options_.commandRate >= options_.commandBurst
               ? buckets_.erase(it)
               : std::next(it);
  auto [it, fresh] = buckets_.try_emplace(client, Bucket{options_.commandBurst, now});
  Bucket& b = it->second;
  b.tokens = std::min(options_.commandBurst, b.tokens + std::max(0.0, now - b.last) * options_.commandRate);
  b.last = now;
  if (b.tokens < 1.0) {
    char rate[32];
    std::snprintf(rate, sizeof rate, "%g", options_.commandRate);
    return exhausted("'" + client + "' sends commands faster than " + rate + " a second (--command-rate); slow down");
  }
  b.tokens -= 1.0;
  return grpc::Status::OK;
}

}  // namespace mhg::server
