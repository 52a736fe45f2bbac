#include "mhg/hierarchy/motion_gap.h"

#include <algorithm>

#include "mhg/hierarchy/motion_engine.h"
#include "mhg/math/so3.h"

namespace mhg {

MotionGap motionGap(const MotionTree& tree, std::shared_ptr<const LocalMotionModel> a,
                    std::shared_ptr<const LocalMotionModel> b, double extent) {
  auto treePtr = std::make_shared<const MotionTree>(tree);
  const MotionEngine ea(treePtr, std::move(a)), eb(treePtr, std::move(b));
  ControlState rest;
  rest.nodes.resize(tree.size());
  MotionFrame fa, fb;
  MotionGap gap;
  double sumRot = 0.0, sumPos = 0.0;
  int count = 0;
  for (int k = 0; k <= 100; ++k) {
    const double t = k / 100.0;
    ea.evaluate(t, rest, &fa);
    eb.evaluate(t, rest, &fb);
    for (int n = 0; n < tree.size(); ++n) {
      const double rot = so3::angleBetween(fa.nodes[n].local.R, fb.nodes[n].local.R) * 180.0 / 3.141592653589793;
      const Vec3 anchor = tree.node(n).anchor;
      const double pos = (fa.nodes[n].global.apply(anchor) - fb.nodes[n].global.apply(anchor)).norm() / extent;
      gap.maxRotationDeg = std::max(gap.maxRotationDeg, rot);
      gap.maxPosition = std::max(gap.maxPosition, pos);
      sumRot += rot;
      sumPos += pos;
      ++count;
    }
  }
  if (count > 0) {
    gap.meanRotationDeg = sumRot / count;
    gap.meanPosition = sumPos / count;
  }
  return gap;
}

}  // namespace mhg
