#version 450
// tsao view's second depth layer (RendererOptions::layerSeparation; docs/ALGORITHM.md, "8.
// Second depth layer"), fragment stage of its own pass after the G-buffer's: every face again,
// keeping only fragments at least `separation` behind the first layer's surface at their pixel,
// so that the depth test leaves the nearest of those: a deep G-buffer's second layer, as the
// harness's Embree G-buffer traces it. Writes depth only.
#extension GL_EXT_samplerless_texture_functions : require
layout(location = 0) in vec3 viewPos;  // gbuffer_layer.vert's

layout(set = 0, binding = 1) uniform texture2D firstDepth;  // the G-buffer pass's depth

layout(push_constant) uniform Push {
  uint object;
  float width;
  float height;
  float p22;         // the projection's m[2][2] and m[3][2]: camera distance = p32 / (d + p22)
  float p32;
  float separation;  // scene units
  float farDepth;    // the first layer's background value
} pc;

void main() {
  float d = texelFetch(firstDepth, ivec2(gl_FragCoord.xy), 0).x;
  float first = pc.p32 / (d + pc.p22);
  if (d == pc.farDepth || -viewPos.z < first + pc.separation) {
    discard;
  }
}
