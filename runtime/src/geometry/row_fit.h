// Per-row least-squares refinement of the parallelogram prediction, shared by the decoder and the
// encoder (which must compute exactly the same numbers).
//
// A parallelogram assumes the vertex sits where the parallelogram puts it; on a real mesh it sits
// elsewhere, and by about the same amount in every coefficient field that is smooth over the
// surface. The coefficients of a row already coded tell where: their residuals r_k against the
// weighted parallelograms are fitted as r_k ~ delta . x_k, x_k the values at coefficient k of the
// rows of the parallelograms (the regressors, VertexPredictionPlan::regressors), by ridge least
// squares over the earlier coefficients of the row in the same stream, each weighted by 1 / s_k^2
// (s_k the typical residual magnitude of coefficient k, sent in the header). The next coefficient
// is predicted by the parallelograms plus delta . x_k: a local interpolation learnt from the
// row's own smooth fields, in place of the parallelogram's fixed weights.
//
// Exactness: every step is an IEEE double operation in a fixed order (the libraries that include
// this are compiled without floating-point contraction, see runtime/src/geometry/CMakeLists.txt),
// and every caller runs the same template for a row's regressor count, so the encoder and the
// decoder agree bit for bit. Safe for any input: values within +-kValueLimit keep every sum
// finite; a pivot that is not positive keeps the previous fit; predictions are clamped to the
// value range.
#pragma once

#include <cfloat>
#include <cmath>
#include <cstdint>

namespace coddyac::geometry {

// Doubles evaluated as doubles (not x87 extended precision): the fit's arithmetic is exact IEEE.
static_assert(FLT_EVAL_METHOD == 0, "the row fit needs IEEE double arithmetic (SSE2 on 32-bit x86)");

class RowFit {
 public:
  // The first distinct rows the parallelograms name (VertexPredictionPlan::regressor_rows).
  // Measured with ideal costs: 3 rows (one parallelogram) give 55 % of the gain of all of them
  // (up to 12), 4 rows 90 %, 5 rows 98 %.
  static constexpr int kMaxRegressors = 5;
  // Ridge (in units of the weighted squares): keeps the first fits, made from a few
  // coefficients, close to zero.
  static constexpr double kRidge = 0.3;
  // Each coefficient added discounts the earlier ones by this factor (the ridge stays): the best
  // interpolation drifts along the coefficients. Measured with ideal costs: 0.9 gives a tenth
  // more of the gain than no forgetting (0.8 to 0.95 within 1 %).
  static constexpr double kForgetting = 0.9;
  // Predictions stay within the quantized values' range (geometry_format.h kMaxQuantized).
  static constexpr int64_t kValueLimit = int64_t(1) << 28;

  // Weight of a coefficient from its header scale code (s = code / 16 steps, code >= 1).
  static double weight_of_scale(uint16_t code) { return 256.0 / (double(code) * double(code)); }

  // Whether to refit before column `column` of a stream: at columns 1, 2, 3, 4 and then every
  // fourth. A fit moves little once it has seen a few coefficients, and a solve costs as much as
  // decoding several values.
  static bool refit_before(uint32_t column) { return column != 0 && (column < 4 || (column & 3) == 0); }

  template <int kN>
  void reset() {
    growth_ = 1.0;
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) normal_[i][j] = 0.0;
      normal_[i][i] = kRidge;
      rhs_[i] = 0.0;
      delta_[i] = 0.0;
    }
  }

  // The prediction `prior` (the weighted parallelograms) plus delta . x rounded to the nearest
  // integer, within the value range.
  template <int kN>
  int64_t refine(int64_t prior, const double* x) const {
    double p = 0.0;
    for (int i = 0; i < kN; ++i) p += delta_[i] * x[i];
    // Clamped, then rounded by truncating a positive number (no floor call, no rounding mode).
    constexpr double kBound = double(2 * kValueLimit), kOffset = double(4 * kValueLimit);
    if (!(p >= -kBound)) p = -kBound;  // also NaN
    if (!(p <= kBound)) p = kBound;
    const int64_t correction = static_cast<int64_t>(p + (kOffset + 0.5)) - static_cast<int64_t>(kOffset);
    const int64_t refined = prior + correction;
    return refined > kValueLimit ? kValueLimit : refined < -kValueLimit ? -kValueLimit : refined;
  }

  // Adds a coefficient: its regressor values x, its residual against the weighted
  // parallelograms (value - prior), its weight (weight_of_scale). The forgetting is applied as
  // growing weights on the new terms (1 / kForgetting per coefficient; the solution does not
  // depend on the scale), brought back by an exact power of two before they grow large.
  template <int kN>
  void add(const double* x, int64_t residual, double weight) {
    growth_ *= kGrowth;
    const double gw = weight * growth_;
    const double r = double(residual);
    const double ridge = growth_ * kRidgeRefill;
    for (int i = 0; i < kN; ++i) {
      const double wx = gw * x[i];
      rhs_[i] += wx * r;
      for (int j = 0; j < i; ++j) normal_[i][j] += wx * x[j];
      normal_[i][i] += ridge + wx * x[i];
    }
    if (growth_ > kRescaleAbove) {
      growth_ *= kRescale;
      for (int i = 0; i < kN; ++i) {
        rhs_[i] *= kRescale;
        for (int j = 0; j <= i; ++j) normal_[i][j] *= kRescale;
      }
    }
  }

  // delta = normal^-1 rhs (lower triangle) by LDL^T; keeps the previous delta when a pivot is not
  // positive or the result is not finite.
  template <int kN>
  void solve() {
    double l[kN][kN];
    double pivot[kN], inverse_pivot[kN];
    for (int j = 0; j < kN; ++j) {
      double lu[kN];  // l[j][k] * d[k]
      double d = normal_[j][j];
      for (int k = 0; k < j; ++k) {
        lu[k] = l[j][k] * pivot[k];
        d -= l[j][k] * lu[k];
      }
      if (!(d > 0.0)) return;
      pivot[j] = d;
      inverse_pivot[j] = 1.0 / d;
      for (int i = j + 1; i < kN; ++i) {
        double v = normal_[i][j];
        for (int k = 0; k < j; ++k) v -= l[i][k] * lu[k];
        l[i][j] = v * inverse_pivot[j];
      }
    }
    double y[kN];
    for (int i = 0; i < kN; ++i) {
      double v = rhs_[i];
      for (int k = 0; k < i; ++k) v -= l[i][k] * y[k];
      y[i] = v;
    }
    double z[kN];
    for (int i = kN - 1; i >= 0; --i) {
      double v = y[i] * inverse_pivot[i];
      for (int k = i + 1; k < kN; ++k) v -= l[k][i] * z[k];
      if (!(v - v == 0.0)) return;  // inf or NaN
      z[i] = v;
    }
    for (int i = 0; i < kN; ++i) delta_[i] = z[i];
  }

 private:
  static constexpr double kRidgeRefill = (1.0 - kForgetting) * kRidge;
  static constexpr double kGrowth = 1.0 / kForgetting;
  static constexpr double kRescaleAbove = 0x1p200, kRescale = 0x1p-200;
  double growth_ = 1.0;
  double normal_[kMaxRegressors][kMaxRegressors];  // lower triangle
  double rhs_[kMaxRegressors];
  double delta_[kMaxRegressors];
};

}  // namespace coddyac::geometry
