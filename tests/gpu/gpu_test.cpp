// GPU reconstruction on lavapipe with the validation layer on (any validation message fails).
// Properties: GPU positions equal a double-precision CPU reference within 1e-5 of the model size
// (every frame, several multi-segment clips, fractional times across segment boundaries, the
// basis limit); fp16 storage within its own bound; normals equal a CPU area-weighted normal;
// many instances at different times in one submit; bad input is refused.
#include <coddyac/vulkan.h>

#include <gtest/gtest.h>

#include "gpu/synthetic_mesh.h"

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace coddyac {
namespace {

using test::SyntheticAsset;

class GpuTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    const char* lavapipe = "/usr/share/vulkan/icd.d/lvp_icd.x86_64.json";
    if (std::filesystem::exists(lavapipe)) setenv("VK_ICD_FILENAMES", lavapipe, 0);
    vk::HeadlessOptions options;
    options.validation = true;
    Result<std::unique_ptr<vk::HeadlessContext>> created = vk::HeadlessContext::create(options);
    if (created) context_ = std::move(created.value()).release();
    else creation_error_ = new std::string(created.error().describe());
  }
  static void TearDownTestSuite() {
    delete context_;
    context_ = nullptr;
  }
  void SetUp() override {
    ASSERT_NE(context_, nullptr) << (creation_error_ ? *creation_error_ : "");
    messages_before_ = context_->validation_message_count();
  }
  void TearDown() override {
    if (!context_) return;
    const std::vector<std::string> messages = context_->validation_messages();
    for (size_t i = messages_before_; i < messages.size(); ++i) ADD_FAILURE() << "validation: " << messages[i];
  }

  vk::HeadlessContext& gpu() { return *context_; }

  template <class T>
  std::vector<T> download(VkBuffer buffer, size_t count) {
    Result<std::vector<uint8_t>> bytes = gpu().download(buffer, 0, count * sizeof(T));
    EXPECT_TRUE(bytes.ok()) << (bytes ? "" : bytes.error().describe());
    std::vector<T> out(count);
    if (bytes) std::memcpy(out.data(), bytes->data(), count * sizeof(T));
    return out;
  }

  static vk::HeadlessContext* context_;
  static std::string* creation_error_;
  size_t messages_before_ = 0;
};

vk::HeadlessContext* GpuTest::context_ = nullptr;
std::string* GpuTest::creation_error_ = nullptr;

SyntheticAsset multi_segment_asset() {
  // Clip 0: three segments with different K; clip 1: one frame; clip 2: K = 0 (mean only).
  return test::make_synthetic_asset(13, 11, {{{5, 4}, {7, 6}, {4, 3}}, {{1, 2}}, {{3, 0}}});
}

// Positions at `time` of a clip from the reference: the blend of two reference frames.
std::vector<double> reference_at(const SyntheticAsset& asset, const FrameSample& s, uint32_t basis_limit = ~0u) {
  const std::vector<double> a = test::reference_frame(asset.segments[s.segment0], s.frame0, basis_limit);
  const std::vector<double> b = test::reference_frame(asset.segments[s.segment1], s.frame1, basis_limit);
  std::vector<double> out(a.size());
  for (size_t i = 0; i < a.size(); ++i) out[i] = a[i] + (b[i] - a[i]) * double(s.weight);
  return out;
}

