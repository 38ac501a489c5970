// Range-checked reading of glTF accessors (dense and sparse) into doubles.
//
// Nothing from the file is trusted: the bufferView and buffer indices, byteOffset, byteStride,
// count and the sparse indices are all checked against the bytes actually present before a
// single byte is read or an element allocated. Integer components are converted as the glTF
// spec says: normalized ones to [0, 1] or [-1, 1], the others to their integer value.
#pragma once

#include <coddyac/result.h>

#include <tiny_gltf.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::cooker::gltf_detail {

enum class ComponentRule {
  any,            // float or any integer type (normalized or not: KHR_mesh_quantization)
  float_only,     // keyframe times, inverse bind matrices
  unsigned_integer,  // indices and joints: unsigned byte/short/int, not normalized
};

struct AccessorValues {
  uint32_t count = 0;       // elements
  uint32_t components = 0;  // per element (1 SCALAR ... 16 MAT4)
  std::vector<double> values;  // count x components, matrices column-major

  const double* element(uint32_t i) const { return values.data() + size_t(i) * components; }
};

// The most elements one accessor may have (also bounds sparse-only accessors, which need no
// buffer bytes for their zero base).
inline constexpr uint64_t kMaxAccessorElements = uint64_t(1) << 26;

// Reads accessor `index`, which must have type `type` (TINYGLTF_TYPE_*). `what` names its use
// for error messages ("POSITION of mesh 0 primitive 1").
Result<AccessorValues> read_accessor(const tinygltf::Model& model, int index, int type, ComponentRule rule,
                                     const std::string& what);

// The bytes of bufferView `index` (images), after checking that it lies inside its buffer.
Result<std::vector<uint8_t>> read_buffer_view_bytes(const tinygltf::Model& model, int index, const std::string& what);

}  // namespace coddyac::cooker::gltf_detail
