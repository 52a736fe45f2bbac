#pragma once
// DGS (Deformable 3D Gaussians, Yang et al. 2023) model folders as our deform stage: the
// Gaussians of MODEL/point_cloud/iteration_N/point_cloud.ply and the deformation network of
// MODEL/deform/iteration_N/deform.pth, read on the CPU whatever device DGS saved from, with
// DGS's layout kept where it differs from ours (the Blender scenes' time network 13 -> 256 ->
// 30, the encodings first at the skip, the scale offset added to exp(log s); deform_model.h).
// The result is an OUT/deform the hierarchy stages, mhg-eval and mhg-server's tools read as
// one we trained; it holds no training state, so it cannot be resumed.
#include <string>

#include "mhg/train/deform_checkpoint.h"
#include "mhg/train/deform_trainer.h"

namespace mhg::train {

struct DgsCheckpoint {
  DeformModel model;  // DGS's Gaussians and network; data, background and downscale left unset
  int iteration = 0;
  std::string pointCloud, deform;  // the files it was read from
  bool whiteBackground = false;    // what cfg_args says DGS trained against, when it says
};

// The checkpoint of `iteration` in DGS's model folder `dir` (-1: the latest that has both
// files). Throws FormatError naming the file, key or shape that is wrong: a missing folder or
// iteration, a 6-DoF network (is_6dof), a network of another layout, a broken archive or PLY.
DgsCheckpoint readDgsCheckpoint(const std::string& dir, int iteration = -1);

struct ImportResult {
  std::string folder;  // OUT/deform
  DgsCheckpoint checkpoint;
  bool kept = false;   // --resume found this import done already
};

// Writes options.out/deform from `dir` (the deform stage, imported instead of trained), with
// options' data, background and downscale as the dataset it is scored on. A folder that
// holds a model is refused unless options.overwrite; options.resume keeps an earlier import.
ImportResult importDgs(const std::string& dir, int iteration, const TrainOptions& options);

}  // namespace mhg::train
