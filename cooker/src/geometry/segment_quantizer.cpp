#include "geometry/segment_quantizer.h"

#include "entropy/range_coder.h"
#include "geometry/residual_cost.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <string>

namespace coddyac::cooker::geometry_detail {

namespace {

using geometry::kMaxQuantized;
using geometry::TemporalPredictor;

// A basis value is O(1) (unit RMS per frame); coarser steps than this only zero it out.
constexpr double kMaxBasisStep = 0.25;

Error step_too_small(const char* what) {
  return make_error(ErrorCode::invalid_argument,
                    std::string("geometry: ") + what + " step too small for the coder's value range");
}

bool usable_step(float step) { return geometry::step_in_range(step); }  // what the decoder accepts

// std::nearbyint without the library call (baseline x86-64 has no rounding instruction): adding
// and subtracting 1.5 * 2^52 rounds in the current rounding mode, exactly like nearbyint, for
// |x| < 2^51. Larger values come back wrong but still beyond kMaxQuantized, where every caller
// rejects them; NaN stays NaN.
inline double round_to_integer(double x) {
  constexpr double kShift = 6755399441055744.0;  // 1.5 * 2^52
  static_assert(double(kMaxQuantized) < kShift / 3.0, "the shift covers the coder's range");
  return (x + kShift) - kShift;
}

// log2(1 + r) to within ~0.09 (exponent plus linear mantissa): enough to compare predictors,
// and far cheaper than std::log2 in the encoder's inner loops.
inline float approx_log2_1p(double r) {
  const float f = float(1.0 + r);
  uint32_t bits;
  std::memcpy(&bits, &f, sizeof bits);
  return float(int32_t(bits >> 23) - 127) + float(bits & 0x7FFFFFu) * (1.0f / float(1u << 23));
}

// Rough cost in bits of coding the residuals with a predictor (log of magnitudes).
double temporal_cost(const int32_t* values, size_t count, TemporalPredictor predictor, uint32_t period) {
  double bits = 0.0;
  for (size_t i = 0; i < count; ++i) {
    double r = std::fabs(double(values[i]) - double(geometry::predict_in_time(values, i, predictor, period)));
    bits += approx_log2_1p(r);
  }
  return bits;
}

// The cheapest predictor of a temporal vector, and with a segment period whether predicting
// from one period earlier is cheaper still (`periodic`).
TemporalPredictor choose_temporal_predictor(const int32_t* values, size_t count, uint32_t segment_period,
                                            bool& periodic) {
  TemporalPredictor best = TemporalPredictor::previous;
  periodic = false;
  double best_cost = temporal_cost(values, count, best, 0);
  for (uint32_t with_period = 0; with_period < (segment_period != 0 ? 2u : 1u); ++with_period)
    for (uint32_t p = 0; p < geometry::kTemporalPredictors; ++p) {
      if (p == 0 && with_period == 0) continue;
      const double cost =
          temporal_cost(values, count, TemporalPredictor(p), geometry::vector_period(segment_period, with_period != 0));
      if (cost < best_cost) best = TemporalPredictor(p), periodic = with_period != 0, best_cost = cost;
    }
  return best;
}

void put_f32(std::vector<uint8_t>& out, size_t at, float value) {
  uint32_t bits;
  std::memcpy(&bits, &value, sizeof bits);
  geometry::write_u32(&out[at], bits);
}

double coefficient_scale(const TrajectoryPca& pca) { return 1.0 / std::sqrt(double(pca.frame_count)); }

}  // namespace

namespace {

double mean_residual_magnitude(const int32_t* values, size_t count, TemporalPredictor predictor, uint32_t period) {
  double sum = 0.0;
  for (size_t i = 0; i < count; ++i)
    sum += std::fabs(double(values[i]) - double(geometry::predict_in_time(values, i, predictor, period)));
  return count ? sum / double(count) : 0.0;
}

// One temporal vector: `x` in steps. Rounded to nearest first (which picks the predictor, whether
// it is periodic where the segment has a period, and the shift), then, with lambda > 0, each
// value the one of its two nearest levels minimising bits + lambda (x - q)^2 in coding order, the
// models evolving as the writer's will. `above` as in geometry::temporal_context; the residual
// magnitudes go to `magnitudes` (count bytes; with lambda > 0 only).
// Without `coded` only the rounding: the predictor, periodic flag and shift are left alone.
bool quantize_temporal(const double* x, size_t count, double lambda, int32_t* q, TemporalPredictor& predictor,
                       uint32_t segment_period, uint8_t& periodic, uint8_t& shift, const uint8_t* above,
                       uint8_t* magnitudes, bool coded = true) {
  for (size_t i = 0; i < count; ++i) {
    const double r = round_to_integer(x[i]);
    if (!(std::fabs(r) + 1.0 <= double(kMaxQuantized))) return false;
    q[i] = int32_t(r);
  }
  if (!coded) return true;
  bool is_periodic = false;
  predictor = choose_temporal_predictor(q, count, segment_period, is_periodic);
  periodic = is_periodic ? 1 : 0;
  const uint32_t period = geometry::vector_period(segment_period, is_periodic);
  shift = uint8_t(geometry::shift_for_mean_magnitude(mean_residual_magnitude(q, count, predictor, period)));
  if (!(lambda > 0.0)) return true;
  geometry::ResidualModel model;
  const float lambda_f = float(lambda);
  int earlier_sign[3] = {0, 0, 0};
  for (size_t i = 0; i < count; ++i) {
    const int context = geometry::temporal_context(magnitudes, above, i);
    const int64_t prediction = geometry::predict_in_time(q, i, predictor, period);
    const int sign_context = geometry::temporal_sign_context(prediction, earlier_sign[i % 3]);
    const double low = std::floor(x[i]);
    const float d_low = float(x[i] - low), d_high = 1.0f - d_low;
    const int32_t r_low = int32_t(int64_t(low) - prediction);
    const float j_low = residual_cost(model, context, r_low, shift, sign_context) + lambda_f * d_low * d_low;
    const float j_high = residual_cost(model, context, r_low + 1, shift, sign_context) + lambda_f * d_high * d_high;
    const int32_t residual = j_high < j_low ? r_low + 1 : r_low;
    update_residual_model(model, context, residual, shift, sign_context);
    earlier_sign[i % 3] = geometry::residual_sign(residual);
    q[i] = int32_t(prediction + residual);
    magnitudes[i] = geometry::context_magnitude(residual, shift);
  }
  return true;
}

}  // namespace

std::vector<double> coefficient_energies(const QuantizedCoefficients& coefficients, uint32_t vertex_count) {
  const uint32_t K = coefficients.basis_count;
  std::vector<double> energy(K, 0.0);
  for (uint32_t i = 0; i < vertex_count; ++i)
    for (uint32_t k = 0; k < K; ++k) {
      const double c = double(geometry::dequantize(coefficients.values[size_t(i) * K + k], coefficients.step));
      energy[k] += c * c;
    }
  return energy;
}

namespace {

// quantize_basis, or with `coded` false round_basis. `fitted` ((K + 1) x 3F: the basis vectors in
// stored units, then the mean; refit_basis_to_coefficients) replaces the PCA's mean and basis.
Result<QuantizedBasis> quantize_basis_for(const TrajectoryPca& pca, uint32_t basis_count, double basis_step,
                                          double lambda, const std::vector<double>* coefficient_energy, bool coded,
                                          const Eigen::MatrixXd* fitted = nullptr) {
  const size_t values = size_t(pca.frame_count) * 3;
  const uint32_t K = std::min(basis_count, pca.component_count());
  QuantizedBasis out;
  out.basis_count = K;
  if (coefficient_energy && coefficient_energy->size() >= K) {
    out.coefficient_energy.assign(coefficient_energy->begin(), coefficient_energy->begin() + K);
  } else {
    out.coefficient_energy.resize(K);
    for (uint32_t k = 0; k < K; ++k) out.coefficient_energy[k] = pca.energy[k] / double(pca.frame_count);
  }
  out.mean_step = float(basis_step * pca.diagonal);
  if (!usable_step(out.mean_step)) return make_error(ErrorCode::invalid_argument, "geometry: basis step not positive");
  std::vector<double> x(values);
  out.mean.assign(values, {});
  out.predictors.assign(K + 1, TemporalPredictor::previous);
  out.periodic.assign(K + 1, 0);
  out.shifts.assign(K + 1, 0);
  out.period = pca.period;
  for (size_t j = 0; j < values; ++j)
    x[j] = (fitted ? (*fitted)(Eigen::Index(K), Eigen::Index(j)) : pca.mean[j]) / double(out.mean_step);
  // The writer's streams (the same choice as quantize_coefficients'): each vector's context looks
  // at the previous one in its stream.
  const uint32_t S = std::max(1u, std::min(choose_stream_count(pca.vertex_count, pca.frame_count, K), geometry::kMaxStreams));
  std::vector<uint8_t> magnitudes(values * (size_t(K) + 1), 0);
  if (!quantize_temporal(x.data(), values, lambda, out.mean.data(), out.predictors[0], out.period, out.periodic[0],
                         out.shifts[0], nullptr, magnitudes.data(), coded))
    return step_too_small("mean");

  const double sqrt_frames = std::sqrt(double(pca.frame_count));
  out.basis_steps.assign(K, {});
  out.basis.assign(values * K, {});
  for (uint32_t k = 0; k < K; ++k) {
    const double rms = std::sqrt(out.coefficient_energy[k] / double(pca.vertex_count));
    double step = rms > 0.0 ? basis_step * pca.diagonal / rms : kMaxBasisStep;
    out.basis_steps[k] = float(std::min(step, kMaxBasisStep));
    if (!usable_step(out.basis_steps[k])) return step_too_small("basis");
    for (size_t j = 0; j < values; ++j)
      x[j] = (fitted ? (*fitted)(Eigen::Index(k), Eigen::Index(j)) : pca.directions(Eigen::Index(j), k) * sqrt_frames) /
             double(out.basis_steps[k]);
    const uint32_t j = k + 1;
    const uint8_t* above = j > S ? &magnitudes[size_t(j - S) * values] : nullptr;
    if (!quantize_temporal(x.data(), values, lambda, &out.basis[size_t(k) * values], out.predictors[j], out.period,
                           out.periodic[j], out.shifts[j], above, &magnitudes[size_t(j) * values], coded))
      return step_too_small("basis");
  }
  return out;
}

}  // namespace

Result<QuantizedBasis> quantize_basis(const TrajectoryPca& pca, uint32_t basis_count, double basis_step,
                                      double lambda, const std::vector<double>* coefficient_energy) {
  return quantize_basis_for(pca, basis_count, basis_step, lambda, coefficient_energy, true);
}

Result<QuantizedBasis> round_basis(const TrajectoryPca& pca, uint32_t basis_count, double basis_step) {
  return quantize_basis_for(pca, basis_count, basis_step, 0.0, nullptr, false);
}

namespace {

// Parallelogram weight per coefficient: the one with the smallest log-magnitude residuals on the
// values rounded to nearest (open loop is close enough to choose a predictor).
std::vector<uint8_t> choose_weights(const std::vector<int32_t>& rounded, uint32_t K,
                                    const geometry::VertexPredictionPlan& plan) {
  std::vector<uint8_t> weights(K, geometry::kMaxParallelogramWeight);
  constexpr uint32_t kWeights = geometry::kMaxParallelogramWeight + 1;
  std::vector<double> cost(size_t(K) * kWeights, 0.0);
  for (const geometry::VertexPrediction& entry : plan.entries) {
    if (entry.kind != geometry::PredictorKind::parallelogram) continue;
    const int32_t* row = &rounded[size_t(entry.row) * K];
    for (uint32_t k = 0; k < K; ++k) {
      // predict_weighted for every weight from one pass over the parallelograms.
      const geometry::ParallelogramSums sums = geometry::parallelogram_sums(entry, plan.more_refs.data(), &rounded[k], K);
      for (uint32_t w = 0; w < kWeights; ++w) {
        const int64_t prediction = geometry::weighted_prediction(sums, entry.parallelograms, w);
        cost[size_t(k) * kWeights + w] += approx_log2_1p(std::fabs(double(row[k]) - double(prediction)));
      }
    }
  }
  for (uint32_t k = 0; k < K; ++k)
    for (uint32_t w = 0; w < kWeights; ++w)
      if (cost[size_t(k) * kWeights + w] < cost[size_t(k) * kWeights + weights[k]] - 1e-9) weights[k] = uint8_t(w);
  return weights;
}

// Mean residual magnitude per coefficient of the rounded values (without the row fit).
std::vector<double> mean_residual_magnitudes(const std::vector<int32_t>& rounded, uint32_t K,
                                             const geometry::VertexPredictionPlan& plan,
                                             const std::vector<uint8_t>& weights) {
  std::vector<double> sum(K, 0.0);
  for (const geometry::VertexPrediction& entry : plan.entries) {
    const int32_t* row = &rounded[size_t(entry.row) * K];
    for (uint32_t k = 0; k < K; ++k)
      sum[k] += std::fabs(double(row[k]) -
                          double(geometry::predict_weighted(entry, plan.more_refs.data(), &rounded[k], K, weights[k])));
  }
  for (double& m : sum) m /= double(std::max<size_t>(1, plan.entries.size()));
  return sum;
}

// The row fit's scale of a coefficient: its mean residual magnitude plus half a step (so that
// nearly-zero coefficients do not dominate the fit), in sixteenths of a step.
uint16_t fit_scale_of(double mean_magnitude) {
  return uint16_t(std::clamp(std::lround(16.0 * (mean_magnitude + 0.5)), 1l, 65535l));
}

// A row's predictions as the decoder forms them: its predictor (the weighted parallelograms for
// most rows), refined for parallelogram rows by the row fit (kN regressors; 0: no fit) of the
// coefficient's stream, in the arithmetic `Fit` (geometry::RowFit or VectorRowFit: the same
// numbers). predict(k) then commit(value), k = 0, 1, ... in order.
template <int kN, class Fit>
class RowPredictor {
 public:
  RowPredictor(const geometry::VertexPrediction& entry, const geometry::VertexPredictionPlan& plan,
               const int32_t* values, uint32_t K, const geometry::StreamLayout& layout, uint8_t fit_streams,
               const uint8_t* weights, const double* fit_terms)
      : entry_(entry), plan_(plan), values_(values), K_(K), layout_(layout), fit_streams_(fit_streams),
        weights_(weights), fit_terms_(fit_terms) {
    if constexpr (kN > 0)
      for (uint32_t s = 0; s < layout_.streams; ++s) fits_[s].template reset<kN>();
  }

