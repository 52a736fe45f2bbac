// The state fan-out of WatchState: a watcher may leave from inside its own push (a failed write
// finishes the stream on the publishing thread), and no watcher is handed a state older than
// one it has (two commands accepted at once may publish out of order).
#include "state_broadcaster.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

using namespace mhg;

namespace {

std::shared_ptr<const ControlState> stateAt(uint64_t version) {
  auto s = std::make_shared<ControlState>();
  s->version = version;
  return s;
}

struct RecordingSink : server::StateSink {
  std::mutex mu;
  std::vector<uint64_t> versions;
  server::StateBroadcaster* removeFrom = nullptr;  // set: removes itself on its first push
  std::chrono::milliseconds takes{0};
  void pushState(const std::shared_ptr<const ControlState>& s) override {
    {
      std::lock_guard<std::mutex> lock(mu);
      versions.push_back(s->version);
    }
    std::this_thread::sleep_for(takes);
    if (removeFrom) {
      removeFrom->remove(this);
      removeFrom = nullptr;
    }
  }
  std::vector<uint64_t> seen() {
    std::lock_guard<std::mutex> lock(mu);
    return versions;
  }
};

}  // namespace

TEST(StateBroadcaster, AWatcherCanLeaveFromInsideItsOwnPush) {
  server::StateBroadcaster b;
  RecordingSink leaving, staying;
  b.add(&leaving, stateAt(0));
  b.add(&staying, stateAt(0));
  leaving.removeFrom = &b;
  b.publish(stateAt(1));  // deadlocked when pushes held the lock that remove() takes
  b.publish(stateAt(2));
  EXPECT_EQ(leaving.seen(), (std::vector<uint64_t>{0, 1}));
  EXPECT_EQ(staying.seen(), (std::vector<uint64_t>{0, 1, 2}));
}

TEST(StateBroadcaster, NoWatcherGetsAnOlderStateThanItHas) {
  server::StateBroadcaster b;
  RecordingSink early;
  b.add(&early, stateAt(3));
  b.publish(stateAt(5));
  b.publish(stateAt(4));  // accepted before 5, published after it
  EXPECT_EQ(early.seen(), (std::vector<uint64_t>{3, 5}));
  // A watcher joining with the state it read before 5 was published starts from 5.
  RecordingSink late;
  b.add(&late, stateAt(4));
  EXPECT_EQ(late.seen(), (std::vector<uint64_t>{5}));
}

TEST(StateBroadcaster, RemoveWaitsForAPushToThatWatcher) {
  server::StateBroadcaster b;
  RecordingSink slow;
  b.add(&slow, stateAt(0));
  slow.takes = std::chrono::milliseconds(200);
  std::thread publisher([&] { b.publish(stateAt(1)); });
  while (slow.seen().size() < 2) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  const auto start = std::chrono::steady_clock::now();
  b.remove(&slow);  // the push of 1 is under way
  EXPECT_GT(std::chrono::steady_clock::now() - start, std::chrono::milliseconds(100)) << "returned during the push";
  publisher.join();
  b.publish(stateAt(2));
  EXPECT_EQ(slow.seen(), (std::vector<uint64_t>{0, 1}));
}