// Area-weighted vertex normals by scattering face normals (a different algorithm from the
// GPU's gather), normalized; zero where the sum is zero.
std::vector<double> reference_normals(const Topology& topology, const std::vector<double>& p) {
  std::vector<double> n(p.size(), 0.0);
  for (size_t t = 0; t + 2 < topology.triangles.size(); t += 3) {
    const uint32_t i[3] = {topology.triangles[t], topology.triangles[t + 1], topology.triangles[t + 2]};
    double e1[3], e2[3];
    for (int a = 0; a < 3; ++a) {
      e1[a] = p[3 * i[1] + a] - p[3 * i[0] + a];
      e2[a] = p[3 * i[2] + a] - p[3 * i[0] + a];
    }
    const double c[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
    for (int corner = 0; corner < 3; ++corner)
      for (int a = 0; a < 3; ++a) n[3 * i[corner] + a] += c[a];
  }
  for (size_t v = 0; v < n.size(); v += 3) {
    const double len = std::sqrt(n[v] * n[v] + n[v + 1] * n[v + 1] + n[v + 2] * n[v + 2]);
    for (int a = 0; a < 3; ++a) n[v + a] = len > 0 ? n[v + a] / len : 0.0;
  }
  return n;
}

double max_abs_difference(const std::vector<float>& gpu, const std::vector<double>& cpu) {
  double worst = 0.0;
  for (size_t i = 0; i < cpu.size(); ++i) worst = std::max(worst, std::fabs(double(gpu[i]) - cpu[i]));
  return worst;
}

// The harness itself: the validation layer is active and its messages are counted (so the
// zero-message checks of the other tests mean something). A zero-sized buffer is invalid usage.
TEST_F(GpuTest, ValidationLayerReportsInvalidUsage) {
  RecordProperty("device", gpu().device_name());
  const uint32_t before = gpu().validation_message_count();
  VkBufferCreateInfo info{};
  info.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
  info.size = 0;
  info.usage = VK_BUFFER_USAGE_STORAGE_BUFFER_BIT;
  VkBuffer buffer = VK_NULL_HANDLE;
  if (vkCreateBuffer(gpu().context().device, &info, nullptr, &buffer) == VK_SUCCESS && buffer)
    vkDestroyBuffer(gpu().context().device, buffer, nullptr);
  EXPECT_GT(gpu().validation_message_count(), before);
  messages_before_ = gpu().validation_message_count();  // expected messages: not a failure
}

TEST_F(GpuTest, EveryFrameOfEveryClipMatchesCpuReference) {
  const SyntheticAsset asset = multi_segment_asset();
  test::MemorySegmentSource source(asset.layout, asset.segments);
  for (uint32_t clip = 0; clip < asset.layout.clips.size(); ++clip) {
    Result<std::vector<float>> frames = vk::reconstruct_clip_gpu(gpu(), asset.topology, source, clip);
    ASSERT_TRUE(frames.ok()) << frames.error().describe();
    const ClipInfo& info = asset.layout.clips[clip];
    const size_t frame_floats = size_t(asset.layout.vertex_count) * 3;
    ASSERT_EQ(frames->size(), info.frame_count * frame_floats);
    for (uint32_t f = 0; f < info.frame_count; ++f) {
      Result<FrameSample> s = sample_clip(asset.layout, clip, f / double(info.frames_per_second), false);
      ASSERT_TRUE(s.ok());
      ASSERT_EQ(s->weight, 0.0f);
      const std::vector<double> expected = test::reference_frame(asset.segments[s->segment0], s->frame0);
      const std::vector<float> got(frames->begin() + f * frame_floats, frames->begin() + (f + 1) * frame_floats);
      EXPECT_LE(max_abs_difference(got, expected), 1e-5 * asset.size) << "clip " << clip << " frame " << f;
    }
  }
}

TEST_F(GpuTest, BasisLimitMatchesReferenceWithFewerBases) {
  const SyntheticAsset asset = multi_segment_asset();
  test::MemorySegmentSource source(asset.layout, asset.segments);
  vk::GpuDecodeOptions options;
  options.basis_limit = 2;
  Result<std::vector<float>> frames = vk::reconstruct_clip_gpu(gpu(), asset.topology, source, 0, options);
  ASSERT_TRUE(frames.ok()) << frames.error().describe();
  const size_t frame_floats = size_t(asset.layout.vertex_count) * 3;
  double full_vs_limited = 0.0;
  for (uint32_t f = 0; f < asset.layout.clips[0].frame_count; ++f) {
    Result<FrameSample> s = sample_clip(asset.layout, 0, f / 30.0, false);
    ASSERT_TRUE(s.ok());
    const std::vector<double> expected = test::reference_frame(asset.segments[s->segment0], s->frame0, 2);
    const std::vector<double> full = test::reference_frame(asset.segments[s->segment0], s->frame0);
    const std::vector<float> got(frames->begin() + f * frame_floats, frames->begin() + (f + 1) * frame_floats);
    EXPECT_LE(max_abs_difference(got, expected), 1e-5 * asset.size) << "frame " << f;
    full_vs_limited = std::max(full_vs_limited, max_abs_difference(got, full));
  }
  EXPECT_GT(full_vs_limited, 1e-3) << "the limit must change the result (the extra bases are not zero)";
}

// Property: fp16 storage stays within its bound in any model units (the coefficients and the mean
// scaled by 1e-9 .. 1e10: halves scaled only to balance the two arrays went subnormal or
// overflowed at the ends).
TEST_F(GpuTest, Fp16StorageWithinItsBound) {
  double worst_ratio = 0.0;
  for (double units : {1e-9, 1.0, 1e10}) {
    SyntheticAsset asset = multi_segment_asset();
    for (DecodedSegment& segment : asset.segments) {
      for (float& c : segment.coefficients) c = float(c * units);
      for (float& m : segment.mean) m = float(m * units);
    }
    asset.size *= units;
    test::MemorySegmentSource source(asset.layout, asset.segments);
    vk::GpuDecodeOptions options;
    options.precision = vk::StoragePrecision::fp16;
    Result<std::vector<float>> frames = vk::reconstruct_clip_gpu(gpu(), asset.topology, source, 0, options);
    ASSERT_TRUE(frames.ok()) << frames.error().describe();
    const size_t frame_floats = size_t(asset.layout.vertex_count) * 3;
    for (uint32_t f = 0; f < asset.layout.clips[0].frame_count; ++f) {
      Result<FrameSample> s = sample_clip(asset.layout, 0, f / 30.0, false);
      ASSERT_TRUE(s.ok());
      const DecodedSegment& seg = asset.segments[s->segment0];
      const std::vector<double> expected = test::reference_frame(seg, s->frame0);
      double max_c = 0.0, max_b = 0.0;
      for (float c : seg.coefficients) max_c = std::max(max_c, double(std::fabs(c)));
      for (float b : seg.basis) max_b = std::max(max_b, double(std::fabs(b)));
      for (uint32_t v = 0; v < seg.vertex_count; ++v)
        for (uint32_t a = 0; a < 3; ++a) {
          // Each half has relative error <= 2^-11 (the product <= 2^-10), or absolute error 2^-25
          // of its array's largest magnitude where it is subnormal; plus the fp32 accumulation.
          double magnitude = 0.0;
          for (uint32_t k = 0; k < seg.basis_count; ++k)
            magnitude += std::fabs(double(seg.coefficients[v * seg.basis_count + k]) *
                                   seg.basis[k * 3 * seg.frame_count + 3 * s->frame0 + a]);
          const double bound = magnitude * std::ldexp(1.0, -10) * 1.01 +
                               std::ldexp(1.0, -24) * max_c * max_b * seg.basis_count + 1e-6 * asset.size;
          const double error = std::fabs(double((*frames)[f * frame_floats + 3 * v + a]) - expected[3 * v + a]);
          EXPECT_LE(error, bound) << "units " << units << " frame " << f << " vertex " << v;
          worst_ratio = std::max(worst_ratio, error / bound);
        }
    }
  }
  RecordProperty("fp16_worst_error_over_bound", std::to_string(worst_ratio));
}

// Uploads every segment of the asset into a GPU asset.
std::unique_ptr<vk::GpuAsset> upload_all(vk::HeadlessContext& gpu, const SyntheticAsset& asset,
                                         vk::StoragePrecision precision = vk::StoragePrecision::fp32) {
  vk::GpuAssetOptions options;
  options.precision = precision;
  Result<std::unique_ptr<vk::GpuAsset>> created = vk::GpuAsset::create(gpu.context(), asset.topology, asset.layout, options);
  EXPECT_TRUE(created.ok()) << (created ? "" : created.error().describe());
  if (!created) return nullptr;
  for (uint32_t s = 0; s < asset.segments.size(); ++s) {
    Result<void> uploaded = created.value()->upload_segment(s, asset.segments[s]);
    EXPECT_TRUE(uploaded.ok()) << (uploaded ? "" : uploaded.error().describe());
  }
  return std::move(created.value());
}

TEST_F(GpuTest, ManyInstancesAtFractionalTimesInOneSubmit) {
  const SyntheticAsset asset = multi_segment_asset();
  std::unique_ptr<vk::GpuAsset> gpu_asset = upload_all(gpu(), asset);
  ASSERT_TRUE(gpu_asset);
  // Times that hit exact frames, mid-frame blends and both segment boundaries (frames 4|5, 11|12).
  const double times[] = {0.0, 0.5 / 30, 4.25 / 30, 4.75 / 30, 11.5 / 30, 15.0 / 30, 7.9 / 30, 2.0 / 30};
  std::vector<std::unique_ptr<vk::GpuInstance>> instances;
  std::vector<vk::GpuInstance*> pointers;
  std::vector<vk::InstanceFrame> frames;
  for (double t : times) {
    Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset);
    ASSERT_TRUE(instance.ok()) << instance.error().describe();
    Result<FrameSample> s = sample_clip(asset.layout, 0, t, false);
    ASSERT_TRUE(s.ok());
    frames.push_back(vk::InstanceFrame{s.value()});
    pointers.push_back(instance.value().get());
    instances.push_back(std::move(instance.value()));
  }
  EXPECT_NE(frames[2].sample.segment0, frames[3].sample.segment1) << "one blend must cross a segment boundary";
  Result<void> recorded;
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) { recorded = vk::record_instances(cmd, pointers, frames); }).ok());
  ASSERT_TRUE(recorded.ok()) << recorded.error().describe();

  const Topology& topo = asset.topology;
  for (size_t i = 0; i < instances.size(); ++i) {
    const std::vector<double> expected = reference_at(asset, frames[i].sample);
    const std::vector<double> normals = reference_normals(topo, expected);
    const std::vector<float> vertices = download<float>(instances[i]->vertex_buffer(), size_t(topo.render_vertex_count()) * 6);
    double position_error = 0.0, normal_error = 0.0;
    for (uint32_t r = 0; r < topo.render_vertex_count(); ++r) {
      const uint32_t v = topo.render_to_vertex[r];
      for (int a = 0; a < 3; ++a) {
        position_error = std::max(position_error, std::fabs(vertices[6 * r + a] - expected[3 * v + a]));
        normal_error = std::max(normal_error, std::fabs(vertices[6 * r + 3 + a] - normals[3 * v + a]));
      }
    }
    EXPECT_LE(position_error, 1e-5 * asset.size) << "instance " << i << " at t=" << times[i];
    EXPECT_LE(normal_error, 1e-4) << "instance " << i;
    // Seam copies (render vertices past the welded ones) carry exactly their vertex's normal.
    for (uint32_t r = topo.vertex_count; r < topo.render_vertex_count(); ++r) {
      const uint32_t v = topo.render_to_vertex[r];
      for (int a = 0; a < 6; ++a) ASSERT_EQ(vertices[6 * r + a], vertices[6 * v + a]) << "seam vertex " << r;
    }
  }
}