  int64_t predict(uint32_t k) {
    if (entry_.kind == geometry::PredictorKind::parallelogram) {
      const geometry::ParallelogramSums sums =
          geometry::parallelogram_sums(entry_, plan_.more_refs.data(), values_ + k, K_);
      prior_ = geometry::weighted_prediction(sums, entry_.parallelograms, weights_[k]);
      bend_ = sums.ab - 2 * sums.c;
    } else {
      prior_ = geometry::predict_value(entry_, values_ + k, K_);
      bend_ = 0;
    }
    if constexpr (kN == 0) {
      return prior_;
    } else {
      k_ = k;
      stream_ = layout_.stream_of_coefficient(k);
      fitted_ = geometry::fit_in_stream(fit_streams_, stream_);
      if (!fitted_) return prior_;
      const uint32_t* regressors = &plan_.regressor_rows[entry_.regressors];
      for (int j = 0; j < kN; ++j) x_[j] = double(values_[size_t(regressors[j]) * K_ + k]);
      return fits_[stream_].template refine<kN>(prior_, x_);
    }
  }
  // The last predict()'s prediction_bend.
  int64_t bend() const { return bend_; }
  // The value chosen for the coefficient of the last predict().
  void commit(int32_t value) {
    if constexpr (kN > 0)
      if (fitted_) fits_[stream_].template add<kN>(x_, int64_t(value) - prior_, fit_terms_[k_]);
  }

