#include "geometry/geometry_decoder.h"

#include "geometry/coefficient_smoothing.h"
#include "entropy/range_coder.h"
#include "geometry/geometry_format.h"
#include "geometry/residual_coding.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <new>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

namespace coddyac {

namespace {

using geometry::kFixedHeaderBytes;

float read_f32(const uint8_t* in) {
  uint32_t bits = geometry::read_u32(in);
  float value;
  std::memcpy(&value, &bits, sizeof value);
  return value;
}

bool valid_step(float step) { return geometry::step_in_range(step); }

// One coefficient stream: its columns (the contiguous block of coefficients k = first[s] ..
// first[s + 1] - 1, StreamLayout) in its own arrays, so that streams decoded on different threads
// never write the same cache line.
struct CoefficientStream {
  entropy::RangeDecoder decoder;
  uint32_t columns = 0;
  std::vector<int32_t> values;       // V x columns, quantized
  std::vector<uint8_t> magnitudes;   // V x columns, residual magnitudes for the contexts
  std::vector<uint8_t> weights, shifts;
  std::vector<double> fit_terms;     // per column, RowFit::add_term_of_scale
  std::vector<geometry::ResidualModel> models;  // kPredictionContexts x columns
  uint32_t period = 0;               // the segment's period as this stream declares it
  std::vector<int64_t> predictions;
  std::vector<uint32_t> sums;
  std::vector<uint8_t> sign_contexts;
  bool out_of_memory = false;
};

// Everything of a row that is not a parallelogram row that depends only on earlier rows (no
// dependence on the coder): the neighbours' magnitude sums, the predictions, the sign contexts.
[[gnu::always_inline]] inline void prepare_row(CoefficientStream& s, const geometry::VertexPrediction& entry,
                                               const uint32_t* more_refs, uint32_t neighbours) {
  geometry::ResidualNeighbourhood(s.magnitudes.data(), s.columns, entry.ref, neighbours).sums(s.columns, s.sums.data());
  geometry::predict_row(entry, more_refs, s.values.data(), s.columns, s.weights.data(), s.predictions.data());
  for (uint32_t i = 0; i < s.columns; ++i) s.sign_contexts[i] = uint8_t(geometry::sign_context(s.predictions[i], 0));
}

// A decoded value and its residual's magnitude (for the contexts); a value beyond the format's
// range marks the stream corrupt.
[[gnu::always_inline]] inline void store_value(entropy::RangeDecoder& decoder, int64_t prediction, int32_t residual,
                                               int shift, geometry::RowActivity& own, int32_t& value_out,
                                               uint8_t& magnitude_out) {
  int64_t value = prediction + residual;
  // |value| > kMaxQuantized as one unsigned comparison.
  if (uint64_t(value + geometry::kMaxQuantized) > uint64_t(2 * geometry::kMaxQuantized)) {
    decoder.mark_corrupt();
    value = 0;
  }
  value_out = int32_t(value);
  magnitude_out = geometry::context_magnitude(residual, shift);
  own.add(magnitude_out);
}

// One value of a row: the residual from the stream's coder, the context from the row's earlier
// residuals in this stream.
[[gnu::always_inline]] inline void decode_value(entropy::RangeDecoder& decoder, CoefficientStream& s,
                                                geometry::ResidualModel* models, uint32_t neighbours,
                                                geometry::RowActivity& own, int32_t* row, uint8_t* row_magnitude,
                                                uint32_t i) {
  const int context = own.context(s.sums[i], neighbours);
  const int32_t residual = geometry::decode_residual(decoder, models[i], context, s.shifts[i], s.sign_contexts[i]);
  store_value(decoder, s.predictions[i], residual, s.shifts[i], own, row[i], row_magnitude[i]);
}

// A parallelogram row of N parallelograms, each value's prediction, bend, fit (kFit regressors;
// 0: none) and contexts computed just before its residual: they depend only on earlier rows and
// the row's earlier values, so the processor works them out while the coder's decisions for the
// previous values are still in flight (computed as a batch before the row, they would wait for
// the row before to finish). Same integers as geometry::predict_weighted and prediction_bend,
// which are linear in the parallelograms: with S_ab the sum of ref0 + ref1 and S_c of ref2 over
// them, the bend is S_ab - 2 S_c and the weighted sum 4 S_ab + w bend. The decoder is a local
// copy so that its state stays in registers through the row.
template <uint32_t N, int kFit, class Fit>
[[gnu::always_inline]] inline void decode_parallelogram_row(CoefficientStream& s, geometry::ResidualModel* models,
                                                            const geometry::VertexPrediction& entry,
                                                            const geometry::VertexPredictionPlan& plan, int32_t* row,
                                                            uint8_t* row_magnitude) {
  entropy::RangeDecoder decoder = s.decoder;
  const uint32_t columns = s.columns;
  const int32_t* values = s.values.data();
  const uint8_t* magnitudes = s.magnitudes.data();
  const int32_t* a[N];
  const int32_t* b[N];
  const int32_t* c[N];
  a[0] = values + size_t(entry.ref[0]) * columns;
  b[0] = values + size_t(entry.ref[1]) * columns;
  c[0] = values + size_t(entry.ref[2]) * columns;
  const uint32_t* m = plan.more_refs.data() + entry.more;
  for (uint32_t j = 1; j < N; ++j, m += 3) {
    a[j] = values + size_t(m[0]) * columns;
    b[j] = values + size_t(m[1]) * columns;
    c[j] = values + size_t(m[2]) * columns;
  }
  const int32_t* regressors[kFit > 0 ? kFit : 1];
  for (int j = 0; j < kFit; ++j) regressors[j] = values + size_t(plan.regressor_rows[entry.regressors + j]) * columns;
  const uint8_t* ma = magnitudes + size_t(entry.ref[0]) * columns;
  const uint8_t* mb = magnitudes + size_t(entry.ref[1]) * columns;
  const uint8_t* mc = magnitudes + size_t(entry.ref[2]) * columns;
  const uint8_t* weights = s.weights.data();
  const uint8_t* shifts = s.shifts.data();
  const double* fit_terms = s.fit_terms.data();
  Fit fit;
  if constexpr (kFit > 0) fit.template reset<kFit>();
  geometry::RowActivity own;
  for (uint32_t i = 0; i < columns; ++i) {
    int64_t ab = 0, cc = 0;
    for (uint32_t j = 0; j < N; ++j) {
      ab += int64_t(a[j][i]) + b[j][i];
      cc += c[j][i];
    }
    const int64_t bend = ab - 2 * cc;
    const int64_t prior = geometry::average_weighted_parallelograms(4 * ab + int64_t(weights[i]) * bend, N);
    int64_t prediction = prior;
    double x[kFit > 0 ? kFit : 1];
    if constexpr (kFit > 0) {
      for (int j = 0; j < kFit; ++j) x[j] = double(regressors[j][i]);
      prediction = fit.template refine<kFit>(prior, x);
    }
    const int shift = shifts[i];
    const uint32_t activity = uint32_t(ma[i]) + mb[i] + mc[i] + geometry::bend_activity_of(N, bend, shift);
    const int context = own.context(activity, 3);
    const int32_t residual = geometry::decode_residual(decoder, models[i], context, shift,
                                                       geometry::sign_context(prediction, bend));
    store_value(decoder, prediction, residual, shift, own, row[i], row_magnitude[i]);
    if constexpr (kFit > 0) fit.template add<kFit>(x, int64_t(row[i]) - prior, fit_terms[i]);
  }
  s.decoder = decoder;
}

// Each kind of row is its own function (noinline), flattened so that the range decoder's bit
// decoding is inlined into its loop (the hot path of decoding). One function per row kind rather
// than all of them inlined into one loop over the plan: a call per row costs nothing beside the
// row's tens of residuals, and compilers took minutes over one function holding them all (seven
// under clang's fuzzer instrumentation).
using RowArguments = void(CoefficientStream&, geometry::ResidualModel*, const geometry::VertexPrediction&,
                          const geometry::VertexPredictionPlan&, int32_t*, uint8_t*);

template <uint32_t N, int kFit>
[[gnu::noinline, gnu::flatten]] void parallelogram_row(CoefficientStream& s, geometry::ResidualModel* models,
                                                       const geometry::VertexPrediction& entry,
                                                       const geometry::VertexPredictionPlan& plan, int32_t* row,
                                                       uint8_t* row_magnitude) {
  decode_parallelogram_row<N, kFit, geometry::RowFit>(s, models, entry, plan, row, row_magnitude);
}

#if defined(CODDYAC_ROW_FIT_AVX2)
// With the row fit in AVX registers where the processor has AVX2 (the fit was most of a row-fit
// stream's decoding: horse's entropy decoding is ~1.4 times as fast). AVX2 rather than AVX alone
// for its broadcasts from registers (AVX broadcasts from memory only).
template <uint32_t N, int kFit>
[[gnu::noinline, gnu::flatten, gnu::target("avx2")]] void parallelogram_row_avx2(
    CoefficientStream& s, geometry::ResidualModel* models, const geometry::VertexPrediction& entry,
    const geometry::VertexPredictionPlan& plan, int32_t* row, uint8_t* row_magnitude) {
  decode_parallelogram_row<N, kFit, geometry::VectorRowFit>(s, models, entry, plan, row, row_magnitude);
}
#endif

// A row predicted from its neighbours' average, one neighbour or nothing (not a parallelogram).
[[gnu::noinline, gnu::flatten]] void neighbour_row(CoefficientStream& s, geometry::ResidualModel* models,
                                                   const geometry::VertexPrediction& entry,
                                                   const geometry::VertexPredictionPlan& plan, int32_t* row,
                                                   uint8_t* row_magnitude) {
  const uint32_t neighbours = geometry::reference_count(entry.kind);
  prepare_row(s, entry, plan.more_refs.data(), neighbours);
  entropy::RangeDecoder decoder = s.decoder;
  geometry::RowActivity own;
  for (uint32_t i = 0; i < s.columns; ++i) decode_value(decoder, s, models, neighbours, own, row, row_magnitude, i);
  s.decoder = decoder;
}

// The row function for N parallelograms (1..4) and kFit regressors (0..5) on one of the paths;
// rows without regressors, or on the path without the fit, need no fit arithmetic.
enum class FitPath { none, scalar, avx2 };

template <FitPath kPath, uint32_t N, int kFit>
constexpr RowArguments* row_function() {
  if constexpr (kPath == FitPath::none || kFit == 0) return &parallelogram_row<N, 0>;
#if defined(CODDYAC_ROW_FIT_AVX2)
  else if constexpr (kPath == FitPath::avx2) return &parallelogram_row_avx2<N, kFit>;
#endif
  else return &parallelogram_row<N, kFit>;
}

using RowsByRegressors = std::array<RowArguments*, geometry::RowFit::kMaxRegressors + 1>;

template <FitPath kPath, uint32_t N>
constexpr RowsByRegressors rows_of() {
  static_assert(geometry::RowFit::kMaxRegressors == 5, "every regressor count is listed");
  return {row_function<kPath, N, 0>(), row_function<kPath, N, 1>(), row_function<kPath, N, 2>(),
          row_function<kPath, N, 3>(), row_function<kPath, N, 4>(), row_function<kPath, N, 5>()};
}

template <FitPath kPath>
constexpr std::array<RowsByRegressors, geometry::kMaxParallelograms> kParallelogramRows = {
    rows_of<kPath, 1>(), rows_of<kPath, 2>(), rows_of<kPath, 3>(), rows_of<kPath, 4>()};

// The coefficient residuals of one stream in plan order, the row fit's arithmetic on `kPath`
// (RowFit or VectorRowFit: the same numbers).
template <FitPath kPath>
void decode_coefficients_on(CoefficientStream& s, const geometry::VertexPredictionPlan& plan) {
  static_assert(geometry::kMaxParallelograms == 4, "every parallelogram count is listed");
  const auto& parallelogram_rows = kParallelogramRows<kPath>;
  for (const geometry::VertexPrediction& entry : plan.entries) {
    geometry::ResidualModel* models = &s.models[size_t(geometry::prediction_context(entry.kind)) * s.columns];
    int32_t* row = &s.values[size_t(entry.row) * s.columns];
    uint8_t* row_magnitude = &s.magnitudes[size_t(entry.row) * s.columns];
    if (entry.kind == geometry::PredictorKind::parallelogram) {
      const uint32_t n = std::clamp<uint32_t>(entry.parallelograms, 1, geometry::kMaxParallelograms) - 1;
      const uint32_t fit = std::min<uint32_t>(entry.regressor_count, geometry::RowFit::kMaxRegressors);
      parallelogram_rows[n][fit](s, models, entry, plan, row, row_magnitude);
    } else {
      neighbour_row(s, models, entry, plan, row, row_magnitude);
    }
    if (s.decoder.failed()) break;
  }
}

void decode_coefficients(CoefficientStream& s, const geometry::VertexPredictionPlan& plan, bool row_fit) {
  if (!row_fit) return decode_coefficients_on<FitPath::none>(s, plan);
#if defined(CODDYAC_ROW_FIT_AVX2)
  if (geometry::row_fit_path() == geometry::RowFitPath::avx2) return decode_coefficients_on<FitPath::avx2>(s, plan);
#endif
  decode_coefficients_on<FitPath::scalar>(s, plan);
}

// The streams' working arrays (~5 bytes per coefficient), kept per calling thread between calls:
// an asset decodes segment after segment, and faulting fresh pages in for every segment costs
// about 3 % of its decoding. Given back after a call that needed more than this.
constexpr size_t kKeptScratchBytes = size_t(32) << 20;

size_t scratch_bytes(const std::vector<CoefficientStream>& streams) {
  size_t bytes = 0;
  for (const CoefficientStream& s : streams)
    bytes += s.values.capacity() * sizeof(int32_t) + s.magnitudes.capacity() +
             s.models.capacity() * sizeof(geometry::ResidualModel);
  return bytes;
}

// Decodes one stream: its temporal vectors (into the segment's mean and basis, disjoint ranges
// per vector), then its coefficients. Streams share nothing, so workers run them concurrently.
struct SegmentDecoder {
  const geometry::VertexPredictionPlan& plan;
  geometry::StreamLayout layout;
  uint32_t K = 0;
  uint8_t fit_streams = 0;  // bit s: stream s with the row fit
  bool streams_declare_period = false;
  size_t values = 0;        // 3F
  float mean_step = 1.0f;
  const float* basis_steps = nullptr;  // K
  std::vector<CoefficientStream>& streams;
  DecodedSegment* segment = nullptr;

