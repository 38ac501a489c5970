// column_products: M^T M of a float matrix, the PCA's covariance (or Gram) matrix, computed the
// same bit for bit on every processor.
//
// Every entry is a plain sum in float over each run of kRunRows consecutive rows, row by row (a
// product, then a sum, each rounded: no fused multiply-add), and the runs' sums are added in
// double in row order. Only the order of those operations defines the result, so the AVX-512,
// AVX2 and portable loops, which run the same operations per entry in vectors of different
// widths, agree exactly, whatever the thread count. Runs short enough keep the float rounding
// (about sqrt(kRunRows) ulps) below what a PCA needs at tight targets: with runs of 2,048 rows,
// chicken's 124 components left 2.3 times the error budget of KG 0.02 % unexplained. Eigen's
// products gave a result that depended on the processor (see docs/design.md, "The same file on
// every machine") and ran baseline SSE2 code: the covariance of 36,000 x 1,200 trajectories took
// 2.9 s on two cores.
#pragma once

#include <Eigen/Core>

#include <atomic>
#include <cstddef>
#include <cstdint>

namespace coddyac::cooker::geometry_detail {

constexpr size_t kRunRows = 128;

// The C x C symmetric matrix M^T M of the R x C matrix M whose entry (i, j) is
// m[i * row_step + j * column_step] (row-major: row_step = C, column_step = 1; column-major: 1 and
// R). Both triangles are filled. Uses up to `threads` threads.
Eigen::MatrixXd column_products(const float* m, size_t rows, size_t columns, size_t row_step, size_t column_step,
                                unsigned threads);

// Which loops column_products runs: the widest the processor has, unless a test chooses
// (every path gives the same bits).
enum class ColumnProductsPath : uint8_t { portable, avx2, avx512 };
std::atomic<ColumnProductsPath>& column_products_path();

}  // namespace coddyac::cooker::geometry_detail
