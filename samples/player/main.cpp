// coddyac-player: plays .cmp animations reconstructed on the GPU by the Coddyac runtime, in a
// window or headless (PNG frames, contact sheets). Exit status: 0 on a clean run; 1 on any error
// or (with --validate) any Vulkan validation message; 2 on a bad command line.
#include "modes.h"
#include "vk_context.h"

#include <cstdio>

int main(int argc, char** argv) {
  using namespace coddyac::player;
  coddyac::Result<Options> options = parse_options(argc, argv);
  if (!options) {
    if (!options.error().message.empty()) std::fprintf(stderr, "coddyac-player: %s\n", options.error().message.c_str());
    std::fputs(usage(), options.error().message.empty() ? stdout : stderr);
    return options.error().message.empty() ? 0 : 2;
  }
  std::vector<TimedCommand> script;
  if (!options->script.empty()) {
    coddyac::Result<std::vector<TimedCommand>> parsed = load_script(options->script);
    if (!parsed) {
      std::fprintf(stderr, "coddyac-player: %s\n", parsed.error().message.c_str());
      return 2;
    }
    script = std::move(*parsed);
  }
  coddyac::Result<void> ran = options->headless ? run_headless(*options, script) : run_window(*options, script);
  int status = 0;
  if (!ran) {
    std::fprintf(stderr, "coddyac-player: %s\n", ran.error().describe().c_str());
    status = 1;
  }
  if (const uint32_t messages = validation_message_count(); messages > 0) {
    std::fprintf(stderr, "coddyac-player: %u Vulkan validation message(s); failing the run\n", messages);
    status = 1;
  }
  return status;
}
