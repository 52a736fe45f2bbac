// The push scheduler: a sink may remove itself from inside its own push (a stream whose client
// went away is finished by the failed write), and the others keep being served; a scheduler
// that is behind schedule still lets streams join and leave.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <memory>
#include <thread>

#include "../support/random_tree.h"
#include "frame_scheduler.h"

using namespace mhg;

namespace {

struct CountingSink : server::FrameSink {
  std::atomic<int> pushes{0};
  server::FrameScheduler* removeFrom = nullptr;  // set: removes itself on its first push
  std::chrono::microseconds takes{0};            // how long a push takes
  void pushFrame(const MotionFrame&, int64_t) override {
    ++pushes;
    if (takes.count()) std::this_thread::sleep_for(takes);
    if (removeFrom) removeFrom->remove(this);
  }
};

// A random 8-node scene whose motion the scheduler evaluates.
struct RandomScene {
  std::shared_ptr<const MotionEngine> engine = std::make_shared<const MotionEngine>(
      std::make_shared<const MotionTree>(test::randomTree(8, 3)), test::randomBank(8, 3));
  const MotionController controller{engine, 2.0, 1.0};
};

}  // namespace

TEST(FrameScheduler, ASinkCanRemoveItselfWhileBeingPushed) {
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller);
  CountingSink leaving, staying;
  leaving.removeFrom = &scheduler;
  scheduler.set(&leaving, 200.0);
  scheduler.set(&staying, 200.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(leaving.pushes.load(), 1);
  EXPECT_GE(staying.pushes.load(), 10) << "the scheduler stalled after a sink removed itself";
  scheduler.stop();
}

TEST(FrameScheduler, StreamsJoinAndLeaveWhileItIsBehindSchedule) {
  // A 1000 Hz sink whose push takes 3 ms keeps the scheduler permanently behind (on a loaded
  // 2-core machine a slow frame evaluation does the same). Holding the lock through a round
  // would then keep set() and remove() (gRPC's threads) out for good.
  const RandomScene scene;
  server::FrameScheduler scheduler(scene.controller);
  CountingSink slow, joining;
  slow.takes = std::chrono::milliseconds(3);
  scheduler.set(&slow, 1000.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(50));

  // Whether `call` returns within a second. (If it does not, the scheduler's teardown hangs
  // too, after the failure is printed.)
  auto within = [](std::function<void()> call) {
    auto done = std::make_shared<std::atomic<bool>>(false);
    std::thread([call, done] {
      call();
      *done = true;
    }).detach();
    for (int waited = 0; waited < 100 && !*done; ++waited) std::this_thread::sleep_for(std::chrono::milliseconds(10));
    return done->load();
  };
  ASSERT_TRUE(within([&] { scheduler.set(&joining, 100.0); })) << "set() waited behind a scheduler that is behind";
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_GE(joining.pushes.load(), 5);
  ASSERT_TRUE(within([&] { scheduler.remove(&slow); })) << "remove() waited behind a scheduler that is behind";
  const int after = slow.pushes.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_EQ(slow.pushes.load(), after) << "pushed to after remove() returned";
  scheduler.stop();
}
