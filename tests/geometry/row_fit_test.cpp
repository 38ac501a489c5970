// The row fit (runtime/src/geometry/row_fit.h): what it learns, and that hostile values stay safe.
#include "geometry/row_fit.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

namespace coddyac {
namespace {

using geometry::RowFit;

// Residuals that are an exact linear function of the regressors: after a few coefficients the
// fit predicts the next ones to within rounding, also after thousands.
TEST(RowFit, LearnsALinearRelationAndKeepsItOverLongRows) {
  constexpr int kN = 4;
  const double delta[kN] = {0.25, -0.5, 0.125, 0.75};
  std::mt19937 rng(3);
  std::uniform_int_distribution<int32_t> value(-5000, 5000);
  RowFit fit;
  fit.reset<kN>();
  const double add_term = RowFit::add_term_of_scale(16 * 20);
  int exact = 0, late = 0;
  for (uint32_t column = 0; column < 3000; ++column) {
    double x[kN];
    double truth = 0.0;
    for (int i = 0; i < kN; ++i) truth += delta[i] * (x[i] = double(value(rng)));
    const int64_t residual = std::llround(truth);
    if (column >= 16) {
      ++late;
      exact += std::llabs(fit.refine<kN>(0, x) - residual) <= 1;
    }
    fit.add<kN>(x, residual, add_term);
  }
  EXPECT_EQ(exact, late);
}

// Regressors that stay equal (neighbours with the same values) excite one direction only; with
// forgetting, P grows along the others. Unbounded, it would overflow after some thousands of
// coefficients and freeze the fit. Bounded, the fit still learns a relation along the other
// directions when they come, after 10,000 coefficients of equal regressors.
TEST(RowFit, LearnsNewDirectionsAfterALongStretchOfEqualRegressors) {
  constexpr int kN = 3;
  std::mt19937 rng(5);
  std::uniform_int_distribution<int32_t> value(-5000, 5000);
  RowFit fit;
  fit.reset<kN>();
  const double add_term = RowFit::add_term_of_scale(16 * 4);
  for (uint32_t column = 0; column < 10000; ++column) {
    const double v = double(value(rng));
    const double x[kN] = {v, v, v};
    fit.add<kN>(x, std::llround(0.75 * v), add_term);  // delta . (1, 1, 1) = 0.75
  }
  // Now all three vary: delta = (0.5, 0, 0.25) agrees with the stretch along (1, 1, 1).
  int exact = 0, late = 0;
  for (uint32_t column = 0; column < 200; ++column) {
    const double x[kN] = {double(value(rng)), double(value(rng)), double(value(rng))};
    const int64_t residual = std::llround(0.5 * x[0] + 0.25 * x[2]);
    if (column >= 50) {
      ++late;
      exact += std::llabs(fit.refine<kN>(0, x) - residual) <= 1;
    }
    fit.add<kN>(x, residual, add_term);
  }
  EXPECT_EQ(exact, late);
}

// Before any coefficient the fit is zero: the prediction is the prior.
TEST(RowFit, StartsAtThePrior) {
  RowFit fit;
  fit.reset<5>();
  const double x[5] = {1e6, -2e6, 3e6, 4, 5};
  EXPECT_EQ(fit.refine<5>(1234, x), 1234);
}

// Extreme values (the largest a decoder accepts, the heaviest weight) and degenerate ones (all
// regressors zero or equal) never leave the value range, whatever the fit does.
TEST(RowFit, HostileValuesStayInRange) {
  const double big = double(RowFit::kValueLimit);
  RowFit fit;
  fit.reset<3>();
  std::mt19937 rng(9);
  for (int step = 0; step < 500; ++step) {
    double x[3];
    for (double& v : x) v = (rng() & 1) ? big : (rng() & 1) ? -big : 0.0;
    if (step % 7 == 0) x[0] = x[1] = x[2];
    const int64_t residual = (rng() & 1) ? (int64_t(1) << 30) : -(int64_t(1) << 30);
    for (int64_t prior : {int64_t(0), RowFit::kValueLimit, -RowFit::kValueLimit}) {
      const int64_t p = fit.refine<3>(prior, x);
      ASSERT_LE(p, RowFit::kValueLimit);
      ASSERT_GE(p, -RowFit::kValueLimit);
    }
    fit.add<3>(x, residual, RowFit::add_term_of_scale(1));
  }
}

uint64_t bits_of(double v) {
  uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

#if defined(CODDYAC_VECTOR_ROW_FIT)
// Rows of random, equal, zero and extreme regressors and residuals, with random scales: after
// every coefficient VectorRowFit's weights and predictions are RowFit's, bit for bit.
template <int kN>
[[gnu::always_inline]] inline void expect_the_scalar_arithmetic(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int32_t> small(-3000, 3000);
  const double big = double(RowFit::kValueLimit);
  for (int row = 0; row < 40; ++row) {
    RowFit reference;
    reference.reset<kN>();
    geometry::VectorRowFit fit;
    fit.reset<kN>();
    const uint32_t columns = row < 36 ? 60 : 20000;  // a few long rows reach the trace bound
    for (uint32_t column = 0; column < columns; ++column) {
      double x[kN];
      const uint32_t kind = rng() % 8;
      for (double& v : x) v = kind == 0 ? 0.0 : kind == 1 ? ((rng() & 1) ? big : -big) : double(small(rng));
      if (kind == 2)
        for (double& v : x) v = x[0];
      const int64_t residual = kind == 1 ? int64_t(1) << 30 : small(rng);
      const double add_term = RowFit::add_term_of_scale(uint16_t(1 + rng() % 4000));
      const int64_t prior = small(rng);
      ASSERT_EQ(fit.refine<kN>(prior, x), reference.refine<kN>(prior, x));
      fit.add<kN>(x, residual, add_term);
      reference.add<kN>(x, residual, add_term);
      for (int i = 0; i < kN; ++i)
        ASSERT_EQ(bits_of(fit.weight(i)), bits_of(reference.weight(i)))
            << "kN " << kN << " row " << row << " column " << column << " weight " << i;
    }
  }
}

[[gnu::always_inline]] inline void expect_the_scalar_arithmetic_for_every_size() {
  expect_the_scalar_arithmetic<1>(11);
  expect_the_scalar_arithmetic<2>(12);
  expect_the_scalar_arithmetic<3>(13);
  expect_the_scalar_arithmetic<4>(14);
  expect_the_scalar_arithmetic<5>(15);
}

// As compiled for the baseline (pairs of SSE2 operations on x86-64)...
TEST(VectorRowFit, RunsExactlyTheScalarArithmetic) { expect_the_scalar_arithmetic_for_every_size(); }

#if defined(__x86_64__)
// ... and for AVX2, as the decoder runs it where the processor has it.
[[gnu::target("avx2")]] void expect_the_scalar_arithmetic_with_avx2() { expect_the_scalar_arithmetic_for_every_size(); }

TEST(VectorRowFit, RunsExactlyTheScalarArithmeticWithAvx2) {
  if (!__builtin_cpu_supports("avx2")) GTEST_SKIP() << "no AVX2 on this processor";
  expect_the_scalar_arithmetic_with_avx2();
}
#endif
#endif

}  // namespace
}  // namespace coddyac
