#version 450
#extension GL_GOOGLE_include_directive : require
// The INRIA per-pixel weight: alpha = min(0.99, opacity * exp(-d^T conic d / 2)), skipped
// below 1/255. Written premultiplied; the pipeline blends it "under" what is already there
// (front-to-back), which is the reference's compositing.
#include "common.glsl"

layout(location = 0) flat in vec2 center;
layout(location = 1) flat in vec4 conicOpacity;
layout(location = 2) flat in vec3 color;
layout(location = 0) out vec4 outColor;

void main() {
  vec2 d = center - gl_FragCoord.xy;
  float power = -0.5 * (conicOpacity.x * d.x * d.x + conicOpacity.z * d.y * d.y) - conicOpacity.y * d.x * d.y;
  if (power > 0.0) discard;
  float alpha = min(0.99, conicOpacity.w * exp(power));
  if (alpha < MIN_ALPHA) discard;
  outColor = vec4(color * alpha, alpha);
}
