// Per-frame OBJ sequence import: a directory of .obj files, one per frame, sharing connectivity.
#pragma once

#include <coddyac/cooker/source_animation.h>
#include <coddyac/result.h>

#include <functional>
#include <string>

namespace coddyac::cooker {

struct ObjSequenceOptions {
  float frames_per_second = 30.0f;
  std::string clip_name;  // empty: the directory's name
  // Called after each frame is read (frames_read, frames_total), on the calling thread; may be empty.
  std::function<void(uint32_t, uint32_t)> progress;
  // Threads that read and parse frames (a few at a time, in file order). The result, and the
  // error for a bad sequence, are the same for any count.
  uint32_t threads = 1;
  // The positions of all frames together (refused beyond, before they are read), and the
  // vertices and triangles of a frame (a .cmp reader's limits, AssetLimits).
  uint64_t max_position_bytes = 2ull << 30;
  uint32_t max_vertices = 1u << 24;
  uint32_t max_triangles = 1u << 25;
};

// Reads every *.obj (any case) in `directory`, in natural numeric order of the file names (2.obj before
// 10.obj), as the frames of one clip. Faces with more than 3 vertices are fanned into triangles.
// Every frame must have the same vertex count and faces as the first: otherwise the error names
// the first frame that differs. Positions must be finite.
Result<SourceAnimation> import_obj_sequence(const std::string& directory, const ObjSequenceOptions& options = {});

}  // namespace coddyac::cooker
