// The player's two ways to run. Each returns when done; errors carry their message.
#pragma once

#include "options.h"
#include "script.h"

#include <coddyac/result.h>

#include <vector>

namespace coddyac::player {

// A GLFW window with a swapchain; input from the keyboard, the mouse and the script.
Result<void> run_window(const Options& options, const std::vector<TimedCommand>& script);
// No window: --frames A:B of every playlist entry to --out DIR, and/or --contact-sheet FILE.
Result<void> run_headless(const Options& options, const std::vector<TimedCommand>& script);

}  // namespace coddyac::player
