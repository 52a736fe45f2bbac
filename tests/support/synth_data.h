#pragma once
// A small mhg-synth dataset of a built-in scene in a test's temporary folder: ground truth
// (gt/) is what the hierarchy tests read; the images are tiny. Needs MHG_SYNTH_BIN.
#include <gtest/gtest.h>

#include <string>

#include "server_process.h"
#include "temp_dir.h"

namespace mhg::test {

// `size` x `size` pixels, `train` training views (with their part masks), one val and one test.
inline std::string synthData(const TempDir& dir, const std::string& scene, unsigned seed, int gaussians, int size,
                             int train) {
  const std::string data = (dir.path() / (scene + std::to_string(seed))).string();
  const ProcessResult r = run({MHG_SYNTH_BIN, "--scene", scene, "--seed", std::to_string(seed), "--gaussians",
                               std::to_string(gaussians), "--width", std::to_string(size), "--height", std::to_string(size),
                               "--train", std::to_string(train), "--val", "1", "--test", "1", "--out", data},
                              120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

inline std::string synthGroundTruth(const TempDir& dir, const std::string& scene, unsigned seed) {
  return synthData(dir, scene, seed, 3000, 16, 2);
}

}  // namespace mhg::test
