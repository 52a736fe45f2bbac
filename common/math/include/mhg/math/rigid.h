#pragma once
// Rigid transforms x -> R x + t, the global motion G_n of a node.
#include "mhg/math/types.h"

namespace mhg {

struct Rigid {
  Quat q = Quat::Identity();
  Vec3 t = Vec3::Zero();

  static Rigid identity() { return {}; }
  Vec3 apply(const Vec3& x) const { return q * x + t; }
  // (*this) o b : first b, then *this.
  Rigid compose(const Rigid& b) const { return {q * b.q, q * b.t + t}; }
  Rigid inverse() const {
    Quat qi = q.conjugate();
    return {qi, -(qi * t)};
  }
};

}  // namespace mhg