 private:
  const geometry::VertexPrediction& entry_;
  const geometry::VertexPredictionPlan& plan_;
  const int32_t* values_;
  uint32_t K_;
  const geometry::StreamLayout& layout_;
  uint8_t fit_streams_;
  const uint8_t* weights_;
  const double* fit_terms_;
  int64_t prior_ = 0, bend_ = 0;
  uint32_t k_ = 0, stream_ = 0;
  bool fitted_ = false;  // the last predict()'s stream has the fit
  double x_[kN > 0 ? kN : 1] = {};
  Fit fits_[kN > 0 ? geometry::kMaxStreams : 1];
};

// Calls f(predictor) with the RowPredictor for the entry's row.
template <class Fit, class F>
[[gnu::always_inline]] inline void with_row_predictor(const geometry::VertexPrediction& entry,
                                                      const geometry::VertexPredictionPlan& plan, const int32_t* values,
                                                      uint32_t K, const geometry::StreamLayout& layout,
                                                      uint8_t fit_streams, const uint8_t* weights,
                                                      const double* fit_terms, F&& f) {
  static_assert(geometry::RowFit::kMaxRegressors == 5, "with_row_predictor lists every fit size");
  const uint32_t n =
      fit_streams != 0 && entry.kind == geometry::PredictorKind::parallelogram ? entry.regressor_count : 0;
  auto run = [&](auto size) {
    RowPredictor<decltype(size)::value, Fit> predictor(entry, plan, values, K, layout, fit_streams, weights,
                                                       fit_terms);
    f(predictor);
  };
  switch (n) {
    case 1: run(std::integral_constant<int, 1>{}); break;
    case 2: run(std::integral_constant<int, 2>{}); break;
    case 3: run(std::integral_constant<int, 3>{}); break;
    case 4: run(std::integral_constant<int, 4>{}); break;
    case 5: run(std::integral_constant<int, 5>{}); break;
    default: run(std::integral_constant<int, 0>{}); break;
  }
}

// Calls row(entry, predictor) for every entry of the plan, in order, with its RowPredictor.
template <class Fit, class Row>
[[gnu::always_inline]] inline void for_each_row_with(const geometry::VertexPredictionPlan& plan, const int32_t* values,
                                                     uint32_t K, const geometry::StreamLayout& layout,
                                                     uint8_t fit_streams, const uint8_t* weights,
                                                     const double* fit_terms, Row& row) {
  for (const geometry::VertexPrediction& entry : plan.entries)
    with_row_predictor<Fit>(entry, plan, values, K, layout, fit_streams, weights, fit_terms,
                            [&](auto& predictor) { row(entry, predictor); });
}

#if defined(CODDYAC_ROW_FIT_AVX2)
// Everything inlined into code compiled for AVX2, where the fit runs in vector registers (the
// fit is most of the encoder's work per coefficient).
template <class Row>
[[gnu::target("avx2"), gnu::flatten]] void for_each_row_avx2(const geometry::VertexPredictionPlan& plan,
                                                            const int32_t* values, uint32_t K,
                                                            const geometry::StreamLayout& layout,
                                                            uint8_t fit_streams, const uint8_t* weights,
                                                            const double* fit_terms, Row& row) {
  for_each_row_with<geometry::VectorRowFit>(plan, values, K, layout, fit_streams, weights, fit_terms, row);
}
#endif

// for_each_row_with in the fastest arithmetic this processor has.
template <class Row>
void for_each_row(const geometry::VertexPredictionPlan& plan, const int32_t* values, uint32_t K,
                  const geometry::StreamLayout& layout, uint8_t fit_streams, const uint8_t* weights,
                  const double* fit_terms, Row&& row) {
#if defined(CODDYAC_ROW_FIT_AVX2)
  if (fit_streams != 0 && geometry::row_fit_path() == geometry::RowFitPath::avx2)
    return for_each_row_avx2(plan, values, K, layout, fit_streams, weights, fit_terms, row);
#endif
  for_each_row_with<geometry::RowFit>(plan, values, K, layout, fit_streams, weights, fit_terms, row);
}

std::vector<double> fit_terms_of(const std::vector<uint16_t>& scales) {
  std::vector<double> terms(scales.size());
  for (size_t k = 0; k < scales.size(); ++k) terms[k] = geometry::RowFit::add_term_of_scale(scales[k]);
  return terms;
}

// Coefficient blocks of about equal decoding work, one per stream (at most one stream per
// coefficient): a value costs a fixed amount (its prediction, fit and first decision) plus about
// one decision per bit of its residual.
geometry::StreamLayout choose_blocks(const std::vector<double>& mean_magnitudes, uint32_t streams) {
  const uint32_t K = uint32_t(mean_magnitudes.size());
  geometry::StreamLayout layout;
  layout.streams = std::clamp(streams, 1u, std::max(1u, K));
  const uint32_t S = layout.streams;
  layout.first[S] = K;
  if (S == 1) return layout;
  constexpr double kFixedCost = 3.0;
  std::vector<double> cost(K);
  double total = 0.0;
  for (uint32_t k = 0; k < K; ++k) total += cost[k] = kFixedCost + std::log2(1.0 + mean_magnitudes[k]);
  double sum = 0.0;
  uint32_t s = 1;
  for (uint32_t k = 0; k < K && s < S; ++k) {
    if (sum >= total * double(s) / double(S)) layout.first[s++] = k;
    sum += cost[k];
  }
  for (; s < S; ++s) layout.first[s] = K;
  // Non-empty blocks: at least one coefficient each, in order.
  for (s = 1; s < S; ++s) layout.first[s] = std::max(layout.first[s], layout.first[s - 1] + 1);
  for (s = S - 1; s >= 1; --s) layout.first[s] = std::min(layout.first[s], layout.first[s + 1] - 1);
  return layout;
}

}  // namespace

// A stream per this many coded values (the decoder gives a thread per stream to large segments).
constexpr uint64_t kValuesPerStream = 40000;

uint32_t choose_stream_count(uint32_t vertex_count, uint32_t frame_count, uint32_t basis_count) {
  const uint64_t values = uint64_t(vertex_count) * basis_count + 3ull * frame_count * (basis_count + 1);
  // Measured on the shared sequences: 2 streams cost ~0.05 % of the bytes, 4 streams ~0.15 %.
  uint32_t streams = values < kValuesPerStream ? 1 : 2;
  return std::max(1u, std::min(streams, basis_count));
}

Result<QuantizedCoefficients> quantize_coefficients(const TrajectoryPca& pca, uint32_t basis_count,
                                                    double coefficient_step,
                                                    const geometry::VertexPredictionPlan& plan, double lambda,
                                                    uint32_t streams, const Eigen::MatrixXd* targets,
                                                    uint8_t fit_streams) {
  const uint32_t K = std::min(basis_count, pca.component_count());
  const uint32_t V = pca.vertex_count;
  QuantizedCoefficients out;
  out.basis_count = K;
  const uint32_t stream_count =
      streams != 0 ? std::min(streams, geometry::kMaxStreams) : choose_stream_count(V, pca.frame_count, K);
  out.layout = geometry::StreamLayout::single(K);
  out.step = float(coefficient_step * pca.diagonal);
  if (!usable_step(out.step)) return make_error(ErrorCode::invalid_argument, "geometry: coefficient step not positive");
  if (plan.row_count != V || plan.entries.size() != V)
    return make_error(ErrorCode::invalid_argument, "geometry: prediction plan does not match the vertices");
  // Values in steps, and their nearest levels (checked against the coder's range).
  const double scale = coefficient_scale(pca) / double(out.step);
  std::vector<double> target(size_t(V) * K);
  out.values.assign(size_t(V) * K, {});
  for (uint32_t i = 0; i < V; ++i)
    for (uint32_t k = 0; k < K; ++k) {
      const double x = (targets ? (*targets)(i, k) : pca.projections(i, k)) * scale;
      const double q = round_to_integer(x);
      if (!(std::fabs(q) + 1.0 <= double(kMaxQuantized))) return step_too_small("coefficient");
      target[size_t(i) * K + k] = x;
      out.values[size_t(i) * K + k] = int32_t(q);
    }
  if (K == 0) return out;
  out.weights = choose_weights(out.values, K, plan);
  const std::vector<double> mean_magnitudes = mean_residual_magnitudes(out.values, K, plan, out.weights);
  out.layout = choose_blocks(mean_magnitudes, stream_count);
  const geometry::StreamLayout& layout = out.layout;
  out.fit_streams = uint8_t(fit_streams & ((1u << layout.streams) - 1u));
  out.shifts.resize(K);
  out.fit_scales.resize(K);
  for (uint32_t k = 0; k < K; ++k) {
    out.shifts[k] = uint8_t(geometry::shift_for_mean_magnitude(mean_magnitudes[k]));
    out.fit_scales[k] = fit_scale_of(mean_magnitudes[k]);
  }
  if (!(lambda > 0.0)) return out;
  const std::vector<double> fit_terms = fit_terms_of(out.fit_scales);

  // Rate-distortion choice between the two levels around each value, in coding order, with the
  // models evolving as the writer's will (same contexts, same updates).
  std::vector<geometry::ResidualModel> models(size_t(geometry::kPredictionContexts) * K);
  std::vector<uint8_t> magnitudes(size_t(V) * K, 0);
  int32_t* q = out.values.data();
  const float lambda_f = float(lambda);
  out.classes.assign(size_t(V) * K, 0);
  for_each_row(plan, q, K, layout, out.fit_streams, out.weights.data(), fit_terms.data(),
               [&](const geometry::VertexPrediction& entry, auto& predictor) {
    geometry::ResidualModel* context_models = &models[size_t(geometry::prediction_context(entry.kind)) * K];
    const geometry::ResidualNeighbourhood neighbourhood(magnitudes.data(), K, entry.ref,
                                                        geometry::reference_count(entry.kind));
    int32_t* row = q + size_t(entry.row) * K;
    const double* x = &target[size_t(entry.row) * K];
    uint8_t* row_magnitude = &magnitudes[size_t(entry.row) * K];
    geometry::RowActivity own_of_stream[geometry::kMaxStreams];
    for (uint32_t k = 0; k < K; ++k) {
      geometry::RowActivity& own = own_of_stream[layout.stream_of_coefficient(k)];
      const int64_t prediction = predictor.predict(k);
      const int shift = out.shifts[k];
      const int context = neighbourhood.context(k, own, geometry::bend_activity(entry, predictor.bend(), shift));
      const double low = std::floor(x[k]);
      const float d_low = float(x[k] - low), d_high = 1.0f - d_low;
      const int32_t r_low = int32_t(int64_t(low) - prediction);
      const int sign_context = geometry::sign_context(prediction, predictor.bend());
      const float j_low =
          residual_cost(context_models[k], context, r_low, shift, sign_context) + lambda_f * d_low * d_low;
      const float j_high =
          residual_cost(context_models[k], context, r_low + 1, shift, sign_context) + lambda_f * d_high * d_high;
      const int32_t residual = j_high < j_low ? r_low + 1 : r_low;
      out.estimated_bits += double(j_high < j_low ? j_high - lambda_f * d_high * d_high : j_low - lambda_f * d_low * d_low);
      update_residual_model(context_models[k], context, residual, shift, sign_context);
      row[k] = int32_t(prediction + residual);
      predictor.commit(row[k]);
      row_magnitude[k] = geometry::context_magnitude(residual, shift);
      out.classes[size_t(entry.row) * K + k] = row_magnitude[k] != 0;
      own.add(row_magnitude[k]);
    }
  });
  return out;
}

std::vector<uint8_t> write_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients,
                                   const geometry::VertexPredictionPlan& plan, uint8_t version) {
  assert(version == geometry::kVersion || (version == 7 && basis.period == 0));
  const uint32_t K = basis.basis_count;
  const size_t values = size_t(pca.frame_count) * 3;
  const geometry::StreamLayout& layout = coefficients.layout;
  const uint32_t S = layout.streams;
  std::vector<entropy::RangeEncoder> encoders(S);
  // Residual magnitudes of every temporal vector (j = 0 the mean), for the next one in its stream.
  std::vector<uint8_t> temporal_magnitudes(values * (size_t(K) + 1));
  // Each stream first declares the segment's period (the streams share nothing).
  if (version >= geometry::kFirstPeriodVersion)
    for (entropy::RangeEncoder& encoder : encoders)
      encoder.encode_direct_bits(basis.period, geometry::period_bits(pca.frame_count));
  geometry::encode_temporal_vector(encoders[layout.stream_of_temporal(0)], basis.mean, basis.predictors[0],
                                   basis.period, basis.periodic[0] != 0, basis.shifts[0], nullptr,
                                   temporal_magnitudes.data());
  for (uint32_t k = 0; k < K; ++k) {
    const uint32_t j = k + 1;
    const uint8_t* above = j > S ? &temporal_magnitudes[size_t(j - S) * values] : nullptr;
    geometry::encode_temporal_vector(encoders[layout.stream_of_temporal(j)],
                                     std::span<const int32_t>(&basis.basis[size_t(k) * values], values),
                                     basis.predictors[j], basis.period, basis.periodic[j] != 0, basis.shifts[j], above,
                                     &temporal_magnitudes[size_t(j) * values]);
  }
  if (K > 0) {
    std::vector<geometry::ResidualModel> models(size_t(geometry::kPredictionContexts) * K);
    std::vector<uint8_t> magnitudes(size_t(pca.vertex_count) * K, 0);
    std::vector<geometry::EncoderSink> sinks;
    for (entropy::RangeEncoder& encoder : encoders) sinks.push_back({encoder});
    const int32_t* q = coefficients.values.data();
    const std::vector<double> fit_terms = fit_terms_of(coefficients.fit_scales);
    for_each_row(plan, q, K, layout, coefficients.fit_streams, coefficients.weights.data(), fit_terms.data(),
                 [&](const geometry::VertexPrediction& entry, auto& predictor) {
      geometry::ResidualModel* context_models = &models[size_t(geometry::prediction_context(entry.kind)) * K];
      const geometry::ResidualNeighbourhood neighbourhood(magnitudes.data(), K, entry.ref,
                                                          geometry::reference_count(entry.kind));
      const int32_t* row = q + size_t(entry.row) * K;
      uint8_t* row_magnitude = &magnitudes[size_t(entry.row) * K];
      geometry::RowActivity own_of_stream[geometry::kMaxStreams];
      for (uint32_t k = 0; k < K; ++k) {
        const uint32_t s = layout.stream_of_coefficient(k);
        const int64_t prediction = predictor.predict(k);
        predictor.commit(row[k]);
        const int32_t residual = int32_t(int64_t(row[k]) - prediction);
        const int sign_context = geometry::sign_context(prediction, predictor.bend());
        const uint32_t bend = geometry::bend_activity(entry, predictor.bend(), coefficients.shifts[k]);
        geometry::code_residual(sinks[s], context_models[k], neighbourhood.context(k, own_of_stream[s], bend), residual,
                                coefficients.shifts[k], sign_context);
        row_magnitude[k] = geometry::context_magnitude(residual, coefficients.shifts[k]);
        own_of_stream[s].add(row_magnitude[k]);
      }
    });
  }
  std::vector<std::vector<uint8_t>> streams(S);
  for (uint32_t s = 0; s < S; ++s) streams[s] = encoders[s].finish();

  // Versions before 9 carry no smoothing.
  const bool smoothed = version >= geometry::kFirstSmoothingVersion && !coefficients.smoothing.empty();
  std::vector<uint8_t> out(geometry::header_bytes(K, S, smoothed));
  std::memcpy(out.data(), geometry::kMagic, 4);
  out[4] = version;
  out[5] = uint8_t(S);
  out[6] = coefficients.fit_streams;
  out[7] = smoothed ? geometry::kSmoothedFlag : 0;
  geometry::write_u32(&out[8], pca.vertex_count);
  geometry::write_u32(&out[12], pca.frame_count);
  geometry::write_u32(&out[16], K);
  put_f32(out, 20, coefficients.step);
  put_f32(out, 24, basis.mean_step);
  for (uint32_t k = 0; k < K; ++k) put_f32(out, geometry::kFixedHeaderBytes + 4 * size_t(k), basis.basis_steps[k]);
  for (uint32_t k = 0; k < K; ++k)
    out[geometry::kFixedHeaderBytes + 4 * size_t(K) + k] = uint8_t(coefficients.weights[k] | (coefficients.shifts[k] << 3));
  for (uint32_t k = 0; k < K; ++k) geometry::write_u16(&out[geometry::fit_scales_offset(K) + 2 * size_t(k)], coefficients.fit_scales[k]);
  for (uint32_t s = 1; s < S; ++s) geometry::write_u32(&out[geometry::stream_blocks_offset(K) + 4 * size_t(s - 1)], layout.first[s]);
  for (uint32_t s = 0; s + 1 < S; ++s)
    geometry::write_u32(&out[geometry::stream_sizes_offset(K, S) + 4 * size_t(s)], uint32_t(streams[s].size()));
  if (smoothed) {
    assert(coefficients.smoothing.size() == size_t(K) * geometry::kSmoothingClasses);
    geometry::pack_smoothing_strengths(coefficients.smoothing, &out[geometry::smoothing_offset(K, S)]);
  }
  for (const std::vector<uint8_t>& stream : streams) out.insert(out.end(), stream.begin(), stream.end());
  return out;
}

