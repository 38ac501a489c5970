// Used while the tree is built without the runtime's Vulkan module: .cmp files cannot be played.
#include "animation.h"

namespace coddyac::player {

Result<std::unique_ptr<Animation>> open_runtime_animation(const VulkanContext&, const std::string& path) {
  return make_error(ErrorCode::unsupported, path + ": this player was built without the runtime's Vulkan module");
}

}  // namespace coddyac::player