// Property: more work groups than maxComputeWorkGroupCount[0] (here: one vertex per group, more
// vertices than the limit) still reconstruct every vertex: the dispatch goes in rows.
TEST_F(GpuTest, DispatchBeyondTheWorkGroupCountLimitCoversEveryVertex) {
  VkPhysicalDeviceProperties properties;
  vkGetPhysicalDeviceProperties(gpu().context().physical_device, &properties);
  const uint32_t limit = properties.limits.maxComputeWorkGroupCount[0];
  if (limit > (1u << 20)) GTEST_SKIP() << "maxComputeWorkGroupCount[0] = " << limit << ": too large to exceed here";
  const uint32_t width = 300, height = (limit + 10) / width + 2;  // more vertices than the limit
  const SyntheticAsset asset = test::make_synthetic_asset(width, height, {{{2, 3}}});
  ASSERT_GT(asset.layout.vertex_count, limit);
  vk::GpuAssetOptions options;
  options.workgroup_size = 1;
  Result<std::unique_ptr<vk::GpuAsset>> gpu_asset = vk::GpuAsset::create(gpu().context(), asset.topology, asset.layout, options);
  ASSERT_TRUE(gpu_asset.ok()) << gpu_asset.error().describe();
  ASSERT_TRUE(gpu_asset.value()->upload_segment(0, asset.segments[0]).ok());
  Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset.value());
  ASSERT_TRUE(instance.ok());
  const FrameSample sample{0, 1, 0, 1, 0.0f};
  Result<void> recorded;
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) { recorded = instance.value()->record(cmd, {sample}); }).ok());
  ASSERT_TRUE(recorded.ok()) << recorded.error().describe();
  const std::vector<float> welded = download<float>(instance.value()->welded_position_buffer(), asset.layout.vertex_count * 3);
  EXPECT_LE(max_abs_difference(welded, reference_at(asset, sample)), 1e-5 * asset.size);
  const std::vector<float> vertices =
      download<float>(instance.value()->vertex_buffer(), size_t(asset.topology.render_vertex_count()) * 6);
  const uint32_t last = asset.topology.render_vertex_count() - 1;
  EXPECT_NE(vertices[6 * last + 3] * vertices[6 * last + 3] + vertices[6 * last + 5] * vertices[6 * last + 5], 0.0f)
      << "the last render vertex has its normal";
}

