#pragma once
// The server's wall clock as this client's steady clock sees it, so that a state stamped by
// the server is anchored at the instant the server read it, not when it arrived (which a busy
// host delays by milliseconds). Each round trip (a pull: sent, answered, the answer's server
// stamp) gives the offset to within half its duration; the tightest of the recent ones wins
// (Cristian's method with a minimum filter). Without any, stamps map to their arrival.
// Not thread-safe: the session guards it with its mutex.
#include <cstddef>
#include <cstdint>
#include <deque>

namespace mhg::net {

class ServerClock {
 public:
  // Round trips kept; the oldest goes first, so a drifting clock is followed.
  static constexpr size_t kWindow = 64;

  // A request sent at steady second `sent`, answered at `received`, stamped `serverMicros`
  // (server wall clock) by the server in between.
  void addRoundTrip(double sent, double received, int64_t serverMicros);
  // Steady second at which the server's clock read `serverMicros`, for a message that arrived
  // at steady second `arrival`: never after its arrival (it was stamped before it was sent).
  double toSteady(int64_t serverMicros, double arrival) const;
  // Half the tightest recent round trip (seconds), how well the offset is known; negative
  // before the first.
  double uncertainty() const;
  void reset() { trips_.clear(); }

 private:
  struct Trip {
    double offset;  // server seconds minus steady seconds
    double half;    // half the round trip
  };
  const Trip* best() const;
  std::deque<Trip> trips_;
};

}  // namespace mhg::net
