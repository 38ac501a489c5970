#include "app.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace coddyac::player {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::string format(const char* fmt, auto... args) {
  char buffer[512];
  std::snprintf(buffer, sizeof(buffer), fmt, args...);
  return buffer;
}

std::string bytes_text(uint64_t bytes) {
  if (bytes >= (10ull << 20)) return format("%.1f MB", double(bytes) / (1 << 20));
  if (bytes >= (10ull << 10)) return format("%.1f KB", double(bytes) / (1 << 10));
  return format("%llu B", static_cast<unsigned long long>(bytes));
}

bool parse_float(const std::string& s, float& out) {
  try {
    size_t used = 0;
    out = std::stof(s, &used);
    return used == s.size() && std::isfinite(out);
  } catch (...) {
    return false;
  }
}

bool parse_int(const std::string& s, int64_t& out) {
  try {
    size_t used = 0;
    out = std::stoll(s, &used);
    return used == s.size();
  } catch (...) {
    return false;
  }
}

constexpr Rgba kWhite{235, 235, 235, 255};
constexpr Rgba kDim{160, 165, 175, 255};
constexpr Rgba kAccent{255, 200, 80, 255};
constexpr Rgba kPanel{0, 0, 0, 140};

const char* kHelp =
    "Controls\n"
    "Space        play / pause\n"
    "Right, Left  next / previous frame\n"
    "drag         orbit      wheel  zoom\n"
    "R            reset view\n"
    "C, Shift+C   next / previous clip\n"
    "+, -         playback speed\n"
    "Q            quality (fewer bases / points)\n"
    "P            point mode\n"
    "1-9, PgUp/PgDn, click  playlist entry\n"
    "click timeline  seek\n"
    "O            overlay    H, F1  this help\n"
    "Esc          quit";

}  // namespace

struct App::Layout {
  float scale;
  float line;
  Rect timeline;
  float playlist_x, playlist_y, playlist_w;
};

App::App(const VulkanContext& context, const Options& options, uint32_t frame_slots)
    : context_(context), options_(options), frame_slots_(frame_slots), slot_has_queries_(frame_slots, false) {
  quality_ = std::min(options.quality, kQualityLevels - 1);
  points_ = options.points;
}

App::~App() {
  vkDeviceWaitIdle(context_.device());
  mesh_.reset();
  animation_.reset();
  if (queries_) vkDestroyQueryPool(context_.device(), queries_, nullptr);
}

