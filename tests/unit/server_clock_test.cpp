// The client's estimate of the server's clock: the tightest round trip wins, stamps never
// map past their arrival, and without round trips a stamp means its arrival.
#include <gtest/gtest.h>

#include "mhg/net/server_clock.h"

namespace mhg::net {
namespace {

// A server whose wall clock is 1000 s ahead of the client's steady clock, stamping each
// answer `wait` seconds after the request left.
int64_t stamp(double sent, double wait) { return static_cast<int64_t>((1000.0 + sent + wait) * 1e6); }

TEST(ServerClock, WithoutRoundTripsAStampIsItsArrival) {
  ServerClock c;
  EXPECT_LT(c.uncertainty(), 0.0);
  EXPECT_DOUBLE_EQ(c.toSteady(stamp(5.0, 0.0), 7.0), 7.0);
}

TEST(ServerClock, TheTightestRoundTripSetsTheOffset) {
  ServerClock c;
  // A slow trip answered late on its way back (the offset it suggests is 4 ms off), then a
  // quick symmetric one.
  c.addRoundTrip(10.0, 10.010, stamp(10.0, 0.001));
  EXPECT_NEAR(c.uncertainty(), 0.005, 1e-9);
  c.addRoundTrip(11.0, 11.0004, stamp(11.0, 0.0002));
  EXPECT_NEAR(c.uncertainty(), 0.0002, 1e-9);
  // A state the server stamped at client second 12.0 that arrived 3 ms later.
  EXPECT_NEAR(c.toSteady(stamp(12.0, 0.0), 12.003), 12.0, 2e-6);
  // A wider trip later does not displace it.
  c.addRoundTrip(13.0, 13.002, stamp(13.0, 0.0015));
  EXPECT_NEAR(c.toSteady(stamp(14.0, 0.0), 14.003), 14.0, 2e-6);
}

TEST(ServerClock, AStampNeverMapsAfterItsArrival) {
  ServerClock c;
  c.addRoundTrip(1.0, 1.001, stamp(1.0, 0.0005));
  // The server's clock jumped ahead since: the mapping would put the stamp in the future.
  EXPECT_DOUBLE_EQ(c.toSteady(stamp(2.0, 0.5), 2.001), 2.001);
}

TEST(ServerClock, OldRoundTripsLeaveTheWindowAndNonsenseIsIgnored) {
  ServerClock c;
  c.addRoundTrip(1.0, 1.0001, stamp(1.0, 0.00005));
  c.addRoundTrip(2.0, 1.0, stamp(2.0, 0.0));  // answered before it was sent
  EXPECT_NEAR(c.uncertainty(), 0.00005, 1e-9);
  for (size_t i = 0; i < ServerClock::kWindow; ++i) c.addRoundTrip(3.0 + i, 3.002 + i, stamp(3.0 + i, 0.001));
  EXPECT_NEAR(c.uncertainty(), 0.001, 1e-9);
  c.reset();
  EXPECT_LT(c.uncertainty(), 0.0);
}

}  // namespace
}  // namespace mhg::net