// Property: a null instance, first or later, and one instance twice in a call are refused.
TEST_F(GpuTest, RecordInstancesRefusesNullAndRepeatedInstances) {
  const SyntheticAsset asset = multi_segment_asset();
  std::unique_ptr<vk::GpuAsset> gpu_asset = upload_all(gpu(), asset);
  ASSERT_TRUE(gpu_asset);
  Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset);
  ASSERT_TRUE(instance.ok());
  const vk::InstanceFrame frame{FrameSample{0, 1, 0, 1, 0.0f}};
  const std::vector<vk::InstanceFrame> two{frame, frame};
  Result<void> null_first, null_second, repeated;
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) {
    vk::GpuInstance* const a[2] = {nullptr, instance.value().get()};
    vk::GpuInstance* const b[2] = {instance.value().get(), nullptr};
    vk::GpuInstance* const c[2] = {instance.value().get(), instance.value().get()};
    null_first = vk::record_instances(cmd, a, two);
    null_second = vk::record_instances(cmd, b, two);
    repeated = vk::record_instances(cmd, c, two);
  }).ok());
  EXPECT_FALSE(null_first.ok());
  EXPECT_FALSE(null_second.ok());
  EXPECT_FALSE(repeated.ok());
}

TEST_F(GpuTest, SameInstanceRecordedTwiceKeepsTheLastFrame) {
  const SyntheticAsset asset = multi_segment_asset();
  std::unique_ptr<vk::GpuAsset> gpu_asset = upload_all(gpu(), asset);
  ASSERT_TRUE(gpu_asset);
  Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(*gpu_asset);
  ASSERT_TRUE(instance.ok());
  const FrameSample first{0, 1, 0, 2, 0.5f}, second{1, 6, 2, 0, 0.25f};
  Result<void> a, b;
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) {
    a = instance.value()->record(cmd, {first});
    b = instance.value()->record(cmd, {second});
  }).ok());
  ASSERT_TRUE(a.ok() && b.ok());
  const std::vector<float> welded = download<float>(instance.value()->welded_position_buffer(), asset.layout.vertex_count * 3);
  EXPECT_LE(max_abs_difference(welded, reference_at(asset, second)), 1e-5 * asset.size);
}

