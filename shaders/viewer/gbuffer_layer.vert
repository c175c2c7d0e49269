#version 450
// tsao view's second depth layer pass, vertex stage: gbuffer.vert's position, and the view-space
// position the fragment stage compares with the first layer (gbuffer_layer.frag).
layout(location = 0) in vec3 inPosition;  // object space
layout(location = 1) in vec3 inNormal;    // unread: the vertex layout is gbuffer.vert's

struct ObjectData {
  mat4 clip;
  mat4 prevClip;
  mat4 view;
  mat4 normalToView;
  vec4 flags;
};
layout(std430, set = 0, binding = 0) readonly buffer Objects { ObjectData objects[]; };
layout(push_constant) uniform Push {
  uint object;
} pc;

layout(location = 0) out vec3 viewPos;

void main() {
  ObjectData o = objects[pc.object];
  vec4 p = vec4(inPosition, 1.0);
  gl_Position = o.clip * p;
  viewPos = (o.view * p).xyz;
}
