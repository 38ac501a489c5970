// Per-frame OBJ sequence import (cooker/include/coddyac/cooker/obj_import.h).
#include <coddyac/cooker/obj_import.h>

#include "cook/natural_order.h"
#include "geometry/parallel_for.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string_view>

namespace coddyac::cooker {

namespace {

namespace fs = std::filesystem;

struct ObjFrame {
  std::vector<float> positions;           // 3 per vertex
  std::vector<float> texcoords;           // 2 per vt line
  std::vector<uint32_t> triangles;        // 0-based, fanned
  std::vector<int64_t> triangle_texcoord;  // per corner: vt index or -1
};

// "'text'" (built by appending: GCC 12 misreports `"literal" + std::string(...)` under -Wrestrict).
std::string quoted(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '\'';
  out.append(text);
  out += '\'';
  return out;
}

std::string_view next_token(std::string_view& line) {
  size_t start = line.find_first_not_of(" \t\r");
  if (start == std::string_view::npos) {
    line = {};
    return {};
  }
  size_t end = line.find_first_of(" \t\r", start);
  std::string_view token = line.substr(start, end == std::string_view::npos ? std::string_view::npos : end - start);
  line = end == std::string_view::npos ? std::string_view{} : line.substr(end);
  return token;
}

// OBJ indices are 1-based, or negative relative to the elements read so far.
bool resolve_index(std::string_view text, size_t count, int64_t& index) {
  int64_t value = 0;
  auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (error != std::errc() || end != text.data() + text.size() || value == 0) return false;
  index = value > 0 ? value - 1 : int64_t(count) + value;
  return index >= 0 && uint64_t(index) < count;
}

// ".obj" in any case (files from Windows tools are often ".OBJ").
bool is_obj_name(std::string_view extension) {
  return extension.size() == 4 && extension[0] == '.' && (extension[1] | 0x20) == 'o' && (extension[2] | 0x20) == 'b' &&
         (extension[3] | 0x20) == 'j';
}

enum class Coordinate { ok, not_a_number, not_finite, out_of_range };

// A coordinate as a float: parsed as a double and rounded, so that values below the float range
// become 0 or subnormal (as any OBJ reader would have it) while values above it are refused.
Coordinate parse_coordinate(std::string_view token, float& value) {
  std::string_view digits = !token.empty() && token[0] == '+' ? token.substr(1) : token;
  double parsed = 0.0;
  auto [ptr, error] = std::from_chars(digits.data(), digits.data() + digits.size(), parsed);
  if (ptr != digits.data() + digits.size() || (error != std::errc() && error != std::errc::result_out_of_range))
    return Coordinate::not_a_number;
  if (error == std::errc::result_out_of_range) {
    // Beyond double: below it (a negative exponent) is zero, above it out of range.
    const size_t e = digits.find_first_of("eE");
    if (e == std::string_view::npos || e + 1 >= digits.size() || digits[e + 1] != '-') return Coordinate::out_of_range;
    value = !digits.empty() && digits[0] == '-' ? -0.0f : 0.0f;
    return Coordinate::ok;
  }
  if (!std::isfinite(parsed)) return Coordinate::not_finite;
  value = float(parsed);  // rounds to nearest: infinite only beyond the largest float's half step
  return std::isfinite(value) ? Coordinate::ok : Coordinate::out_of_range;
}

Result<ObjFrame> parse_obj(const std::string& name, const std::string& text, bool want_texcoords) {
  ObjFrame frame;
  std::vector<uint32_t> face;
  std::vector<int64_t> face_texcoord;
  size_t line_number = 0;
  size_t position = 0;
  auto fail = [&](const std::string& what) {
    return make_error(ErrorCode::corrupt, name + ":" + std::to_string(line_number) + ": " + what);
  };
  while (position < text.size()) {
    size_t end = text.find('\n', position);
    if (end == std::string::npos) end = text.size();
    std::string_view line(text.data() + position, end - position);
    position = end + 1;
    ++line_number;
    std::string_view keyword = next_token(line);
    if (keyword == "v" || (keyword == "vt" && want_texcoords)) {
      int wanted = keyword == "v" ? 3 : 2;
      std::vector<float>& out = keyword == "v" ? frame.positions : frame.texcoords;
      for (int i = 0; i < wanted; ++i) {
        std::string_view token = next_token(line);
        if (token.empty() && keyword == "vt" && i == 1) {
          out.push_back(0.0f);  // "vt u": v defaults to 0
          continue;
        }
        if (token.empty()) return fail(std::string(keyword) + " line with fewer than " + std::to_string(wanted) + " numbers");
        float value = 0;
        switch (parse_coordinate(token, value)) {
          case Coordinate::ok: break;
          case Coordinate::not_a_number: return fail(quoted(token) + " is not a number");
          case Coordinate::not_finite: return fail("coordinate " + quoted(token) + " is not finite");
          case Coordinate::out_of_range: return fail("coordinate " + quoted(token) + " is beyond the float range");
        }
        out.push_back(value);
      }
    } else if (keyword == "f") {
      face.clear();
      face_texcoord.clear();
      const size_t vertex_count = frame.positions.size() / 3;
      for (std::string_view token = next_token(line); !token.empty(); token = next_token(line)) {
        size_t slash = token.find('/');
        int64_t index = 0;
        if (!resolve_index(token.substr(0, slash), vertex_count, index)) {
          return fail("face index " + quoted(token) + " is not a vertex of the file");
        }
        face.push_back(uint32_t(index));
        int64_t texcoord = -1;
        if (slash != std::string_view::npos && want_texcoords) {
          std::string_view rest = token.substr(slash + 1);
          std::string_view vt = rest.substr(0, rest.find('/'));
          if (!vt.empty() && !resolve_index(vt, frame.texcoords.size() / 2, texcoord)) {
            return fail("texture coordinate index " + quoted(token) + " out of range");
          }
        }
        face_texcoord.push_back(texcoord);
      }
      if (face.size() < 3) return fail("face with fewer than 3 vertices");
      for (size_t i = 1; i + 1 < face.size(); ++i) {
        frame.triangles.insert(frame.triangles.end(), {face[0], face[i], face[i + 1]});
        frame.triangle_texcoord.insert(frame.triangle_texcoord.end(), {face_texcoord[0], face_texcoord[i], face_texcoord[i + 1]});
      }
    }
    // Everything else (vn, g, o, s, usemtl, mtllib, comments) does not affect positions.
  }
  if (frame.positions.empty()) return make_error(ErrorCode::corrupt, name + ": no vertices");
  return frame;
}

Result<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return make_error(ErrorCode::io, path.string() + ": cannot open");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) return make_error(ErrorCode::io, path.string() + ": read failed");
  return std::move(text).str();
}

