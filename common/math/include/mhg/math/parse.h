#pragma once
// Values typed on command lines.
#include <string>

#include "mhg/math/types.h"

namespace mhg {

// "r,g,b" with each in [0, 1]; false (and *out untouched) otherwise.
bool parseColor(const std::string& text, Vec3f* out);

}  // namespace mhg
