// column_products (cooker/src/geometry/column_products.h): M^T M, the same bits on every path and
// thread count, close to the exact product.
#include "geometry/column_products.h"

#include <gtest/gtest.h>

#include <cmath>

#include <random>
#include <vector>

namespace coddyac {
namespace {

using cooker::geometry_detail::column_products;
using cooker::geometry_detail::column_products_path;
using cooker::geometry_detail::ColumnProductsPath;

// Sets the path for a scope; later tests run the processor's own.
struct PathGuard {
  ColumnProductsPath saved = column_products_path().load();
  ~PathGuard() { column_products_path() = saved; }
};

std::vector<ColumnProductsPath> paths_this_processor_runs() {
  std::vector<ColumnProductsPath> paths{ColumnProductsPath::portable};
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) paths.push_back(ColumnProductsPath::avx2);
  if (__builtin_cpu_supports("avx512f")) paths.push_back(ColumnProductsPath::avx512);
#endif
  return paths;
}

// Row-major R x C values with a common offset (as uncentred data would have) and a spread.
std::vector<float> random_rows(size_t rows, size_t columns, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> value(0.0f, 1.0f);
  std::vector<float> m(rows * columns);
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < columns; ++j) m[i * columns + j] = 0.3f + value(rng) * float(1 + j % 5);
  return m;
}

TEST(ColumnProducts, EveryPathLayoutAndThreadCountGivesTheSameBits) {
  // Three packed blocks of 2,048 rows (the last one short, ending inside a run) and a column count
  // that is not a whole number of panels: the padding and the block boundaries are in play.
  const size_t rows = 2 * 2048 + 37, columns = 45;
  const std::vector<float> m = random_rows(rows, columns, 5);
  std::vector<float> column_major(rows * columns);
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < columns; ++j) column_major[j * rows + i] = m[i * columns + j];
  PathGuard guard;
  Eigen::MatrixXd first;
  for (ColumnProductsPath path : paths_this_processor_runs())
    for (unsigned threads : {1u, 2u, 3u})
      for (bool row_major : {true, false}) {
        column_products_path() = path;
        const Eigen::MatrixXd p = row_major ? column_products(m.data(), rows, columns, columns, 1, threads)
                                            : column_products(column_major.data(), rows, columns, 1, rows, threads);
        if (first.size() == 0) first = p;
        ASSERT_EQ(p.rows(), Eigen::Index(columns));
        EXPECT_TRUE((p.array() == first.array()).all())
            << "path " << int(path) << ", " << threads << " threads, row-major " << row_major;
      }
  EXPECT_TRUE((first.array() == first.transpose().array()).all());  // symmetric exactly
}

TEST(ColumnProducts, IsCloseToTheProductInDouble) {
  const size_t rows = 2048 + 500, columns = 70;
  const std::vector<float> m = random_rows(rows, columns, 9);
  Eigen::MatrixXd exact{Eigen::Index(rows), Eigen::Index(columns)};
  for (size_t i = 0; i < rows; ++i)
    for (size_t j = 0; j < columns; ++j) exact(Eigen::Index(i), Eigen::Index(j)) = double(m[i * columns + j]);
  const Eigen::MatrixXd want = exact.transpose() * exact;
  for (ColumnProductsPath path : paths_this_processor_runs()) {
    PathGuard guard;
    column_products_path() = path;
    const Eigen::MatrixXd got = column_products(m.data(), rows, columns, columns, 1, 2);
    // Exact products summed in double, in another order than Eigen's: relative differences of a
    // few 1e-16 per entry, measured against the entry's scale sqrt(P_aa P_cc) (off-diagonal
    // entries can be near zero). Float sums had been off by a few 1e-7.
    for (Eigen::Index a = 0; a < want.rows(); ++a)
      for (Eigen::Index c = 0; c < want.cols(); ++c)
        ASSERT_NEAR(got(a, c), want(a, c), 1e-13 * std::sqrt(want(a, a) * want(c, c))) << a << ", " << c;
  }
}

TEST(ColumnProducts, SumsOfEqualTermsKeepDoublePrecision) {
  // Sums of equal positive terms are where rounding grows fastest (in step with the count): over
  // 4,096 rows the error stays within a few hundred double ulps, where float sums in runs of 128
  // rows reached ~15 float ulps (1e-6), enough to leave a PCA's small components unresolved.
  const size_t rows = 4096, columns = 40;
  const std::vector<float> m(rows * columns, 0.3f);
  const double exact = double(rows) * double(0.3f) * double(0.3f);
  const Eigen::MatrixXd got = column_products(m.data(), rows, columns, columns, 1, 2);
  const double ulp = 0x1p-53;
  for (Eigen::Index a = 0; a < got.rows(); ++a)
    for (Eigen::Index c = 0; c < got.cols(); ++c)
      ASSERT_LE(std::fabs(got(a, c) - exact), 1024.0 * ulp * exact) << a << ", " << c;
}

TEST(ColumnProducts, EmptyMatrices) {
  const float one = 1.0f;
  EXPECT_EQ(column_products(&one, 0, 3, 3, 1, 2), Eigen::MatrixXd::Zero(3, 3));  // no rows: zeros
  EXPECT_EQ(column_products(&one, 4, 0, 0, 1, 2).size(), 0);
  const Eigen::MatrixXd single = column_products(&one, 1, 1, 1, 1, 1);
  EXPECT_EQ(single(0, 0), 1.0);
}

}  // namespace
}  // namespace coddyac
