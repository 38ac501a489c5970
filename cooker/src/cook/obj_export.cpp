#include <coddyac/cooker/obj_export.h>

#include <charconv>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sys/stat.h>
#include <system_error>

namespace coddyac::cooker {

namespace fs = std::filesystem;

std::string obj_text(std::span<const float> positions, std::span<const uint32_t> triangles) {
  std::string text;
  text.reserve(positions.size() * 12 + triangles.size() * 8);
  char buffer[64];
  for (size_t v = 0; v + 2 < positions.size(); v += 3) {
    text += 'v';
    for (int k = 0; k < 3; ++k) {
      auto result = std::to_chars(buffer, buffer + sizeof buffer, positions[v + size_t(k)]);
      text += ' ';
      text.append(buffer, result.ptr);
    }
    text += '\n';
  }
  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    text += 'f';
    for (int k = 0; k < 3; ++k) {
      auto result = std::to_chars(buffer, buffer + sizeof buffer, uint64_t(triangles[t + size_t(k)]) + 1);
      text += ' ';
      text.append(buffer, result.ptr);
    }
    text += '\n';
  }
  return text;
}

namespace {

bool holds_only_obj_files(const fs::path& directory) {
  std::error_code error;
  for (const fs::directory_entry& entry : fs::directory_iterator(directory, error)) {
    if (entry.is_directory(error)) {
      if (!holds_only_obj_files(entry.path())) return false;
    } else if (!entry.is_regular_file(error) || entry.path().extension() != ".obj") {
      return false;
    }
  }
  return !error;
}

}  // namespace

Result<StagingDirectory> StagingDirectory::create(const std::string& target) {
  fs::path path = fs::path(target).lexically_normal();
  if (path.has_filename() == false) path = path.parent_path();
  std::error_code error;
  if (fs::exists(path, error)) {
    if (!fs::is_directory(path, error)) return make_error(ErrorCode::io, target + ": exists and is not a directory");
    if (!holds_only_obj_files(path)) {
      return make_error(ErrorCode::io, target + ": exists and holds files other than .obj frames; not replacing it");
    }
  }
  fs::path parent = path.parent_path();
  if (parent.empty()) parent = ".";
  if (!fs::is_directory(parent, error)) return make_error(ErrorCode::io, parent.string() + ": no such directory");
  std::string name = ".";
  name.append(path.filename().string());
  name.append(".tmp-XXXXXX");
  std::string pattern = (parent / name).string();
  if (!mkdtemp(pattern.data())) return make_error(ErrorCode::io, target + ": cannot create a temporary directory");
  return StagingDirectory(path.string(), pattern);
}

StagingDirectory::StagingDirectory(StagingDirectory&& other) noexcept
    : target_(std::move(other.target_)), staging_(std::move(other.staging_)) {
  other.staging_.clear();
}

StagingDirectory::~StagingDirectory() {
  if (!staging_.empty()) {
    std::error_code error;
    fs::remove_all(staging_, error);
  }
}

Result<void> StagingDirectory::write_file(const std::string& relative_path, std::string_view contents) {
  fs::path path = fs::path(staging_) / relative_path;
  std::error_code error;
  fs::create_directories(path.parent_path(), error);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(contents.data(), std::streamsize(contents.size()));
  out.close();
  if (!out) return make_error(ErrorCode::io, (fs::path(target_) / relative_path).string() + ": write failed");
  return {};
}

Result<void> StagingDirectory::commit() {
  std::error_code error;
  // mkdtemp made the directory private; the output gets the usual permissions (less the umask).
  mode_t mask = umask(0);
  umask(mask);
  fs::permissions(staging_, fs::perms(0777 & ~mask), error);
  std::string old;
  if (fs::exists(target_, error)) {
    // Move the earlier output aside first, so that a failed rename leaves it in place.
    old = staging_ + ".old";
    fs::rename(target_, old, error);
    if (error) return make_error(ErrorCode::io, target_ + ": cannot replace: " + error.message());
  }
  fs::rename(staging_, target_, error);
  if (error) {
    if (!old.empty()) fs::rename(old, target_, error);
    return make_error(ErrorCode::io, target_ + ": cannot rename the output into place");
  }
  staging_.clear();
  if (!old.empty()) fs::remove_all(old, error);
  return {};
}

}  // namespace coddyac::cooker