std::vector<size_t> stream_sizes(std::span<const uint8_t> segment) {
  const uint32_t S = segment[5], K = geometry::read_u32(&segment[16]);
  std::vector<size_t> sizes(S);
  size_t rest = segment.size() - geometry::header_bytes(K, S, (segment[7] & geometry::kSmoothedFlag) != 0);
  for (uint32_t s = 0; s + 1 < S; ++s) {
    sizes[s] = geometry::read_u32(&segment[geometry::stream_sizes_offset(K, S) + 4 * size_t(s)]);
    rest -= sizes[s];
  }
  sizes[S - 1] = rest;
  return sizes;
}

uint8_t streams_where_the_fit_pays(const std::vector<size_t>& with_fit, const std::vector<size_t>& without_fit) {
  auto pays = [](size_t with, size_t without) { return double(with) < (1.0 - kMinFitSaving) * double(without); };
  if (with_fit.size() != without_fit.size()) {
    size_t with = 0, without = 0;
    for (size_t bytes : with_fit) with += bytes;
    for (size_t bytes : without_fit) without += bytes;
    return pays(with, without) ? geometry::kFitInEveryStream : 0;
  }
  uint8_t streams = 0;
  for (size_t s = 0; s < with_fit.size(); ++s)
    if (pays(with_fit[s], without_fit[s])) streams |= uint8_t(1u << s);
  return streams;
}

