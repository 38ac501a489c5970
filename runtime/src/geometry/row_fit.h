// Per-row least-squares refinement of the parallelogram prediction, shared by the decoder and the
// encoder (which must compute exactly the same numbers).
//
// A parallelogram assumes the vertex sits where the parallelogram puts it; on a real mesh it sits
// elsewhere, and by about the same amount in every coefficient field that is smooth over the
// surface. The coefficients of a row already coded tell where: their residuals r_k against the
// weighted parallelograms are fitted as r_k ~ delta . x_k, x_k the values at coefficient k of the
// rows of the parallelograms (the regressors, VertexPredictionPlan::regressors), by exponentially
// weighted least squares over the earlier coefficients of the row in the same stream, each
// weighted by 1 / s_k^2 (s_k the typical residual magnitude of coefficient k, sent in the header).
// The next coefficient is predicted by the parallelograms plus delta . x_k: a local interpolation
// learnt from the row's own smooth fields, in place of the parallelogram's fixed weights.
//
// The fit is recursive least squares: P (the inverse of the weighted normal matrix) and delta are
// updated by each coefficient in O(kN^2) with one division, so delta is current at every
// coefficient without a solve. P starts at I / kRidge (a prior that keeps the first fits, made
// from a few coefficients, close to zero).
//
// Exactness: every step is an IEEE double operation in a fixed order (the libraries that include
// this are compiled without floating-point contraction, see runtime/src/geometry/CMakeLists.txt),
// and every caller runs the same template for a row's regressor count, so the encoder and the
// decoder agree bit for bit; VectorRowFit (below) runs the same operations in vector registers
// for callers compiled for AVX2 (row_fit_path). Safe for any input: values within +-kValueLimit
// keep every product finite; an update whose denominator or result is not finite is skipped; P's
// growth is bounded (no wind-up along directions the regressors do not excite); predictions are
// clamped to the value range.
#pragma once

#include <atomic>
#include <cfloat>
#include <cstdint>

namespace coddyac::geometry {

// Doubles evaluated as doubles (not x87 extended precision): the fit's arithmetic is exact IEEE.
static_assert(FLT_EVAL_METHOD == 0, "the row fit needs IEEE double arithmetic (SSE2 on 32-bit x86)");

// The sum of t[0 .. kN) as a tree (shorter dependency chains than a running sum); for kN = 5:
// ((t0 + t1) + (t2 + t3)) + t4. Every sum of the fit is in this order, in both implementations.
template <int kN, class T>
[[gnu::always_inline]] inline void sum_in_tree_order(const T* t, T& sum) {
  static_assert(kN >= 1 && kN <= 5);
  if constexpr (kN == 1) sum = t[0];
  if constexpr (kN == 2) sum = t[0] + t[1];
  if constexpr (kN == 3) sum = (t[0] + t[1]) + t[2];
  if constexpr (kN == 4) sum = (t[0] + t[1]) + (t[2] + t[3]);
  if constexpr (kN == 5) sum = ((t[0] + t[1]) + (t[2] + t[3])) + t[4];
}

class RowFit {
 public:
  // The first distinct rows the parallelograms name (VertexPredictionPlan::regressor_rows).
  // Measured with ideal costs: 3 rows (one parallelogram) give 55 % of the gain of all of them
  // (up to 12), 4 rows 90 %, 5 rows 98 %.
  static constexpr int kMaxRegressors = 5;
  // The prior's weight, in units of the weighted squares (measured: 1 to 3 best; 0.1 and 10
  // cost 0.5 to 3 %).
  static constexpr double kRidge = 1.0;
  // Each coefficient added discounts the earlier ones by this factor: the best interpolation
  // drifts along the coefficients (measured: 0.85 and 0.94 both 0.1 to 0.5 % larger).
  static constexpr double kForgetting = 0.9;
  // Predictions stay within the quantized values' range (geometry_format.h kMaxQuantized).
  static constexpr int64_t kValueLimit = int64_t(1) << 28;

  // Weight of a coefficient from its header scale code (s = code / 16 steps, code >= 1).
  static double weight_of_scale(uint16_t code) { return 256.0 / (double(code) * double(code)); }
  // What add() takes for a coefficient of that scale: kForgetting / its weight (callers keep one
  // per column, a division fewer per coefficient).
  static double add_term_of_scale(uint16_t code) { return kForgetting / weight_of_scale(code); }

