#version 450
// Puts the rendered splat image (premultiplied, same size as the window) over the background
// into a presentable image.
layout(binding = 0) uniform sampler2D image;
layout(push_constant) uniform Push { vec4 background; } pc;
layout(location = 0) out vec4 outColor;

void main() {
  vec4 c = texelFetch(image, ivec2(gl_FragCoord.xy), 0);
  outColor = vec4(c.rgb + (1.0 - c.a) * pc.background.rgb, 1.0);
}
