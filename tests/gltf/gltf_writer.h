// Small glTF files written by the tests: a binary buffer with one bufferView per accessor, and
// the rest of the JSON (meshes, nodes, animations, ...) given as text by each test.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace coddyac::test {

// A folder under the system temp directory, removed with everything in it at the end.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("coddyac_gltf_test_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

inline void write_bytes(const std::string& path, const std::vector<uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

inline void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

class GltfWriter {
 public:
  static constexpr int kByte = 5120, kUnsignedByte = 5121, kShort = 5122, kUnsignedShort = 5123, kUnsignedInt = 5125,
                       kFloat = 5126;

  // Appends `values` as one bufferView and one accessor; returns the accessor's index.
  int floats(const std::vector<float>& values, const std::string& type) {
    return add(values.data(), values.size() * 4, kFloat, type, values.size() / components(type));
  }
  int u16(const std::vector<uint16_t>& values, const std::string& type) {
    return add(values.data(), values.size() * 2, kUnsignedShort, type, values.size() / components(type));
  }
  int u32(const std::vector<uint32_t>& values, const std::string& type) {
    return add(values.data(), values.size() * 4, kUnsignedInt, type, values.size() / components(type));
  }
  int i16_normalized(const std::vector<int16_t>& values, const std::string& type) {
    return add(values.data(), values.size() * 2, kShort, type, values.size() / components(type), ",\"normalized\":true");
  }
  // Raw bytes as a bufferView only (for images); returns the bufferView's index.
  int view(const std::vector<uint8_t>& bytes) {
    align();
    const size_t offset = bin_.size();
    bin_.insert(bin_.end(), bytes.begin(), bytes.end());
    views_.push_back("{\"buffer\":0,\"byteOffset\":" + std::to_string(offset) + ",\"byteLength\":" + std::to_string(bytes.size()) + "}");
    return int(views_.size()) - 1;
  }
  // An accessor given as JSON text (for sparse accessors and deliberately broken ones).
  int accessor_json(const std::string& json) {
    accessors_.push_back(json);
    return int(accessors_.size()) - 1;
  }
  int view_json(const std::string& json) {
    views_.push_back(json);
    return int(views_.size()) - 1;
  }

  std::vector<uint8_t>& bin() { return bin_; }
  const std::vector<uint8_t>& bin() const { return bin_; }
  std::vector<std::string>& accessors() { return accessors_; }

  // The .gltf text: `rest` is the JSON members after the buffer tables, e.g. "\"nodes\":[...]".
  std::string json(const std::string& rest, const std::string& buffer_uri = "data.bin") const {
    std::string text = "{\"asset\":{\"version\":\"2.0\"},\"buffers\":[{\"byteLength\":" + std::to_string(bin_.size());
    if (!buffer_uri.empty()) text += ",\"uri\":\"" + buffer_uri + "\"";
    text += "}],\"bufferViews\":[" + join(views_) + "],\"accessors\":[" + join(accessors_) + "]";
    if (!rest.empty()) text += "," + rest;
    return text + "}";
  }

  // Writes name.gltf and data.bin into `dir`; returns the .gltf path.
  std::string write(const TempDir& dir, const std::string& rest, const std::string& name = "test.gltf") const {
    write_bytes(dir.file("data.bin"), bin_);
    write_text(dir.file(name), json(rest));
    return dir.file(name);
  }

  // The same asset as a GLB with the buffer in its BIN chunk.
  std::vector<uint8_t> glb(const std::string& rest) const {
    std::string text = json(rest, "");
    while (text.size() % 4 != 0) text += ' ';
    std::vector<uint8_t> bin = bin_;
    while (bin.size() % 4 != 0) bin.push_back(0);
    std::vector<uint8_t> out{'g', 'l', 'T', 'F'};
    auto u32le = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    u32le(2);
    u32le(uint32_t(12 + 8 + text.size() + 8 + bin.size()));
    u32le(uint32_t(text.size()));
    u32le(0x4E4F534Au);
    out.insert(out.end(), text.begin(), text.end());
    u32le(uint32_t(bin.size()));
    u32le(0x004E4942u);
    out.insert(out.end(), bin.begin(), bin.end());
    return out;
  }

  static size_t components(const std::string& type) {
    if (type == "SCALAR") return 1;
    if (type == "VEC2") return 2;
    if (type == "VEC3") return 3;
    if (type == "VEC4") return 4;
    if (type == "MAT4") return 16;
    return 1;
  }

 private:
  void align() {
    while (bin_.size() % 4 != 0) bin_.push_back(0);
  }
  int add(const void* data, size_t bytes, int component_type, const std::string& type, size_t count, const std::string& extra = "") {
    std::vector<uint8_t> raw(bytes);
    if (bytes > 0) std::memcpy(raw.data(), data, bytes);
    const int v = view(raw);
    accessors_.push_back("{\"bufferView\":" + std::to_string(v) + ",\"componentType\":" + std::to_string(component_type) +
                         ",\"count\":" + std::to_string(count) + ",\"type\":\"" + type + "\"" + extra + "}");
    return int(accessors_.size()) - 1;
  }
  static std::string join(const std::vector<std::string>& items) {
    std::string text;
    for (size_t i = 0; i < items.size(); ++i) text += (i ? "," : "") + items[i];
    return text;
  }

  std::vector<uint8_t> bin_;
  std::vector<std::string> views_;
  std::vector<std::string> accessors_;
};

// "[a,b,c]" of integers, for JSON text.
inline std::string json_list(const std::vector<int>& values) {
  std::string text = "[";
  for (size_t i = 0; i < values.size(); ++i) text += (i ? "," : "") + std::to_string(values[i]);
  return text + "]";
}

}  // namespace coddyac::test