namespace {

// The segment as decoded, before the smoothing.
DecodedSegment unsmoothed_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                  const QuantizedCoefficients& coefficients) {
  const uint32_t K = basis.basis_count;
  const size_t values = size_t(pca.frame_count) * 3;
  DecodedSegment segment;
  segment.vertex_count = pca.vertex_count;
  segment.frame_count = pca.frame_count;
  segment.basis_count = K;
  segment.mean.assign(values, {});
  for (size_t j = 0; j < values; ++j) segment.mean[j] = geometry::dequantize(basis.mean[j], basis.mean_step);
  segment.basis.assign(values * K, {});
  for (uint32_t k = 0; k < K; ++k)
    for (size_t j = 0; j < values; ++j)
      segment.basis[k * values + j] = geometry::dequantize(basis.basis[k * values + j], basis.basis_steps[k]);
  segment.coefficients.assign(coefficients.values.size(), {});
  for (size_t i = 0; i < coefficients.values.size(); ++i)
    segment.coefficients[i] = geometry::dequantize(coefficients.values[i], coefficients.step);
  return segment;
}

}  // namespace

DecodedSegment dequantized_segment(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                   const QuantizedCoefficients& coefficients, const geometry::VertexPredictionPlan& plan) {
  DecodedSegment segment = unsmoothed_segment(pca, basis, coefficients);
  if (!coefficients.smoothing.empty())
    geometry::smooth_segment(plan.neighbours, segment, coefficients.step, coefficients.classes, coefficients.values,
                             coefficients.smoothing);
  return segment;
}

