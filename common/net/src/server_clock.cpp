#include "mhg/net/server_clock.h"

#include <algorithm>

namespace mhg::net {

void ServerClock::addRoundTrip(double sent, double received, int64_t serverMicros) {
  if (!(received >= sent)) return;
  // The stamp was taken somewhere in [sent, received]; its middle is off by at most half.
  trips_.push_back({static_cast<double>(serverMicros) * 1e-6 - 0.5 * (sent + received), 0.5 * (received - sent)});
  if (trips_.size() > kWindow) trips_.pop_front();
}

const ServerClock::Trip* ServerClock::best() const {
  if (trips_.empty()) return nullptr;
  return &*std::min_element(trips_.begin(), trips_.end(), [](const Trip& a, const Trip& b) { return a.half < b.half; });
}

double ServerClock::toSteady(int64_t serverMicros, double arrival) const {
  const Trip* b = best();
  if (!b) return arrival;
  return std::min(arrival, static_cast<double>(serverMicros) * 1e-6 - b->offset);
}

double ServerClock::uncertainty() const {
  const Trip* b = best();
  return b ? b->half : -1.0;
}

}  // namespace mhg::net
