// The push scheduler: a sink may remove itself from inside its own push (a stream whose client
// went away is finished by the failed write), and the others keep being served.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "../support/random_tree.h"
#include "frame_scheduler.h"

using namespace mhg;

namespace {

struct CountingSink : server::FrameSink {
  std::atomic<int> pushes{0};
  server::FrameScheduler* removeFrom = nullptr;  // set: removes itself on its first push
  void pushFrame(const MotionFrame&, int64_t) override {
    ++pushes;
    if (removeFrom) removeFrom->remove(this);
  }
};

}  // namespace

TEST(FrameScheduler, ASinkCanRemoveItselfWhileBeingPushed) {
  auto tree = std::make_shared<const MotionTree>(test::randomTree(8, 3));
  auto engine = std::make_shared<const MotionEngine>(tree, test::randomBank(8, 3));
  const MotionController controller(engine, 2.0, 1.0);
  server::FrameScheduler scheduler(controller);
  CountingSink leaving, staying;
  leaving.removeFrom = &scheduler;
  scheduler.set(&leaving, 200.0);
  scheduler.set(&staying, 200.0);
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(leaving.pushes.load(), 1);
  EXPECT_GE(staying.pushes.load(), 10) << "the scheduler stalled after a sink removed itself";
  scheduler.stop();
}