std::vector<double> choose_smoothing(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                     QuantizedCoefficients& coefficients, const geometry::VertexPredictionPlan& plan,
                                     const Eigen::MatrixXd* targets, double other_error) {
  coefficients.smoothing.clear();
  const uint32_t K = coefficients.basis_count, V = pca.vertex_count;
  if (K == 0 || coefficients.classes.size() != size_t(V) * K) return coefficient_error_terms(pca, coefficients, targets);
  DecodedSegment segment = unsmoothed_segment(pca, basis, coefficients);
  const std::vector<float> weights = geometry::neighbour_weights(plan.neighbours, segment.coefficients, segment.basis,
                                                                 K, segment.frame_count, coefficients.step);
  std::vector<float> differences(segment.coefficients.size());
  geometry::neighbour_differences(plan.neighbours, weights, K, segment.coefficients, differences);
  const double scale = coefficient_scale(pca);
  auto wanted = [&](uint32_t i, uint32_t k) { return (targets ? (*targets)(i, k) : pca.projections(i, k)) * scale; };
  // Least squares per (k, class): the strength a minimising |wanted - c - a d|^2.
  constexpr int C = geometry::kSmoothingClasses;
  std::vector<double> dot(size_t(K) * C, 0.0), norm(size_t(K) * C, 0.0);
  for (uint32_t i = 0; i < V; ++i)
    for (uint32_t k = 0; k < K; ++k) {
      const size_t at = size_t(i) * K + k;
      const size_t slot = size_t(k) * C + geometry::smoothing_class(coefficients.classes[at], coefficients.values[at]);
      const double d = differences[at];
      dot[slot] += d * (wanted(i, k) - double(segment.coefficients[at]));
      norm[slot] += d * d;
    }
  coefficients.smoothing.assign(size_t(K) * C, 0);
  for (size_t slot = 0; slot < dot.size(); ++slot)
    if (norm[slot] > 0.0 && dot[slot] > 0.0)
      coefficients.smoothing[slot] = uint8_t(std::min<long>(
          std::lround(dot[slot] / norm[slot] / double(geometry::kSmoothingUnit)), geometry::kMaxSmoothingStrength));
  const std::vector<double> unsmoothed = coefficient_error_terms(pca, coefficients, targets);
  if (!geometry::smoothing_active(coefficients.smoothing)) {
    coefficients.smoothing.clear();
    return unsmoothed;
  }
  geometry::apply_smoothing(differences, coefficients.classes, coefficients.values, coefficients.smoothing, K,
                            segment.coefficients);
  std::vector<double> terms(K, 0.0);
  for (uint32_t i = 0; i < V; ++i)
    for (uint32_t k = 0; k < K; ++k) {
      const double d = wanted(i, k) - double(segment.coefficients[size_t(i) * K + k]);
      terms[k] += d * d;
    }
  double before = other_error, after = 0.0;
  for (uint32_t k = 0; k < K; ++k) {
    terms[k] *= double(pca.frame_count);  // |b_k|^2 = F
    before += unsmoothed[k];
    after += terms[k];
  }
  after += other_error;
  if (!smoothing_pays(before - after, before, coefficients.estimated_bits, geometry::smoothing_bytes(K))) {
    coefficients.smoothing.clear();
    return unsmoothed;
  }
  return terms;
}