  template <int kN>
  void reset() {
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) p_[i][j] = 0.0;
      p_[i][i] = 1.0 / kRidge;
      delta_[i] = 0.0;
    }
  }

  // The prediction `prior` (the weighted parallelograms) plus delta . x rounded to the nearest
  // integer, within the value range.
  template <int kN>
  int64_t refine(int64_t prior, const double* x) const {
    return corrected(prior, dot<kN>(delta_, x));
  }

  // Adds a coefficient: its regressor values x, its residual against the weighted
  // parallelograms (value - prior), and add_term_of_scale of its scale.
  template <int kN>
  void add(const double* x, int64_t residual, double add_term) {
    // P's chain (px, the division, P) depends only on the regressors and the weights, not on the
    // decoded values, so the processor runs it ahead of the coder. Sums are trees: shorter chains.
    double px[kN];
    for (int i = 0; i < kN; ++i) px[i] = dot<kN>(p_[i], x);
    const double denominator = add_term + dot<kN>(x, px);
    if (!(denominator > 0.0) || !(denominator < kLargest)) return;
    const double inverse = 1.0 / denominator;
    const double gain = (double(residual) - dot<kN>(x, delta_)) * inverse;
    double next[kN];
    for (int i = 0; i < kN; ++i) {
      next[i] = delta_[i] + px[i] * gain;
      if (!(next[i] - next[i] == 0.0)) return;  // inf or NaN
    }
    for (int i = 0; i < kN; ++i) delta_[i] = next[i];
    // Forgetting grows P along directions the regressors do not excite (1 / kForgetting per
    // coefficient); past kMaxTraceGrowth times its start it would lose precision, then overflow
    // and freeze the fit, so there the forgetting stops (rows that long are rare: the weights
    // just keep more history).
    double trace = 0.0;
    for (int i = 0; i < kN; ++i) trace += p_[i][i];
    const double growth = trace < kMaxTraceGrowth * double(kN) / kRidge ? 1.0 / kForgetting : 1.0;
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j <= i; ++j) p_[i][j] = p_[j][i] = (p_[i][j] - (px[i] * px[j]) * inverse) * growth;
  }

  // The fitted weight of regressor i: the state encoder and decoder must share (for tests).
  double weight(int i) const { return delta_[i]; }

  // prior + p rounded to the nearest integer, p clamped first (also NaN), within the value range.
  static int64_t corrected(int64_t prior, double p) {
    // Rounded by truncating a positive number (no floor call, no rounding mode).
    constexpr double kBound = double(2 * kValueLimit), kOffset = double(4 * kValueLimit);
    if (!(p >= -kBound)) p = -kBound;  // also NaN
    if (!(p <= kBound)) p = kBound;
    const int64_t correction = static_cast<int64_t>(p + (kOffset + 0.5)) - static_cast<int64_t>(kOffset);
    const int64_t refined = prior + correction;
    return refined > kValueLimit ? kValueLimit : refined < -kValueLimit ? -kValueLimit : refined;
  }

  static constexpr double kLargest = 0x1p1000;        // denominators at or above it: no update
  static constexpr double kMaxTraceGrowth = 0x1p20;   // see add()

 private:
  template <int kN>
  static double dot(const double* a, const double* b) {
    static_assert(kN >= 1 && kN <= kMaxRegressors);
    double products[kN];
    for (int i = 0; i < kN; ++i) products[i] = a[i] * b[i];
    double sum;
    sum_in_tree_order<kN>(products, sum);
    return sum;
  }

  double p_[kMaxRegressors][kMaxRegressors];
  double delta_[kMaxRegressors];
};

#if defined(__GNUC__)  // GCC and Clang
#define CODDYAC_VECTOR_ROW_FIT 1

// RowFit with P and delta in four-lane vectors: the same IEEE operations on the same operands in
// the same order, lane by lane, so the same doubles bit for bit (tests/geometry/row_fit_test.cpp
// checks it against RowFit). About twice as fast as RowFit where the caller is compiled for AVX2
// (one instruction per lane group, P in registers; measured alone, 33 against 62 ns per
// coefficient); slower with SSE2 only, so callers pick it in AVX2 code only. GCC and Clang vector
// extensions.
class VectorRowFit {
 public:
  template <int kN>
  [[gnu::always_inline]] void reset() {
    static_assert(kN >= 1 && kN <= kMaxRegressors);
    for (Lanes& row : rows_) row = Lanes{};
    for (int i = 0; i < kN && i < kLanes; ++i) rows_[i][i] = 1.0 / kRidge;
    p_last_ = 1.0 / kRidge;
    delta_ = Lanes{};
    delta_last_ = 0.0;
  }

  template <int kN>
  [[gnu::always_inline]] int64_t refine(int64_t prior, const double* x) const {
    Lanes xs;
    load<kN>(x, xs);
    return RowFit::corrected(prior, dot<kN>(delta_, delta_last_, xs, last<kN>(x)));
  }

