#version 450
#extension GL_GOOGLE_include_directive : require
// One quad (two triangles) per visible splat, in depth order (front to back).
#include "common.glsl"

layout(std430, binding = BINDING_SPLATS) readonly buffer Splats { Splat splats[]; };
layout(std430, binding = BINDING_VALUES_IN) readonly buffer Order { uint order[]; };
layout(push_constant) uniform Push { vec4 viewport; } pc;  // width, height

layout(location = 0) flat out vec2 outCenter;
layout(location = 1) flat out vec4 outConicOpacity;
layout(location = 2) flat out vec3 outColor;

const vec2 CORNERS[6] = vec2[6](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(0, 1), vec2(1, 0), vec2(1, 1));

void main() {
  uint k = uint(gl_VertexIndex);
  Splat s = splats[order[k / QUAD_VERTICES]];
  vec2 pixel = mix(s.rect.xy, s.rect.zw, CORNERS[k % QUAD_VERTICES]);
  gl_Position = vec4(pixel / pc.viewport.xy * 2.0 - 1.0, 0.0, 1.0);
  outCenter = s.centerDepth.xy;
  outConicOpacity = s.conicOpacity;
  outColor = s.color.rgb;
}
