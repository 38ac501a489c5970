#include "import/gltf/gltf_loader.h"

#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <system_error>

namespace coddyac::cooker::gltf_detail {
namespace {

namespace fs = std::filesystem;

// What the file-system callbacks share: the folder external files must stay in, the size limit,
// and the first refusal (tinygltf only turns a failed image read into a warning, so the refusal
// is remembered here and reported whether or not tinygltf went on).
struct FileAccessPolicy {
  std::string folder;  // canonical, without a trailing '/'
  uint64_t max_file_bytes = 0;
  uint64_t max_total_bytes = 0;  // all files read, the .gltf/.glb included
  uint64_t total_bytes = 0;
  bool refused = false;
  Error refusal;

  void refuse(ErrorCode code, std::string message) {
    if (refused) return;
    refused = true;
    refusal = make_error(code, std::move(message));
  }
};

// "'text'" (built by appending: GCC 12 warns falsely on "'" + std::string under -O3).
std::string quoted(const std::string& text) {
  std::string result;
  result.reserve(text.size() + 2);
  result += '\'';
  result += text;
  result += '\'';
  return result;
}

bool has_parent_component(const std::string& relative) {
  size_t start = 0;
  while (start <= relative.size()) {
    size_t end = relative.find_first_of("/\\", start);
    if (end == std::string::npos) end = relative.size();
    if (relative.compare(start, end - start, "..") == 0 && end - start == 2) return true;
    start = end + 1;
  }
  return false;
}

// tinygltf joins the asset folder and the (URL-decoded) URI; anything not under our folder is a
// second lookup (relative to the working directory) that we never allow.
bool confined_path(FileAccessPolicy& policy, const std::string& joined, fs::path* resolved) {
  const std::string prefix = policy.folder + "/";
  if (joined.compare(0, prefix.size(), prefix) != 0) return false;
  const std::string uri = joined.substr(prefix.size());
  const bool absolute = uri.empty() || uri[0] == '/' || uri[0] == '\\' || (uri.size() > 1 && uri[1] == ':');
  if (absolute || has_parent_component(uri)) {
    policy.refuse(ErrorCode::corrupt, "external URI '" + uri + "' points outside the asset's folder");
    return false;
  }
  std::error_code ec;
  fs::path canonical = fs::weakly_canonical(fs::path(joined), ec);
  if (ec) return false;
  const std::string text = canonical.string();
  if (text.compare(0, prefix.size(), prefix) != 0) {  // a symbolic link leading out
    policy.refuse(ErrorCode::corrupt, "external URI '" + uri + "' resolves outside the asset's folder");
    return false;
  }
  *resolved = canonical;
  return true;
}

bool policy_file_exists(const std::string& path, void* user) {
  auto& policy = *static_cast<FileAccessPolicy*>(user);
  fs::path resolved;
  if (!confined_path(policy, path, &resolved)) return false;
  std::error_code ec;
  return fs::is_regular_file(resolved, ec);
}

std::string policy_expand_path(const std::string& path, void*) { return path; }

// Reads a whole regular file of at most max_bytes. Used for the main file and external files.
Result<std::vector<unsigned char>> read_file_limited(const fs::path& path, uint64_t max_bytes) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return make_error(ErrorCode::io, quoted(path.string()) + " is not a readable file");
  const uint64_t size = fs::file_size(path, ec);
  if (ec) return make_error(ErrorCode::io, "cannot get the size of '" + path.string() + "': " + ec.message());
  if (size > max_bytes) {
    return make_error(ErrorCode::limit_exceeded, quoted(path.string()) + " is " + std::to_string(size) +
                                                     " bytes, more than max_file_bytes (" + std::to_string(max_bytes) + ")");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::io, "cannot open '" + path.string() + "'");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (size > 0) in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size));
  if (!in || static_cast<uint64_t>(in.gcount()) != size) return make_error(ErrorCode::io, "cannot read '" + path.string() + "'");
  return bytes;
}

bool policy_read_file(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  auto& policy = *static_cast<FileAccessPolicy*>(user);
  fs::path resolved;
  if (!confined_path(policy, path, &resolved)) {
    if (err) *err += "refused";
    return false;
  }
  auto bytes = read_file_limited(resolved, policy.max_file_bytes);
  if (bytes && bytes->size() > policy.max_total_bytes - policy.total_bytes) {
    // Many URIs can name one large file: the total is bounded too.
    bytes = make_error(ErrorCode::limit_exceeded, quoted(path) + ": the files read come to more than max_total_file_bytes (" +
                                                      std::to_string(policy.max_total_bytes) + ")");
  }
  if (!bytes) {
    policy.refuse(bytes.error().code, bytes.error().message);
    if (err) *err += bytes.error().message;
    return false;
  }
  policy.total_bytes += bytes->size();
  *out = std::move(bytes.value());
  return true;
}

bool policy_write_file(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "writing is not allowed";
  return false;
}

// Keeps the encoded bytes instead of decoding pixels. For images in a bufferView tinygltf hands
// over a pointer it has not range-checked: those bytes are not touched here, the importer reads
// the bufferView itself after checking it.
bool keep_encoded_image(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                        const unsigned char* bytes, int size, void*) {
  image->as_is = true;
  if (image->bufferView >= 0) return true;
  if (size > 0 && bytes != nullptr) image->image.assign(bytes, bytes + size);
  return true;
}

uint32_t read_u32le(const unsigned char* p) {
  return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
}