ErrorTerms basis_error_terms(const TrajectoryPca& pca, const QuantizedBasis& basis) {
  const uint32_t K = basis.basis_count;
  const size_t values = size_t(pca.frame_count) * 3;
  const double sqrt_frames = std::sqrt(double(pca.frame_count));
  ErrorTerms terms;
  for (size_t j = 0; j < values; ++j) {
    double d = pca.mean[j] - double(geometry::dequantize(basis.mean[j], basis.mean_step));
    terms.mean += d * d;
  }
  terms.mean *= double(pca.vertex_count);
  terms.basis.assign(K, {});
  for (uint32_t k = 0; k < K; ++k) {
    double sum = 0.0;
    for (size_t j = 0; j < values; ++j) {
      double d = pca.directions(Eigen::Index(j), k) * sqrt_frames -
                 double(geometry::dequantize(basis.basis[k * values + j], basis.basis_steps[k]));
      sum += d * d;
    }
    terms.basis[k] = sum * basis.coefficient_energy[k];
  }
  return terms;
}

std::vector<double> coefficient_error_terms(const TrajectoryPca& pca, const QuantizedCoefficients& coefficients,
                                            const Eigen::MatrixXd* targets) {
  const uint32_t K = coefficients.basis_count;
  const double scale = coefficient_scale(pca);
  std::vector<double> terms(K, 0.0);
  for (uint32_t i = 0; i < pca.vertex_count; ++i)
    for (uint32_t k = 0; k < K; ++k) {
      double d = (targets ? (*targets)(i, k) : pca.projections(i, k)) * scale -
                 double(geometry::dequantize(coefficients.values[size_t(i) * K + k], coefficients.step));
      terms[k] += d * d;
    }
  for (double& t : terms) t *= double(pca.frame_count);  // |b_k|^2 = F
  return terms;
}

ErrorTerms refit_to_quantized_basis(const TrajectoryPca& pca, const QuantizedBasis& basis, Eigen::MatrixXd* targets) {
  const uint32_t K = basis.basis_count;
  const Eigen::Index values = Eigen::Index(pca.frame_count) * 3;
  const double sqrt_frames = std::sqrt(double(pca.frame_count));
  // Columns: the quantized basis vectors B' and their errors dB = B - B' (|b_k|^2 = F).
  Eigen::MatrixXd quantized(values, K), error(values, K);
  for (uint32_t k = 0; k < K; ++k)
    for (Eigen::Index j = 0; j < values; ++j) {
      quantized(j, k) = double(geometry::dequantize(basis.basis[size_t(k) * size_t(values) + size_t(j)], basis.basis_steps[k]));
      error(j, k) = pca.directions(j, k) * sqrt_frames - quantized(j, k);
    }
  Eigen::VectorXd mean_error(values);
  for (Eigen::Index j = 0; j < values; ++j)
    mean_error(j) = pca.mean[size_t(j)] - double(geometry::dequantize(basis.mean[size_t(j)], basis.mean_step));
  // With c_i = p_i / sqrt(F): x_i - m' = dm + c_i B + tail_i, and the best c'_i solves
  // c'_i G = dm B'^T + c_i B B'^T with G = B' B'^T; B B'^T = G + W, W = dB B'^T.
  const Eigen::MatrixXd gram = quantized.transpose() * quantized;
  const Eigen::MatrixXd cross = error.transpose() * quantized;  // W
  const Eigen::VectorXd mean_in_basis = quantized.transpose() * mean_error;
  const Eigen::LDLT<Eigen::MatrixXd> solver(gram);
  if (targets) {
    // c'_i = c_i (I + W G^-1) + sqrt(F) (G^-1 dm B'^T)^T: one V x K x K product.
    const auto p = pca.projections.leftCols(K);
    const Eigen::MatrixXd map = Eigen::MatrixXd::Identity(K, K) + solver.solve(cross.transpose()).transpose();
    const Eigen::VectorXd offset = sqrt_frames * solver.solve(mean_in_basis);
    *targets = p * map;
    targets->rowwise() += offset.transpose();
  }
  // What is left of an error y is |y|^2 - (B' y)^T G^-1 (B' y).
  ErrorTerms terms;
  terms.mean = double(pca.vertex_count) *
               std::max(0.0, mean_error.squaredNorm() - mean_in_basis.dot(solver.solve(mean_in_basis)));
  terms.basis.assign(K, 0.0);
  for (uint32_t k = 0; k < K; ++k) {
    const Eigen::VectorXd w = cross.row(k).transpose();
    const double left = std::max(0.0, error.col(k).squaredNorm() - w.dot(solver.solve(w)));
    terms.basis[k] = left * pca.energy[k] / double(pca.frame_count);
  }
  return terms;
}

