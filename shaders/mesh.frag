#version 450
// Lambert + ambient, two-sided (reconstructed meshes are not guaranteed to be closed).
layout(set = 0, binding = 0) uniform sampler2D base_color_texture;

layout(push_constant) uniform Push {
  mat4 view_proj;
  vec4 light_dir;
  vec4 base_color;
  vec4 params;
} pc;

layout(location = 0) in vec3 v_normal;
layout(location = 1) in vec2 v_texcoord;
layout(location = 0) out vec4 out_color;

void main() {
  float len = length(v_normal);
  float diffuse = len > 1e-12 ? abs(dot(v_normal / len, normalize(pc.light_dir.xyz))) : 0.0;
  vec4 albedo = pc.base_color;
  if (pc.params.y > 0.5) albedo *= texture(base_color_texture, v_texcoord);
  float ambient = pc.light_dir.w;
  out_color = vec4(albedo.rgb * (ambient + (1.0 - ambient) * diffuse), 1.0);
}
