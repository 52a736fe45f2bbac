#pragma once
// Datasets in the D-NeRF/Blender layout: transforms_{train,val,test}.json with camera_angle_x
// and frames (file_path without extension, time, camera-to-world transform_matrix in
// OpenGL/Blender axes), PNG images (RGB, or RGBA composited over a chosen background), and
// optional masks/<split>/<level>/<frame>.png with an instance id per pixel (level 1 coarse ..
// L fine). Every problem is a FormatError naming the file and what is wrong.
#include <cstdint>
#include <string>
#include <vector>

#include "mhg/math/types.h"
#include "mhg/imaging/camera.h"
#include "mhg/imaging/image.h"

namespace mhg::dataset {

struct ReadOptions {
  Vec3f background = Vec3f::Zero();  // what transparent pixels of RGBA images become
  int downscale = 1;                 // integer factor; images are box-filtered
  bool masks = true;                 // read masks where the dataset has them
  std::string maskRoot;              // where <split>/<level>/ lie (default DIR/masks; mhg-synth's
                                     // true parts are DIR/gt/parts)
};

// One view: a camera at one time step. `image` holds colour over the background and, for RGBA
// sources, the alpha (1 everywhere for RGB).
struct View {
  std::string name;  // file_path as written in the JSON
  double time = 0.0;
  Camera camera;
  Image image;
  std::vector<std::vector<int32_t>> masks;  // per level (index 0 = level 1), an id per pixel
};

struct Split {
  std::string name;  // train, val or test
  double cameraAngleX = 0.0;
  std::vector<View> views;
  int width() const { return views.empty() ? 0 : views.front().image.width; }
  int height() const { return views.empty() ? 0 : views.front().image.height; }
  int maskLevels() const { return views.empty() ? 0 : static_cast<int>(views.front().masks.size()); }
};

Split readSplit(const std::string& dir, const std::string& split, const ReadOptions& options = {});

// Writes transforms_<split>.json and each view's image as <dir>/<name>.png, RGBA when the
// image has alpha below 1 somewhere (colour un-premultiplied from over-black), else RGB; and
// masks/<split>/<level>/<frame>.png as 8-bit grey (ids 0..255). Creates folders; throws
// FormatError.
void writeSplit(const std::string& dir, const Split& split);

}  // namespace mhg::dataset
