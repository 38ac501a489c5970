#include "import/gltf/accessor_reader.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

namespace coddyac::cooker::gltf_detail {
namespace {

struct ByteRange {
  const uint8_t* data = nullptr;
  uint64_t size = 0;
};

std::string accessor_label(int index, const std::string& what) { return "accessor " + std::to_string(index) + " (" + what + ")"; }

// The bytes of a bufferView, after checking that the view lies inside its buffer.
Result<ByteRange> view_range(const tinygltf::Model& model, int view_index, const std::string& label) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size()) {
    return make_error(ErrorCode::corrupt, label + ": bufferView " + std::to_string(view_index) + " does not exist");
  }
  const tinygltf::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size()) {
    return make_error(ErrorCode::corrupt, label + ": bufferView " + std::to_string(view_index) + " names buffer " +
                                              std::to_string(view.buffer) + ", which does not exist");
  }
  const std::vector<unsigned char>& buffer = model.buffers[size_t(view.buffer)].data;
  const uint64_t buffer_size = buffer.size();
  if (uint64_t(view.byteOffset) > buffer_size || uint64_t(view.byteLength) > buffer_size - view.byteOffset) {
    return make_error(ErrorCode::corrupt, label + ": bufferView " + std::to_string(view_index) + " (byteOffset " +
                                              std::to_string(view.byteOffset) + ", byteLength " + std::to_string(view.byteLength) +
                                              ") is out of range of buffer " + std::to_string(view.buffer) + " (" +
                                              std::to_string(buffer_size) + " bytes)");
  }
  return ByteRange{buffer.data() + view.byteOffset, uint64_t(view.byteLength)};
}

double component_value(const uint8_t* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(double(v) / 127.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? double(*p) / 255.0 : double(*p);
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(double(v) / 32767.0, -1.0) : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? double(v) / 65535.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return normalized ? double(v) / 4294967295.0 : double(v);
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return double(v);
    }
    default: return 0.0;
  }
}

// Reads `count` elements of `components` components each, `stride` bytes apart, from `bytes`.
void decode_elements(const uint8_t* bytes, uint64_t count, uint64_t stride, uint32_t components, uint32_t component_size,
                     int component_type, bool normalized, double* out) {
  for (uint64_t i = 0; i < count; ++i) {
    const uint8_t* element = bytes + i * stride;
    for (uint32_t c = 0; c < components; ++c) {
      out[i * components + c] = component_value(element + uint64_t(c) * component_size, component_type, normalized);
    }
  }
}

bool is_integer_index_type(int component_type) {
  return component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE || component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
         component_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

Result<void> apply_sparse(const tinygltf::Model& model, const tinygltf::Accessor& accessor, const std::string& label,
                          uint32_t components, uint32_t component_size, AccessorValues& result) {
  const auto& sparse = accessor.sparse;
  if (sparse.count < 1 || uint64_t(sparse.count) > accessor.count) {
    return make_error(ErrorCode::corrupt, label + ": sparse count " + std::to_string(sparse.count) + " is not in [1, " +
                                              std::to_string(accessor.count) + "]");
  }
  if (!is_integer_index_type(sparse.indices.componentType)) {
    return make_error(ErrorCode::corrupt, label + ": sparse indices have component type " +
                                              std::to_string(sparse.indices.componentType) + " (must be an unsigned integer)");
  }
  const uint64_t sparse_count = uint64_t(sparse.count);
  auto indices_view = view_range(model, sparse.indices.bufferView, label + " sparse indices");
  if (!indices_view) return indices_view.error();
  auto values_view = view_range(model, sparse.values.bufferView, label + " sparse values");
  if (!values_view) return values_view.error();
  const uint64_t index_size = uint64_t(tinygltf::GetComponentSizeInBytes(uint32_t(sparse.indices.componentType)));
  const uint64_t element_size = uint64_t(components) * component_size;
  if (sparse.indices.byteOffset < 0 || uint64_t(sparse.indices.byteOffset) > indices_view->size ||
      sparse_count * index_size > indices_view->size - uint64_t(sparse.indices.byteOffset)) {
    return make_error(ErrorCode::corrupt, label + ": sparse indices (" + std::to_string(sparse_count) + " at byteOffset " +
                                              std::to_string(sparse.indices.byteOffset) + ") run past their bufferView");
  }
  if (sparse.values.byteOffset < 0 || uint64_t(sparse.values.byteOffset) > values_view->size ||
      sparse_count * element_size > values_view->size - uint64_t(sparse.values.byteOffset)) {
    return make_error(ErrorCode::corrupt, label + ": sparse values (" + std::to_string(sparse_count) + " at byteOffset " +
                                              std::to_string(sparse.values.byteOffset) + ") run past their bufferView");
  }
  std::vector<double> indices(sparse_count);
  decode_elements(indices_view->data + sparse.indices.byteOffset, sparse_count, index_size, 1, uint32_t(index_size),
                  sparse.indices.componentType, false, indices.data());
  std::vector<double> values(sparse_count * components);
  decode_elements(values_view->data + sparse.values.byteOffset, sparse_count, element_size, components, component_size,
                  accessor.componentType, accessor.normalized, values.data());
  for (uint64_t i = 0; i < sparse_count; ++i) {
    if (indices[i] >= double(accessor.count)) {
      return make_error(ErrorCode::corrupt, label + ": sparse index " + std::to_string(uint64_t(indices[i])) +
                                                " is out of range (count " + std::to_string(accessor.count) + ")");
    }
    const size_t target = size_t(indices[i]);
    std::copy_n(values.begin() + std::ptrdiff_t(i * components), components, result.values.begin() + std::ptrdiff_t(target * components));
  }
  return {};
}

}  // namespace

