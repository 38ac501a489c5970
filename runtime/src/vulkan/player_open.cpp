// Player::open: the Asset convenience, in its own file because it is the only part of the Vulkan
// module that links the asset reader.
#include <coddyac/vulkan.h>

namespace coddyac::vk {

Result<std::unique_ptr<Player>> Player::open(const DeviceContext& context, Asset asset, const PlayerOptions& options) {
  Result<std::shared_ptr<AssetSegmentSource>> source = AssetSegmentSource::create(std::move(asset));
  if (!source) return source.error();
  std::shared_ptr<const Topology> topology = source.value()->topology();
  return Player::create(context, std::move(topology), std::move(source.value()), options);
}

}  // namespace coddyac::vk
