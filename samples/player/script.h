// Scripted input for tests and demos: timed commands run on given frame numbers.
//
// Text form: commands separated by ';' or newlines, each `FRAME COMMAND [ARGS...]`, '#' starts a
// comment. FRAME counts rendered frames from 0; commands of one frame run in order before it is
// drawn. Example: "0 play; 10 step +1; 20 rotate 40 10; 30 zoom 0.8; 40 next-entry; 60 quit".
//
// Commands (keys in parentheses do the same in the window):
//   play | pause | toggle-play (Space)   step N (Right/Left: +1/-1)   seek FRAME
//   rotate DX DY (drag, pixels)   zoom F (wheel; F > 1 zooms out)   reset-view (R)
//   next-entry | prev-entry (PageDown/PageUp)   entry N (1-9, 1-based)
//   next-clip | prev-clip (C / Shift+C)   clip N (0-based)
//   speed F | faster | slower (+/-)   quality [N] (Q cycles)   points [on|off] (P)
//   help (H, F1)   overlay (O)   resize W H (window size)   quit (Escape)
//   click X Y (a left click at pixel X, Y of the last frame: timeline seek, playlist entry)
#pragma once

#include <coddyac/result.h>

#include <cstdint>
#include <string>
#include <vector>

namespace coddyac::player {

struct Command {
  std::string name;
  std::vector<std::string> args;
};

struct TimedCommand {
  uint64_t frame = 0;
  Command command;
};

// Parses the text form; checks command names and argument counts (not values: see App).
Result<std::vector<TimedCommand>> parse_script(const std::string& text);
// `spec` is a file name when such a file exists, else the script text itself.
Result<std::vector<TimedCommand>> load_script(const std::string& spec);

}  // namespace coddyac::player