TEST_F(GpuTest, RefusesMissingSegmentsAndBadFrames) {
  const SyntheticAsset asset = multi_segment_asset();
  Result<std::unique_ptr<vk::GpuAsset>> created = vk::GpuAsset::create(gpu().context(), asset.topology, asset.layout);
  ASSERT_TRUE(created.ok());
  vk::GpuAsset& gpu_asset = *created.value();
  ASSERT_TRUE(gpu_asset.upload_segment(0, asset.segments[0]).ok());
  Result<std::unique_ptr<vk::GpuInstance>> instance = vk::GpuInstance::create(gpu_asset);
  ASSERT_TRUE(instance.ok());
  Result<void> missing, bad_frame, bad_weight;
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) {
    missing = instance.value()->record(cmd, {FrameSample{0, 4, 1, 0, 0.5f}});
    bad_frame = instance.value()->record(cmd, {FrameSample{0, 5, 0, 0, 0.0f}});
    bad_weight = instance.value()->record(cmd, {FrameSample{0, 0, 0, 1, 2.0f}});
  }).ok());
  EXPECT_FALSE(missing.ok());
  EXPECT_FALSE(bad_frame.ok());
  EXPECT_FALSE(bad_weight.ok());
  // Shape mismatch and out-of-range segment index are refused on upload.
  EXPECT_FALSE(gpu_asset.upload_segment(1, asset.segments[0]).ok());
  EXPECT_FALSE(gpu_asset.upload_segment(99, asset.segments[0]).ok());
  // Topology with an index out of range is refused.
  Topology broken = asset.topology;
  broken.triangles[4] = broken.vertex_count;
  EXPECT_FALSE(vk::GpuAsset::create(gpu().context(), broken, asset.layout).ok());
  broken = asset.topology;
  broken.render_triangles.back() = broken.render_vertex_count();
  EXPECT_FALSE(vk::GpuAsset::create(gpu().context(), broken, asset.layout).ok());
}