// Per-vertex texture coordinates from per-corner vt indices, when every corner has one and
// every vertex uses one value; otherwise none (the OBJ's seams would need split vertices).
std::vector<float> vertex_texcoords(const ObjFrame& frame, std::vector<std::string>& warnings) {
  if (frame.texcoords.empty()) return {};
  const size_t vertex_count = frame.positions.size() / 3;
  std::vector<int64_t> chosen(vertex_count, -1);
  for (size_t corner = 0; corner < frame.triangles.size(); ++corner) {
    int64_t vt = frame.triangle_texcoord[corner];
    uint32_t v = frame.triangles[corner];
    if (vt < 0) {
      warnings.push_back("some faces have no texture coordinates: texture coordinates dropped");
      return {};
    }
    if (chosen[v] >= 0 && (frame.texcoords[size_t(chosen[v]) * 2] != frame.texcoords[size_t(vt) * 2] ||
                           frame.texcoords[size_t(chosen[v]) * 2 + 1] != frame.texcoords[size_t(vt) * 2 + 1])) {
      warnings.push_back("a vertex has several texture coordinates (UV seam in the OBJ): texture coordinates dropped");
      return {};
    }
    chosen[v] = vt;
  }
  std::vector<float> texcoords(vertex_count * 2, 0.0f);
  for (size_t v = 0; v < vertex_count; ++v) {
    if (chosen[v] < 0) continue;
    texcoords[v * 2] = frame.texcoords[size_t(chosen[v]) * 2];
    texcoords[v * 2 + 1] = frame.texcoords[size_t(chosen[v]) * 2 + 1];
  }
  return texcoords;
}

}  // namespace

