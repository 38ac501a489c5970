// column_products: M^T M of a float matrix, the PCA's covariance (or Gram) matrix, computed the
// same bit for bit on every processor.
//
// Every entry is a sum in double of the exact products (a float times a float fits a double's
// mantissa) over each run of kRunRows consecutive rows, row by row (no fused multiply-add), and
// the runs' sums are added in row order. Only the order of those operations defines the result,
// so the AVX-512, AVX2 and portable loops, which run the same operations per entry in vectors of
// different widths, agree exactly, whatever the thread count. Sums in float (the first versions)
// left a floor the PCA could not resolve below: eigenvalues under about 1e-7 of the largest were
// noise, so the built-in sample could not be cooked below KG 0.0107 %, Fox's walk below 0.007 %
// (now 0.0002 % and 0.001 %). Eigen's products gave a result that depended on the processor (see
// docs/design.md, "The same file on every machine") and ran baseline SSE2 code: the covariance of
// 36,000 x 1,200 trajectories took 2.9 s on two cores.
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