// Checks the GLB header and chunk table against the bytes present (tinygltf's checks are partial).
Result<void> check_glb_layout(const std::vector<unsigned char>& bytes) {
  const uint64_t size = bytes.size();
  if (size < 20) return make_error(ErrorCode::truncated, "GLB: " + std::to_string(size) + " bytes, shorter than its 20-byte header");
  const uint32_t version = read_u32le(&bytes[4]);
  const uint32_t length = read_u32le(&bytes[8]);
  if (version != 2) return make_error(ErrorCode::unsupported, "GLB container version " + std::to_string(version) + " (only 2 is supported)");
  if (length > size) {
    return make_error(ErrorCode::truncated, "GLB declares " + std::to_string(length) + " bytes but the file has " + std::to_string(size));
  }
  const uint64_t json_length = read_u32le(&bytes[12]);
  const uint32_t json_type = read_u32le(&bytes[16]);
  if (json_type != 0x4E4F534Au) return make_error(ErrorCode::corrupt, "GLB: the first chunk is not JSON");
  if (json_length == 0 || 20 + json_length > length) {
    return make_error(ErrorCode::truncated, "GLB: the JSON chunk (" + std::to_string(json_length) + " bytes) does not fit in the " +
                                               std::to_string(length) + " declared bytes");
  }
  uint64_t offset = 20 + json_length;
  if (offset < length) {
    if (offset + 8 > length) return make_error(ErrorCode::truncated, "GLB: the BIN chunk header is cut off");
    const uint64_t bin_length = read_u32le(&bytes[offset]);
    if (offset + 8 + bin_length > length) {
      return make_error(ErrorCode::truncated, "GLB: the BIN chunk declares " + std::to_string(bin_length) + " bytes, only " +
                                                  std::to_string(length - offset - 8) + " present");
    }
  }
  return {};
}

// tinygltf's JSON parser recurses once per nesting level, so a file of deeply nested arrays or
// objects (e.g. in `extras`) overflows the stack inside the library. Real glTF needs a depth of about
// ten; refuse anything deeper than this before tinygltf sees it.
constexpr uint32_t kMaxJsonNesting = 256;

Result<void> check_json_nesting(const unsigned char* text, size_t size) {
  uint32_t depth = 0;
  bool in_string = false, escaped = false;
  for (size_t i = 0; i < size; ++i) {
    const unsigned char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonNesting) {
        return make_error(ErrorCode::limit_exceeded, "JSON nested deeper than " + std::to_string(kMaxJsonNesting) +
                                                         " levels (at byte " + std::to_string(i) + ")");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return {};
}

std::string trimmed(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r' || text.back() == ' ')) text.pop_back();
  for (char& c : text) {
    if (c == '\n') c = ';';
  }
  return text;
}

}  // namespace

Result<LoadedModel> load_gltf_model(const std::string& path, uint64_t max_file_bytes, uint64_t max_total_bytes) {
  std::error_code ec;
  const fs::path file(path);
  if (!fs::exists(file, ec)) return make_error(ErrorCode::io, quoted(path) + " does not exist");
  auto bytes = read_file_limited(file, max_file_bytes);
  if (!bytes) return bytes.error();
  if (bytes->empty()) return make_error(ErrorCode::truncated, quoted(path) + " is empty");
  if (bytes->size() > std::numeric_limits<unsigned int>::max()) {
    return make_error(ErrorCode::limit_exceeded, quoted(path) + " is larger than 4 GiB");
  }

  FileAccessPolicy policy;
  fs::path folder = fs::weakly_canonical(fs::absolute(file, ec).parent_path(), ec);
  if (ec) return make_error(ErrorCode::io, "cannot resolve the folder of '" + path + "': " + ec.message());
  policy.folder = folder.string();
  while (policy.folder.size() > 1 && policy.folder.back() == '/') policy.folder.pop_back();
  policy.max_file_bytes = max_file_bytes;
  policy.max_total_bytes = max_total_bytes;
  policy.total_bytes = std::min<uint64_t>(bytes->size(), max_total_bytes);

  tinygltf::TinyGLTF loader;
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&policy_file_exists, &policy_expand_path, &policy_read_file, &policy_write_file, &policy});
  loader.SetImageLoader(&keep_encoded_image, nullptr);

  LoadedModel loaded;
  std::string err, warn;
  bool ok = false;
  const bool binary = bytes->size() >= 4 && std::memcmp(bytes->data(), "glTF", 4) == 0;
  if (binary) CODDYAC_TRY(check_glb_layout(*bytes));
  {
    // The JSON text: the whole file, or a GLB's first chunk (its layout was checked just above).
    const unsigned char* json = bytes->data() + (binary ? 20 : 0);
    const size_t json_size = binary ? read_u32le(&(*bytes)[12]) : bytes->size();
    if (Result<void> nesting = check_json_nesting(json, json_size); !nesting) {
      return make_error(nesting.error().code, quoted(path) + ": " + nesting.error().message);
    }
  }
  try {
    if (binary) {
      ok = loader.LoadBinaryFromMemory(&loaded.model, &err, &warn, bytes->data(), static_cast<unsigned int>(bytes->size()),
                                       policy.folder);
    } else {
      ok = loader.LoadASCIIFromString(&loaded.model, &err, &warn, reinterpret_cast<const char*>(bytes->data()),
                                      static_cast<unsigned int>(bytes->size()), policy.folder);
    }
  } catch (const std::exception& e) {
    return make_error(ErrorCode::corrupt, quoted(path) + ": glTF parse failure: " + e.what());
  }
  if (policy.refused) return policy.refusal;
  if (!ok) {
    return make_error(ErrorCode::corrupt, quoted(path) + ": " + (err.empty() ? std::string("glTF parse failure") : trimmed(err)));
  }
  if (!warn.empty()) loaded.warnings.push_back("tinygltf: " + trimmed(warn));
  return loaded;
}

}  // namespace coddyac::cooker::gltf_detail
