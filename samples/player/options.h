// Command line of coddyac-player (see usage() for the text).
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::player {

struct PlaylistEntry {
  std::string path;  // empty for the procedural demo
  std::string label;
};

struct Options {
  std::vector<PlaylistEntry> entries;  // files, then the playlist file's lines, then the demo
  bool headless = false;
  bool validate = false;
  bool overlay_in_headless = false;
  bool fixed_step = false;  // playing advances exactly one clip frame per rendered frame
  bool points = false;
  uint32_t width = 1280, height = 720;
  bool size_given = false;
  uint32_t first_frame = 0, last_frame = 0;  // --frames A:B (inclusive)
  bool frames_given = false;
  uint32_t clip = 0;
  uint32_t quality = 0;
  uint32_t sheet_frames = 4;
  std::string out_dir;
  std::string contact_sheet;
  std::string script;
  int64_t max_frames = -1;
  bool provoke_validation_error = false;  // tests: prove that --validate catches misuse
};

const char* usage();
// Parses argv; reads the playlist file. Errors name the offending argument.
Result<Options> parse_options(int argc, char** argv);
// Reads a playlist: one path per line, relative to the playlist's folder; '#' comments.
Result<std::vector<PlaylistEntry>> read_playlist(const std::string& path);

}  // namespace coddyac::player
