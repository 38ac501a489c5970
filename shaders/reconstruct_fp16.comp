#version 450
// As reconstruct.comp, with coefficients and basis stored as IEEE halves, two per 32-bit word
// (element i in word i/2, low half first); the mean stays fp32. Needs no 16-bit storage feature.
layout(local_size_x_id = 0) in;

layout(std430, set = 0, binding = 0) readonly buffer CoefficientsA { uint coefficients_a[]; };
layout(std430, set = 0, binding = 1) readonly buffer BasisA { uint basis_a[]; };
layout(std430, set = 0, binding = 2) readonly buffer MeanA { float mean_a[]; };
layout(std430, set = 0, binding = 3) readonly buffer CoefficientsB { uint coefficients_b[]; };
layout(std430, set = 0, binding = 4) readonly buffer BasisB { uint basis_b[]; };
layout(std430, set = 0, binding = 5) readonly buffer MeanB { float mean_b[]; };
layout(std430, set = 1, binding = 0) writeonly buffer Positions { float positions[]; };

layout(push_constant) uniform Frame {
  uint vertex_count;
  uint basis_count_a;
  uint basis_count_b;
  uint basis_used_a;
  uint basis_used_b;
  uint row_a;
  uint row_b;
  uint frame_a;
  uint frame_b;
  float weight;
  float scale_a;  // the products of the normalised halves times this: c * b
  float scale_b;
} frame;

float half_a_coefficient(uint i) { return unpackHalf2x16(coefficients_a[i >> 1u])[i & 1u]; }
float half_a_basis(uint i) { return unpackHalf2x16(basis_a[i >> 1u])[i & 1u]; }
float half_b_coefficient(uint i) { return unpackHalf2x16(coefficients_b[i >> 1u])[i & 1u]; }
float half_b_basis(uint i) { return unpackHalf2x16(basis_b[i >> 1u])[i & 1u]; }

vec3 position_a(uint v) {
  const uint f = 3u * frame.frame_a;
  vec3 sum = vec3(0.0);
  for (uint k = 0u; k < frame.basis_used_a; ++k) {
    const float c = half_a_coefficient(v * frame.basis_count_a + k);
    const uint b = k * frame.row_a + f;
    sum += c * vec3(half_a_basis(b), half_a_basis(b + 1u), half_a_basis(b + 2u));
  }
  return vec3(mean_a[f], mean_a[f + 1u], mean_a[f + 2u]) + frame.scale_a * sum;
}

vec3 position_b(uint v) {
  const uint f = 3u * frame.frame_b;
  vec3 sum = vec3(0.0);
  for (uint k = 0u; k < frame.basis_used_b; ++k) {
    const float c = half_b_coefficient(v * frame.basis_count_b + k);
    const uint b = k * frame.row_b + f;
    sum += c * vec3(half_b_basis(b), half_b_basis(b + 1u), half_b_basis(b + 2u));
  }
  return vec3(mean_b[f], mean_b[f + 1u], mean_b[f + 2u]) + frame.scale_b * sum;
}

void main() {
  // Rows of work groups (maxComputeWorkGroupCount[0] may be 65535): see dispatch_items.
  const uint v = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
  if (v >= frame.vertex_count) return;
  vec3 p = position_a(v);
  if (frame.weight != 0.0) p = mix(p, position_b(v), frame.weight);
  positions[3u * v] = p.x;
  positions[3u * v + 1u] = p.y;
  positions[3u * v + 2u] = p.z;
}
