#version 450
// The background, blended under the splats like one last opaque layer.
layout(push_constant) uniform Push { vec4 viewport; vec4 background; } pc;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(pc.background.rgb, 1.0); }
