#include "script.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace coddyac::player {

namespace {

struct Signature {
  const char* name;
  size_t min_args, max_args;
};

constexpr Signature kCommands[] = {
    {"play", 0, 0},       {"pause", 0, 0},      {"toggle-play", 0, 0}, {"step", 1, 1},      {"seek", 1, 1},
    {"rotate", 2, 2},     {"zoom", 1, 1},       {"reset-view", 0, 0},  {"next-entry", 0, 0}, {"prev-entry", 0, 0},
    {"entry", 1, 1},      {"next-clip", 0, 0},  {"prev-clip", 0, 0},   {"clip", 1, 1},      {"speed", 1, 1},
    {"faster", 0, 0},     {"slower", 0, 0},     {"quality", 0, 1},     {"points", 0, 1},    {"help", 0, 0},
    {"overlay", 0, 0},    {"resize", 2, 2},     {"click", 2, 2},     {"quit", 0, 0},
};

}  // namespace

Result<std::vector<TimedCommand>> parse_script(const std::string& text) {
  std::vector<TimedCommand> commands;
  std::string normalized = text;
  std::replace(normalized.begin(), normalized.end(), ';', '\n');
  std::istringstream lines(normalized);
  std::string line;
  size_t number = 0;
  while (std::getline(lines, line)) {
    ++number;
    if (size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string frame_word;
    if (!(words >> frame_word)) continue;
    const std::string where = "script command " + std::to_string(number) + " ('" + line + "')";
    if (!frame_word.empty() && frame_word[0] == '@') frame_word.erase(0, 1);
    size_t used = 0;
    uint64_t frame = 0;
    if (!frame_word.empty() && frame_word[0] >= '0' && frame_word[0] <= '9') {
      try {
        frame = std::stoull(frame_word, &used);
      } catch (...) {
        used = 0;
      }
    }
    if (used == 0 || used != frame_word.size())
      return make_error(ErrorCode::invalid_argument, where + ": expected a frame number first");
    TimedCommand timed;
    timed.frame = frame;
    if (!(words >> timed.command.name)) return make_error(ErrorCode::invalid_argument, where + ": no command");
    for (std::string arg; words >> arg;) timed.command.args.push_back(arg);
    const Signature* signature = nullptr;
    for (const Signature& s : kCommands)
      if (timed.command.name == s.name) signature = &s;
    if (!signature) return make_error(ErrorCode::invalid_argument, where + ": unknown command '" + timed.command.name + "'");
    if (timed.command.args.size() < signature->min_args || timed.command.args.size() > signature->max_args)
      return make_error(ErrorCode::invalid_argument, where + ": wrong number of arguments");
    commands.push_back(std::move(timed));
  }
  // Stable: commands of one frame keep their written order.
  std::stable_sort(commands.begin(), commands.end(),
                   [](const TimedCommand& a, const TimedCommand& b) { return a.frame < b.frame; });
  return commands;
}

Result<std::vector<TimedCommand>> load_script(const std::string& spec) {
  std::error_code ec;
  if (std::filesystem::is_regular_file(spec, ec)) {
    std::ifstream file(spec);
    if (!file) return make_error(ErrorCode::io, spec + ": cannot read the script");
    std::stringstream text;
    text << file.rdbuf();
    return parse_script(text.str());
  }
  return parse_script(spec);
}

}  // namespace coddyac::player
