// Latest-wins writing, on a fake reactor that records its writes: a newer message replaces the
// waiting one, an answer is kept, and each message learns which message is written just
// before it (what a delta frame is against).
#include "latest_writer.h"

#include <gtest/gtest.h>

#include <vector>

namespace {

struct FakeReactor {
  virtual ~FakeReactor() = default;
  void StartWrite(const int* m) { started.push_back(*m); }
  void Finish(const grpc::Status&) { finished = true; }
  virtual void OnWriteDone(bool) {}
  virtual void OnCancel() {}
  std::vector<int> started;
  bool finished = false;
};

struct Writer : mhg::server::LatestWriter<FakeReactor, int> {
  void writeDone() { OnWriteDone(true); }
  // Offers message `tag` and returns the tag it was told is written before it (-1: not filled).
  int offerRound(int tag, bool sticky = false) {
    int before = -1;
    offerTagged(
        [&](int* m, const Preceding& p) {
          *m = tag;
          before = static_cast<int>(p.last);
          beforeThat = static_cast<int>(p.beforeLast);
        },
        static_cast<uint64_t>(tag), sticky);
    return before;
  }
  int beforeThat = -1;  // of the last message filled
};

}  // namespace

TEST(LatestWriter, EachMessageLearnsTheOneWrittenBeforeIt) {
  Writer w;
  EXPECT_EQ(w.offerRound(1), 0) << "the first message has none before it";
  EXPECT_EQ(w.beforeThat, 0);
  EXPECT_EQ(w.offerRound(2), 1) << "waiting behind 1";
  EXPECT_EQ(w.offerRound(3), 1) << "2 was replaced, never written: 3 follows 1";
  EXPECT_EQ(w.beforeThat, 0);
  EXPECT_EQ(w.dropped(), 1u);
  w.writeDone();  // 1 written, 3 starts
  EXPECT_EQ(w.offerRound(4), 3);
  EXPECT_EQ(w.beforeThat, 1) << "2 never went out between them";
  w.writeDone();  // 3 written, 4 starts
  w.writeDone();  // idle
  EXPECT_EQ(w.offerRound(5), 4) << "after the last written one";
  EXPECT_EQ(w.beforeThat, 3);
  // An answer (untagged, sticky) waits; a round offered after it is not taken, and the round
  // after the answer follows the answer, which is no round (0).
  int before = -1;
  w.offerTagged([&](int* m, const Writer::Preceding& p) { *m = 100, before = static_cast<int>(p.last); }, 0, true);
  EXPECT_EQ(before, 5);
  EXPECT_EQ(w.offerRound(6), -1) << "a round does not replace a waiting answer";
  w.writeDone();  // 5 written, the answer starts
  EXPECT_EQ(w.offerRound(7), 0);
  EXPECT_EQ(w.beforeThat, 5);
  EXPECT_EQ(w.offerRound(8), 0) << "7 waits: 8 replaces it, after the answer";
  w.writeDone();
  w.writeDone();
  EXPECT_EQ(w.started, (std::vector<int>{1, 3, 4, 5, 100, 8}));
}
