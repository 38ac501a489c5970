// The command-line tools on bad input (what a build farm feeds them when an artist commits a
// broken file): coddyac-cook exits non-zero with a message naming the tool and leaves no output
// (an existing output stays as it was); coddyac-decode on a damaged .cmp exits 1 and writes
// nothing.
#include <coddyac/cooker/cook.h>

#include "fuzz/seed_meshes.h"
#include "gltf/gltf_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <cstdio>
#include <string>
#include <sys/wait.h>

namespace coddyac {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

// The file's bytes (empty when it cannot be read).
inline std::string read_file_text(const std::string& path) {
  std::string text;
  if (std::FILE* in = std::fopen(path.c_str(), "rb")) {
    char buffer[4096];
    size_t got = 0;
    while ((got = std::fread(buffer, 1, sizeof(buffer), in)) > 0) text.append(buffer, got);
    std::fclose(in);
  }
  return text;
}

struct ToolRun {
  int exit_code = -1;
  std::string output;  // stdout and stderr
};

std::string quoted(const std::string& text) {
  std::string out = "'";
  for (char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out.push_back(c);
    }
  }
  out.push_back('\'');
  return out;
}

ToolRun run_tool(const std::string& tool, const std::vector<std::string>& args, const TempDir& dir) {
  std::string command = quoted(tool);
  for (const std::string& arg : args) {
    command += ' ';
    command += quoted(arg);
  }
  const std::string log = dir.file("tool.log");
  command += " >";
  command += quoted(log);
  command += " 2>&1";
  const int status = std::system(command.c_str());
  ToolRun run;
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  run.output = read_file_text(log);
  fs::remove(log);
  return run;
}

// Everything in `dir` (recursively) other than the inputs named in `inputs`.
std::vector<std::string> outputs_in(const TempDir& dir, const std::vector<std::string>& inputs) {
  std::vector<std::string> found;
  for (const auto& entry : fs::recursive_directory_iterator(dir.path())) {
    const std::string name = fs::relative(entry.path(), dir.path()).string();
    bool input = false;
    for (const std::string& in : inputs) input = input || name == in || name.rfind(in + "/", 0) == 0;
    if (!input) found.push_back(name);
  }
  return found;
}

void write_obj(const std::string& path, const std::string& text) { test::write_text(path, text); }

std::vector<uint8_t> valid_cmp() {
  cooker::CookOptions options;
  options.explicit_parameters = true;
  options.parameters.basis_count = 2;
  auto cooked = cooker::cook_animation(fuzz::waving_grid(4, 6), options);
  EXPECT_TRUE(cooked.ok()) << (cooked.ok() ? "" : cooked.error().describe());
  return cooked.ok() ? cooked->bytes : std::vector<uint8_t>{};
}

