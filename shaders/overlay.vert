#version 450
// 2D overlay: pixel coordinates (origin top left) and a colour per vertex.
layout(location = 0) in vec2 in_position;
layout(location = 1) in vec4 in_color;

layout(push_constant) uniform Push { vec2 viewport; } pc;

layout(location = 0) out vec4 v_color;

void main() {
  gl_Position = vec4(in_position / pc.viewport * 2.0 - 1.0, 0.0, 1.0);
  v_color = in_color;
}
