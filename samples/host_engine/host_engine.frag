#version 450
// Two-sided Lambert with a little ambient light: enough to see the shape.
layout(location = 0) in vec3 in_normal;
layout(location = 0) out vec4 out_color;

void main() {
  const vec3 light = normalize(vec3(0.4, 0.7, 0.6));
  float lambert = abs(dot(normalize(in_normal + vec3(1e-8)), light));
  out_color = vec4(vec3(0.9, 0.6, 0.3) * (0.25 + 0.75 * lambert), 1.0);
}