Result<void> App::init(VkFormat color_format) {
  Result<std::unique_ptr<MeshRenderer>> renderer = MeshRenderer::create(context_, color_format, VertexLayout{});
  if (!renderer) return renderer.error();
  renderer_ = std::move(*renderer);
  Result<std::unique_ptr<Overlay>> overlay = Overlay::create(context_, color_format, frame_slots_);
  if (!overlay) return overlay.error();
  overlay_ = std::move(*overlay);
  if (context_.timestamp_period_ns() > 0.0) {
    VkQueryPoolCreateInfo info{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
    info.queryType = VK_QUERY_TYPE_TIMESTAMP;
    info.queryCount = 4 * frame_slots_;
    PLAYER_VK(vkCreateQueryPool(context_.device(), &info, nullptr, &queries_));
  }
  CODDYAC_TRY(load_entry(0));
  clip_ = std::min<uint32_t>(options_.clip, uint32_t(animation_->clips().size() - 1));
  frame_camera();
  return {};
}

Result<void> App::load_entry(size_t index) {
  if (index >= options_.entries.size())
    return make_error(ErrorCode::invalid_argument, "playlist entry " + std::to_string(index + 1) + " does not exist");
  vkDeviceWaitIdle(context_.device());
  mesh_.reset();
  animation_.reset();
  std::fill(slot_has_queries_.begin(), slot_has_queries_.end(), false);
  const PlaylistEntry& entry = options_.entries[index];
  Result<std::unique_ptr<Animation>> animation = entry.path.empty() ? create_demo_animation(context_, frame_slots_)
                                                                    : open_runtime_animation(context_, entry.path);
  if (!animation) return animation.error();
  if ((*animation)->clips().empty()) return make_error(ErrorCode::invalid_argument, entry.label + ": no clip");
  Result<std::unique_ptr<GpuMesh>> mesh = renderer_->upload((*animation)->mesh());
  if (!mesh) return make_error(mesh.error().code, entry.label + ": " + mesh.error().message);
  animation_ = std::move(*animation);
  mesh_ = std::move(*mesh);
  entry_ = index;
  clip_ = 0;
  time_ = 0.0;
  frame_camera();
  return {};
}

void App::frame_camera() { camera_.frame(clip_desc().bounds); }

void App::set_clip(uint32_t clip) {
  clip_ = clip % uint32_t(animation_->clips().size());
  time_ = 0.0;
  frame_camera();
}

uint32_t App::current_frame() const {
  const ClipDesc& clip = clip_desc();
  if (clip.frame_count == 0) return 0;
  const double frame = std::floor(time_ * clip.frames_per_second + 1e-4);
  return uint32_t(std::clamp(frame, 0.0, double(clip.frame_count - 1)));
}

void App::seek_frame(int64_t frame) {
  const ClipDesc& clip = clip_desc();
  const int64_t count = std::max<int64_t>(clip.frame_count, 1);
  frame = ((frame % count) + count) % count;
  time_ = double(frame) / clip.frames_per_second;
}

void App::advance(double dt_seconds) {
  if (!playing_) return;
  const ClipDesc& clip = clip_desc();
  if (clip.frame_count <= 1) return;
  time_ += options_.fixed_step ? speed_ / clip.frames_per_second : dt_seconds * speed_;
  // The time model of the runtime: a looping clip wraps in [0, (frames - 1) / fps).
  const double duration = double(clip.frame_count - 1) / clip.frames_per_second;
  time_ = std::fmod(time_, duration);
  if (time_ < 0) time_ += duration;
}

uint32_t App::basis_limit() const {
  if (quality_ == 0) return ~0u;
  return std::max<uint32_t>(1, clip_desc().max_bases >> quality_);
}

bool App::take_resize_request(uint32_t& width, uint32_t& height) {
  if (!resize_requested_) return false;
  resize_requested_ = false;
  width = resize_width_;
  height = resize_height_;
  return true;
}

Result<void> App::execute(const Command& c) {
  auto bad = [&](const std::string& why) {
    return make_error(ErrorCode::invalid_argument, "command '" + c.name + "': " + why);
  };
  const std::string& name = c.name;
  if (name == "play") {
    playing_ = true;
  } else if (name == "pause") {
    playing_ = false;
  } else if (name == "toggle-play") {
    playing_ = !playing_;
  } else if (name == "step" || name == "seek") {
    int64_t n = 0;
    if (!parse_int(c.args[0], n)) return bad("expected an integer");
    playing_ = false;
    seek_frame(name == "step" ? int64_t(current_frame()) + n : n);
  } else if (name == "rotate") {
    float dx = 0, dy = 0;
    if (!parse_float(c.args[0], dx) || !parse_float(c.args[1], dy)) return bad("expected two numbers");
    camera_.rotate(dx, dy);
  } else if (name == "zoom") {
    float f = 0;
    if (!parse_float(c.args[0], f) || f <= 0) return bad("expected a positive factor");
    camera_.zoom(f);
  } else if (name == "reset-view") {
    camera_.reset();
  } else if (name == "next-entry" || name == "prev-entry") {
    const size_t n = options_.entries.size();
    return load_entry(name == "next-entry" ? (entry_ + 1) % n : (entry_ + n - 1) % n);
  } else if (name == "entry") {
    int64_t n = 0;
    if (!parse_int(c.args[0], n) || n < 1 || size_t(n) > options_.entries.size()) return bad("no such entry");
    return load_entry(size_t(n - 1));
  } else if (name == "next-clip" || name == "prev-clip") {
    const uint32_t n = uint32_t(animation_->clips().size());
    set_clip(name == "next-clip" ? clip_ + 1 : clip_ + n - 1);
  } else if (name == "clip") {
    int64_t n = 0;
    if (!parse_int(c.args[0], n) || n < 0 || size_t(n) >= animation_->clips().size()) return bad("no such clip");
    set_clip(uint32_t(n));
  } else if (name == "speed") {
    float f = 0;
    if (!parse_float(c.args[0], f) || std::abs(f) > 64) return bad("expected a speed in -64..64");
    speed_ = f;
  } else if (name == "faster") {
    speed_ = std::copysign(std::min(std::abs(speed_) * 2.0f, 64.0f), speed_);  // the direction stays
  } else if (name == "slower") {
    speed_ = std::copysign(std::max(std::abs(speed_) * 0.5f, 1.0f / 64.0f), speed_);
  } else if (name == "quality") {
    if (c.args.empty()) {
      quality_ = (quality_ + 1) % kQualityLevels;
    } else {
      int64_t n = 0;
      if (!parse_int(c.args[0], n) || n < 0 || n >= kQualityLevels) return bad("expected 0..3");
      quality_ = uint32_t(n);
    }
  } else if (name == "points") {
    if (c.args.empty()) points_ = !points_;
    else if (c.args[0] == "on") points_ = true;
    else if (c.args[0] == "off") points_ = false;
    else return bad("expected on or off");
  } else if (name == "help") {
    show_help_ = !show_help_;
  } else if (name == "overlay") {
    show_overlay_ = !show_overlay_;
  } else if (name == "resize") {
    int64_t w = 0, h = 0;
    if (!parse_int(c.args[0], w) || !parse_int(c.args[1], h) || w < 1 || h < 1 || w > 8192 || h > 8192)
      return bad("expected a size in 1..8192");
    resize_requested_ = true;
    resize_width_ = uint32_t(w);
    resize_height_ = uint32_t(h);
  } else if (name == "click") {
    float x = 0, y = 0;
    if (!parse_float(c.args[0], x) || !parse_float(c.args[1], y)) return bad("expected two numbers");
    Result<bool> taken = click(x, y, last_extent_);
    if (!taken) return taken.error();
  } else if (name == "quit") {
    quit_ = true;
  } else {
    return bad("unknown command");
  }
  return {};
}

App::Layout App::layout(VkExtent2D extent) const {
  Layout l;
  l.scale = extent.width >= 800 ? 2.0f : 1.0f;
  l.line = 10.0f * l.scale;
  const float margin = 10.0f * l.scale;
  l.timeline = {margin, float(extent.height) - margin - 6 * l.scale, float(extent.width) - margin,
                float(extent.height) - margin, {}};
  l.playlist_w = 130.0f * l.scale;
  l.playlist_x = float(extent.width) - l.playlist_w - margin;
  l.playlist_y = margin;
  return l;
}

bool App::timeline_hit(float x, float y, VkExtent2D extent) const {
  const Layout l = layout(extent);
  const float pad = 4.0f * l.scale;
  return x >= l.timeline.x0 && x <= l.timeline.x1 && y >= l.timeline.y0 - pad && y <= l.timeline.y1 + pad;
}

Result<bool> App::click(float x, float y, VkExtent2D extent) {
  if (!show_overlay_) return false;
  const Layout l = layout(extent);
  if (timeline_hit(x, y, extent)) {
    const float fraction = std::clamp((x - l.timeline.x0) / (l.timeline.x1 - l.timeline.x0), 0.0f, 1.0f);
    const ClipDesc& clip = clip_desc();
    seek_frame(int64_t(std::lround(fraction * float(std::max<uint32_t>(clip.frame_count, 1) - 1))));
    return true;
  }
  if (x >= l.playlist_x && x <= l.playlist_x + l.playlist_w && y >= l.playlist_y + l.line) {
    const size_t row = size_t((y - l.playlist_y - l.line) / l.line);
    if (row < options_.entries.size()) {
      if (row != entry_) CODDYAC_TRY(load_entry(row));
      return true;
    }
  }
  return false;
}

Result<void> App::prepare(uint32_t slot, bool wait) {
  if (queries_ && slot_has_queries_[slot]) {
    uint64_t ticks[4] = {};
    if (vkGetQueryPoolResults(context_.device(), queries_, slot * 4, 4, sizeof(ticks), ticks, sizeof(uint64_t),
                              VK_QUERY_RESULT_64_BIT) == VK_SUCCESS) {
      const double ns = context_.timestamp_period_ns();
      timings_ = {double(ticks[1] - ticks[0]) * ns * 1e-6, double(ticks[3] - ticks[2]) * ns * 1e-6, true};
    }
  } else if (!queries_) {
    timings_ = {cpu_compute_ms_, cpu_draw_ms_, false};
  }
  animation_->set_basis_limit(basis_limit());
  CODDYAC_TRY(animation_->set_position(clip_, time_, playing_ ? speed_ : 0.0f));
  return animation_->update(wait);
}

Result<void> App::record_compute(VkCommandBuffer cmd, uint32_t slot) {
  const Clock::time_point start = Clock::now();
  if (queries_) {
    vkCmdResetQueryPool(cmd, queries_, slot * 4, 4);
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries_, slot * 4);
  }
  Result<void> recorded = animation_->record(cmd, slot);
  if (queries_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries_, slot * 4 + 1);
  cpu_compute_ms_ = ms_since(start);
  return recorded;
}