  template <int kN>
  [[gnu::always_inline]] void add(const double* x, int64_t residual, double add_term) {
    Lanes xs;
    load<kN>(x, xs);
    const double x_last = last<kN>(x);
    // px = P x. P is symmetric, so its rows are its columns: lane i of sum_j row_j x_j is
    // (P x)_i, with the same products and the same tree of sums as row i . x.
    Lanes terms[kMaxRegressors];
    for (int j = 0; j < kN; ++j) terms[j] = rows_[j] * x[j];
    Lanes px;
    sum_in_tree_order<kN>(terms, px);
    // (P x)_4, for five regressors: P's last column is row 4 (lanes 0-3) and p_last_.
    double px_last = 0.0;
    if constexpr (kN == kMaxRegressors) px_last = dot<kN>(rows_[kLanes], p_last_, xs, x_last);
    const double denominator = add_term + dot<kN>(xs, x_last, px, px_last);
    if (!(denominator > 0.0) || !(denominator < kLargest)) return;
    const double inverse = 1.0 / denominator;
    const double gain = (double(residual) - dot<kN>(xs, x_last, delta_, delta_last_)) * inverse;
    const Lanes next = delta_ + px * gain;
    const double next_last = delta_last_ + px_last * gain;
    // next - next is 0 in a finite lane and NaN in an inf or NaN one (lanes past kN are 0), and a
    // sum with a NaN is NaN: one test for every lane.
    const Lanes zero_if_finite = next - next;
    if (!(pair_sums(zero_if_finite) + (next_last - next_last) == 0.0)) return;
    delta_ = next;
    delta_last_ = next_last;
    double trace = 0.0;
    for (int i = 0; i < kN && i < kLanes; ++i) trace += rows_[i][i];
    if constexpr (kN == kMaxRegressors) trace += p_last_;
    const double growth = trace < kMaxTraceGrowth * double(kN) / kRidge ? 1.0 / kForgetting : 1.0;
    // P -= (px px^T) / denominator, then grown: lane j of row i is P_ij - (px_j px_i) inverse,
    // the reference's P_ij - (px_i px_j) inverse (a product of two doubles does not depend on
    // their order). Lanes past kN stay zero.
    for (int i = 0; i < kN; ++i) rows_[i] = (rows_[i] - (px * (i < kLanes ? px[i & 3] : px_last)) * inverse) * growth;
    if constexpr (kN == kMaxRegressors) p_last_ = (p_last_ - (px_last * px_last) * inverse) * growth;
  }

  double weight(int i) const { return i < kLanes ? delta_[i] : delta_last_; }

 private:
  static constexpr int kMaxRegressors = RowFit::kMaxRegressors;
  static constexpr double kRidge = RowFit::kRidge, kForgetting = RowFit::kForgetting;
  static constexpr double kLargest = RowFit::kLargest, kMaxTraceGrowth = RowFit::kMaxTraceGrowth;

  // Four doubles per vector, lane by lane the same IEEE operations as scalar code (GCC and Clang
  // vector extensions: AVX where the caller is compiled for it, else pairs of SSE2 operations; a
  // scalar operand is broadcast). Vectors pass by reference: by value they would take an ABI that
  // depends on the instruction set.
  static constexpr int kLanes = 4;
  typedef double Lanes __attribute__((vector_size(4 * sizeof(double))));
  template <int kN>
  [[gnu::always_inline]] static void load(const double* x, Lanes& v) {
    v = Lanes{};
    for (int i = 0; i < kN && i < kLanes; ++i) v[i] = x[i];
  }
  // The fifth regressor's value (0 with fewer).
  template <int kN>
  [[gnu::always_inline]] static double last(const double* x) {
    if constexpr (kN == kMaxRegressors) return x[kLanes];
    return 0.0;
  }
  // (v0 + v1) + (v2 + v3), with one shuffle and one vector add (v1 + v0 is v0 + v1 exactly).
  [[gnu::always_inline]] static double pair_sums(const Lanes& v) {
    const Lanes pairs = v + __builtin_shufflevector(v, v, 1, 0, 3, 2);
    return pairs[0] + pairs[2];
  }
  // a . b over kN regressors: lanes 0-3, then for five regressors a_last * b_last; the sums in
  // sum_in_tree_order's order.
  template <int kN>
  [[gnu::always_inline]] static double dot(const Lanes& a, double a_last, const Lanes& b, double b_last) {
    const Lanes products = a * b;
    if constexpr (kN == 4) return pair_sums(products);
    if constexpr (kN == kMaxRegressors) return pair_sums(products) + a_last * b_last;
    double t[kMaxRegressors];
    for (int i = 0; i < kN && i < kLanes; ++i) t[i] = products[i];
    double sum;
    sum_in_tree_order<kN>(t, sum);
    return sum;
  }

  // P, the inverse of the weighted normal matrix: row i (i < 5) holds P_i0 .. P_i3; with five
  // regressors P_i4 = P_4i is row 4's lane i, and P_44 is p_last_. delta likewise.
  Lanes rows_[kMaxRegressors];
  double p_last_;
  Lanes delta_;
  double delta_last_;
};

#if defined(__x86_64__)
#define CODDYAC_ROW_FIT_AVX2 1
#endif
#endif  // __GNUC__

// Which code the encoder's and the decoder's row-fit loops run: VectorRowFit in code compiled for
// AVX2 where the processor has it, else RowFit. The same numbers either way; tests switch it to
// check that (a file cooked on one machine decodes on any other).
enum class RowFitPath : uint8_t { scalar, avx2 };
inline std::atomic<RowFitPath>& row_fit_path() {
#if defined(CODDYAC_ROW_FIT_AVX2)
  static std::atomic<RowFitPath> path{__builtin_cpu_supports("avx2") ? RowFitPath::avx2 : RowFitPath::scalar};
#else
  static std::atomic<RowFitPath> path{RowFitPath::scalar};
#endif
  return path;
}

}  // namespace coddyac::geometry
