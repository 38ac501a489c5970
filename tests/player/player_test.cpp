// coddyac-player end to end: headless renders against golden images (tolerance: a pixel differs
// when a channel differs by more than kChannelThreshold; at most kMaxDifferingFraction may differ;
// the diff image is written next to the render on failure), auto-framing over whole clips, the
// contact sheet's layout, the windowed player under Xvfb with scripted input, exit statuses, and
// the script parser. Renders use lavapipe (VK_ICD_FILENAMES) with validation on: any validation
// message makes the player exit non-zero, which fails the test.
//
// Regenerate goldens: CODDYAC_UPDATE_GOLDENS=1 ctest -R player (see tests/player/README.md).
#include "image_compare.h"
#include "script.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace fs = std::filesystem;
using namespace coddyac::player;
using namespace coddyac::player::test;

namespace {

// Correct renders differ from the goldens in 0 to 0.04 % of their pixels (point mode, whose
// single pixels move with the last bits of a position: 0.32 %); half the bases, or the frame
// before or after, in 0.7 to 1.3 %: the bound sits between them.
constexpr int kChannelThreshold = 24;
constexpr double kMaxDifferingFraction = 0.005;

// Every render of these tests uses lavapipe, whose output the goldens hold; without it the golden
// comparisons are skipped (another device renders other pixels).
const std::string kLavapipe = [] {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator("/usr/share/vulkan/icd.d", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("lvp_icd.", 0) == 0 && entry.path().extension() == ".json") {
      setenv("VK_ICD_FILENAMES", entry.path().c_str(), 1);
      return entry.path().string();
    }
  }
  return std::string();
}();

fs::path fresh_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  fs::path dir = fs::path(WORK_DIR) / (std::string(info->test_suite_name()) + "." + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string quote(const std::string& s) { return "'" + s + "'"; }

struct RunResult {
  int status = -1;
  std::string output;
};

// Runs a shell command, capturing stdout and stderr.
RunResult run(const std::string& command, const fs::path& dir) {
  const fs::path log = dir / "command.log";
  const int raw = std::system((command + " > " + quote(log.string()) + " 2>&1").c_str());
  RunResult result;
  result.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream in(log);
  std::stringstream text;
  text << in.rdbuf();
  result.output = text.str();
  return result;
}

std::string player() { return quote(PLAYER_EXE) + " --validate"; }

bool updating_goldens() {
  const char* env = std::getenv("CODDYAC_UPDATE_GOLDENS");
  return env && *env && std::string(env) != "0";
}

// Compares a render with tests/player/golden/NAME (or replaces the golden when updating).
void expect_golden(const fs::path& actual_path, const std::string& golden_name) {
  const fs::path golden = fs::path(GOLDEN_DIR) / golden_name;
  if (updating_goldens()) {
    fs::copy_file(actual_path, golden, fs::copy_options::overwrite_existing);
    std::printf("updated golden %s\n", golden.c_str());
    return;
  }
  if (kLavapipe.empty()) GTEST_SKIP() << "lavapipe is not installed: the goldens hold its renders";
  ASSERT_TRUE(fs::exists(golden)) << golden << " is missing; regenerate with CODDYAC_UPDATE_GOLDENS=1";
  coddyac::Result<RgbaImage> expected = read_png(golden.string());
  coddyac::Result<RgbaImage> actual = read_png(actual_path.string());
  ASSERT_TRUE(expected.ok()) << expected.error().describe();
  ASSERT_TRUE(actual.ok()) << actual.error().describe();
  CompareResult result = compare_images(*expected, *actual, kChannelThreshold);
  ASSERT_TRUE(result.same_size) << actual_path << " is " << actual->width << "x" << actual->height << ", golden "
                                << expected->width << "x" << expected->height;
  if (result.fraction() > kMaxDifferingFraction) {
    fs::path diff = actual_path;
    diff.replace_extension(".diff.png");
    (void)write_png(diff.string(), result.diff);
    ADD_FAILURE() << actual_path << " differs from " << golden << " in " << result.differing << " of " << result.total
                  << " pixels (max channel difference " << result.max_channel_difference << "); diff image: " << diff;
  }
}

RgbaImage load(const fs::path& path) {
  coddyac::Result<RgbaImage> image = read_png(path.string());
  EXPECT_TRUE(image.ok()) << path;
  return image.ok() ? *image : RgbaImage{};
}

// The built-in sample, made and cooked by the project's tools (empty when they are not built).
// Cooked at a small error (0.05 %), so the goldens show the sample itself and stay valid when the
// rate control's choices at the default error change.
fs::path cooked_sample(const fs::path& dir) {
  if (std::string(MAKE_SAMPLE_EXE).empty() || std::string(COOK_EXE).empty()) return {};
  const fs::path obj = dir / "sample-obj", cmp = dir / "sample.cmp";
  RunResult made = run(quote(MAKE_SAMPLE_EXE) + " " + quote(obj.string()), dir);
  EXPECT_EQ(made.status, 0) << made.output;
  RunResult cooked = run(quote(COOK_EXE) + " " + quote(obj.string()) + " -o " + quote(cmp.string()) + " --error 0.05 --quiet", dir);
  EXPECT_EQ(cooked.status, 0) << cooked.output;
  return made.status == 0 && cooked.status == 0 ? cmp : fs::path();
}

#define SKIP_WITHOUT_SAMPLE(path)                                                               \
  if (path.empty()) {                                                                           \
    if (::testing::Test::HasFailure()) return;                                                  \
    GTEST_SKIP() << "coddyac-make-sample / coddyac-cook are not part of this build";            \
  }

}  // namespace

