#version 450
#extension GL_GOOGLE_include_directive : require
// Moves every Gaussian by its node's streamed global transform (paper Eq. 3 applied on the GPU).
#include "common.glsl"

layout(local_size_x = 256) in;
layout(std430, binding = BINDING_GAUSSIANS) readonly buffer Gaussians { Gaussian gaussians[]; };
layout(std430, binding = BINDING_NODES) readonly buffer Nodes { Node nodes[]; };
layout(std430, binding = BINDING_WORLD) writeonly buffer World { WorldGaussian world[]; };
layout(push_constant) uniform Push { uint count; uint nodeCount; } pc;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= pc.count) return;
  Gaussian g = gaussians[i];
  uint node = floatBitsToUint(g.posNode.w);
  vec3 p = g.posNode.xyz;
  vec4 q = g.rot;
  if (node < pc.nodeCount) {
    Node n = nodes[node];
    p = quatRotate(n.rot, p) + n.trans.xyz;
    q = quatMul(n.rot, q);
  }
  world[i] = WorldGaussian(vec4(p, g.posNode.w), q);
}
