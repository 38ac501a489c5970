#version 450
// The player's mesh: positions + normals from the runtime's reconstruction, texcoords apart.
layout(location = 0) in vec3 in_position;
layout(location = 1) in vec3 in_normal;
layout(location = 2) in vec2 in_texcoord;

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 light_dir;   // xyz: towards the light (world space), w: ambient term
  vec4 base_color;  // the material's base colour factor
  vec4 params;      // x: point size, y: 1 when a base colour texture is bound
} pc;

layout(location = 0) out vec3 v_normal;
layout(location = 1) out vec2 v_texcoord;

void main() {
  gl_Position = pc.view_proj * vec4(in_position, 1.0);
  gl_PointSize = pc.params.x;
  v_normal = in_normal;
  v_texcoord = in_texcoord;
}