Result<void> App::record_draw(VkCommandBuffer cmd, uint32_t slot, VkExtent2D extent, VkRect2D area, bool overlay) {
  const Clock::time_point start = Clock::now();
  if (queries_) vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries_, slot * 4 + 2);
  if (animation_->has_frame()) {
    DrawParams params;
    const float aspect = float(area.extent.width) / float(std::max(area.extent.height, 1u));
    params.view_proj = camera_.view_proj(aspect);
    // A light near the viewer, a little above: the side facing the camera is always lit.
    const glm::vec3 view_dir = glm::normalize(camera_.eye() - camera_.target());
    params.light_dir = glm::normalize(view_dir + glm::vec3(0.0f, 0.6f, 0.0f));
    params.points = points_;
    params.point_size = area.extent.width >= 800 ? 3.0f : 2.0f;
    params.point_stride = point_stride();
    params.area = area;
    renderer_->draw(cmd, *mesh_, animation_->vertex_buffer(), 0, params);
  }
  if (queries_) {
    vkCmdWriteTimestamp2(cmd, VK_PIPELINE_STAGE_2_ALL_COMMANDS_BIT, queries_, slot * 4 + 3);
    slot_has_queries_[slot] = true;
  }
  cpu_draw_ms_ = ms_since(start);
  if (overlay && show_overlay_) CODDYAC_TRY(overlay_->draw(cmd, slot, extent));
  return {};
}