std::optional<RefittedBasis> refit_basis_to_coefficients(const TrajectoryPca& pca, const QuantizedBasis& basis,
                                                         const QuantizedCoefficients& coefficients,
                                                         const geometry::VertexPredictionPlan& plan, double basis_step) {
  const uint32_t K = coefficients.basis_count, V = pca.vertex_count;
  const Eigen::Index T = Eigen::Index(pca.frame_count) * 3, n = Eigen::Index(K) + 1;
  if (K == 0 || K != basis.basis_count || K > pca.component_count() || V == 0) return std::nullopt;
  const DecodedSegment decoded = dequantized_segment(pca, basis, coefficients, plan);
  // Rows [c_i 1]: the decoder's coefficients and the mean's 1. Z^T Z (symmetric: a rank update
  // computes one triangle) and Z^T P, P the data's first K projections.
  Eigen::MatrixXd rows(V, n);
  for (uint32_t i = 0; i < V; ++i)
    for (uint32_t k = 0; k < K; ++k) rows(i, k) = double(decoded.coefficients[size_t(i) * K + k]);
  rows.col(K).setOnes();
  Eigen::MatrixXd gram = Eigen::MatrixXd::Zero(n, n);
  gram.selfadjointView<Eigen::Lower>().rankUpdate(rows.transpose());
  gram.triangularView<Eigen::StrictlyUpper>() = gram.transpose();
  const Eigen::MatrixXd projected = rows.transpose() * pca.projections.leftCols(K);  // Z^T P
  const Eigen::Map<const Eigen::VectorXd> mean(pca.mean.data(), T);
  const auto directions = pca.directions.leftCols(K);
  // Z^T Y for the data inside the first K components, y_i = mean + D p_i.
  const Eigen::MatrixXd cross = gram.col(K) * mean.transpose() + projected * directions.transpose();
  const Eigen::MatrixXd fitted = Eigen::LDLT<Eigen::MatrixXd>(gram).solve(cross);
  if (!fitted.allFinite()) return std::nullopt;
  auto refitted = quantize_basis_for(pca, K, basis_step, kCoefficientLambda, nullptr, true, &fitted);
  if (!refitted) return std::nullopt;
  // |Y - Z W|^2 = |Y|^2 - 2 <W, Z^T Y> + <W, Z^T Z W>, plus the energy beyond K.
  double data =
      double(V) * mean.squaredNorm() + 2.0 * mean.dot(directions * projected.row(K).transpose());
  for (uint32_t k = 0; k < K; ++k) data += pca.energy[k];
  auto error_of = [&](const QuantizedBasis& b) {
    Eigen::MatrixXd w(n, T);
    for (uint32_t k = 0; k < K; ++k)
      for (Eigen::Index j = 0; j < T; ++j)
        w(k, j) = double(geometry::dequantize(b.basis[size_t(k) * size_t(T) + size_t(j)], b.basis_steps[k]));
    for (Eigen::Index j = 0; j < T; ++j) w(K, j) = double(geometry::dequantize(b.mean[size_t(j)], b.mean_step));
    const double inside = data - 2.0 * (w.array() * cross.array()).sum() + (w.array() * (gram * w).array()).sum();
    return pca.tail_energy(K) + std::max(0.0, inside);
  };
  RefittedBasis out;
  out.error_before = error_of(basis);
  out.error = error_of(*refitted);
  out.basis = std::move(*refitted);
  return out;
}

Result<QuantizedSegment> quantize_segment(const TrajectoryPca& pca, uint32_t basis_count, double coefficient_step,
                                          double basis_step, const geometry::VertexPredictionPlan& plan,
                                          uint8_t fit_streams, int basis_refits) {
  const uint32_t K = std::min(basis_count, pca.component_count());
  auto first_basis = quantize_basis(pca, K, basis_step);
  if (!first_basis) return first_basis.error();
  std::optional<QuantizedSegment> best;
  for (int round = 0;; ++round) {
    QuantizedBasis basis = best ? best->basis : std::move(*first_basis);
    Eigen::MatrixXd targets;
    const ErrorTerms terms = refit_to_quantized_basis(pca, basis, &targets);
    auto coefficients =
        quantize_coefficients(pca, K, coefficient_step, plan, kCoefficientLambda, 0, &targets, fit_streams);
    if (!coefficients) {
      if (best) break;
      return coefficients.error();
    }
    QuantizedSegment out{std::move(basis), std::move(*coefficients), pca.tail_energy(K) + terms.mean};
    for (double t : terms.basis) out.error += t;
    const double other_error = out.error;
    for (double t : choose_smoothing(pca, out.basis, out.coefficients, plan, &targets, other_error)) out.error += t;
    if (round < basis_refits) {
      if (auto refit = refit_basis_to_coefficients(pca, out.basis, out.coefficients, plan, basis_step)) {
        out.error = refit->error_before;
        if (refit->error < refit->error_before) {
          out.basis = std::move(refit->basis);
          out.error = refit->error;
        }
      }
    }
    if (best && out.error >= best->error) break;
    best = std::move(out);
    if (round + 1 >= basis_refits) break;
  }
  return std::move(*best);
}

std::optional<double> rounded_coefficient_error(const TrajectoryPca& pca, uint32_t basis_count,
                                                double coefficient_step) {
  const uint32_t K = std::min(basis_count, pca.component_count());
  const double step = double(float(coefficient_step * pca.diagonal));
  if (!(step > 0.0)) return std::nullopt;
  const double scale = coefficient_scale(pca) / step;
  double sum = 0.0;
  for (uint32_t k = 0; k < K; ++k)
    for (uint32_t i = 0; i < pca.vertex_count; ++i) {
      const double x = pca.projections(i, k) * scale;
      const double q = round_to_integer(x);
      if (!(std::fabs(q) + 1.0 <= double(kMaxQuantized))) return std::nullopt;
      sum += (x - q) * (x - q);
    }
  return sum * step * step * double(pca.frame_count);
}

}  // namespace coddyac::cooker::geometry_detail
