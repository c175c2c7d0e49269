#version 450
// tsao view's G-buffer pass, vertex stage: one draw per object (the static scene, each mover),
// flat-shaded vertices (each carries its triangle's normal, as Embree's geometric normal).
layout(location = 0) in vec3 inPosition;  // object space
layout(location = 1) in vec3 inNormal;    // object space, the triangle's

struct ObjectData {
  mat4 clip;          // object -> clip, this frame
  mat4 prevClip;      // object -> clip, the previous frame (its camera and its transform)
  mat4 view;          // object -> view, this frame
  mat4 normalToView;  // inverse transpose of view's upper 3x3, in a mat4
  vec4 flags;         // x: 1 on a moving object
};
layout(std430, set = 0, binding = 0) readonly buffer Objects { ObjectData objects[]; };
layout(push_constant) uniform Push {
  uint object;
  float width;
  float height;
} pc;

layout(location = 0) out vec4 prevClip;
layout(location = 1) out vec3 viewPos;
layout(location = 2) out vec3 viewNormal;
layout(location = 3) flat out uint moving;

void main() {
  ObjectData o = objects[pc.object];
  vec4 p = vec4(inPosition, 1.0);
  gl_Position = o.clip * p;
  prevClip = o.prevClip * p;
  viewPos = (o.view * p).xyz;
  viewNormal = mat3(o.normalToView) * inNormal;
  moving = o.flags.x > 0.5 ? 1u : 0u;
}