TEST(ToolsBadInput, CookRefusesBadInputAndLeavesNoOutput) {
  // Property: for each broken input, coddyac-cook exits non-zero, prints a message that names the
  // tool, and the output file does not appear.
  TempDir dir;
  test::write_text(dir.file("broken.gltf"), "{\"asset\":{\"version\":\"2.0\"},\"meshes\":[{\"primitives\":[{");
  test::write_bytes(dir.file("truncated.glb"), {'g', 'l', 'T', 'F', 2, 0, 0, 0, 200, 0, 0, 0, 40, 0});
  test::write_text(dir.file("not_gltf.glb"), "hello");
  fs::create_directories(dir.path() / "empty_sequence");
  fs::create_directories(dir.path() / "mismatched_sequence");
  write_obj(dir.file("mismatched_sequence/1.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  write_obj(dir.file("mismatched_sequence/2.obj"), "v 0 0 0\nv 1 0 0\nf 1 2 2\n");
  fs::create_directories(dir.path() / "bad_index_sequence");
  write_obj(dir.file("bad_index_sequence/1.obj"), "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99\n");
  fs::create_directories(dir.path() / "nan_sequence");
  write_obj(dir.file("nan_sequence/1.obj"), "v 0 0 nan\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::vector<std::string> inputs = {"broken.gltf", "truncated.glb", "not_gltf.glb", "empty_sequence",
                                           "mismatched_sequence", "bad_index_sequence", "nan_sequence"};
  for (const std::string& input : inputs) {
    const std::string out = dir.file("out.cmp");
    ToolRun run = run_tool(CODDYAC_COOK_TOOL, {dir.file(input), "-o", out, "--quiet"}, dir);
    EXPECT_NE(run.exit_code, 0) << input << ": " << run.output;
    EXPECT_LT(run.exit_code, 128) << input << " crashed: " << run.output;
    EXPECT_NE(run.output.find("coddyac-cook"), std::string::npos) << input << ": no message: " << run.output;
    EXPECT_EQ(outputs_in(dir, inputs), std::vector<std::string>{}) << input << " left output behind";
  }
  ToolRun missing = run_tool(CODDYAC_COOK_TOOL, {dir.file("no_such_input"), "-o", dir.file("out.cmp")}, dir);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_FALSE(fs::exists(dir.file("out.cmp")));
}

TEST(ToolsBadInput, CookFailureKeepsAnExistingOutputIntact) {
  // Property: a failed cook over an existing output leaves that file byte for byte as it was.
  TempDir dir;
  test::write_text(dir.file("broken.gltf"), "{ not json");
  test::write_text(dir.file("out.cmp"), "the previous, good asset");
  ToolRun run = run_tool(CODDYAC_COOK_TOOL, {dir.file("broken.gltf"), "-o", dir.file("out.cmp"), "--quiet"}, dir);
  EXPECT_NE(run.exit_code, 0);
  EXPECT_EQ(read_file_text(dir.file("out.cmp")), "the previous, good asset");
  EXPECT_EQ(outputs_in(dir, {"broken.gltf", "out.cmp"}), std::vector<std::string>{});
}

TEST(ToolsBadInput, DecodeRefusesDamagedFilesAndWritesNothing) {
  // Property: coddyac-decode on a valid file writes frames (the baseline); on a file with one
  // byte changed, a truncated file, an empty file or a missing one, it exits 1, names the problem,
  // and neither the frames file nor the OBJ folder appears.
  TempDir dir;
  const std::vector<uint8_t> file = valid_cmp();
  ASSERT_FALSE(file.empty());
  test::write_bytes(dir.file("good.cmp"), file);
  ToolRun good = run_tool(CODDYAC_DECODE_TOOL, {dir.file("good.cmp"), "--frames", dir.file("good.f32")}, dir);
  ASSERT_EQ(good.exit_code, 0) << good.output;
  EXPECT_EQ(fs::file_size(dir.file("good.f32")), size_t(6) * 16 * 3 * 4);
  fs::remove(dir.file("good.f32"));

  std::vector<uint8_t> flipped = file;
  flipped[flipped.size() / 2] ^= 0x20;
  test::write_bytes(dir.file("flipped.cmp"), flipped);
  test::write_bytes(dir.file("truncated.cmp"), std::vector<uint8_t>(file.begin(), file.begin() + std::ptrdiff_t(file.size() - 7)));
  test::write_bytes(dir.file("empty.cmp"), {});
  const std::vector<std::string> inputs = {"good.cmp", "flipped.cmp", "truncated.cmp", "empty.cmp"};
  for (const char* input : {"flipped.cmp", "truncated.cmp", "empty.cmp", "missing.cmp"}) {
    for (const char* mode : {"--frames", "--obj"}) {
      const std::string out = dir.file(std::string(mode) == "--frames" ? "out.f32" : "out_obj");
      ToolRun run = run_tool(CODDYAC_DECODE_TOOL, {dir.file(input), mode, out}, dir);
      EXPECT_EQ(run.exit_code, 1) << input << " " << mode << ": " << run.output;
      EXPECT_NE(run.output.find("coddyac-decode"), std::string::npos) << input << ": no message: " << run.output;
      EXPECT_EQ(outputs_in(dir, inputs), std::vector<std::string>{}) << input << " " << mode << " wrote output";
    }
  }
}

}  // namespace
}  // namespace coddyac
