#version 450
// Puts the rendered splat image (premultiplied, the size of the image it goes into) over the
// background. Its colours are display-referred: into an sRGB image (background.w = 1) they
// are decoded first, so the hardware's encoding stores them unchanged.
layout(binding = 0) uniform sampler2D image;
layout(push_constant) uniform Push { vec4 background; } pc;
layout(location = 0) out vec4 outColor;

vec3 srgbToLinear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}

void main() {
  vec4 c = texelFetch(image, ivec2(gl_FragCoord.xy), 0);
  vec3 display = clamp(c.rgb + (1.0 - c.a) * pc.background.rgb, 0.0, 1.0);
  outColor = vec4(pc.background.w > 0.5 ? srgbToLinear(display) : display, 1.0);
}
