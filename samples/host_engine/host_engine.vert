#version 450
// The host engine's own vertex shader. It reads Coddyac's output vertex buffer as an ordinary
// vertex buffer: position at location 0, normal at location 1 (24-byte stride, see vulkan.h).
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;

layout(push_constant) uniform Camera {
  mat4 view_projection;  // column-major, Vulkan clip space (y down, depth 0..1)
} camera;

layout(location = 0) out vec3 out_normal;

void main() {
  gl_Position = camera.view_projection * vec4(in_position, 1.0);
  out_normal = in_normal;
}
