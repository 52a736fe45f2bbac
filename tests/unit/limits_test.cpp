// Per-client limits, white-box: slots are given back, a bucket refills at its rate, and one
// client's flood leaves another's bucket alone.
#include <gtest/gtest.h>

#include "client_limits.h"

namespace mhg::server {
namespace {

TEST(Limits, StreamSlotsPerClientAndInAll) {
  Limits l({.streamsPerClient = 2, .maxClients = 2, .commandRate = 1, .commandBurst = 1});
  EXPECT_TRUE(l.openStream("a").ok());
  EXPECT_TRUE(l.openStream("a").ok());
  EXPECT_EQ(l.openStream("a").error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_TRUE(l.openStream("b").ok());
  EXPECT_EQ(l.openStream("c").error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  l.closeStream("b");
  EXPECT_TRUE(l.openStream("c").ok()) << "b's slot came back";
  l.closeStream("a");
  EXPECT_TRUE(l.openStream("a").ok());
}

TEST(Limits, CommandsRefillAtTheirRate) {
  Limits l({.streamsPerClient = 1, .maxClients = 1, .commandRate = 10, .commandBurst = 5});
  int ok = 0;
  for (int i = 0; i < 20; ++i) ok += l.command("flood", 100.0).ok();
  EXPECT_EQ(ok, 5) << "the burst, all at one instant";
  EXPECT_TRUE(l.command("calm", 100.0).ok()) << "another client has its own bucket";
  EXPECT_FALSE(l.command("flood", 100.05).ok()) << "half a token after 50 ms";
  EXPECT_TRUE(l.command("flood", 100.2).ok()) << "two tokens after 200 ms";
  EXPECT_TRUE(l.command("flood", 100.2).ok());
  EXPECT_FALSE(l.command("flood", 100.2).ok());
  const grpc::Status s = l.command("flood", 100.2);
  EXPECT_NE(s.error_message().find("faster than 10 a second (--command-rate)"), std::string::npos) << s.error_message();
  // Many clients that came and went are swept without losing a busy one's debt.
  for (int i = 0; i < 5000; ++i) l.command("one-off-" + std::to_string(i), 200.0 + i);
  EXPECT_TRUE(l.command("flood", 6000.0).ok());
}

}  // namespace
}  // namespace mhg::server
