#include "mhg/math/parse.h"

#include <cstdio>

namespace mhg {

bool parseColor(const std::string& text, Vec3f* out) {
  float r, g, b;
  char tail;
  if (std::sscanf(text.c_str(), "%f,%f,%f%c", &r, &g, &b, &tail) != 3) return false;
  for (float c : {r, g, b})
    if (!(c >= 0.0f && c <= 1.0f)) return false;
  *out = Vec3f(r, g, b);
  return true;
}

}  // namespace mhg
