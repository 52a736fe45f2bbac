#pragma once
// The hierarchy stages of mhg-train (design section 7) over a deformation source. Each writes
// OUT/<stage>/: a complete model bundle (bundle.json, gaussians.ply, networks.pt, written by
// the code mhg-server --model reads), the stage's report (<stage>.json), a drawing of the
// hierarchy (hierarchy_<stage>.dot) and model.json last, which marks the stage done. OUT/bundle
// is the latest stage's bundle, what mhg-server --model serves. No LibTorch in this header.
#include <functional>
#include <string>

#include "mhg/networks/fit.h"
#include "mhg/train/profile.h"

namespace mhg::train {

struct HierarchyOptions {
  std::string data;  // the dataset (its gt/ for the ground-truth source)
  std::string out;   // OUT/deform is the learned source
  bool groundTruth = false;  // --deform-source gt
  TrainProfile profile = TrainProfile::fast();
  bool resume = false;     // a finished stage is kept, not redone
  bool overwrite = false;  // a finished stage is redone (else refused)
  int threads = 0;
  uint64_t seed = 1;
  bool progress = true;
  // Asked after each decomposition iteration; true ends the stage unfinished (mhg-train asks
  // whether Ctrl-C was pressed).
  std::function<bool(int iteration)> shouldStop;
};

struct InitResult {
  std::string folder;  // OUT/init
  bool kept = false;   // --resume found it finished
  int nodes = 0, layers = 0, times = 0;
  double explained = 0;  // share of the motion features' variance the clustering saw
  networks::FitReport fit;
  double seconds = 0;
};

// Paper Sec. 3.2: parts, their tree and edge types (hierarchy_init.h), and the node networks
// distilled from the parts' motion. Throws FormatError naming a missing or broken source file,
// std::invalid_argument for a finished stage without --resume or --overwrite.
InitResult runInitStage(const HierarchyOptions& options);

struct DecomposeResult {
  std::string folder;  // OUT/decompose
  bool kept = false;   // --resume found it finished
  bool interrupted = false;
  int iterations = 0;
  double trainPsnr = 0;  // over the last iterations, the per-node motion as served
  std::string scoredOn;  // the split scored at the end (val where the dataset has one)
  double psnr = 0, ssim = 0;
  double seconds = 0;
};

// Paper Sec. 3.3: from OUT/init, the node networks and the Gaussians trained on the training
// images with the hierarchy's per-node motion (what the server serves) under L1 + D-SSIM and
// the regularisers alpha L_S + beta L_T + gamma L_H on a sample of each node's Gaussians.
// Throws FormatError naming a missing or broken OUT/init or dataset file.
DecomposeResult runDecomposeStage(const HierarchyOptions& options);

struct RefineResult {
  std::string folder;  // OUT/refine
  bool kept = false;   // --resume found it finished
  bool interrupted = false;
  int rounds = 0;            // rounds whose refinement ran
  bool converged = false;    // the last of them changed nothing
  size_t operations = 0;     // over all rounds (OUT/refine/operations.jsonl)
  int nodesBefore = 0, nodesAfter = 0;
  int iterations = 0;        // decomposition iterations over all rounds
  double trainPsnr = 0;
  std::string scoredOn;
  double psnr = 0, ssim = 0;
  double seconds = 0;
};

// Paper Sec. 3.4: from OUT/decompose, refine_rounds rounds of refinement (refinement.h: the
// hierarchy's nodes and edges against the deformation source's motion), each followed by
// refine_iterations of decomposition; a round that changes nothing ends them. Every operation
// is a line of OUT/refine/operations.jsonl with its values and threshold; the final tree is
// hierarchy_final.dot. Throws FormatError naming a missing or broken OUT/decompose, source or
// dataset file.
RefineResult runRefineStage(const HierarchyOptions& options);

// Writes OUT/bundle from OUT/<stage>; returns its path.
std::string publishBundle(const std::string& out, const std::string& stage);

}  // namespace mhg::train
