// The one translation unit with the stb_image / stb_image_write implementations.
#include "image_codec.h"

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstring>
#include <filesystem>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wall"
#pragma GCC diagnostic ignored "-Wextra"
#pragma GCC diagnostic ignored "-Wpedantic"
#pragma GCC diagnostic ignored "-Wshadow"
#pragma GCC diagnostic ignored "-Wcast-align"
#pragma GCC diagnostic ignored "-Wnull-dereference"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wdouble-promotion"
#define STBI_ONLY_PNG
#define STBI_ONLY_JPEG
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#pragma GCC diagnostic pop

namespace coddyac::player {

constexpr int kMaxImageSide = 16384;

Result<RgbaImage> decode_image(std::span<const uint8_t> encoded) {
  if (encoded.empty() || encoded.size() > size_t(INT_MAX))
    return make_error(ErrorCode::invalid_argument, "image: empty or too large");
  int width = 0, height = 0, channels = 0;
  if (!stbi_info_from_memory(encoded.data(), int(encoded.size()), &width, &height, &channels))
    return make_error(ErrorCode::corrupt, std::string("image: ") + stbi_failure_reason());
  if (width <= 0 || height <= 0 || width > kMaxImageSide || height > kMaxImageSide)
    return make_error(ErrorCode::limit_exceeded, "image: " + std::to_string(width) + "x" + std::to_string(height) +
                                                     " is beyond the player's limit");
  stbi_uc* pixels = stbi_load_from_memory(encoded.data(), int(encoded.size()), &width, &height, &channels, 4);
  if (!pixels) return make_error(ErrorCode::corrupt, std::string("image: ") + stbi_failure_reason());
  RgbaImage image;
  image.width = uint32_t(width);
  image.height = uint32_t(height);
  image.pixels.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
  stbi_image_free(pixels);
  return image;
}

Result<RgbaImage> read_png(const std::string& path) {
  int width = 0, height = 0, channels = 0;
  stbi_uc* pixels = stbi_load(path.c_str(), &width, &height, &channels, 4);
  if (!pixels) return make_error(ErrorCode::io, path + ": " + stbi_failure_reason());
  RgbaImage image;
  image.width = uint32_t(width);
  image.height = uint32_t(height);
  image.pixels.assign(pixels, pixels + size_t(width) * size_t(height) * 4);
  stbi_image_free(pixels);
  return image;
}

Result<void> write_png(const std::string& path, const RgbaImage& image) {
  if (image.pixels.size() != size_t(image.width) * image.height * 4 || image.width == 0)
    return make_error(ErrorCode::invalid_argument, path + ": image size does not match its pixels");
  // stb's encoder counts bytes in int: its filtered rows (4 W + 1 bytes each) must stay below that.
  if ((uint64_t(image.width) * 4 + 1) * image.height > uint64_t(INT_MAX) / 2)
    return make_error(ErrorCode::limit_exceeded, path + ": " + std::to_string(image.width) + "x" +
                                                     std::to_string(image.height) + " is too large for a PNG here");
  int length = 0;
  unsigned char* encoded =
      stbi_write_png_to_mem(image.pixels.data(), int(image.width * 4), int(image.width), int(image.height), 4, &length);
  if (!encoded || length <= 0) {
    STBIW_FREE(encoded);
    return make_error(ErrorCode::out_of_memory, path + ": could not encode the PNG");
  }
  // Complete or nothing: a temporary beside it, every write and the close checked, then renamed.
  // A path that exists and is no regular file (a pipe, /dev/stdout) is written in place.
  std::error_code ec;
  const std::filesystem::file_status status = std::filesystem::status(path, ec);
  const bool in_place = std::filesystem::exists(status) && !std::filesystem::is_regular_file(status);
  const std::string temporary = in_place ? path : path + ".tmp";
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  bool written = file && std::fwrite(encoded, 1, size_t(length), file) == size_t(length);
  if (file) written = std::fclose(file) == 0 && written;
  STBIW_FREE(encoded);
  if (!written || (!in_place && std::rename(temporary.c_str(), path.c_str()) != 0)) {
    const int error = errno;
    if (!in_place) std::remove(temporary.c_str());
    return make_error(ErrorCode::io, path + ": could not write the PNG: " + std::strerror(error));
  }
  return {};
}

}  // namespace coddyac::player
