// Writing OBJ frames, and directories of output files that appear complete or not at all.
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <span>
#include <string>

namespace coddyac::cooker {

// An OBJ file's text: `v x y z` per vertex (shortest form that reads back to the same float)
// and `f a b c` per triangle (1-based).
std::string obj_text(std::span<const float> positions, std::span<const uint32_t> triangles);

// Output directory built under a temporary name next to the target and renamed into place by
// commit(); destroyed without commit(), it is removed. A target that exists is replaced only if
// it holds nothing but .obj files (and folders of them): an earlier output, never user data.
class StagingDirectory {
 public:
  static Result<StagingDirectory> create(const std::string& target);
  StagingDirectory(StagingDirectory&& other) noexcept;
  StagingDirectory& operator=(StagingDirectory&&) = delete;
  StagingDirectory(const StagingDirectory&) = delete;
  ~StagingDirectory();

  // Writes `relative_path` (subfolders are created) inside the staging directory.
  Result<void> write_file(const std::string& relative_path, std::string_view contents);
  Result<void> commit();

 private:
  StagingDirectory(std::string target, std::string staging) : target_(std::move(target)), staging_(std::move(staging)) {}
  std::string target_;
  std::string staging_;  // empty once committed or moved from
};

}  // namespace coddyac::cooker
