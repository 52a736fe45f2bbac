#pragma once
// A small mhg-synth dataset of a built-in scene in a test's temporary folder: ground truth
// (gt/) is what the hierarchy tests read; the images are tiny. Needs MHG_SYNTH_BIN.
#include <gtest/gtest.h>

#include <string>

#include "server_process.h"
#include "temp_dir.h"

namespace mhg::test {

inline std::string synthGroundTruth(const TempDir& dir, const std::string& scene, unsigned seed) {
  const std::string data = (dir.path() / (scene + std::to_string(seed))).string();
  const ProcessResult r = run({MHG_SYNTH_BIN, "--scene", scene, "--seed", std::to_string(seed), "--gaussians", "3000",
                               "--width", "16", "--height", "16", "--train", "2", "--val", "1", "--test", "1", "--out", data},
                              120);
  EXPECT_EQ(r.exitCode, 0) << r.err;
  return data;
}

}  // namespace mhg::test
