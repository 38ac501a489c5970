// PCA of the V x 3F trajectory matrix without a full SVD.
//
// The small side of the matrix decides: with 3F <= V the 3F x 3F covariance Xc^T Xc is formed,
// otherwise the V x V Gram matrix Xc Xc^T (column_products.h: the same bits on every processor).
// Its top eigenpairs come from a dense solver while the matrix is small, else from Lanczos with
// full reorthogonalisation, which needs only ~2K matrix-vector products for K components. Any
// orthonormal basis of the top subspace is as good for coding (coefficients are projections), so
// Ritz vectors that are not fully converged cost a little energy, never correctness.
#include "geometry/trajectory_pca.h"

#include "geometry/column_products.h"
#include "geometry/parallel_for.h"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <limits>
#include <mutex>

namespace coddyac::cooker::geometry_detail {

namespace {

constexpr Eigen::Index kBlockRows = 2048;
constexpr Eigen::Index kDenseEigenLimit = 400;
constexpr double kRankTolerance = 1e-12;

struct Eigenpairs {
  Eigen::VectorXd values;   // decreasing
  Eigen::MatrixXd vectors;  // columns
};

// Top `count` eigenpairs of a symmetric positive semi-definite matrix, all of them when dense.
Eigenpairs dense_eigenpairs(const Eigen::MatrixXd& m) {
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> solver(m);
  const Eigen::Index n = m.rows();
  Eigenpairs out;
  out.values = solver.eigenvalues().reverse();
  out.vectors = solver.eigenvectors().rowwise().reverse();
  (void)n;
  return out;
}

// Deterministic pseudo-random start vectors (a fixed LCG), so results never vary between runs.
Eigen::VectorXd start_vector(Eigen::Index n, uint64_t seed) {
  Eigen::VectorXd v(n);
  uint64_t state = 0x9E3779B97F4A7C15ull ^ (seed * 0xBF58476D1CE4E5B9ull);
  for (Eigen::Index i = 0; i < n; ++i) {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    v[i] = double(state >> 11) / double(1ull << 53) - 0.5;
  }
  return v.normalized();
}

// Lanczos with full reorthogonalisation: top `count` Ritz pairs from a Krylov space of ~2 count.
Eigenpairs lanczos_eigenpairs(const Eigen::MatrixXd& m, Eigen::Index count) {
  const Eigen::Index n = m.rows();
  const Eigen::Index steps = std::min<Eigen::Index>(n, 2 * count + 40);
  Eigen::MatrixXd q(n, steps);
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(steps), beta = Eigen::VectorXd::Zero(steps);
  const double scale = std::max(m.diagonal().sum(), std::numeric_limits<double>::min());
  q.col(0) = start_vector(n, 0);
  Eigen::Index used = steps;
  for (Eigen::Index j = 0; j < steps; ++j) {
    Eigen::VectorXd w = m.selfadjointView<Eigen::Lower>() * q.col(j);
    alpha[j] = q.col(j).dot(w);
    for (int pass = 0; pass < 2; ++pass) w -= q.leftCols(j + 1) * (q.leftCols(j + 1).transpose() * w);
    if (j + 1 == steps) break;
    double norm = w.norm();
    if (norm <= 1e-13 * scale) {
      // Invariant subspace: continue from a fresh direction (repeated eigenvalues need it).
      w = start_vector(n, uint64_t(j + 1));
      for (int pass = 0; pass < 2; ++pass) w -= q.leftCols(j + 1) * (q.leftCols(j + 1).transpose() * w);
      double fresh = w.norm();
      if (fresh < 1e-8) {
        used = j + 1;
        break;
      }
      beta[j] = 0.0;
      q.col(j + 1) = w / fresh;
    } else {
      beta[j] = norm;
      q.col(j + 1) = w / norm;
    }
  }
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> tridiagonal;
  Eigen::VectorXd sub = beta.head(std::max<Eigen::Index>(used - 1, 0));
  tridiagonal.computeFromTridiagonal(alpha.head(used), sub, Eigen::ComputeEigenvectors);
  const Eigen::Index keep = std::min(count, used);
  Eigenpairs out;
  out.values = tridiagonal.eigenvalues().tail(keep).reverse();
  out.vectors = q.leftCols(used) * tridiagonal.eigenvectors().rightCols(keep).rowwise().reverse();
  return out;
}

Eigenpairs top_eigenpairs(const Eigen::MatrixXd& m, Eigen::Index count) {
  if (m.rows() <= kDenseEigenLimit || count * 3 >= m.rows()) return dense_eigenpairs(m);
  return lanczos_eigenpairs(m, count);
}

// Orthonormalises the columns in place (modified Gram-Schmidt, twice); drops null columns.
Eigen::MatrixXd orthonormal_columns(Eigen::MatrixXd v) {
  Eigen::Index kept = 0;
  for (Eigen::Index j = 0; j < v.cols(); ++j) {
    Eigen::VectorXd c = v.col(j);
    double original = c.norm();
    for (int pass = 0; pass < 2; ++pass)
      for (Eigen::Index i = 0; i < kept; ++i) c -= v.col(i).dot(c) * v.col(i);
    double norm = c.norm();
    if (!(norm > 1e-6 * original) || norm == 0.0) continue;
    v.col(kept++) = c / norm;
  }
  return v.leftCols(kept);
}

}  // namespace

double TrajectoryPca::tail_energy(uint32_t k) const {
  double captured = 0.0;
  for (uint32_t i = 0; i < k && i < energy.size(); ++i) captured += energy[i];
  return std::max(0.0, centered_energy - captured);
}

void use_machine_independent_blocking() {
  // A common L1 and per-core L2 and L3 share: blocks that suit today's processors.
  constexpr std::ptrdiff_t kL1 = 32 << 10, kL2 = 512 << 10, kL3 = 4 << 20;
  // Eigen keeps the sizes in unguarded statics: two cooks starting at once must not both write.
  static std::mutex guard;
  const std::lock_guard<std::mutex> lock(guard);
  if (Eigen::l1CacheSize() != kL1 || Eigen::l2CacheSize() != kL2 || Eigen::l3CacheSize() != kL3)
    Eigen::setCpuCacheSizes(kL1, kL2, kL3);
}

TrajectoryPca compute_trajectory_pca(const SegmentFrames& frames, uint32_t max_components, unsigned threads,
                                     double tail_energy_goal, double growth) {
  use_machine_independent_blocking();
  const uint32_t V = frames.vertex_count, F = frames.frame_count;
  const Eigen::Index n = Eigen::Index(3) * F;
  TrajectoryPca pca;
  pca.vertex_count = V;
  pca.frame_count = F;

  // Trajectory matrix (V x 3F), centred, with the bounding box, the mean and the energy, a frame
  // (three columns) per work item: every sum runs in vertex order, whatever the thread count.
  Eigen::MatrixXf x(V, n);
  pca.mean.assign(size_t(n), 0.0);
  std::vector<double> column_energy(size_t(n), 0.0);
  std::vector<float> frame_bounds(size_t(F) * 6);  // per frame: lo[3], hi[3]
  const float* p = frames.positions.data();
  parallel_for(F, threads, [&](size_t f) {
    const float* frame = p + f * V * 3;
    float* columns[3] = {x.data() + 3 * f * V, x.data() + (3 * f + 1) * V, x.data() + (3 * f + 2) * V};
    float lo[3] = {std::numeric_limits<float>::max(), std::numeric_limits<float>::max(),
                   std::numeric_limits<float>::max()};
    float hi[3] = {-lo[0], -lo[1], -lo[2]};
    double sum[3] = {0.0, 0.0, 0.0};
    for (uint32_t i = 0; i < V; ++i)
      for (int a = 0; a < 3; ++a) {
        const float value = frame[3 * size_t(i) + size_t(a)];
        columns[a][i] = value;
        lo[a] = std::min(lo[a], value);
        hi[a] = std::max(hi[a], value);
        sum[a] += double(value);
      }
    for (int a = 0; a < 3; ++a) {
      const size_t j = 3 * f + size_t(a);
      pca.mean[j] = sum[a] / double(V);
      const float mean = float(pca.mean[j]);
      double energy = 0.0;
      for (uint32_t i = 0; i < V; ++i) {
        columns[a][i] -= mean;
        energy += double(columns[a][i]) * double(columns[a][i]);
      }
      column_energy[j] = energy;
      frame_bounds[6 * f + size_t(a)] = lo[a];
      frame_bounds[6 * f + 3 + size_t(a)] = hi[a];
    }
  });
  double diagonal = 0.0;
  for (int a = 0; a < 3; ++a) {
    float lo = std::numeric_limits<float>::max(), hi = -lo;
    for (uint32_t f = 0; f < F; ++f) {
      lo = std::min(lo, frame_bounds[6 * size_t(f) + size_t(a)]);
      hi = std::max(hi, frame_bounds[6 * size_t(f) + 3 + size_t(a)]);
    }
    diagonal += double(hi - lo) * double(hi - lo);
  }
  diagonal = std::sqrt(diagonal);
  pca.diagonal = diagonal > 0.0 && std::isfinite(diagonal) ? diagonal : 1.0;
  pca.centered_energy = 0.0;
  for (double e : column_energy) pca.centered_energy += e;

  const Eigen::Index rank_bound = std::min<Eigen::Index>(n, V > 0 ? V - 1 : 0);
  Eigen::Index wanted = std::min<Eigen::Index>(max_components, rank_bound);
  if (wanted <= 0 || !(pca.centered_energy > 0.0)) {
    pca.directions.resize(n, 0);
    pca.projections.resize(V, 0);
    return pca;
  }

  const bool use_covariance = n <= Eigen::Index(V);
  // x is column-major: x^T x reads it as V rows of n, x x^T as n rows of V.
  const Eigen::MatrixXd m = use_covariance ? column_products(x.data(), V, size_t(n), 1, V, threads)
                                           : column_products(x.data(), size_t(n), V, V, 1, threads);

  // How many components: all requested, or (rate control) enough to reach the tail goal.
  Eigenpairs pairs;
  if (tail_energy_goal > 0.0) {
    const double total = m.diagonal().sum();
    Eigen::Index trial = std::min<Eigen::Index>(wanted, 48);
    for (;;) {
      pairs = top_eigenpairs(m, trial);
      double captured = 0.0;
      Eigen::Index needed = -1;
      for (Eigen::Index k = 0; k < pairs.values.size(); ++k) {
        if (total - captured <= tail_energy_goal) {
          needed = k;
          break;
        }
        captured += std::max(0.0, pairs.values[k]);
      }
      if (needed < 0 && total - captured <= tail_energy_goal) needed = pairs.values.size();
      if (needed >= 0) {
        wanted = std::min<Eigen::Index>(wanted, Eigen::Index(std::ceil(double(needed) * growth)) + 2);
        break;
      }
      if (trial >= wanted || pairs.values.size() >= m.rows()) break;
      trial = std::min<Eigen::Index>(wanted, trial * 2);
    }
    if (pairs.values.size() < wanted) pairs = top_eigenpairs(m, wanted);
  } else {
    pairs = top_eigenpairs(m, wanted);
  }

  Eigen::Index keep = 0;
  const double largest = pairs.values.size() > 0 ? pairs.values[0] : 0.0;
  while (keep < std::min<Eigen::Index>(wanted, pairs.values.size()) && pairs.values[keep] > kRankTolerance * largest &&
         pairs.values[keep] > 0.0)
    ++keep;

  Eigen::MatrixXd directions;
  if (use_covariance) {
    directions = pairs.vectors.leftCols(keep);
  } else {
    // Gram eigenvectors w give trajectory directions Xc^T w (normalised below).
    directions = (x.transpose() * pairs.vectors.leftCols(keep).cast<float>()).cast<double>();
  }
  pca.directions = orthonormal_columns(std::move(directions));
  const Eigen::Index K = pca.directions.cols();

  // Projections in double (in float, their rounding was a floor under tight targets), in row
  // blocks (each block's GEMM is the same whatever the thread count).
  pca.projections.resize(V, K);
  const Eigen::Index blocks = (Eigen::Index(V) + kBlockRows - 1) / kBlockRows;
  parallel_for(size_t(blocks), threads, [&](size_t b) {
    const Eigen::Index begin = Eigen::Index(b) * kBlockRows;
    const Eigen::Index size = std::min(kBlockRows, Eigen::Index(V) - begin);
    pca.projections.middleRows(begin, size) = x.middleRows(begin, size).cast<double>() * pca.directions;
  });
  pca.energy.resize(size_t(K));
  for (Eigen::Index k = 0; k < K; ++k) pca.energy[size_t(k)] = pca.projections.col(k).squaredNorm();
  // Keep the components in decreasing order of their measured energy.
  std::vector<Eigen::Index> order(static_cast<size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) order[size_t(k)] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](Eigen::Index a, Eigen::Index b) { return pca.energy[size_t(a)] > pca.energy[size_t(b)]; });
  Eigen::MatrixXd sorted_directions(n, K), sorted_projections(V, K);
  std::vector<double> sorted_energy(static_cast<size_t>(K));
  for (Eigen::Index k = 0; k < K; ++k) {
    sorted_directions.col(k) = pca.directions.col(order[size_t(k)]);
    sorted_projections.col(k) = pca.projections.col(order[size_t(k)]);
    sorted_energy[size_t(k)] = pca.energy[size_t(order[size_t(k)])];
  }
  pca.directions = std::move(sorted_directions);
  pca.projections = std::move(sorted_projections);
  pca.energy = std::move(sorted_energy);
  pca.period = detect_period(pca.directions, pca.energy);
  return pca;
}

