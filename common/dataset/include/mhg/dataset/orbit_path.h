#pragma once
// A camera path for looking at a reconstruction from views it was not trained on: a full
// circle around the point a split's cameras look at, at their mean distance and elevation.
#include <vector>

#include "mhg/dataset/dnerf.h"
#include "mhg/imaging/camera.h"

namespace mhg::dataset {

// The point nearest to every view's optical axis (least squares; D-NeRF's cameras give about
// the origin); where the axes do not decide (one camera, as D-NeRF Lego's val split), the point
// of the axis nearest the origin. Throws std::invalid_argument when the split has no views.
Vec3 lookAtPoint(const Split& split);

// `frames` cameras evenly round a circle about +z (D-NeRF's up) through the first view's
// azimuth, at the views' mean distance and elevation from lookAtPoint, with the split's field
// of view and image size.
std::vector<Camera> orbitPath(const Split& split, int frames);

}  // namespace mhg::dataset