  void decode_stream(uint32_t s) {
    CoefficientStream& stream = streams[s];
    std::vector<int32_t> q(values);
    std::vector<uint8_t> magnitudes(values), above(values);
    const uint32_t frames = uint32_t(values / 3);
    uint32_t period = 0;
    if (streams_declare_period) {
      period = stream.decoder.decode_direct_bits(geometry::period_bits(frames));
      if (period >= frames) {
        stream.decoder.mark_corrupt();
        period = 0;
      }
      stream.period = period;  // the same in every stream (checked once all are decoded)
    }
    for (uint32_t j = s; j <= K && !stream.decoder.failed(); j += layout.streams) {
      // The stream's previous vector's magnitudes, unless it is the mean or there is none.
      const bool has_above = j > layout.streams;
      magnitudes.swap(above);
      geometry::decode_temporal_vector(stream.decoder, q.data(), magnitudes.data(), has_above ? above.data() : nullptr,
                                       values, period);
      const float step = j == 0 ? mean_step : basis_steps[j - 1];
      float* out = j == 0 ? segment->mean.data() : segment->basis.data() + size_t(j - 1) * values;
      for (size_t i = 0; i < values; ++i) out[i] = geometry::dequantize(q[i], step);
    }
    if (stream.decoder.failed() || stream.columns == 0) return;
    // The models (~1.8 KB per coefficient) only once the temporal vectors decoded: a truncated
    // stream with a large declared K is refused before this allocation.
    try {
      stream.models.assign(size_t(geometry::kPredictionContexts) * stream.columns, geometry::ResidualModel{});
    } catch (const std::bad_alloc&) {
      stream.out_of_memory = true;
      return;
    }
    decode_coefficients(stream, plan, geometry::fit_in_stream(fit_streams, s));
  }
};

// Below this many coded values a segment decodes on the calling thread (a thread start costs
// tens of microseconds).
constexpr uint64_t kValuesPerExtraThread = 50000;

}  // namespace

Result<GeometryHeaderInfo> read_geometry_header(std::span<const uint8_t> bytes, const GeometryLimits& limits) {
  if (bytes.size() < kFixedHeaderBytes)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(bytes.size()) + " bytes, header needs " +
                                                std::to_string(kFixedHeaderBytes));
  if (std::memcmp(bytes.data(), geometry::kMagic, 4) != 0)
    return make_error(ErrorCode::corrupt, "geometry: bad magic");
  const uint8_t version = bytes[4];
  if (version < geometry::kOldestReadVersion || version > geometry::kVersion)
    return make_error(ErrorCode::unsupported, "geometry: version " + std::to_string(version) + " (this decoder reads " +
                                                  std::to_string(geometry::kOldestReadVersion) + " to " +
                                                  std::to_string(geometry::kVersion) + ")");
  const uint32_t streams = bytes[5];
  if (streams == 0 || streams > geometry::kMaxStreams)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(streams) + " streams (1 to " +
                                              std::to_string(geometry::kMaxStreams) + " allowed)");
  const uint8_t flags = bytes[6];
  const uint8_t known_flags = version == 6 ? geometry::kVersion6FlagRowFit : uint8_t((1u << streams) - 1u);
  const uint8_t known_smoothing = version >= geometry::kFirstSmoothingVersion ? geometry::kSmoothedFlag : 0;
  if ((flags & ~known_flags) != 0 || (bytes[7] & ~known_smoothing) != 0)
    return make_error(ErrorCode::corrupt, "geometry: reserved header bits are not zero");
  GeometryHeaderInfo info;
  info.fit_streams = version == 6 && flags != 0 ? uint8_t((1u << streams) - 1u) : flags;
  info.stream_count = streams;
  info.streams_declare_period = version >= geometry::kFirstPeriodVersion;
  info.smoothed = (bytes[7] & known_smoothing) != 0;
  info.vertex_count = geometry::read_u32(&bytes[8]);
  info.frame_count = geometry::read_u32(&bytes[12]);
  info.basis_count = geometry::read_u32(&bytes[16]);
  if (info.frame_count == 0) return make_error(ErrorCode::corrupt, "geometry: zero frames");
  if (info.frame_count > limits.max_frames)
    return make_error(ErrorCode::limit_exceeded, "geometry: " + std::to_string(info.frame_count) +
                                                     " frames, limit " + std::to_string(limits.max_frames));
  if (info.basis_count > limits.max_bases)
    return make_error(ErrorCode::limit_exceeded, "geometry: " + std::to_string(info.basis_count) +
                                                     " bases, limit " + std::to_string(limits.max_bases));
  const uint64_t values = 3ull * info.frame_count;
  if (info.basis_count > values || info.basis_count > info.vertex_count)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(info.basis_count) +
                                              " bases for " + std::to_string(info.vertex_count) + " vertices and " +
                                              std::to_string(info.frame_count) + " frames");
  const uint64_t floats = uint64_t(info.vertex_count) * info.basis_count + (uint64_t(info.basis_count) + 1) * values;
  if (floats * sizeof(float) > limits.max_decoded_bytes)
    return make_error(ErrorCode::limit_exceeded, "geometry: decoded segment would take " +
                                                     std::to_string(floats * sizeof(float)) + " bytes, limit " +
                                                     std::to_string(limits.max_decoded_bytes));
  return info;
}

Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const DecodedConnectivity& connectivity,
                                       const GeometryLimits& limits) {
  // Refuse a mismatched or oversized header before building anything from the connectivity.
  auto info = read_geometry_header(bytes, limits);
  if (!info) return info.error();
  if (info->vertex_count != connectivity.input_vertex_count)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(info->vertex_count) +
                                              " vertices, the connectivity has " +
                                              std::to_string(connectivity.input_vertex_count));
  auto plan = geometry::build_vertex_prediction(connectivity);
  if (!plan) return plan.error();
  return decode_geometry(bytes, *plan, limits);
}

