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
  // Only the fields this pass needs: it is bound by memory traffic.
  vec4 posNode = gaussians[i].posNode;
  vec4 q = gaussians[i].rot;
  uint node = floatBitsToUint(posNode.w);
  vec3 p = posNode.xyz;
  if (node < pc.nodeCount) {
    vec4 r = nodes[node].rot;
    p = quatRotate(r, p) + nodes[node].trans.xyz;
    q = quatMul(r, q);
  }
  world[i].posNode = vec4(p, posNode.w);
  world[i].rot = q;
}