uint32_t detect_period(const Eigen::MatrixXd& directions, const std::vector<double>& energy) {
  // A period must predict at most kMaxRatio of what the previous frame leaves (smooth motion is
  // always close to itself a few frames back, relative to its values). Ratios below
  // kExactRepeat are a repetition up to the PCA's rounding: the first wins (with several cycles
  // its multiples repeat as well).
  constexpr double kMaxRatio = 0.25, kExactRepeat = 1e-9;
  const Eigen::Index n = directions.rows(), K = std::min<Eigen::Index>(directions.cols(), Eigen::Index(energy.size()));
  const uint32_t F = uint32_t(n / 3);
  if (F < 3) return 0;
  // What the previous frame leaves, from value i on: suffix sums over i of the energy-weighted
  // squared differences one frame apart (the same for every P).
  std::vector<double> one_frame_from(size_t(n) + 1, 0.0);
  for (Eigen::Index i = n - 1; i >= 3; --i) {
    double sum = 0.0;
    for (Eigen::Index k = 0; k < K; ++k) {
      const double f = directions(i, k) - directions(i - 3, k);
      sum += energy[size_t(k)] * (f * f);
    }
    one_frame_from[size_t(i)] = one_frame_from[size_t(i) + 1] + sum;
  }
  uint32_t best = 0;
  double best_ratio = kMaxRatio;
  for (uint32_t P = 2; P < F && best_ratio > kExactRepeat; ++P) {
    const Eigen::Index back = 3 * Eigen::Index(P);
    double one_period = 0.0;
    for (Eigen::Index k = 0; k < K; ++k) {
      const double* d = directions.col(k).data();
      double pk = 0.0;
      for (Eigen::Index i = back; i < n; ++i) {
        const double e = d[i] - d[i - back];
        pk += e * e;
      }
      one_period += energy[size_t(k)] * pk;
    }
    const double one_frame = one_frame_from[size_t(back)];
    if (one_frame > 0.0 && one_period < best_ratio * one_frame) {
      best = P;
      best_ratio = one_period / one_frame;
    }
  }
  return best;
}

}  // namespace coddyac::cooker::geometry_detail