TEST_F(GpuTest, MemoryIsReportedAndReleasedAfterFramesInFlight) {
  const SyntheticAsset asset = multi_segment_asset();
  std::unique_ptr<vk::GpuAsset> fp32 = upload_all(gpu(), asset);
  std::unique_ptr<vk::GpuAsset> fp16 = upload_all(gpu(), asset, vk::StoragePrecision::fp16);
  ASSERT_TRUE(fp32 && fp16);
  uint64_t decoded_bytes = 0;
  for (uint32_t s = 0; s < asset.segments.size(); ++s) decoded_bytes += asset.layout.decoded_bytes(s);
  const vk::GpuMemoryStats m32 = fp32->memory(), m16 = fp16->memory();
  EXPECT_EQ(m32.resident_segments, asset.segments.size());
  EXPECT_GE(m32.segment_bytes, decoded_bytes);
  EXPECT_LT(m16.segment_bytes, m32.segment_bytes);
  EXPECT_GT(m32.topology_bytes, asset.topology.render_triangles.size() * 4);

  fp32->release_segment(0);
  EXPECT_FALSE(fp32->is_resident(0));
  EXPECT_GT(fp32->memory().pending_release_bytes, 0u);
  for (uint32_t i = 0; i < fp32->options().frames_in_flight; ++i) fp32->next_frame();
  EXPECT_EQ(fp32->memory().pending_release_bytes, 0u);
  EXPECT_LT(fp32->memory().segment_bytes, m32.segment_bytes);
}

}  // namespace
}  // namespace coddyac

namespace coddyac {
namespace {

// The Player ties the streamer and the GPU: instances at different times (one of them blending
// across a segment boundary) show exactly their reference frames once their segments arrived;
// before that they report no frame; a seek far away releases the old GPU segments.
TEST_F(GpuTest, PlayerShowsEachInstanceAtItsTime) {
  const SyntheticAsset asset = multi_segment_asset();
  auto topology = std::make_shared<const Topology>(asset.topology);
  auto source = std::make_shared<const test::MemorySegmentSource>(asset.layout, asset.segments);
  vk::PlayerOptions options;
  options.gpu_window_seconds = 0.0;
  options.streamer.prefetch_seconds = 0.1;
  Result<std::unique_ptr<vk::Player>> created = vk::Player::create(gpu().context(), topology, source, options);
  ASSERT_TRUE(created.ok()) << created.error().describe();
  vk::Player& player = *created.value();

  const PlaybackPosition positions[] = {{0, 0.5 / 30, 1.0f, false}, {0, 4.5 / 30, 1.0f, false}, {1, 0.0, 1.0f, true},
                                        {0, 13.25 / 30, -1.0f, true}};
  std::vector<vk::InstanceId> ids;
  for (const PlaybackPosition& p : positions) {
    Result<vk::InstanceId> id = player.add_instance(p);
    ASSERT_TRUE(id.ok());
    ids.push_back(id.value());
  }
  EXPECT_FALSE(player.add_instance({9, 0.0, 1.0f, true}).ok()) << "unknown clip";

  // Nothing decoded yet: recording shows nothing (and must not fail validation).
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) { player.record(cmd); }).ok());
  for (vk::InstanceId id : ids) EXPECT_FALSE(player.has_frame(id));
  EXPECT_EQ(player.stats().frames_shown, 0u);

  ASSERT_TRUE(player.update().ok());
  ASSERT_TRUE(player.streamer().wait_idle(10.0));
  ASSERT_TRUE(player.update().ok());
  ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) { player.record(cmd); }).ok());
  const vk::Player::Stats stats = player.stats();
  EXPECT_EQ(stats.frames_shown, std::size(positions));
  EXPECT_EQ(stats.frames_partial, 0u);

  const Topology& topo = asset.topology;
  for (size_t i = 0; i < ids.size(); ++i) {
    ASSERT_TRUE(player.has_frame(ids[i]));
    Result<FrameSample> sample = sample_clip(asset.layout, positions[i].clip, positions[i].time_seconds, positions[i].loop);
    ASSERT_TRUE(sample.ok());
    const std::vector<double> expected = reference_at(asset, sample.value());
    const std::vector<float> vertices = download<float>(player.vertex_buffer(ids[i]), size_t(topo.render_vertex_count()) * 6);
    double error = 0.0;
    for (uint32_t r = 0; r < topo.render_vertex_count(); ++r)
      for (int a = 0; a < 3; ++a) error = std::max(error, std::fabs(vertices[6 * r + a] - expected[3 * topo.render_to_vertex[r] + a]));
    EXPECT_LE(error, 1e-5 * asset.size) << "instance " << i;
  }

  // Everyone seeks to clip 2: the clip 0/1 segments leave the GPU after the frames in flight.
  for (vk::InstanceId id : ids) ASSERT_TRUE(player.set_position(id, {2, 0.0, 1.0f, true}).ok());
  player.remove_instance(ids.back());
  EXPECT_EQ(player.vertex_buffer(ids.back()), VkBuffer(VK_NULL_HANDLE));
  for (int frame = 0; frame < 4; ++frame) {
    ASSERT_TRUE(player.update().ok());
    ASSERT_TRUE(player.streamer().wait_idle(10.0));
    player.advance(1.0 / 30);
    ASSERT_TRUE(gpu().submit_and_wait([&](VkCommandBuffer cmd) { player.record(cmd); }).ok());
  }
  EXPECT_EQ(player.gpu_asset().memory().pending_release_bytes, 0u);
  for (uint32_t s = 0; s < 4; ++s) EXPECT_FALSE(player.gpu_asset().is_resident(s)) << "segment " << s;
  EXPECT_TRUE(player.gpu_asset().is_resident(4));
  EXPECT_GT(player.stats().segments_released, 0u);
}

}  // namespace
}  // namespace coddyac