// The renderer on its own (procedural demo: CPU positions and normals, textured material).
TEST(PlayerHeadlessDemo, ShadedFramesMatchGoldens) {
  const fs::path dir = fresh_dir();
  for (const char* frames : {"0:0", "20:20"}) {
    RunResult r = run(player() + " --headless --demo --size 256x256 --frames " + frames + " --out " + quote(dir.string()), dir);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  expect_golden(dir / "demo_0000.png", "demo_shaded_0000.png");
  expect_golden(dir / "demo_0020.png", "demo_shaded_0020.png");
}

TEST(PlayerHeadlessDemo, PointModeWithSubsamplingMatchesGolden) {
  const fs::path dir = fresh_dir();
  RunResult r = run(player() + " --headless --demo --points --quality 1 --clip 1 --size 256x256 --frames 10:10 --out " +
                        quote(dir.string()),
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  expect_golden(dir / "demo_0010.png", "demo_points_q1_clip1_0010.png");
}

TEST(PlayerHeadlessDemo, ScriptedCameraAndOverlayMatchGolden) {
  // The overlay's timings are zero on the first headless frame, so the text is deterministic.
  const fs::path dir = fresh_dir();
  RunResult r = run(player() + " --headless --demo --overlay --size 400x300 --frames 5:5 --script " +
                        quote("0 rotate 80 -40; 0 zoom 0.7") + " --out " + quote(dir.string()),
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  expect_golden(dir / "demo_0005.png", "demo_overlay_rotated_0005.png");
}

// A click on the timeline seeks: clicking where frame 30 of 60 lies must give exactly the image
// of frame 30 (overlay included: it shows the frame number and the marker).
TEST(PlayerHeadlessDemo, TimelineClickSeeksToTheClickedFrame) {
  const fs::path dir = fresh_dir();
  // At 400x300 the timeline spans x 10..390 at y 284..290; frame f of 60 lies at 10 + 380 f / 59.
  const std::string x = std::to_string(10.0 + 380.0 * 30.0 / 59.0);
  RunResult clicked = run(player() + " --headless --demo --overlay --size 400x300 --frames 0:0 --script " +
                              quote("0 click " + x + " 287") + " --out " + quote((dir / "clicked").string()),
                          dir);
  ASSERT_EQ(clicked.status, 0) << clicked.output;
  RunResult direct = run(player() + " --headless --demo --overlay --size 400x300 --frames 30:30 --out " +
                             quote((dir / "direct").string()),
                         dir);
  ASSERT_EQ(direct.status, 0) << direct.output;
  const CompareResult result = compare_images(load(dir / "direct" / "demo_0030.png"), load(dir / "clicked" / "demo_0000.png"), 0);
  ASSERT_TRUE(result.same_size);
  EXPECT_EQ(result.differing, 0u);
}

TEST(PlayerHeadlessDemo, EveryFrameOfEveryClipStaysFramed) {
  const fs::path dir = fresh_dir();
  for (const char* clip : {"0", "1"}) {
    RunResult r = run(player() + " --headless --demo --clip " + clip + " --size 64x64 --frames 0:59 --out " +
                          quote((dir / clip).string()),
                      dir);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  int checked = 0;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().extension() != ".png") continue;
    const Coverage c = coverage(load(e.path()));
    EXPECT_GT(c.covered_fraction, 0.05) << e.path();
    EXPECT_FALSE(c.touches_border) << e.path();
    ++checked;
  }
  EXPECT_EQ(checked, 60 + 45);  // clip 0 has 60 frames, clip 1 has 45 (the range is clamped)
}

TEST(PlayerContactSheet, DemoSheetHasOneLabelledCellPerFrame) {
  const fs::path dir = fresh_dir();
  const fs::path sheet = dir / "sheet.png";
  RunResult r = run(player() + " --headless --demo --size 128x96 --sheet-frames 4 --contact-sheet " + quote(sheet.string()), dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const RgbaImage image = load(sheet);
  ASSERT_EQ(image.width, 4u * 128u);
  ASSERT_EQ(image.height, 96u);
  // Cells hold different frames: the rippling sphere changes between them.
  int differing_cells = 0;
  for (uint32_t cell = 1; cell < 4; ++cell) {
    uint64_t diff = 0;
    for (uint32_t y = 24; y < 96; ++y)
      for (uint32_t x = 0; x < 127; ++x) diff += image.pixel(x, y)[0] != image.pixel(cell * 128 + x, y)[0];
    differing_cells += diff > 100;
  }
  EXPECT_EQ(differing_cells, 3);
  expect_golden(sheet, "demo_contact_sheet.png");
}

// The whole chain: the project's sample, cooked, decoded by the runtime's streamer and
// reconstructed by its compute shader, drawn with the recomputed normals.
TEST(PlayerHeadlessSample, CookedSampleFramesMatchGoldensAndStayFramed) {
  const fs::path dir = fresh_dir();
  const fs::path cmp = cooked_sample(dir);
  SKIP_WITHOUT_SAMPLE(cmp);
  RunResult r = run(player() + " --headless --size 256x256 --frames 0:3 --out " + quote(dir.string()) + " " +
                        quote(cmp.string()),
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* frame : {"sample_0000.png", "sample_0003.png"}) expect_golden(dir / frame, frame);
  RunResult points = run(player() + " --headless --points --size 256x256 --frames 2:2 --out " +
                             quote((dir / "points").string()) + " " + quote(cmp.string()),
                         dir);
  ASSERT_EQ(points.status, 0) << points.output;
  expect_golden(dir / "points" / "sample_0002.png", "sample_points_0002.png");
  // Auto-framing from the clip bounds: every frame in view.
  RunResult all = run(player() + " --headless --size 64x64 --frames 0:100000 --out " + quote((dir / "all").string()) +
                          " " + quote(cmp.string()),
                      dir);
  ASSERT_EQ(all.status, 0) << all.output;
  int checked = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(dir / "all")) {
    const Coverage c = coverage(load(e.path()));
    EXPECT_GT(c.covered_fraction, 0.02) << e.path();
    EXPECT_FALSE(c.touches_border) << e.path();
    ++checked;
  }
  EXPECT_GT(checked, 1);
}

// Quality level 3 reconstructs with K >> 3 bases: a cheaper, visibly different frame that is
// still in view.
TEST(PlayerHeadlessSample, LowerQualityUsesFewerBases) {
  const fs::path dir = fresh_dir();
  const fs::path cmp = cooked_sample(dir);
  SKIP_WITHOUT_SAMPLE(cmp);
  for (const char* quality : {"0", "3"}) {
    RunResult r = run(player() + " --headless --size 256x256 --frames 40:40 --quality " + quality + " --out " +
                          quote((dir / quality).string()) + " " + quote(cmp.string()),
                      dir);
    ASSERT_EQ(r.status, 0) << r.output;
  }
  const RgbaImage full = load(dir / "0" / "sample_0040.png"), cheap = load(dir / "3" / "sample_0040.png");
  const CompareResult result = compare_images(full, cheap, kChannelThreshold);
  ASSERT_TRUE(result.same_size);
  EXPECT_GT(result.fraction(), 0.002) << result.differing << " of " << result.total;
  std::printf("quality 3 vs 0: %.2f%% of the pixels differ\n", 100.0 * result.fraction());
  EXPECT_FALSE(coverage(cheap).touches_border);
}

TEST(PlayerHeadlessSample, ContactSheetHasARowPerPlaylistEntry) {
  const fs::path dir = fresh_dir();
  const fs::path cmp = cooked_sample(dir);
  SKIP_WITHOUT_SAMPLE(cmp);
  // A playlist file with a relative path, plus the demo: two rows.
  std::ofstream(dir / "list.txt") << "# the sample\nsample.cmp\n";
  const fs::path sheet = dir / "sheet.png";
  RunResult r = run(player() + " --headless --demo --size 96x96 --sheet-frames 3 --playlist " +
                        quote((dir / "list.txt").string()) + " --contact-sheet " + quote(sheet.string()),
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  const RgbaImage image = load(sheet);
  EXPECT_EQ(image.width, 3u * 96u);
  EXPECT_EQ(image.height, 2u * 96u);
}

// --max-frames counts over every entry (and stops before rendering), entries with one name get
// files of their own, frames past a clip's end and empty or unreadable playlists are errors.
TEST(PlayerHeadlessSample, MaxFramesSpansEntriesAndNamesStayApart) {
  const fs::path dir = fresh_dir();
  const fs::path cmp = cooked_sample(dir);
  SKIP_WITHOUT_SAMPLE(cmp);
  std::ofstream(dir / "twice.txt") << "sample.cmp\nsample.cmp\n";
  const fs::path out = dir / "out";
  RunResult r = run(player() + " --headless --size 64x64 --frames 0:1 --max-frames 3 --playlist " +
                        quote((dir / "twice.txt").string()) + " --out " + quote(out.string()),
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "sample_0000.png") && fs::exists(out / "sample_0001.png"));
  EXPECT_TRUE(fs::exists(out / "sample_1_0000.png")) << "the second entry's own name";
  EXPECT_FALSE(fs::exists(out / "sample_1_0001.png")) << "--max-frames 3 across both entries";
  size_t files = 0;
  for (const auto& entry : fs::directory_iterator(out)) files += entry.path().extension() == ".png";
  EXPECT_EQ(files, 3u);

  RunResult none = run(player() + " --headless --size 64x64 --max-frames 0 --out " + quote((dir / "none").string()) + " " +
                           quote(cmp.string()),
                       dir);
  EXPECT_EQ(none.status, 0) << none.output;
  EXPECT_TRUE(!fs::exists(dir / "none") || fs::is_empty(dir / "none")) << "--max-frames 0 renders nothing";

  RunResult past = run(player() + " --headless --size 64x64 --frames 500:600 --out " + quote(out.string()) + " " +
                           quote(cmp.string()),
                       dir);
  EXPECT_NE(past.status, 0) << past.output;
  EXPECT_NE(past.output.find("--frames starts at 500"), std::string::npos) << past.output;
  std::ofstream(dir / "empty.txt") << "# nothing\n";
  RunResult empty = run(player() + " --headless --playlist " + quote((dir / "empty.txt").string()) + " --out " +
                            quote(out.string()),
                        dir);
  EXPECT_NE(empty.status, 0) << empty.output;
  EXPECT_NE(empty.output.find("lists no file"), std::string::npos) << empty.output;
  RunResult folder = run(player() + " --headless --playlist " + quote(dir.string()) + " --out " + quote(out.string()), dir);
  EXPECT_NE(folder.status, 0) << folder.output;
  // A PNG that cannot be written is an error (the device is full), not a file cut short.
  if (fs::exists("/dev/full")) {
    RunResult full = run(player() + " --headless --demo --size 64x64 --contact-sheet /dev/full", dir);
    EXPECT_EQ(full.status, 1) << full.output;
    EXPECT_NE(full.output.find("could not write"), std::string::npos) << full.output;
  }
}

// The window: swapchain, input through the script (play, step, rotate, zoom, quality, points,
// help, a click on the playlist, resize: a swapchain rebuild, switching playlist entries and
// clips), clean exit.
TEST(PlayerWindow, ScriptedSessionUnderXvfbExitsCleanly) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = fresh_dir();
  const fs::path cmp = cooked_sample(dir);
  std::string entries = "--demo";
  if (!cmp.empty()) {
    std::ofstream(dir / "list.txt") << "sample.cmp\n";
    entries += " --playlist " + quote((dir / "list.txt").string());
  }
  const std::string script =
      "0 play; 5 pause; 6 step +1; 7 step -1; 8 rotate 40 15; 9 zoom 0.8; 10 play; 12 quality; 14 points; "
      "16 help; 17 click 520 35; 18 resize 500 360; 22 next-entry; 26 faster; 28 next-clip; 30 reset-view; 32 points off; "
      "34 prev-entry; 38 entry 1; 40 quit";
  RunResult r = run("xvfb-run -a -s '-screen 0 1024x768x24' " + player() + " --size 640x480 --max-frames 200 --script " +
                        quote(script) + " " + entries,
                    dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("coddyac-player: 40 frames"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("validation"), std::string::npos) << r.output;
}

TEST(PlayerWindow, MaxFramesEndsTheLoop) {
  if (std::system("command -v xvfb-run > /dev/null 2>&1") != 0) GTEST_SKIP() << "xvfb-run is not installed";
  const fs::path dir = fresh_dir();
  RunResult r = run("xvfb-run -a " + player() + " --demo --size 320x240 --max-frames 12 --script '0 play'", dir);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("coddyac-player: 12 frames"), std::string::npos) << r.output;
}

TEST(PlayerCommandLine, BadInputFailsWithAMessage) {
  const fs::path dir = fresh_dir();
  RunResult unknown = run(player() + " --headless --no-such-option", dir);
  EXPECT_EQ(unknown.status, 2);
  EXPECT_NE(unknown.output.find("--no-such-option"), std::string::npos) << unknown.output;
  RunResult range = run(player() + " --headless --frames 5:2 --out " + quote(dir.string()), dir);
  EXPECT_EQ(range.status, 2) << range.output;
  RunResult script = run(player() + " --headless --demo --out " + quote(dir.string()) + " --script '0 fly away'", dir);
  EXPECT_EQ(script.status, 2) << script.output;
  EXPECT_NE(script.output.find("fly"), std::string::npos) << script.output;
  RunResult missing = run(player() + " --headless --out " + quote(dir.string()) + " " + quote((dir / "none.cmp").string()), dir);
  EXPECT_EQ(missing.status, 1) << missing.output;
  EXPECT_NE(missing.output.find("none.cmp"), std::string::npos) << missing.output;
  std::ofstream(dir / "garbage.cmp") << "this is not a cmp file";
  RunResult garbage = run(player() + " --headless --out " + quote(dir.string()) + " " + quote((dir / "garbage.cmp").string()), dir);
  EXPECT_EQ(garbage.status, 1) << garbage.output;
}

// The "no validation message" checks above can fail: one invalid call makes the run fail.
TEST(PlayerCommandLine, ValidationMessagesFailTheRun) {
  const fs::path dir = fresh_dir();
  RunResult r = run(player() + " --headless --demo --provoke-validation-error --out " + quote(dir.string()), dir);
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("validation message"), std::string::npos) << r.output;
}

TEST(PlayerScript, ParsesTimedCommandsInFrameOrder) {
  coddyac::Result<std::vector<TimedCommand>> script =
      parse_script("10 step +1; 0 play # start\n@5 rotate 3 -4\n10 quit");
  ASSERT_TRUE(script.ok()) << script.error().describe();
  ASSERT_EQ(script->size(), 4u);
  EXPECT_EQ((*script)[0].frame, 0u);
  EXPECT_EQ((*script)[0].command.name, "play");
  EXPECT_EQ((*script)[1].frame, 5u);
  EXPECT_EQ((*script)[1].command.args, (std::vector<std::string>{"3", "-4"}));
  // Same frame: written order kept.
  EXPECT_EQ((*script)[2].command.name, "step");
  EXPECT_EQ((*script)[3].command.name, "quit");
}

TEST(PlayerScript, RejectsMalformedCommands) {
  for (const char* bad : {"play", "x play", "3", "3 warp", "3 rotate 1", "3 step", "3 quit now", "-1 play"}) {
    coddyac::Result<std::vector<TimedCommand>> script = parse_script(bad);
    EXPECT_FALSE(script.ok()) << "accepted: " << bad;
  }
}
