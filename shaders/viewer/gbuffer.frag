#version 450
// tsao view's G-buffer pass, fragment stage: what an engine hands tsao besides hardware depth.
// Motion is uv_prev - uv at the pixel centre (tsao/vulkan.h), from the perspective-correct
// previous clip position, which is exact for a point on the triangle's plane.
layout(location = 0) in vec4 prevClip;
layout(location = 1) in vec3 viewPos;
layout(location = 2) in vec3 viewNormal;
layout(location = 3) flat in uint moving;

layout(push_constant) uniform Push {
  uint object;
  float width;
  float height;
} pc;

layout(location = 0) out vec2 outMotion;
layout(location = 1) out vec4 outNormal;
layout(location = 2) out uint outMask;

void main() {
  vec2 uv = gl_FragCoord.xy / vec2(pc.width, pc.height);
  vec2 prevUv = (prevClip.xy / prevClip.w) * 0.5 + 0.5;
  outMotion = prevClip.w > 0.0 ? prevUv - uv : vec2(0.0);
  vec3 n = normalize(viewNormal);
  if (dot(n, viewPos) > 0.0) {
    n = -n;  // facing the camera, as the harness's G-buffer
  }
  outNormal = vec4(n, 0.0);
  outMask = moving;
}
