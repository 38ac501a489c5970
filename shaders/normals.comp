#version 450
// Output vertices: per render vertex, its welded vertex's position and the normalized,
// area-weighted sum of the face normals around that welded vertex (a gather over a CSR
// vertex -> triangle adjacency: no atomics). Seam copies of a vertex get the same normal.
layout(local_size_x_id = 0) in;

layout(std430, set = 0, binding = 0) readonly buffer AdjacencyOffsets { uint adjacency_offsets[]; };  // V + 1
layout(std430, set = 0, binding = 1) readonly buffer Adjacency { uint adjacency[]; };  // triangle ids
layout(std430, set = 0, binding = 2) readonly buffer Triangles { uint triangles[]; };  // 3 per triangle
layout(std430, set = 0, binding = 3) readonly buffer RenderToVertex { uint render_to_vertex[]; };
layout(std430, set = 1, binding = 0) readonly buffer Positions { float positions[]; };
layout(std430, set = 1, binding = 1) writeonly buffer Vertices { float vertices[]; };  // 6 per render vertex

layout(push_constant) uniform Counts {
  uint render_vertex_count;
} counts;

vec3 position(uint v) { return vec3(positions[3u * v], positions[3u * v + 1u], positions[3u * v + 2u]); }

void main() {
  // Rows of work groups (maxComputeWorkGroupCount[0] may be 65535): see dispatch_items.
  const uint r = gl_GlobalInvocationID.y * (gl_NumWorkGroups.x * gl_WorkGroupSize.x) + gl_GlobalInvocationID.x;
  if (r >= counts.render_vertex_count) return;
  const uint v = render_to_vertex[r];
  vec3 n = vec3(0.0);
  const uint end = adjacency_offsets[v + 1u];
  for (uint i = adjacency_offsets[v]; i < end; ++i) {
    const uint t = 3u * adjacency[i];
    const vec3 a = position(triangles[t]);
    const vec3 b = position(triangles[t + 1u]);
    const vec3 c = position(triangles[t + 2u]);
    n += cross(b - a, c - a);  // length = twice the area: the area weighting
  }
  const float len = length(n);
  n = len > 0.0 ? n / len : vec3(0.0);
  const vec3 p = position(v);
  vertices[6u * r] = p.x;
  vertices[6u * r + 1u] = p.y;
  vertices[6u * r + 2u] = p.z;
  vertices[6u * r + 3u] = n.x;
  vertices[6u * r + 4u] = n.y;
  vertices[6u * r + 5u] = n.z;
}
