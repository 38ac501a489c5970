#include "import/gltf/gltf_materials.h"

#include "import/gltf/accessor_reader.h"

#include <cmath>
#include <cstring>
#include <map>

namespace coddyac::cooker::gltf_detail {
namespace {

std::string sniff_mime_type(const std::vector<uint8_t>& bytes) {
  static const uint8_t png[8] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (bytes.size() >= 8 && std::memcmp(bytes.data(), png, 8) == 0) return "image/png";
  if (bytes.size() >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) return "image/jpeg";
  return "";
}

Result<SourceImage> read_image(const tinygltf::Model& model, size_t index) {
  const tinygltf::Image& image = model.images[index];
  SourceImage result;
  result.name = !image.name.empty() ? image.name : (image.uri.rfind("data:", 0) == 0 ? "image " + std::to_string(index) : image.uri);
  const std::string label = "image " + std::to_string(index) + " ('" + result.name + "')";
  if (image.bufferView >= 0) {
    auto bytes = read_buffer_view_bytes(model, image.bufferView, label);
    if (!bytes) return bytes.error();
    result.encoded = std::move(bytes.value());
  } else {
    result.encoded.assign(image.image.begin(), image.image.end());
  }
  if (result.encoded.empty()) return make_error(ErrorCode::io, label + " could not be read");
  const std::string sniffed = sniff_mime_type(result.encoded);
  if (sniffed.empty()) {
    return make_error(ErrorCode::unsupported, label + " is not a PNG or JPEG file (mime type '" + image.mimeType + "')");
  }
  result.mime_type = sniffed;
  return result;
}

}  // namespace

Result<void> import_materials(const tinygltf::Model& model, const std::vector<int32_t>& gltf_triangle_material,
                              SourceAnimation& out) {
  std::map<int, int32_t> image_slot;  // glTF image index -> index in out.images
  for (size_t m = 0; m < model.materials.size(); ++m) {
    const tinygltf::Material& material = model.materials[m];
    const std::string label = "material " + std::to_string(m);
    SourceMaterial result;
    result.name = material.name;
    const std::vector<double>& factor = material.pbrMetallicRoughness.baseColorFactor;
    if (!factor.empty()) {
      if (factor.size() != 4) return make_error(ErrorCode::corrupt, label + ": baseColorFactor has " + std::to_string(factor.size()) + " numbers");
      for (size_t c = 0; c < 4; ++c) {
        if (!std::isfinite(factor[c])) return make_error(ErrorCode::corrupt, label + ": baseColorFactor is not finite");
        result.base_color_factor[c] = float(factor[c]);
      }
    }
    const int texture = material.pbrMetallicRoughness.baseColorTexture.index;
    if (texture >= 0) {
      if (size_t(texture) >= model.textures.size()) {
        return make_error(ErrorCode::corrupt, label + " names texture " + std::to_string(texture) + ", which does not exist");
      }
      if (material.pbrMetallicRoughness.baseColorTexture.texCoord != 0) {
        out.warnings.push_back(label + ": its base colour texture uses TEXCOORD_" +
                               std::to_string(material.pbrMetallicRoughness.baseColorTexture.texCoord) +
                               ", only TEXCOORD_0 is kept");
      }
      const int source = model.textures[size_t(texture)].source;
      if (source < 0) {
        out.warnings.push_back(label + ": texture " + std::to_string(texture) + " has no PNG/JPEG source: dropped");
      } else if (size_t(source) >= model.images.size()) {
        return make_error(ErrorCode::corrupt, "texture " + std::to_string(texture) + " names image " + std::to_string(source) +
                                                  ", which does not exist");
      } else {
        auto slot = image_slot.find(source);
        if (slot == image_slot.end()) {
          auto image = read_image(model, size_t(source));
          if (!image) return image.error();
          slot = image_slot.emplace(source, int32_t(out.images.size())).first;
          out.images.push_back(std::move(image.value()));
        }
        result.base_color_image = slot->second;
      }
    }
    out.materials.push_back(std::move(result));
  }

  int32_t default_material = -1;
  out.triangle_material.reserve(gltf_triangle_material.size());
  for (int32_t material : gltf_triangle_material) {
    if (material < 0) {
      if (default_material < 0) {
        default_material = int32_t(out.materials.size());
        SourceMaterial fallback;
        fallback.name = "default";
        out.materials.push_back(fallback);
      }
      material = default_material;
    }
    out.triangle_material.push_back(uint32_t(material));
  }
  return {};
}

}  // namespace coddyac::cooker::gltf_detail