void App::build_overlay(VkExtent2D extent, double frames_per_second) {
  overlay_->clear();
  last_extent_ = extent;
  if (!show_overlay_) return;
  const Layout l = layout(extent);
  const ClipDesc& clip = clip_desc();
  const AnimationInfo& info = animation_->info();
  const AnimationTimings decode = animation_->timings();
  const float margin = 10.0f * l.scale;

  std::string text;
  text += format("%s  clip %u/%zu '%s'\n", info.name.c_str(), clip_ + 1, animation_->clips().size(), clip.name.c_str());
  text += format("frame %u/%u  t %.3f s  %s  speed %.2gx\n", current_frame(), clip.frame_count, time_,
                 playing_ ? "playing" : "paused", double(speed_));
  text += format("%.1f fps  decode %.2f ms  reconstruct %.3f ms  draw %.3f ms (%s)\n", frames_per_second,
                 decode.decode_ms, timings_.reconstruct_ms, timings_.draw_ms, timings_.gpu ? "GPU" : "CPU record");
  const uint32_t k = clip.max_bases, used = quality_ == 0 ? k : std::min(k, basis_limit());
  text += format("vertices %u (welded %u)  triangles %u  bases %u/%u\n", info.vertices, info.welded_vertices,
                 info.triangles, used, k);
  const double ratio = info.file_bytes ? double(info.raw_bytes) / double(info.file_bytes) : 0.0;
  text += format("raw %s  file %s  ratio %.1f:1\n", bytes_text(info.raw_bytes).c_str(),
                 bytes_text(info.file_bytes).c_str(), ratio);
  text += format("quality %u  %s", quality_,
                 points_ ? format("points 1/%u", point_stride()).c_str() : "shaded");
  if (decode.frames_stale) text += format("  stale frames %llu", static_cast<unsigned long long>(decode.frames_stale));
  text += "\nH: help";
  const float text_w = text_width(text, l.scale), text_h = text_height(text, l.scale);
  overlay_->rect(margin * 0.5f, margin * 0.5f, text_w + margin, text_h + margin * 0.5f, kPanel);
  overlay_->text(margin, margin, text, kWhite, l.scale);

  // Playlist.
  const float list_h = l.line * float(options_.entries.size() + 1) + margin * 0.5f;
  overlay_->rect(l.playlist_x - margin * 0.5f, l.playlist_y - margin * 0.5f, l.playlist_w + margin, list_h, kPanel);
  overlay_->text(l.playlist_x, l.playlist_y, "playlist", kDim, l.scale);
  for (size_t i = 0; i < options_.entries.size(); ++i) {
    std::string line = format("%zu %s", i + 1, options_.entries[i].label.c_str());
    if (line.size() > 20) line = line.substr(0, 19) + "~";
    overlay_->text(l.playlist_x, l.playlist_y + l.line * float(i + 1), line, i == entry_ ? kAccent : kWhite, l.scale);
  }

  // Timeline: the bar, the played part and a marker on the current frame.
  const Rect& t = l.timeline;
  overlay_->rect(t.x0, t.y0, t.x1 - t.x0, t.y1 - t.y0, {60, 60, 70, 200});
  const float fraction = clip.frame_count > 1 ? float(current_frame()) / float(clip.frame_count - 1) : 0.0f;
  overlay_->rect(t.x0, t.y0, (t.x1 - t.x0) * fraction, t.y1 - t.y0, {90, 140, 220, 230});
  overlay_->rect(t.x0 + (t.x1 - t.x0) * fraction - l.scale, t.y0 - 2 * l.scale, 2 * l.scale,
                 t.y1 - t.y0 + 4 * l.scale, kAccent);

  if (show_help_) {
    const float w = text_width(kHelp, l.scale), h = text_height(kHelp, l.scale);
    const float x = (float(extent.width) - w) * 0.5f, y = (float(extent.height) - h) * 0.5f;
    overlay_->rect(x - margin, y - margin, w + 2 * margin, h + 2 * margin, {0, 0, 0, 200});
    overlay_->text(x, y, kHelp, kWhite, l.scale);
  }
}

}  // namespace coddyac::player
