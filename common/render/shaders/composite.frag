#version 450
// Copies the rendered splat image into a presentable image (the window's swapchain).
layout(binding = 0) uniform sampler2D image;
layout(location = 0) in vec2 uv;
layout(location = 0) out vec4 outColor;

void main() { outColor = vec4(texelFetch(image, ivec2(gl_FragCoord.xy), 0).rgb, 1.0); }