#ifdef CODDYAC_HAVE_COOK
#include <coddyac/cooker/cook.h>
#include <coddyac/cooker/sample_animation.h>
#ifdef CODDYAC_HAVE_GLTF
#include <coddyac/cooker/gltf_import.h>
#endif

#include "common/test_assets.h"

namespace coddyac {
namespace {

// Cooks an animation into a .cmp in memory (several segments per clip) and opens it.
Result<std::shared_ptr<AssetSegmentSource>> cook_and_open(const cooker::SourceAnimation& animation, uint32_t segment_frames) {
  cooker::CookOptions options;
  options.explicit_parameters = true;
  options.parameters.basis_count = 12;
  options.segment_frames = segment_frames;
  Result<cooker::CookResult> cooked = cooker::cook_animation(animation, options);
  if (!cooked) return cooked.error();
  Result<Asset> asset = Asset::open_memory(std::move(cooked->bytes));
  if (!asset) return asset.error();
  return AssetSegmentSource::create(std::move(asset.value()));
}

double clip_size(const ClipInfo& clip) {
  double d = 0.0;
  for (int a = 0; a < 3; ++a) d += double(clip.bounds_max[a] - clip.bounds_min[a]) * (clip.bounds_max[a] - clip.bounds_min[a]);
  return std::sqrt(d);
}

// Every frame of every clip through the GPU equals the runtime's CPU reconstruction
// (DecodedSegment::reconstruct_frame) within 1e-5 of the clip's size; and a Player instance at a
// fractional time across a segment boundary equals the CPU blend of the two frames.
void check_cooked_asset(vk::HeadlessContext& gpu, const AssetSegmentSource& source) {
  const StreamLayout& layout = source.layout();
  const Topology& topology = *source.topology();
  const size_t frame_floats = size_t(layout.vertex_count) * 3;
  std::vector<float> cpu(frame_floats);
  for (uint32_t clip = 0; clip < layout.clips.size(); ++clip) {
    const ClipInfo& info = layout.clips[clip];
    const double size = clip_size(info);
    ASSERT_GT(size, 0.0);
    Result<std::vector<float>> frames = vk::reconstruct_clip_gpu(gpu, topology, source, clip);
    ASSERT_TRUE(frames.ok()) << frames.error().describe();
    ASSERT_EQ(frames->size(), info.frame_count * frame_floats);
    for (uint32_t s = info.first_segment; s < info.first_segment + info.segment_count; ++s) {
      Result<DecodedSegment> segment = source.decode(s);
      ASSERT_TRUE(segment.ok()) << segment.error().describe();
      for (uint32_t f = 0; f < segment->frame_count; ++f) {
        segment->reconstruct_frame(f, cpu);
        const size_t base = size_t(layout.segments[s].first_frame + f) * frame_floats;
        double error = 0.0;
        for (size_t i = 0; i < frame_floats; ++i) error = std::max(error, std::fabs(double((*frames)[base + i]) - cpu[i]));
        ASSERT_LE(error, 1e-5 * size) << "clip " << clip << " segment " << s << " frame " << f;
      }
    }
  }

  // A fractional time straddling the first segment boundary of clip 0.
  const ClipInfo& clip = layout.clips[0];
  if (clip.segment_count < 2) return;
  const SegmentInfo& first = layout.segments[clip.first_segment];
  const double time = (first.frame_count - 1 + 0.4) / clip.frames_per_second;
  auto shared_source = AssetSegmentSource::create(source.asset(), source.topology());
  Result<std::unique_ptr<vk::Player>> player = vk::Player::create(gpu.context(), source.topology(), shared_source);
  ASSERT_TRUE(player.ok()) << player.error().describe();
  Result<vk::InstanceId> id = player.value()->add_instance({0, time, 1.0f, false});
  ASSERT_TRUE(id.ok());
  ASSERT_TRUE(player.value()->update().ok());
  ASSERT_TRUE(player.value()->streamer().wait_idle(30.0));
  ASSERT_TRUE(player.value()->update().ok());
  ASSERT_TRUE(gpu.submit_and_wait([&](VkCommandBuffer cmd) { player.value()->record(cmd); }).ok());
  ASSERT_TRUE(player.value()->has_frame(id.value()));
  Result<FrameSample> sample = sample_clip(layout, 0, time, false);
  ASSERT_TRUE(sample.ok());
  ASSERT_NE(sample->segment0, sample->segment1);
  Result<DecodedSegment> a = source.decode(sample->segment0), b = source.decode(sample->segment1);
  ASSERT_TRUE(a.ok() && b.ok());
  std::vector<float> pa(frame_floats), pb(frame_floats);
  a->reconstruct_frame(sample->frame0, pa);
  b->reconstruct_frame(sample->frame1, pb);
  Result<std::vector<uint8_t>> bytes = gpu.download(player.value()->vertex_buffer(id.value()), 0,
                                                    uint64_t(topology.render_vertex_count()) * 24);
  ASSERT_TRUE(bytes.ok());
  std::vector<float> vertices(topology.render_vertex_count() * 6);
  std::memcpy(vertices.data(), bytes->data(), bytes->size());
  double error = 0.0;
  for (uint32_t r = 0; r < topology.render_vertex_count(); ++r)
    for (int axis = 0; axis < 3; ++axis) {
      const size_t i = 3 * size_t(topology.render_to_vertex[r]) + axis;
      const double expected = pa[i] + (double(pb[i]) - pa[i]) * sample->weight;
      error = std::max(error, std::fabs(vertices[6 * r + axis] - expected));
    }
  EXPECT_LE(error, 1e-5 * clip_size(clip));
}

TEST_F(GpuTest, CookedSampleAnimationMatchesCpu) {
  Result<std::shared_ptr<AssetSegmentSource>> source = cook_and_open(cooker::make_sample_animation(40), 16);
  ASSERT_TRUE(source.ok()) << source.error().describe();
  ASSERT_GE(source.value()->layout().segments.size(), 3u);
  check_cooked_asset(gpu(), *source.value());
}

#ifdef CODDYAC_HAVE_GLTF
TEST_F(GpuTest, CookedCesiumManMatchesCpu) {
  const std::string relative = "gltf-CesiumMan/glTF-Binary/CesiumMan.glb";
  if (!test::has_asset(relative)) GTEST_SKIP() << test::missing_asset_message(relative);
  Result<cooker::SourceAnimation> animation = cooker::import_gltf((test::assets_dir() / relative).string());
  ASSERT_TRUE(animation.ok()) << animation.error().describe();
  Result<std::shared_ptr<AssetSegmentSource>> source = cook_and_open(animation.value(), 24);
  ASSERT_TRUE(source.ok()) << source.error().describe();
  ASSERT_GE(source.value()->layout().segments.size(), 2u);
  check_cooked_asset(gpu(), *source.value());
}
#endif

}  // namespace
}  // namespace coddyac
#endif
