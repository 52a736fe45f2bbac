// Training profiles: every field can be set by the name --set uses, and bad values are refused
// without changing the profile.
#include <gtest/gtest.h>

#include <cmath>

#include "mhg/train/profile.h"

using namespace mhg::train;

TEST(TrainProfile, EveryListedFieldCanBeSetByName) {
  const TrainProfile paper = TrainProfile::paper();
  TrainProfile p = TrainProfile::fast();
  // Setting each field of `paper` by name onto `fast` turns it into `paper`.
  for (const std::string& kv : paper.fields()) {
    const size_t eq = kv.find('=');
    p.set(kv.substr(0, eq), kv.substr(eq + 1));
  }
  EXPECT_EQ(p.fields(), paper.fields());
  EXPECT_EQ(p.network.width, 256);
  EXPECT_EQ(p.warmup, 3000);
  EXPECT_DOUBLE_EQ(p.lrDeform, 8e-4);
  EXPECT_NO_THROW(p.validate());
  // INRIA's low-pass, as a double that model.json prints as 0.3, equal to the rasterizer's float.
  EXPECT_EQ(paper.lowPass, 0.3);
  EXPECT_EQ(static_cast<float>(paper.lowPass), mhg::splat::kLowPass);
}

TEST(TrainProfile, BadFieldsAndValuesAreRefused) {
  TrainProfile p = TrainProfile::fast();
  const std::vector<std::string> before = p.fields();
  EXPECT_THROW(p.set("warmupp", "1"), std::invalid_argument);
  EXPECT_THROW(p.set("warmup", "-1"), std::invalid_argument);
  EXPECT_THROW(p.set("warmup", "1.5"), std::invalid_argument);
  EXPECT_THROW(p.set("warmup", "99999999999"), std::invalid_argument);
  EXPECT_THROW(p.set("lr_deform", "1e-3x"), std::invalid_argument);
  EXPECT_THROW(p.set("lr_deform", ""), std::invalid_argument);
  EXPECT_EQ(p.fields(), before);
  p.set("sh_degree", "4");
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.set("sh_degree", "0");
  p.set("initial_gaussians", "70000");  // above fast's budget of 60000
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p.set("initial_gaussians", "1000");
  EXPECT_NO_THROW(p.validate());
  p.set("low_pass", "0");  // a splat could vanish between pixel centres
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(TrainProfile, TheRunFollowsTheNumberOfTrainingViews) {
  TrainProfile p = TrainProfile::fast();
  ASSERT_GT(p.minPasses, 0);
  EXPECT_EQ(p.iterationsFor(50), p.iterations) << "Lego's 50 views keep the profile's count";
  EXPECT_EQ(p.iterationsFor(200), static_cast<int>(std::ceil(p.minPasses * 200))) << "Jumping Jacks' 200 get more";
  EXPECT_GT(p.iterationsFor(200), p.iterations);
  p.set("min_passes", "0");
  EXPECT_EQ(p.iterationsFor(200), p.iterations);
  EXPECT_THROW(p.set("min_passes", "-1"), std::invalid_argument);
}

TEST(TrainProfile, AnExplicitLengthScalesThePhasesAndIgnoresThePasses) {
  const TrainProfile fast = TrainProfile::fast();
  const TrainProfile p = fast.scaledTo(fast.iterations / 2);
  EXPECT_EQ(p.iterations, fast.iterations / 2);
  EXPECT_EQ(p.iterationsFor(200), p.iterations) << "--iterations means exactly that many";
  EXPECT_EQ(p.densifyUntil, fast.densifyUntil / 2);
  EXPECT_EQ(p.opacityResetInterval, fast.opacityResetInterval / 2);
  // A short run keeps up to a third of itself as warm-up, so the network starts on a fit.
  const TrainProfile tiny = fast.scaledTo(300);
  EXPECT_EQ(tiny.warmup, std::min(fast.warmup, 100));
  EXPECT_EQ(tiny.checkpointInterval, 300);
}
