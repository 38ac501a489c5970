// Orbit camera around the clip's bounds: drag rotates (yaw, pitch), the wheel zooms, reset goes
// back to the framed view. Framing fits the bounding sphere of the clip's bounds (over all its
// frames, from ClipInfo) in the field of view, so the model stays in view for the whole clip.
#pragma once

#include <glm/glm.hpp>

namespace coddyac::player {

struct Bounds {
  glm::vec3 min{-1.0f};
  glm::vec3 max{1.0f};
};

class OrbitCamera {
 public:
  static constexpr float kFovY = 0.7f;  // radians (about 40 degrees)

  void frame(const Bounds& bounds);  // sets the target and the fitting distance; resets the view
  void reset();
  void rotate(float dx_pixels, float dy_pixels);
  void zoom(float factor);  // > 1 moves away

  // Vulkan clip space (y down, depth 0..1).
  glm::mat4 view_proj(float aspect) const;
  glm::vec3 eye() const;
  glm::vec3 target() const { return target_; }

  float yaw = 0.0f;
  float pitch = 0.0f;
  float zoom_factor = 1.0f;

 private:
  glm::vec3 target_{0.0f};
  float radius_ = 1.0f;
};

}  // namespace coddyac::player