Result<AccessorValues> read_accessor(const tinygltf::Model& model, int index, int type, ComponentRule rule,
                                     const std::string& what) {
  const std::string label = accessor_label(index, what);
  if (index < 0 || size_t(index) >= model.accessors.size()) return make_error(ErrorCode::corrupt, label + " does not exist");
  const tinygltf::Accessor& accessor = model.accessors[size_t(index)];
  if (accessor.type != type) {
    return make_error(ErrorCode::corrupt, label + ": type " + std::to_string(accessor.type) + ", expected " + std::to_string(type));
  }
  const int component_type = accessor.componentType;
  const int32_t component_size_signed = tinygltf::GetComponentSizeInBytes(uint32_t(component_type));
  const int32_t components_signed = tinygltf::GetNumComponentsInType(uint32_t(type));
  if (component_size_signed <= 0 || component_type == TINYGLTF_COMPONENT_TYPE_DOUBLE || components_signed <= 0) {
    return make_error(ErrorCode::corrupt, label + ": invalid component type " + std::to_string(component_type));
  }
  const bool is_float = component_type == TINYGLTF_COMPONENT_TYPE_FLOAT;
  if (rule == ComponentRule::float_only && !is_float) {
    return make_error(ErrorCode::corrupt, label + ": component type " + std::to_string(component_type) + " (must be float)");
  }
  if (rule == ComponentRule::unsigned_integer && (!is_integer_index_type(component_type) || accessor.normalized)) {
    return make_error(ErrorCode::corrupt, label + ": component type " + std::to_string(component_type) +
                                              " (must be a non-normalized unsigned integer)");
  }
  // Matrices of 1- and 2-byte components have padded columns; nothing in the spec uses them here.
  const bool matrix = type == TINYGLTF_TYPE_MAT2 || type == TINYGLTF_TYPE_MAT3 || type == TINYGLTF_TYPE_MAT4;
  if (matrix && !is_float) return make_error(ErrorCode::unsupported, label + ": matrices of integer components");
  if (accessor.count < 1 || uint64_t(accessor.count) > kMaxAccessorElements) {
    return make_error(ErrorCode::corrupt, label + ": count " + std::to_string(accessor.count) + " is not in [1, " +
                                              std::to_string(kMaxAccessorElements) + "]");
  }
  const uint32_t component_size = uint32_t(component_size_signed);
  const uint32_t components = uint32_t(components_signed);
  const uint64_t count = accessor.count;
  const uint64_t element_size = uint64_t(components) * component_size;

  AccessorValues result;
  result.count = uint32_t(count);
  result.components = components;
  if (accessor.bufferView >= 0) {
    auto view = view_range(model, accessor.bufferView, label);
    if (!view) return view.error();
    const uint64_t declared_stride = model.bufferViews[size_t(accessor.bufferView)].byteStride;
    const uint64_t stride = declared_stride != 0 ? declared_stride : element_size;
    if (stride < element_size || stride > 252) {
      return make_error(ErrorCode::corrupt, label + ": byteStride " + std::to_string(stride) + " for " +
                                                std::to_string(element_size) + "-byte elements");
    }
    const uint64_t offset = accessor.byteOffset;
    if (offset > view->size || (count - 1) * stride + element_size > view->size - offset) {
      return make_error(ErrorCode::corrupt, label + ": " + std::to_string(count) + " elements at byteOffset " +
                                                std::to_string(offset) + " with stride " + std::to_string(stride) +
                                                " run past bufferView " + std::to_string(accessor.bufferView) + " (" +
                                                std::to_string(view->size) + " bytes)");
    }
    result.values.resize(count * components);
    decode_elements(view->data + offset, count, stride, components, component_size, component_type, accessor.normalized,
                    result.values.data());
  } else {
    if (!accessor.sparse.isSparse) return make_error(ErrorCode::corrupt, label + ": neither a bufferView nor sparse values");
    result.values.assign(count * components, 0.0);  // a sparse accessor without bufferView starts from zeros
  }
  if (accessor.sparse.isSparse) CODDYAC_TRY(apply_sparse(model, accessor, label, components, component_size, result));
  return result;
}

Result<std::vector<uint8_t>> read_buffer_view_bytes(const tinygltf::Model& model, int index, const std::string& what) {
  auto view = view_range(model, index, what);
  if (!view) return view.error();
  return std::vector<uint8_t>(view->data, view->data + view->size);
}

}  // namespace coddyac::cooker::gltf_detail
