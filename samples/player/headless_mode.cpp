// Headless rendering: an offscreen target, no window and no surface. Every frame is rendered
// with the data of exactly that frame (the animation waits for its segments), read back and
// written as PNG.
#include "app.h"
#include "modes.h"
#include "render_target.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <set>

namespace coddyac::player {

namespace {

// Renders the app's current state into the target and reads it back.
Result<RgbaImage> render_frame(const VulkanContext& context, App& app, OffscreenTarget& target, bool overlay) {
  CODDYAC_TRY(app.prepare(0, true));
  app.build_overlay(target.extent(), 0.0);  // also lays out what scripted clicks hit
  Result<void> recorded;
  CODDYAC_TRY(context.submit_and_wait([&](VkCommandBuffer cmd) {
    recorded = app.record_compute(cmd, 0);
    if (!recorded) return;
    target.begin(cmd, App::kClearColor);
    recorded = app.record_draw(cmd, 0, target.extent(), {{0, 0}, target.extent()}, overlay);
    target.end_and_copy(cmd);
  }));
  CODDYAC_TRY(recorded);
  if (!app.animation().has_frame()) return make_error(ErrorCode::internal, "no frame was reconstructed");
  return target.read();
}

// Frames of the current clip: `count` evenly spaced from the first to the last.
std::vector<uint32_t> spread_frames(uint32_t frame_count, uint32_t count) {
  std::vector<uint32_t> frames;
  if (frame_count == 0) return frames;
  count = std::min(count, frame_count);
  for (uint32_t i = 0; i < count; ++i)
    frames.push_back(count == 1 ? 0 : uint32_t((uint64_t(i) * (frame_count - 1) + (count - 1) / 2) / (count - 1)));
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  return frames;
}

}  // namespace

Result<void> run_headless(const Options& options, const std::vector<TimedCommand>& script) {
  ContextOptions context_options;
  context_options.validate = options.validate;
  Result<std::unique_ptr<VulkanContext>> context = VulkanContext::create(context_options);
  if (!context) return context.error();
  Result<std::unique_ptr<OffscreenTarget>> target = OffscreenTarget::create(**context, {options.width, options.height});
  if (!target) return target.error();
  auto app = std::make_unique<App>(**context, options, 1);
  CODDYAC_TRY(app->init(kOffscreenFormat));
  app->build_overlay((*target)->extent(), 0.0);
  if (options.provoke_validation_error) {
    // A zero-sized buffer breaks a valid-usage rule (VUID-VkBufferCreateInfo-size-00912).
    VkBufferCreateInfo info{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    info.usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
    VkBuffer buffer = VK_NULL_HANDLE;
    if (vkCreateBuffer((*context)->device(), &info, nullptr, &buffer) == VK_SUCCESS && buffer)
      vkDestroyBuffer((*context)->device(), buffer, nullptr);
  }

  size_t next_command = 0;
  uint64_t rendered = 0;
  // Script commands run before the frame of their number (counting every rendered image); a
  // frame's layout for clicks is the previous frame's, as in the window.
  auto run_script = [&]() -> Result<void> {
    while (next_command < script.size() && script[next_command].frame <= rendered)
      CODDYAC_TRY(app->execute(script[next_command++].command));
    return {};
  };
  auto start_entry = [&](size_t entry) -> Result<void> {
    if (app->entry_index() != entry) CODDYAC_TRY(app->load_entry(entry));
    app->set_clip(std::min<uint32_t>(options.clip, uint32_t(app->animation().clips().size() - 1)));
    return {};
  };

  if (!options.out_dir.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(options.out_dir, ec);
    if (ec) return make_error(ErrorCode::io, options.out_dir + ": " + ec.message());
    // File names from the entries' labels; a label another entry took gets the entry's index.
    std::set<std::string> labels;
    std::vector<std::string> names(app->entry_count());
    for (size_t entry = 0; entry < app->entry_count(); ++entry) {
      names[entry] = options.entries[entry].label;
      std::string suffix(1, '_');
      suffix += std::to_string(entry);
      while (!labels.insert(names[entry]).second) names[entry].append(suffix);
    }
    bool done = false;  // --max-frames reached or the script quit: every entry stops
    for (size_t entry = 0; entry < app->entry_count() && !done; ++entry) {
      CODDYAC_TRY(start_entry(entry));
      const uint32_t frame_count = app->animation().clips()[app->clip()].frame_count;
      if (options.first_frame >= frame_count)
        return make_error(ErrorCode::invalid_argument, options.entries[entry].path + ": --frames starts at " +
                                                           std::to_string(options.first_frame) + ", the clip has " +
                                                           std::to_string(frame_count) + " frames");
      const uint32_t last = std::min(options.last_frame, frame_count - 1);
      for (uint32_t frame = options.first_frame; frame <= last && !done; ++frame) {
        if (options.max_frames >= 0 && rendered >= uint64_t(options.max_frames)) {
          done = true;
          break;
        }
        app->seek_frame(frame);
        CODDYAC_TRY(run_script());  // after the seek, so that a script may move the playback
        if (app->quit_requested()) {
          done = true;
          break;
        }
        Result<RgbaImage> image = render_frame(**context, *app, **target, options.overlay_in_headless);
        if (!image) return image.error();
        char name[64];
        std::snprintf(name, sizeof(name), "_%04u.png", frame);
        const std::string path = (std::filesystem::path(options.out_dir) / (names[entry] + name)).string();
        CODDYAC_TRY(write_png(path, *image));
        std::printf("%s\n", path.c_str());
        ++rendered;
      }
    }
  }

  if (!options.contact_sheet.empty()) {
    // A row per entry, options.sheet_frames columns; each cell labelled with its frame.
    const uint32_t cell_w = options.width, cell_h = options.height;
    const uint32_t columns = options.sheet_frames;
    RgbaImage sheet;
    sheet.width = cell_w * columns;
    sheet.height = cell_h * uint32_t(app->entry_count());
    sheet.pixels.assign(size_t(sheet.width) * sheet.height * 4, 0);
    for (size_t i = 3; i < sheet.pixels.size(); i += 4) sheet.pixels[i] = 255;
    const float scale = cell_w >= 400 ? 2.0f : 1.0f;
    for (size_t entry = 0; entry < app->entry_count(); ++entry) {
      CODDYAC_TRY(start_entry(entry));
      const ClipDesc& clip = app->animation().clips()[app->clip()];
      const std::vector<uint32_t> frames = spread_frames(clip.frame_count, columns);
      for (size_t column = 0; column < frames.size(); ++column) {
        app->seek_frame(frames[column]);
        Result<RgbaImage> cell = render_frame(**context, *app, **target, false);
        if (!cell) return cell.error();
        const uint32_t x0 = uint32_t(column) * cell_w, y0 = uint32_t(entry) * cell_h;
        for (uint32_t y = 0; y < cell_h; ++y)
          std::copy_n(cell->pixel(0, y), size_t(cell_w) * 4, sheet.pixel(x0, y0 + y));
        std::string label = "frame " + std::to_string(frames[column]);
        if (column == 0) label = options.entries[entry].label + " '" + clip.name + "'\n" + label;
        std::vector<Rect> rects;
        const float pad = 3.0f * scale;
        rects.push_back({float(x0), float(y0), float(x0) + text_width(label, scale) + 2 * pad,
                         float(y0) + text_height(label, scale) + 2 * pad, {0, 0, 0, 160}});
        text_rects(float(x0) + pad, float(y0) + pad, scale, label, {240, 240, 240, 255}, rects);
        // Cell borders, so frames of similar colour stay apart.
        rects.push_back({float(x0), float(y0 + cell_h - 1), float(x0 + cell_w), float(y0 + cell_h), {0, 0, 0, 255}});
        rects.push_back({float(x0 + cell_w - 1), float(y0), float(x0 + cell_w), float(y0 + cell_h), {0, 0, 0, 255}});
        fill_rects(sheet, rects);
      }
    }
    CODDYAC_TRY(write_png(options.contact_sheet, sheet));
    std::printf("%s\n", options.contact_sheet.c_str());
  }
  app.reset();
  target->reset();
  return {};
}

}  // namespace coddyac::player
