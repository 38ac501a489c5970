#include "camera.h"

#define GLM_FORCE_DEPTH_ZERO_TO_ONE
#include <algorithm>
#include <cmath>
#include <glm/gtc/matrix_transform.hpp>

namespace coddyac::player {

namespace {
constexpr float kDefaultYaw = 0.6f;
constexpr float kDefaultPitch = 0.3f;
constexpr float kRadiansPerPixel = 0.01f;
}  // namespace

void OrbitCamera::frame(const Bounds& bounds) {
  target_ = 0.5f * (bounds.min + bounds.max);
  radius_ = std::max(0.5f * glm::length(bounds.max - bounds.min), 1e-6f);
  reset();
}

void OrbitCamera::reset() {
  yaw = kDefaultYaw;
  pitch = kDefaultPitch;
  zoom_factor = 1.0f;
}

void OrbitCamera::rotate(float dx_pixels, float dy_pixels) {
  yaw -= dx_pixels * kRadiansPerPixel;
  pitch = std::clamp(pitch + dy_pixels * kRadiansPerPixel, -1.55f, 1.55f);
}

void OrbitCamera::zoom(float factor) {
  if (factor > 0.0f && std::isfinite(factor)) zoom_factor = std::clamp(zoom_factor * factor, 0.05f, 50.0f);
}

glm::vec3 OrbitCamera::eye() const {
  // The distance at which the bounding sphere fits a field of view of kFovY.
  const float distance = radius_ / std::sin(kFovY * 0.5f) * zoom_factor;
  const glm::vec3 direction(std::cos(pitch) * std::sin(yaw), std::sin(pitch), std::cos(pitch) * std::cos(yaw));
  return target_ + direction * distance;
}

glm::mat4 OrbitCamera::view_proj(float aspect) const {
  aspect = std::max(aspect, 1e-3f);
  // In a window narrower than tall, widen the vertical field so that the horizontal one is
  // kFovY: the sphere then fits across at the same distance.
  float fov = kFovY;
  if (aspect < 1.0f) fov = 2.0f * std::atan(std::tan(kFovY * 0.5f) / aspect);
  const glm::vec3 from = eye();
  const float distance = glm::length(from - target_);
  const float near_plane = std::max(distance - 2.0f * radius_, distance * 0.01f);
  const float far_plane = distance + 2.0f * radius_;
  glm::mat4 proj = glm::perspective(fov, aspect, near_plane, far_plane);
  proj[1][1] *= -1.0f;  // Vulkan's y points down
  const glm::vec3 up = std::abs(std::cos(pitch)) > 1e-3f ? glm::vec3(0, 1, 0) : glm::vec3(0, 0, 1);
  return proj * glm::lookAt(from, target_, up);
}

}  // namespace coddyac::player
