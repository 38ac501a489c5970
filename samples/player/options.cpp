#include "options.h"

#include <charconv>
#include <filesystem>
#include <fstream>

namespace coddyac::player {

const char* usage() {
  return "usage: coddyac-player [options] [FILE.cmp ...]\n"
         "  --playlist FILE       more .cmp files, one per line (relative to FILE)\n"
         "  --demo                add the procedural demo animation to the playlist\n"
         "  --size WxH            window or headless frame size (default 1280x720, headless 256x256)\n"
         "  --clip N              clip to start with (default 0)\n"
         "  --points              start in point mode\n"
         "  --quality N           start at quality level N (0 best .. 3)\n"
         "  --validate            enable VK_LAYER_KHRONOS_validation; any message fails the run\n"
         "  --script CMDS|FILE    timed commands, e.g. \"0 play; 30 step +1; 60 quit\"\n"
         "  --max-frames N        exit after N rendered frames\n"
         "  --fixed-step          playback advances one clip frame per rendered frame\n"
         "  --headless            no window: render to PNG files\n"
         "  --frames A:B          headless: clip frames A..B inclusive (default 0:0)\n"
         "  --out DIR             headless: where the PNGs go (NAME_FRAME.png)\n"
         "  --overlay             headless: draw the text overlay too\n"
         "  --contact-sheet FILE  headless: several frames of every entry on one labelled image\n"
         "  --sheet-frames N      frames per entry on the contact sheet (default 4)\n"
         "  --provoke-validation-error  make one invalid Vulkan call (tests of --validate)\n";
}

namespace {

bool parse_u32(const std::string& s, uint32_t& out) {
  const char* end = s.data() + s.size();
  auto [ptr, ec] = std::from_chars(s.data(), end, out);
  return ec == std::errc() && ptr == end;
}

}  // namespace

Result<std::vector<PlaylistEntry>> read_playlist(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) return make_error(ErrorCode::io, path + ": not a playlist file");
  std::ifstream file(path);
  if (!file) return make_error(ErrorCode::io, path + ": cannot read the playlist");
  const std::filesystem::path base = std::filesystem::path(path).parent_path();
  std::vector<PlaylistEntry> entries;
  for (std::string line; std::getline(file, line);) {
    if (size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    while (!line.empty() && (line.back() == ' ' || line.back() == '\r' || line.back() == '\t')) line.pop_back();
    size_t start = line.find_first_not_of(" \t");
    if (start == std::string::npos) continue;
    std::filesystem::path entry = line.substr(start);
    if (entry.is_relative()) entry = base / entry;
    entries.push_back({entry.lexically_normal().string(), entry.stem().string()});
  }
  return entries;
}

Result<Options> parse_options(int argc, char** argv) {
  Options options;
  std::string playlist;
  bool demo = false;
  auto fail = [](const std::string& what) { return make_error(ErrorCode::invalid_argument, what); };
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    auto value = [&](std::string& out) -> bool {
      if (i + 1 >= argc) return false;
      out = argv[++i];
      return true;
    };
    std::string v;
    if (arg == "--help" || arg == "-h") {
      return make_error(ErrorCode::invalid_argument, "");
    } else if (arg == "--headless") {
      options.headless = true;
    } else if (arg == "--validate") {
      options.validate = true;
    } else if (arg == "--demo") {
      demo = true;
    } else if (arg == "--overlay") {
      options.overlay_in_headless = true;
    } else if (arg == "--fixed-step") {
      options.fixed_step = true;
    } else if (arg == "--provoke-validation-error") {
      options.provoke_validation_error = true;
    } else if (arg == "--points") {
      options.points = true;
    } else if (arg == "--playlist") {
      if (!value(playlist)) return fail("--playlist needs a file");
    } else if (arg == "--size") {
      if (!value(v)) return fail("--size needs WxH");
      const size_t x = v.find('x');
      if (x == std::string::npos || !parse_u32(v.substr(0, x), options.width) ||
          !parse_u32(v.substr(x + 1), options.height) || options.width == 0 || options.height == 0 ||
          options.width > 16384 || options.height > 16384)
        return fail("--size " + v + ": expected WxH, 1..16384 each");
      options.size_given = true;
    } else if (arg == "--frames") {
      if (!value(v)) return fail("--frames needs A:B");
      const size_t colon = v.find(':');
      if (colon == std::string::npos || !parse_u32(v.substr(0, colon), options.first_frame) ||
          !parse_u32(v.substr(colon + 1), options.last_frame) || options.last_frame < options.first_frame)
        return fail("--frames " + v + ": expected A:B with A <= B");
      options.frames_given = true;
    } else if (arg == "--clip") {
      if (!value(v) || !parse_u32(v, options.clip)) return fail("--clip needs a clip index");
    } else if (arg == "--quality") {
      if (!value(v) || !parse_u32(v, options.quality) || options.quality > 3) return fail("--quality needs 0..3");
    } else if (arg == "--sheet-frames") {
      if (!value(v) || !parse_u32(v, options.sheet_frames) || options.sheet_frames == 0 || options.sheet_frames > 64)
        return fail("--sheet-frames needs 1..64");
    } else if (arg == "--out") {
      if (!value(options.out_dir)) return fail("--out needs a folder");
    } else if (arg == "--contact-sheet") {
      if (!value(options.contact_sheet)) return fail("--contact-sheet needs a file");
    } else if (arg == "--script") {
      if (!value(options.script)) return fail("--script needs commands or a file");
    } else if (arg == "--max-frames") {
      uint32_t n = 0;
      if (!value(v) || !parse_u32(v, n)) return fail("--max-frames needs a count");
      options.max_frames = n;
    } else if (!arg.empty() && arg[0] == '-') {
      return fail("unknown option " + arg);
    } else {
      options.entries.push_back({arg, std::filesystem::path(arg).stem().string()});
    }
  }
  if (!playlist.empty()) {
    Result<std::vector<PlaylistEntry>> listed = read_playlist(playlist);
    if (!listed) return listed.error();
    if (listed->empty()) return fail(playlist + ": the playlist lists no file");
    options.entries.insert(options.entries.end(), listed->begin(), listed->end());
  }
  if (demo || options.entries.empty()) options.entries.push_back({"", "demo"});
  if (options.headless && !options.size_given) options.width = options.height = 256;
  if (options.headless && options.out_dir.empty() && options.contact_sheet.empty())
    return fail("--headless needs --out DIR or --contact-sheet FILE");
  return options;
}

}  // namespace coddyac::player
