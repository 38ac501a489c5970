// column_products: blocks of rows packed by panels of 32 columns (zero-padded), then, per panel
// (one work item each, largest first), register tiles of a few rows by two vectors whose double
// sums stay in registers over a run of rows and are then added to the entries' sums. See
// column_products.h for the order of operations that makes every path give the same bits.
#include "geometry/column_products.h"

#include "geometry/parallel_for.h"

#include <algorithm>
#include <cstring>
#include <vector>

namespace coddyac::cooker::geometry_detail {

namespace {

constexpr size_t kPanel = 32;         // output columns per work item: two AVX-512 tiles wide
constexpr size_t kPackedRows = 2048;  // rows packed at a time

// Double vectors of 2, 4 and 8 lanes, and the float vectors their lanes are loaded from.
using Doubles2 = double __attribute__((vector_size(16)));
using Doubles4 = double __attribute__((vector_size(32)));
using Doubles8 = double __attribute__((vector_size(64)));
using Floats2 = float __attribute__((vector_size(8)));
using Floats4 = float __attribute__((vector_size(16)));
using Floats8 = float __attribute__((vector_size(32)));
template <class D> struct FloatsOf;  // the float vector with D's lanes
template <> struct FloatsOf<Doubles2> { using type = Floats2; };
template <> struct FloatsOf<Doubles4> { using type = Floats4; };
template <> struct FloatsOf<Doubles8> { using type = Floats8; };

// A block's rows packed by panels, [column / kPanel][row][column % kPanel], so that the loops
// below read memory in order (a padded row of 1,200 columns is 4.8 kB long: too long a stride for
// the processor's prefetchers).
struct PackedBlock {
  size_t rows = 0;
  const float* panels = nullptr;
};

// For the tile of kRows rows by two vectors at (a, c), c in the panel at b: the products
// M[i][a + r] * M[i][c + j] of the block's rows, in double (exact: a float times a float fits a
// double's mantissa), summed in double over each run of kRunRows rows in order, each run's sum
// added to sums[a + r][c + j] (row-major, `stride` doubles).
template <class D, int kRows>
[[gnu::always_inline]] inline void add_tile(const PackedBlock& block, size_t a, size_t b, size_t c, double* sums,
                                            size_t stride) {
  constexpr size_t kLanes = sizeof(D) / sizeof(double);
  using F = typename FloatsOf<D>::type;
  // No helper functions taking or returning vectors: their ABI would differ between targets.
  const float* tile = block.panels + a / kPanel * block.rows * kPanel + a % kPanel;
  const float* panel = block.panels + b / kPanel * block.rows * kPanel + (c - b);
  for (size_t first = 0; first < block.rows; first += kRunRows) {
    const size_t end = std::min(block.rows, first + kRunRows);
    D low[kRows] = {}, high[kRows] = {};
    for (size_t i = first; i < end; ++i, tile += kPanel, panel += kPanel) {
      F floats_low, floats_high;
      std::memcpy(&floats_low, panel, sizeof(F));
      std::memcpy(&floats_high, panel + kLanes, sizeof(F));
      const D row_low = __builtin_convertvector(floats_low, D), row_high = __builtin_convertvector(floats_high, D);
      for (int r = 0; r < kRows; ++r) {
        const D x = double(tile[r]) - D{};  // a broadcast (x - 0 is x, so the compiler drops the subtraction)
        low[r] = low[r] + x * row_low;
        high[r] = high[r] + x * row_high;
      }
    }
    for (int r = 0; r < kRows; ++r) {
      double* out = sums + (a + size_t(r)) * stride + c;
      D sum_low, sum_high;
      std::memcpy(&sum_low, out, sizeof(D));
      std::memcpy(&sum_high, out + kLanes, sizeof(D));
      sum_low = sum_low + low[r];
      sum_high = sum_high + high[r];
      std::memcpy(out, &sum_low, sizeof(D));
      std::memcpy(out + kLanes, &sum_high, sizeof(D));
    }
  }
}

// The panel of columns [b, b + kPanel): every tile that holds an entry (a, c) with a <= c. Its
// tiles sweep the block's rows one after another: the panel's rows (up to 256 kB) stay in L2.
template <class D, int kRows>
[[gnu::always_inline]] inline void add_panel(const PackedBlock& block, size_t b, double* sums, size_t stride) {
  constexpr size_t kTileColumns = 2 * sizeof(D) / sizeof(double);
  static_assert(kPanel % kTileColumns == 0 && kPanel % kRows == 0, "tiles divide the panel");
  for (size_t c = b; c < b + kPanel; c += kTileColumns)
    for (size_t a = 0; a < c + kTileColumns; a += size_t(kRows)) add_tile<D, kRows>(block, a, b, c, sums, stride);
}

using PanelFunction = void (*)(const PackedBlock&, size_t, double*, size_t);

void add_panel_portable(const PackedBlock& block, size_t b, double* sums, size_t stride) {
  add_panel<Doubles2, 4>(block, b, sums, stride);
}

#if defined(__x86_64__) && defined(__GNUC__)
[[gnu::target("avx2"), gnu::flatten]] void add_panel_avx2(const PackedBlock& block, size_t b, double* sums,
                                                          size_t stride) {
  add_panel<Doubles4, 4>(block, b, sums, stride);
}
[[gnu::target("avx512f"), gnu::flatten]] void add_panel_avx512(const PackedBlock& block, size_t b, double* sums,
                                                               size_t stride) {
  add_panel<Doubles8, 8>(block, b, sums, stride);
}
#endif

PanelFunction panel_function(ColumnProductsPath path) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (path == ColumnProductsPath::avx512) return add_panel_avx512;
  if (path == ColumnProductsPath::avx2) return add_panel_avx2;
#endif
  (void)path;
  return add_panel_portable;
}

ColumnProductsPath widest_path() {
#if defined(__x86_64__) && defined(__GNUC__)
  if (__builtin_cpu_supports("avx512f")) return ColumnProductsPath::avx512;
  if (__builtin_cpu_supports("avx2")) return ColumnProductsPath::avx2;
#endif
  return ColumnProductsPath::portable;
}

}  // namespace

