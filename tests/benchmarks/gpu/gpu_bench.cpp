// GPU reconstruction benchmarks on synthetic PCA segments (a 7k- and a 100k-vertex grid, 32
// frames per segment, K = 16): time per reconstructed frame (positions + normals) on the device
// of a HeadlessContext (the first Vulkan device the loader lists; VK_ICD_FILENAMES picks one, e.g.
// lavapipe's /usr/share/vulkan/icd.d/lvp_icd.x86_64.json), the CPU reference
// (DecodedSegment::reconstruct_frame) in ns per vertex-frame, and GPU memory per asset.
#include <coddyac/vulkan.h>

#include <benchmark/benchmark.h>

#include "gpu/synthetic_mesh.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <map>

namespace coddyac {
namespace {

constexpr uint32_t kFrames = 32, kBases = 16, kFramesPerSubmit = 8;

struct Mesh {
  const char* name;
  uint32_t width, height;
};
const Mesh kMeshes[] = {{"7k", 84, 84}, {"100k", 317, 317}};

vk::HeadlessContext* gpu() {
  static std::unique_ptr<vk::HeadlessContext> context = [] {
    Result<std::unique_ptr<vk::HeadlessContext>> created = vk::HeadlessContext::create();
    if (!created) {
      std::fprintf(stderr, "gpu_bench: %s\n", created.error().describe().c_str());
      return std::unique_ptr<vk::HeadlessContext>();
    }
    std::fprintf(stderr, "gpu_bench: device %s\n", created.value()->device_name().c_str());
    return std::move(created.value());
  }();
  return context.get();
}

const test::SyntheticAsset& asset_for(int mesh) {
  static std::map<int, test::SyntheticAsset> cache;
  auto it = cache.find(mesh);
  if (it == cache.end())
    it = cache.emplace(mesh, test::make_synthetic_asset(kMeshes[mesh].width, kMeshes[mesh].height,
                                                        {{{kFrames, kBases}, {kFrames, kBases}}}))
             .first;
  return it->second;
}

void BM_GpuReconstructFrame(benchmark::State& state) {
  const int mesh = int(state.range(0));
  const auto precision = state.range(1) ? vk::StoragePrecision::fp16 : vk::StoragePrecision::fp32;
  const uint32_t basis_limit = uint32_t(state.range(2));
  vk::HeadlessContext* context = gpu();
  if (!context) return state.SkipWithError("no Vulkan device");
  const test::SyntheticAsset& asset = asset_for(mesh);
  vk::GpuAssetOptions options;
  options.precision = precision;
  Result<std::unique_ptr<vk::GpuAsset>> gpu_asset = vk::GpuAsset::create(context->context(), asset.topology, asset.layout, options);
  if (!gpu_asset) return state.SkipWithError(gpu_asset.error().describe().c_str());
  for (uint32_t s = 0; s < asset.segments.size(); ++s)
    if (!gpu_asset.value()->upload_segment(s, asset.segments[s])) return state.SkipWithError("upload failed");
  Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset.value());
  if (!instance) return state.SkipWithError(instance.error().describe().c_str());