Result<SourceAnimation> import_obj_sequence(const std::string& directory, const ObjSequenceOptions& options) {
  std::error_code error;
  fs::path folder(directory);
  if (!fs::is_directory(folder, error)) return make_error(ErrorCode::io, directory + ": not a directory");
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, error)) {
    if (is_obj_name(entry.path().extension().string()) && entry.is_regular_file(error))
      names.push_back(entry.path().filename().string());
  }
  if (error) return make_error(ErrorCode::io, directory + ": cannot list: " + error.message());
  if (names.empty()) return make_error(ErrorCode::invalid_argument, directory + ": no .obj files");
  sort_naturally(names);
  if (!(options.frames_per_second > 0) || !std::isfinite(options.frames_per_second)) {
    return make_error(ErrorCode::invalid_argument, "frame rate must be positive");
  }

  SourceAnimation animation;
  SourceClip clip;
  clip.name = options.clip_name;
  if (clip.name.empty()) {
    fs::path normal = folder.lexically_normal();
    clip.name = (normal.has_filename() ? normal.filename() : normal.parent_path().filename()).string();
  }
  clip.frames_per_second = options.frames_per_second;
  clip.frame_count = uint32_t(names.size());

  const uint32_t total = uint32_t(names.size());
  auto display_name = [&](uint32_t f) {
    if (folder.filename().empty()) return (folder / names[f]).string();
    return (fs::path(folder.filename()) / names[f]).string();
  };
  auto read_frame = [&](uint32_t f) -> Result<ObjFrame> {
    try {
      auto text = read_text(folder / names[f]);
      if (!text) return text.error();
      return parse_obj(display_name(f), *text, f == 0);
    } catch (const std::bad_alloc&) {
      return make_error(ErrorCode::out_of_memory, display_name(f) + ": out of memory");
    }
  };
  // Frames are parsed a batch at a time on the threads, then checked and appended in order, so
  // the first bad frame is the one reported whatever the thread count, and at most a batch of
  // parsed frames is held besides the positions.
  const uint32_t threads = std::max(1u, options.threads);
  const uint32_t batch = threads == 1 ? 1 : 4 * threads;
  std::vector<std::optional<Result<ObjFrame>>> parsed(batch);
  for (uint32_t first = 0; first < total; first += batch) {
    const uint32_t count = std::min(batch, total - first);
    geometry_detail::parallel_for(count, threads, [&](size_t i) { parsed[i].emplace(read_frame(first + uint32_t(i))); });
    for (uint32_t i = 0; i < count; ++i) {
      const uint32_t f = first + i;
      Result<ObjFrame>& frame = *parsed[i];
      if (!frame) return frame.error();
      const std::string display = display_name(f);
      const uint32_t vertex_count = uint32_t(frame->positions.size() / 3);
      if (f == 0) {
        if (vertex_count > options.max_vertices || frame->triangles.size() / 3 > options.max_triangles) {
          return make_error(ErrorCode::limit_exceeded, display + ": " + std::to_string(vertex_count) +
                                                           " vertices and " + std::to_string(frame->triangles.size() / 3) +
                                                           " triangles, more than " + std::to_string(options.max_vertices) +
                                                           " and " + std::to_string(options.max_triangles));
        }
        if (uint64_t(total) * vertex_count * 3 * sizeof(float) > options.max_position_bytes) {
          return make_error(ErrorCode::limit_exceeded, std::to_string(total) + " frames of " + std::to_string(vertex_count) +
                                                           " vertices exceed max_position_bytes (" +
                                                           std::to_string(options.max_position_bytes) + ")");
        }
        animation.vertex_count = vertex_count;
        animation.texcoords = vertex_texcoords(*frame, animation.warnings);  // reads the faces: before they move
        animation.triangles = std::move(frame->triangles);
        animation.positions.reserve(size_t(total) * vertex_count * 3);
      } else {
        if (vertex_count != animation.vertex_count) {
          return make_error(ErrorCode::corrupt, display + ": " + std::to_string(vertex_count) + " vertices, expected " +
                                                    std::to_string(animation.vertex_count));
        }
        if (frame->triangles != animation.triangles) {
          size_t differs = 0;
          while (differs < frame->triangles.size() && differs < animation.triangles.size() &&
                 frame->triangles[differs] == animation.triangles[differs]) {
            ++differs;
          }
          return make_error(ErrorCode::corrupt, display + ": faces differ from the first frame's (" +
                                                    std::to_string(frame->triangles.size() / 3) + " triangles, expected " +
                                                    std::to_string(animation.triangles.size() / 3) +
                                                    "; first difference at triangle " + std::to_string(differs / 3) + ")");
        }
      }
      animation.positions.insert(animation.positions.end(), frame->positions.begin(), frame->positions.end());
      parsed[i].reset();
      if (options.progress) options.progress(f + 1, total);
    }
  }
  animation.clips.push_back(std::move(clip));
  return animation;
}

}  // namespace coddyac::cooker
