#include "mhg/train/profile.h"

#include <stdexcept>

namespace mhg::train {

TrainProfile TrainProfile::paper() {
  TrainProfile p;
  p.name = "paper";
  return p;  // the defaults are DGS's
}

TrainProfile TrainProfile::fast() {
  TrainProfile p;
  p.name = "fast";
  p.iterations = 8000;
  p.warmup = 1000;
  p.densifyFrom = 300;
  p.densifyUntil = 5000;
  p.densifyInterval = 100;
  p.opacityResetInterval = 2000;
  p.initialGaussians = 10000;
  p.maxGaussians = 60000;
  p.shDegree = 1;
  p.network = {4, 64, 6, 4};
  p.lrDeform = 1e-3;
  p.lrDeformFinal = 1e-5;
  p.checkpointInterval = 2000;
  return p;
}

TrainProfile TrainProfile::named(const std::string& name) {
  if (name == "paper") return paper();
  if (name == "fast") return fast();
  throw std::invalid_argument("unknown profile '" + name + "' (paper or fast)");
}

}  // namespace mhg::train
