#version 450
// Positions of one time: a blend of frame0 of segment A and frame1 of segment B, each
//   p[v][a](f) = mean[3f + a] + sum_{k < K'} coefficients[v*K + k] * basis[k*3F + 3f + a]
// (K' = the basis limit). One invocation per welded vertex. fp32 storage.
layout(local_size_x_id = 0) in;

layout(std430, set = 0, binding = 0) readonly buffer CoefficientsA { float coefficients_a[]; };
layout(std430, set = 0, binding = 1) readonly buffer BasisA { float basis_a[]; };
layout(std430, set = 0, binding = 2) readonly buffer MeanA { float mean_a[]; };
layout(std430, set = 0, binding = 3) readonly buffer CoefficientsB { float coefficients_b[]; };
layout(std430, set = 0, binding = 4) readonly buffer BasisB { float basis_b[]; };
layout(std430, set = 0, binding = 5) readonly buffer MeanB { float mean_b[]; };
layout(std430, set = 1, binding = 0) writeonly buffer Positions { float positions[]; };

layout(push_constant) uniform Frame {
  uint vertex_count;
  uint basis_count_a;   // K of segment A (row stride of its coefficients)
  uint basis_count_b;
  uint basis_used_a;    // bases summed (the quality knob), <= K
  uint basis_used_b;
  uint row_a;           // 3 * frame_count_a: row stride of A's basis
  uint row_b;
  uint frame_a;         // frame within segment A
  uint frame_b;
  float weight;         // 0: frame A only
} frame;

vec3 position_a(uint v) {
  const uint f = 3u * frame.frame_a;
  vec3 p = vec3(mean_a[f], mean_a[f + 1u], mean_a[f + 2u]);
  for (uint k = 0u; k < frame.basis_used_a; ++k) {
    const float c = coefficients_a[v * frame.basis_count_a + k];
    const uint b = k * frame.row_a + f;
    p += c * vec3(basis_a[b], basis_a[b + 1u], basis_a[b + 2u]);
  }
  return p;
}

vec3 position_b(uint v) {
  const uint f = 3u * frame.frame_b;
  vec3 p = vec3(mean_b[f], mean_b[f + 1u], mean_b[f + 2u]);
  for (uint k = 0u; k < frame.basis_used_b; ++k) {
    const float c = coefficients_b[v * frame.basis_count_b + k];
    const uint b = k * frame.row_b + f;
    p += c * vec3(basis_b[b], basis_b[b + 1u], basis_b[b + 2u]);
  }
  return p;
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