std::atomic<ColumnProductsPath>& column_products_path() {
  static std::atomic<ColumnProductsPath> path{widest_path()};
  return path;
}

Eigen::MatrixXd column_products(const float* m, size_t rows, size_t columns, size_t row_step, size_t column_step,
                                unsigned threads) {
  Eigen::MatrixXd total = Eigen::MatrixXd::Zero(Eigen::Index(columns), Eigen::Index(columns));
  if (columns == 0 || rows == 0) return total;
  const size_t padded = (columns + kPanel - 1) / kPanel * kPanel;
  const size_t panels = padded / kPanel;
  static_assert(kPackedRows % kRunRows == 0, "runs of rows never straddle two packed blocks");
  std::vector<float> packed(std::min(rows, kPackedRows) * padded);
  std::vector<double> sums(padded * padded, 0.0);  // row-major, the upper triangle's tiles
  const PanelFunction add_panel_of = panel_function(column_products_path().load());
  for (size_t first = 0; first < rows; first += kPackedRows) {
    const size_t count = std::min(kPackedRows, rows - first);
    parallel_for(panels, threads, [&](size_t p) {
      float* out = &packed[p * count * kPanel];
      for (size_t i = 0; i < count; ++i, out += kPanel)
        for (size_t j = 0; j < kPanel; ++j) {
          const size_t column = p * kPanel + j;
          out[j] = column < columns ? m[(first + i) * row_step + column * column_step] : 0.0f;
        }
    });
    const PackedBlock block{count, packed.data()};
    // Largest panels first, so that the threads finish together.
    parallel_for(panels, threads, [&](size_t i) { add_panel_of(block, (panels - 1 - i) * kPanel, sums.data(), padded); });
  }
  for (size_t a = 0; a < columns; ++a)
    for (size_t c = a; c < columns; ++c)
      total(Eigen::Index(a), Eigen::Index(c)) = total(Eigen::Index(c), Eigen::Index(a)) = sums[a * padded + c];
  return total;
}

}  // namespace coddyac::cooker::geometry_detail