Result<DecodedSegment> decode_geometry(std::span<const uint8_t> bytes, const geometry::VertexPredictionPlan& plan,
                                       const GeometryLimits& limits) {
  auto info = read_geometry_header(bytes, limits);
  if (!info) return info.error();
  const uint32_t V = info->vertex_count, F = info->frame_count, K = info->basis_count;
  if (V != plan.row_count || plan.entries.size() != plan.row_count || plan.neighbours.offsets.size() != size_t(V) + 1)
    return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(V) + " vertices, the connectivity has " +
                                              std::to_string(plan.row_count));
  const uint32_t S = info->stream_count;
  const size_t header_bytes = geometry::header_bytes(K, S, info->smoothed);
  if (bytes.size() < header_bytes)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(bytes.size()) + " bytes, the header of " +
                                                std::to_string(K) + " bases and " + std::to_string(S) +
                                                " streams needs " + std::to_string(header_bytes));
  const float coefficient_step = read_f32(&bytes[20]);
  const float mean_step = read_f32(&bytes[24]);
  if (!valid_step(coefficient_step) || !valid_step(mean_step))
    return make_error(ErrorCode::corrupt, "geometry: quantization step not a positive finite number");
  std::vector<float> basis_steps(K);
  for (uint32_t k = 0; k < K; ++k) {
    basis_steps[k] = read_f32(&bytes[kFixedHeaderBytes + 4 * k]);
    if (!valid_step(basis_steps[k]))
      return make_error(ErrorCode::corrupt, "geometry: basis " + std::to_string(k) + " step not a positive finite number");
  }
  const uint8_t* coding = &bytes[kFixedHeaderBytes + 4ull * K];
  for (uint32_t k = 0; k < K; ++k)
    if ((coding[k] & 7) > geometry::kMaxParallelogramWeight || (coding[k] >> 3) > geometry::kMaxShift)
      return make_error(ErrorCode::corrupt, "geometry: coefficient " + std::to_string(k) + " coding byte " +
                                                std::to_string(coding[k]) + " out of range");
  std::vector<uint16_t> fit_scales(K);
  for (uint32_t k = 0; k < K; ++k) {
    fit_scales[k] = geometry::read_u16(&bytes[geometry::fit_scales_offset(K) + 2ull * k]);
    if (fit_scales[k] == 0)
      return make_error(ErrorCode::corrupt, "geometry: coefficient " + std::to_string(k) + " fit scale 0");
  }
  // The streams' coefficient blocks: non-empty, in order.
  geometry::StreamLayout layout;
  layout.streams = S;
  layout.first[S] = K;
  for (uint32_t s = 1; s < S; ++s) {
    layout.first[s] = geometry::read_u32(&bytes[geometry::stream_blocks_offset(K) + 4ull * (s - 1)]);
    if (layout.first[s] <= layout.first[s - 1] || layout.first[s] >= K)
      return make_error(ErrorCode::corrupt, "geometry: stream " + std::to_string(s) + " starts at coefficient " +
                                                std::to_string(layout.first[s]) + " (after " +
                                                std::to_string(layout.first[s - 1]) + ", before " + std::to_string(K) +
                                                " needed)");
  }
  const std::span<const uint8_t> payload = bytes.subspan(header_bytes);
  // The streams' sizes, each within what is left.
  std::vector<std::span<const uint8_t>> stream_bytes(S);
  {
    size_t offset = 0;
    for (uint32_t s = 0; s + 1 < S; ++s) {
      const uint32_t size = geometry::read_u32(&bytes[geometry::stream_sizes_offset(K, S) + 4ull * s]);
      if (size > payload.size() - offset)
        return make_error(ErrorCode::truncated, "geometry: stream " + std::to_string(s) + " of " +
                                                    std::to_string(size) + " bytes, " +
                                                    std::to_string(payload.size() - offset) + " left");
      stream_bytes[s] = payload.subspan(offset, size);
      offset += size;
    }
    stream_bytes[S - 1] = payload.subspan(offset);
  }
  const size_t values = 3ull * F;
  const uint64_t decisions = uint64_t(values) * (K + 1) + uint64_t(V) * K;
  if (decisions > (uint64_t(payload.size()) + 8 * S) * geometry::kMaxDecisionsPerByte)
    return make_error(ErrorCode::truncated, "geometry: " + std::to_string(payload.size()) +
                                                " payload bytes cannot hold " + std::to_string(decisions) + " values");

  DecodedSegment segment;
  segment.vertex_count = V;
  segment.frame_count = F;
  segment.basis_count = K;
  thread_local std::vector<CoefficientStream> scratch;
  struct GiveBackLargeScratch {
    std::vector<CoefficientStream>& streams;
    ~GiveBackLargeScratch() {
      if (scratch_bytes(streams) > kKeptScratchBytes) std::vector<CoefficientStream>().swap(streams);
    }
  } give_back{scratch};
  SegmentDecoder decoder{plan,      layout, K, info->fit_streams, info->streams_declare_period, values,
                         mean_step, basis_steps.data(), scratch, &segment};
  try {
    segment.mean.resize(values);
    segment.basis.resize(values * K);
    segment.coefficients.resize(size_t(V) * K);
    decoder.streams.resize(S);
    for (uint32_t s = 0; s < S; ++s) {
      CoefficientStream& stream = decoder.streams[s];
      stream.out_of_memory = false;
      stream.decoder.reset(stream_bytes[s]);
      stream.columns = layout.columns(s);
      stream.values.assign(size_t(V) * stream.columns, 0);
      stream.magnitudes.assign(size_t(V) * stream.columns, 0);
      stream.predictions.resize(stream.columns);
      stream.sums.resize(stream.columns);
      stream.sign_contexts.resize(stream.columns);
      stream.weights.resize(stream.columns);
      stream.shifts.resize(stream.columns);
      stream.fit_terms.resize(stream.columns);
      for (uint32_t i = 0; i < stream.columns; ++i) {
        const uint8_t c = coding[layout.coefficient_of(s, i)];
        stream.weights[i] = c & 7;
        stream.shifts[i] = c >> 3;
        stream.fit_terms[i] = geometry::RowFit::add_term_of_scale(fit_scales[layout.coefficient_of(s, i)]);
      }
    }
  } catch (const std::bad_alloc&) {
    return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the decoded segment");
  }

  // Streams spread over the workers (stream s on worker s % workers).
  const uint64_t coded_values = uint64_t(values) * (K + 1) + uint64_t(V) * K;
  uint32_t workers = std::max(1u, std::min<uint32_t>(limits.threads, S));
  workers = uint32_t(std::min<uint64_t>(workers, std::max<uint64_t>(1, coded_values / kValuesPerExtraThread)));
  auto run_worker = [&](uint32_t w) {
    for (uint32_t s = w; s < S; s += workers) decoder.decode_stream(s);
  };
  if (workers > 1) {
    std::vector<std::thread> pool;
    try {
      for (uint32_t w = 1; w < workers; ++w) pool.emplace_back(run_worker, w);
    } catch (const std::system_error&) {
      // No thread to be had: what the missing workers would decode runs here (same result).
    }
    for (uint32_t s = 0; s < S; ++s)
      if (s % workers == 0 || s % workers > pool.size()) decoder.decode_stream(s);
    for (std::thread& t : pool) t.join();
  } else {
    run_worker(0);
  }

  for (uint32_t s = 1; s < S; ++s)
    if (decoder.streams[s].period != decoder.streams[0].period)
      return make_error(ErrorCode::corrupt, "geometry: stream " + std::to_string(s) + " declares another period");
  for (uint32_t s = 0; s < S; ++s) {
    const entropy::RangeDecoder& d = decoder.streams[s].decoder;
    if (decoder.streams[s].out_of_memory)
      return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the coefficient models");
    if (d.overrun())
      return make_error(ErrorCode::truncated, "geometry: stream " + std::to_string(s) + " ends before its values");
    if (d.failed())
      return make_error(ErrorCode::corrupt, "geometry: impossible value in stream " + std::to_string(s));
    // The decoder reads exactly the bytes the encoder wrote: anything else is a damaged stream.
    if (d.bytes_consumed() != stream_bytes[s].size())
      return make_error(ErrorCode::corrupt, "geometry: " + std::to_string(stream_bytes[s].size() - d.bytes_consumed()) +
                                                " bytes after stream " + std::to_string(s));
  }
  // Back to the host layout, row by row (rows are contiguous in the output).
  for (uint32_t v = 0; v < V; ++v) {
    float* out = segment.coefficients.data() + size_t(v) * K;
    for (uint32_t s = 0; s < S; ++s) {
      const CoefficientStream& stream = decoder.streams[s];
      const int32_t* q = stream.values.data() + size_t(v) * stream.columns;
      float* block = out + layout.first[s];
      for (uint32_t i = 0; i < stream.columns; ++i) block[i] = geometry::dequantize(q[i], coefficient_step);
    }
  }
  if (info->smoothed) {
    try {
      std::vector<uint8_t> strengths(size_t(K) * geometry::kSmoothingClasses);
      geometry::unpack_smoothing_strengths(&bytes[geometry::smoothing_offset(K, S)], strengths);
      if (!geometry::smoothing_active(strengths)) return segment;
      // Each stream's block from its own integers and residual magnitudes (the coefficients
      // written above are the unsmoothed values the weights come from).
      const std::vector<float> weights = geometry::neighbour_weights(plan.neighbours, segment.coefficients, segment.basis,
                                                                     K, F, coefficient_step);
      for (uint32_t s = 0; s < S; ++s) {
        const CoefficientStream& stream = decoder.streams[s];
        geometry::smooth_block(plan.neighbours, weights, stream.values, stream.magnitudes, coefficient_step, strengths, K,
                               layout.first[s], stream.columns, segment.coefficients);
      }
    } catch (const std::bad_alloc&) {
      return make_error(ErrorCode::out_of_memory, "geometry: cannot allocate the smoothing's arrays");
    }
  }
  return segment;
}

}  // namespace coddyac