  uint32_t frame = 0;
  for (auto _ : state) {
    Result<void> submitted = context->submit_and_wait([&](VkCommandBuffer cmd) {
      for (uint32_t i = 0; i < kFramesPerSubmit; ++i, ++frame) {
        // Fractional times that cross the segment boundary now and then: both segments bound.
        const FrameSample sample{0, frame % kFrames, (frame % kFrames) + 1 == kFrames ? 1u : 0u,
                                 ((frame % kFrames) + 1) % kFrames, 0.5f};
        (void)instance.value()->record(cmd, vk::InstanceFrame{sample, basis_limit});
      }
    });
    if (!submitted) return state.SkipWithError(submitted.error().describe().c_str());
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * kFramesPerSubmit);  // items = frames
  // A rate, inverted: elapsed seconds / (frames * 1e-3) = milliseconds per frame.
  state.counters["ms_per_frame"] = benchmark::Counter(double(state.iterations()) * kFramesPerSubmit * 1e-3,
                                                      benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["vertices"] = asset.layout.vertex_count;
  state.SetLabel(std::string(kMeshes[mesh].name) + (precision == vk::StoragePrecision::fp16 ? " fp16" : " fp32") +
                 " K=" + std::to_string(std::min(basis_limit, kBases)));
}
BENCHMARK(BM_GpuReconstructFrame)
    ->Args({0, 0, 16})->Args({0, 1, 16})->Args({0, 0, 4})
    ->Args({1, 0, 16})->Args({1, 1, 16})->Args({1, 0, 4})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(0.5);

#ifdef CODDYAC_HAVE_CPU_RECONSTRUCT
void BM_CpuReconstructFrame(benchmark::State& state) {
  const test::SyntheticAsset& asset = asset_for(int(state.range(0)));
  const DecodedSegment& segment = asset.segments[0];
  std::vector<float> positions(size_t(segment.vertex_count) * 3);
  uint32_t frame = 0;
  for (auto _ : state) {
    segment.reconstruct_frame(frame++ % segment.frame_count, positions);
    benchmark::DoNotOptimize(positions.data());
  }
  const double vertex_frames = double(state.iterations()) * segment.vertex_count;
  state.counters["ns_per_vertex_frame"] =
      benchmark::Counter(vertex_frames * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.SetLabel(std::string(kMeshes[state.range(0)].name) + " K=16");
}
BENCHMARK(BM_CpuReconstructFrame)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->MinTime(0.3);
#endif

// GPU memory of each mesh's asset (two segments of 32 frames) against the raw float positions
// and a 16-bit-per-channel vertex animation texture (RGBA16: 8 bytes per vertex-frame; RGB16
// would be 6) of the same 64 frames.
void print_memory_table() {
  vk::HeadlessContext* context = gpu();
  if (!context) return;
  std::printf("\nGPU memory per asset (%u frames, K=%u, render vertices incl. seam copies):\n", 2 * kFrames, kBases);
  std::printf("%-6s %-5s %12s %12s %12s %14s %14s %10s\n", "mesh", "store", "topology", "segments", "instance",
              "raw float xyz", "VAT RGBA16", "vs VAT");
  for (int mesh = 0; mesh < 2; ++mesh) {
    const test::SyntheticAsset& asset = asset_for(mesh);
    for (auto precision : {vk::StoragePrecision::fp32, vk::StoragePrecision::fp16}) {
      vk::GpuAssetOptions options;
      options.precision = precision;
      Result<std::unique_ptr<vk::GpuAsset>> gpu_asset =
          vk::GpuAsset::create(context->context(), asset.topology, asset.layout, options);
      if (!gpu_asset) continue;
      for (uint32_t s = 0; s < asset.segments.size(); ++s) (void)gpu_asset.value()->upload_segment(s, asset.segments[s]);
      Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset.value());
      const vk::GpuMemoryStats m = gpu_asset.value()->memory();
      const uint64_t frames = 2 * kFrames, vertices = asset.topology.render_vertex_count();
      const uint64_t raw = vertices * frames * 12, vat = vertices * frames * 8;
      std::printf("%-6s %-5s %12llu %12llu %12llu %14llu %14llu %9.2fx\n", kMeshes[mesh].name,
                  precision == vk::StoragePrecision::fp16 ? "fp16" : "fp32", (unsigned long long)m.topology_bytes,
                  (unsigned long long)m.segment_bytes, (unsigned long long)(instance ? instance.value()->memory_bytes() : 0),
                  (unsigned long long)raw, (unsigned long long)vat, double(vat) / double(m.segment_bytes));
    }
  }
}

}  // namespace
}  // namespace coddyac

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  coddyac::print_memory_table();
  return 0;
}
