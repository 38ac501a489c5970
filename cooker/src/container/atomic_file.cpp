// Complete-or-nothing file output: temporary file in the target's directory, fsync, rename.
#include <coddyac/cooker/container_writer.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <filesystem>
#include <unistd.h>

namespace coddyac::cooker {

namespace {

// Writes `bytes` to a new temporary file beside `path`, flushed; returns its name.
Result<std::string> write_temporary(const std::string& path, std::span<const uint8_t> bytes) {
  std::filesystem::path target(path);
  std::filesystem::path directory = target.parent_path();
  if (directory.empty()) directory = ".";
  // ".NAME.tmp-XXXXXX", NAME cut short so that a name near the file system's limit (255 bytes)
  // still has a temporary beside it.
  std::string name = ".";
  name.append(target.filename().string().substr(0, 200));
  name.append(".tmp-XXXXXX");
  std::string temporary = (directory / name).string();
  int fd = mkstemp(temporary.data());
  if (fd < 0) return make_error(ErrorCode::io, path + ": cannot create a temporary file: " + std::strerror(errno));
  auto fail = [&](const char* what) {
    int error = errno;
    ::close(fd);
    ::unlink(temporary.c_str());
    return make_error(ErrorCode::io, path + ": " + what + ": " + std::strerror(error));
  };
  size_t written = 0;
  while (written < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      return fail("write failed");
    }
    written += size_t(n);
  }
  if (::fchmod(fd, 0644) != 0) return fail("chmod failed");
  if (::fsync(fd) != 0) return fail("fsync failed");
  if (::close(fd) != 0) {
    int error = errno;
    ::unlink(temporary.c_str());
    return make_error(ErrorCode::io, path + ": close failed: " + std::strerror(error));
  }
  return temporary;
}

}  // namespace

Result<void> write_file_atomically(const std::string& path, std::span<const uint8_t> bytes) {
  StagedFiles files;
  CODDYAC_TRY(files.stage(path, bytes));
  return files.commit();
}

StagedFiles::~StagedFiles() {
  for (const Staged& file : staged_) ::unlink(file.temporary.c_str());
}

Result<void> StagedFiles::stage(const std::string& path, std::span<const uint8_t> bytes) {
  Result<std::string> temporary = write_temporary(path, bytes);
  if (!temporary) return temporary.error();
  try {
    staged_.push_back(Staged{*temporary, path});
  } catch (...) {
    ::unlink(temporary->c_str());
    throw;
  }
  return {};
}

Result<void> StagedFiles::commit() {
  while (!staged_.empty()) {
    const Staged& file = staged_.front();
    if (std::rename(file.temporary.c_str(), file.path.c_str()) != 0) {
      const int error = errno;
      return make_error(ErrorCode::io, file.path + ": rename failed: " + std::strerror(error));
    }
    staged_.erase(staged_.begin());
  }
  return {};
}

}  // namespace coddyac::cooker
