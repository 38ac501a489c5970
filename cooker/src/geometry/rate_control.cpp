// encode_geometry_for_error: the smallest output whose KG error is at most the target.
//
// The PCA is computed once, for the largest K worth considering (enough components to bring the
// truncation error under the budget, and half as many again). For a candidate (K, Q/D ratio), the
// largest coefficient step D whose estimated error with rounding to nearest fits the budget is
// found first (rounded_step): the estimate (segment_quantizer.h) costs O(V K + K F), no
// reconstruction. The rate-distortion
// quantizer then needs a smaller D than rounding to nearest, by a share that varies little between
// candidates: measured on the middle candidate, it starts the others' searches, most of which then
// need one quantization. Only each candidate's final steps are entropy coded, to compare sizes.
// K is searched coarse to fine (the size is close to unimodal in K), the ratio around the
// high-rate optimum V Q^2 = F D^2. The winner is decoded and its exact error measured; when the
// estimate was optimistic the steps shrink until it fits.
// Candidates run in parallel; each is computed independently and ties break on K, so the output
// is byte-identical whatever the thread count.
#include <coddyac/cooker/geometry_encoder.h>

#include "geometry/encoder_common.h"
#include "geometry/geometry_decoder.h"
#include "geometry/parallel_for.h"
#include "geometry/segment_quantizer.h"
#include "geometry/trajectory_pca.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>

namespace coddyac::cooker {

using namespace geometry_detail;

namespace {

// Aim a little under the budget: the estimate leaves out cross terms of the quantization noise.
constexpr double kBudgetShare = 0.97;
constexpr double kMinStep = 1e-7, kMaxStep = 0.25;
constexpr int kBisectionSteps = 14;
constexpr int kRoundedSecantSteps = 8;
constexpr double kRoundedTolerance = 2e-3;  // in log(error - truncation): D to about 0.1 %
constexpr int kRdoIterations = 5;
constexpr double kRdoCloseEnough = 0.985;
constexpr double kRdoBracket = 1.002;  // stop once the largest fitting and smallest failing D are this close
// Where the rate-distortion search starts, below the calibrated D: a first quantization that
// fits ends the search when its error is close enough; one that does not costs another.
constexpr double kRdoStartMargin = 0.997;
// Before any calibration: the share measured on the shared sequences and generated sheets lies
// between 0.86 (horse) and 0.93 (cow).
constexpr double kUncalibratedRdoStart = 0.89;
// The search ranks its candidates with the basis refitted once (segment_quantizer.h); the winner
// is encoded with kBasisRefits, whose second refit lowers the error further and the exact check's
// growth of the steps turns into bytes. With both refits in the search as well, measured at KG
// 0.2 %: horse 60,549 bytes instead of 60,375, cow 119,335 instead of 119,462, chicken 88,518
// instead of 88,708, for twice the cook time (the second refit quantizes the coefficients again).
constexpr int kSearchBasisRefits = 1;
constexpr double kMaxGrowth = 1.05;  // the final step growth towards the exact target, per round
constexpr int kGrowthRounds = 3;  // stop the secant steps once the error is this close

struct Candidate {
  uint32_t basis_count = 0;
  double ratio = 1.0;  // Q / (D sqrt(F / V))
  double coefficient_step = 0.0;
  double basis_step = 0.0;
  size_t bytes = ~size_t(0);
  std::vector<size_t> stream_bytes;  // of each coder stream (stream_sizes)
  bool feasible = false;
  double rounded_step = 0.0;  // the rounded-to-nearest D (Search::calibrate)
};

class Search {
 public:
  // fit_streams: bit s, coder stream s with the row fit (geometry_format.h).
  Search(const TrajectoryPca& pca, const geometry::VertexPredictionPlan& plan, double budget, uint8_t fit_streams)
      : pca_(pca), plan_(plan), budget_(budget), fit_streams_(fit_streams),
        balance_(std::sqrt(double(pca.frame_count) / double(std::max(1u, pca.vertex_count)))) {}

  // Starts every later evaluate() at the share of the rounded-to-nearest D that this candidate's
  // search ended at (coefficient_step / rounded_step), which varies little between candidates.
  // It also keeps the candidate's rounded-to-nearest D as the guess that starts rounded_step.
  void calibrate(const Candidate& c) {
    if (!c.feasible) return;
    rdo_start_ = c.coefficient_step / c.rounded_step * kRdoStartMargin;
    const double room = budget_ * kBudgetShare - pca_.tail_energy(c.basis_count);
    if (room > 0.0 && c.basis_count > 0) {
      rounded_guess_ = c.rounded_step;
      guess_room_per_basis_ = room / double(c.basis_count);
    }
  }

  double basis_step_for(double coefficient_step, double ratio) const {
    return std::clamp(coefficient_step * ratio * balance_, kMinStep, kMaxStep);
  }

  // Error estimate with the coefficients rounded to nearest (cheap: no coding order, no refit of
  // the coefficients, only of the error terms).
  std::optional<double> rounded_error(uint32_t K, double coefficient_step, double basis_step) const {
    auto basis = round_basis(pca_, K, basis_step);
    if (!basis) return std::nullopt;
    auto coefficient_error = rounded_coefficient_error(pca_, basis->basis_count, coefficient_step);
    if (!coefficient_error) return std::nullopt;
    const ErrorTerms terms = refit_to_quantized_basis(pca_, *basis, nullptr);
    double error = pca_.tail_energy(basis->basis_count) + terms.mean + *coefficient_error;
    for (double t : terms.basis) error += t;
    return error;
  }

  // The largest D whose rounded_error fits the goal, nullopt where none does. With a guess
  // (calibrate), secant steps on log(error - truncation) against log D (the slope is about 2:
  // rounding errors grow as D^2) inside a bracket, until the error is within kRoundedTolerance
  // under the goal: 2-4 estimates. Without one, or when the steps do not bracket it, a log
  // bisection over the whole step range (16 estimates).
  std::optional<double> rounded_step(uint32_t K, double ratio, double goal) const {
    auto error_at = [&](double log_step) {
      const double d = std::exp(log_step);
      return rounded_error(K, d, basis_step_for(d, ratio));
    };
    const double tail = pca_.tail_energy(K), min_log = std::log(kMinStep), max_log = std::log(kMaxStep);
    if (rounded_guess_ > 0.0 && goal > tail) {
      // The coefficients' rounding error is about K D^2 times a constant: scale the guess to K.
      const double scale = std::sqrt((goal - tail) / double(K) / guess_room_per_basis_);
      double x = std::clamp(std::log(rounded_guess_ * scale), min_log, max_log);
      constexpr double kNone = std::numeric_limits<double>::infinity();
      double fit_log = -kNone, over_log = kNone;  // the bracket: fits at fit_log, not at over_log
      double previous_x = 0.0, previous_f = 0.0, slope = 2.0;
      bool have_previous = false;
      for (int step = 0; step < kRoundedSecantSteps; ++step) {
        const std::optional<double> e = error_at(x);
        if (!e) break;  // values beyond the coder's range: the bisection below finds where they end
        const bool fit = *e <= goal;
        if (fit)
          fit_log = std::max(fit_log, x);
        else
          over_log = std::min(over_log, x);
        double next;
        if (*e > tail) {
          const double f = std::log(*e - tail) - std::log(goal - tail);
          if (fit && (f > -kRoundedTolerance || x >= max_log)) return std::exp(x);
          if (have_previous && x != previous_x) slope = std::clamp((f - previous_f) / (x - previous_x), 0.5, 4.0);
          previous_x = x;
          previous_f = f;
          have_previous = true;
          next = x - (f + 0.5 * kRoundedTolerance) / slope;  // aim inside the tolerance
        } else {
          next = x + 1.0;  // no error above the truncation: a much larger D
        }
        if (next <= fit_log || next >= over_log) next = 0.5 * (std::max(fit_log, min_log) + std::min(over_log, max_log));
        if (over_log - fit_log < 0.5 * kRoundedTolerance) break;
        x = std::clamp(next, min_log, max_log);
      }
      if (fit_log > -kNone) return std::exp(fit_log);
    }
    double lo = min_log, hi = max_log;
    auto fits = [&](double log_step) {
      const std::optional<double> e = error_at(log_step);
      return e && *e <= goal;
    };
    // With `holds` true at `yes` and false at `no`, moves both towards where it changes.
    auto bisect = [](double& yes, double& no, auto&& holds) {
      for (int i = 0; i < kBisectionSteps; ++i) {
        const double mid = 0.5 * (yes + no);
        (holds(mid) ? yes : no) = mid;
      }
    };
    if (!error_at(lo)) {
      // A mesh far from the origin for its size: at the finest steps its mean (or coefficients)
      // leave the coder's range. They stay in it from some step on: search from there.
      if (!error_at(hi)) return std::nullopt;
      double out_of_range = lo;
      bisect(hi, out_of_range, [&](double x) { return error_at(x).has_value(); });
      lo = hi;
      hi = max_log;
    }
    if (!fits(lo)) return std::nullopt;
    if (fits(hi)) return std::exp(hi);
    bisect(lo, hi, fits);
    return std::exp(lo);
  }

  // The real quantization (refitted, rate-distortion optimised coefficients) and its error
  // estimate.
  std::optional<QuantizedSegment> quantized(uint32_t K, double coefficient_step, double basis_step,
                                            int basis_refits) const {
    auto q = quantize_segment(pca_, K, coefficient_step, basis_step, plan_, fit_streams_, basis_refits);
    if (!q) return std::nullopt;
    return std::move(*q);
  }

  Candidate evaluate(uint32_t K, double ratio) const {
    Candidate c;
    c.basis_count = K;
    c.ratio = ratio;
    const double goal = budget_ * kBudgetShare;
    if (pca_.tail_energy(K) >= goal) return c;
    const std::optional<double> rounded = rounded_step(K, ratio, goal);
    if (!rounded) return c;
    // The rate-distortion quantizer trades error for bits: from the rounded step scaled by the
    // calibration, find the largest D whose error fits, by secant steps on "error above the
    // truncation grows as D^2" until the search is bracketed, then by interpolation in the bracket.
    const double tail = pca_.tail_energy(K);
    const double rounded_d = *rounded;
    const double aim = goal * 0.5 * (1.0 + kRdoCloseEnough);  // the middle of the accepted errors
    double d = std::max(kMinStep, rounded_d * rdo_start_);
    std::optional<QuantizedSegment> best;
    double best_d = 0.0;
    double over_d = 0.0, over_error = 0.0;  // the smallest D tried whose error was over the goal
    for (int iteration = 0; iteration < kRdoIterations; ++iteration) {
      auto q = quantized(K, d, basis_step_for(d, ratio), kSearchBasisRefits);
      if (!q) break;
      if (q->error <= goal) {
        if (d > best_d) {
          best_d = d;
          best = std::move(q);
          if (best->error >= goal * kRdoCloseEnough) break;
        }
      } else if (over_d == 0.0 || d < over_d) {
        over_d = d;
        over_error = q->error;
      }
      double next;
      if (best && over_d > 0.0) {
        if (over_d <= best_d * kRdoBracket) break;
        const double low = std::log(std::max(best->error - tail, 1e-300)),
                     high = std::log(std::max(over_error - tail, 1e-300)), wanted = std::log(aim - tail);
        const double t = high > low ? std::clamp((wanted - low) / (high - low), 0.1, 0.9) : 0.5;
        next = std::exp(std::log(best_d) + t * (std::log(over_d) - std::log(best_d)));
      } else {
        const double excess = (best ? best->error : q->error) - tail;
        const double factor = std::clamp(excess > 0.0 ? std::sqrt((aim - tail) / excess) : 1.5, 0.6, 1.5);
        if (best && factor <= 1.0) break;
        next = d * (best ? factor : std::min(factor, 0.995));
      }
      d = std::max(kMinStep, next);
      if (best && d <= best_d) break;
    }
    if (!best) return c;
    c.coefficient_step = best_d;
    c.rounded_step = rounded_d;
    c.basis_step = basis_step_for(best_d, ratio);
    const std::vector<uint8_t> bytes = write_segment(pca_, best->basis, best->coefficients, plan_);
    c.bytes = bytes.size();
    c.stream_bytes = stream_sizes(bytes);
    c.feasible = true;
    return c;
  }

  Result<std::vector<uint8_t>> encode(uint32_t K, double coefficient_step, double basis_step) const {
    auto q = quantized(K, coefficient_step, basis_step, kBasisRefits);
    if (!q) return make_error(ErrorCode::invalid_argument, "geometry: steps too small for the coder's value range");
    return write_segment(pca_, q->basis, q->coefficients, plan_);
  }

 private:
  const TrajectoryPca& pca_;
  const geometry::VertexPredictionPlan& plan_;
  double budget_;
  uint8_t fit_streams_;
  double balance_;
  double rdo_start_ = kUncalibratedRdoStart;
  double rounded_guess_ = 0.0;          // a calibration candidate's rounded-to-nearest D, 0: none
  double guess_room_per_basis_ = 1.0;   // its (goal - truncation) / K
};

bool better(const Candidate& a, const Candidate& b) {
  if (a.feasible != b.feasible) return a.feasible;
  if (a.bytes != b.bytes) return a.bytes < b.bytes;
  if (a.basis_count != b.basis_count) return a.basis_count < b.basis_count;
  return a.ratio < b.ratio;
}

}  // namespace

Result<GeometryEncodeResult> encode_geometry_for_error(const SegmentFrames& frames,
                                                       const DecodedConnectivity& connectivity,
                                                       double target_kg_error_percent,
                                                       const GeometryEncodeOptions& options) {
  CODDYAC_TRY(validate_frames(frames, connectivity));
  if (!(target_kg_error_percent > 0.0) || !std::isfinite(target_kg_error_percent))
    return make_error(ErrorCode::invalid_argument, "geometry: target KG error must be positive and finite");
  auto plan = geometry::build_vertex_prediction(connectivity);
  if (!plan) return plan.error();
  const unsigned threads = std::max(1u, options.threads);
  const double denominator = kg_denominator(frames, threads);
  // The search's error estimates count every vertex once; with weights, the budget is scaled to
  // that count (as if errors spread evenly over the vertices). The exact check below measures the
  // weighted error and moves the steps to the target from there.
  double budget = std::pow(target_kg_error_percent / 100.0, 2.0) * denominator;
  if (!frames.weights.empty()) budget *= double(frames.vertex_count) / total_weight(frames);

  const uint32_t max_bases = GeometryLimits{}.max_bases;
  const TrajectoryPca pca =
      compute_trajectory_pca(frames, max_bases, threads, budget * kBudgetShare * 0.5, 1.5);
  Search with_fit(pca, *plan, budget, options.row_fit == RowFit::never ? 0 : geometry::kFitInEveryStream),
      without_fit(pca, *plan, budget, 0);
  std::optional<Search> some_fit;  // the fit in some streams only
  Search* search = &with_fit;

  const uint32_t available = pca.component_count();
  uint32_t first = 0;
  while (first < available && pca.tail_energy(first) >= budget * kBudgetShare) ++first;

  std::map<std::pair<uint32_t, double>, Candidate> evaluated;
  auto run = [&](const std::vector<std::pair<uint32_t, double>>& wanted) {
    std::vector<std::pair<uint32_t, double>> todo;
    for (const auto& w : wanted)
      if (w.first <= available && !evaluated.count(w) && std::find(todo.begin(), todo.end(), w) == todo.end()) todo.push_back(w);
    std::vector<Candidate> results(todo.size());
    parallel_for(todo.size(), threads, [&](size_t i) { results[i] = search->evaluate(todo[i].first, todo[i].second); });
    for (size_t i = 0; i < todo.size(); ++i) evaluated[todo[i]] = results[i];
  };
  auto best_of = [&](double ratio, bool any_ratio) {
    Candidate best;
    for (const auto& [key, c] : evaluated)
      if ((any_ratio || key.second == ratio) && better(c, best)) best = c;
    return best;
  };

  Candidate best;
  if (first <= available && available > 0 && pca.centered_energy > 0.0) {
    // Coarse K scan (geometric from the first feasible K up to all components), at the
    // high-rate optimal ratio.
    std::vector<uint32_t> ks;
    const uint32_t lo = std::max(first, 1u), hi = available;
    const int points = 8;
    for (int i = 0; i < points; ++i) {
      double t = points == 1 ? 0.0 : double(i) / double(points - 1);
      uint32_t k = uint32_t(std::lround(double(lo) * std::pow(double(hi) / double(lo), t)));
      ks.push_back(std::clamp(k, lo, hi));
    }
    // The row fit pays where the mesh is irregular; on near-ideal parallelograms with noisy
    // coefficients it can cost, more often in the high coefficients' streams than in the low
    // ones'. Decided stream by stream (streams_where_the_fit_pays) on the middle of the scan,
    // coded both ways (in parallel). The middle candidate also calibrates the other searches.
    const uint32_t middle = ks[points / 2];
    if (options.row_fit == RowFit::where_it_pays) {
      Candidate both[2];
      parallel_for(2, threads, [&](size_t i) { both[i] = (i ? without_fit : with_fit).evaluate(middle, 1.0); });
      with_fit.calibrate(both[0]);
      without_fit.calibrate(both[1]);
      uint8_t fit_streams = geometry::kFitInEveryStream;
      if (both[0].feasible && both[1].feasible)
        fit_streams = streams_where_the_fit_pays(both[0].stream_bytes, both[1].stream_bytes);
      else if (both[1].feasible)
        fit_streams = 0;
      if (fit_streams == 0) {
        search = &without_fit;
        evaluated[{middle, 1.0}] = both[1];
      } else if (!both[0].feasible ||
                 geometry::fit_in_every_stream(fit_streams, uint32_t(both[0].stream_bytes.size()))) {
        evaluated[{middle, 1.0}] = both[0];
      } else {
        // Mixed: the middle candidate is evaluated again with the fit in some streams only.
        Search& mixed = some_fit.emplace(pca, *plan, budget, fit_streams);
        mixed.calibrate(both[0]);
        search = &mixed;
      }
    } else {
      run({{middle, 1.0}});
      with_fit.calibrate(evaluated[{middle, 1.0}]);
    }
    std::vector<std::pair<uint32_t, double>> wanted;
    for (uint32_t k : ks) wanted.push_back({k, 1.0});
    run(wanted);
    // Refine K around the best: halve the spacing until neighbours are adjacent.
    for (int round = 0; round < 6; ++round) {
      Candidate b = best_of(1.0, false);
      if (!b.feasible) break;
      uint32_t below = lo, above = hi;
      for (const auto& [key, c] : evaluated) {
        if (key.second != 1.0) continue;
        if (key.first < b.basis_count) below = std::max(below, key.first);
        if (key.first > b.basis_count) above = std::min(above, key.first);
      }
      std::vector<std::pair<uint32_t, double>> next;
      if (b.basis_count - below > 1) next.push_back({(b.basis_count + below) / 2, 1.0});
      if (above - b.basis_count > 1) next.push_back({(b.basis_count + above + 1) / 2, 1.0});
      if (next.empty()) break;
      run(next);
    }
    // Ratio of basis to coefficient step around the high-rate optimum, at the best K.
    Candidate b = best_of(1.0, false);
    if (b.feasible) {
      run({{b.basis_count, 0.5}, {b.basis_count, 0.7}, {b.basis_count, 1.4}, {b.basis_count, 2.0}});
      Candidate r = best_of(0.0, true);
      if (r.ratio != 1.0 && r.basis_count > 1)  // the ratio moved: check K's neighbours with it
        run({{r.basis_count - 1, r.ratio}, {r.basis_count + 1, r.ratio}});
    }
    best = best_of(0.0, true);
  }

  if (!best.feasible) {
    // No component (static or single-point data) or nothing fits: the mean alone, fine steps.
    best.basis_count = std::min(available, first);
    best.coefficient_step = kMinStep;
    best.basis_step = kMinStep;
  }

  // Exact check by decoding; shrink the steps while the estimate was too optimistic.
  std::optional<Result<GeometryEncodeResult>> closest;  // the last exact check, when the steps then shrank
  for (int attempt = 0;; ++attempt) {
    auto bytes = search->encode(best.basis_count, best.coefficient_step, best.basis_step);
    if (!bytes) {
      // Steps so fine that values leave the coder's range (a mesh far from the origin for its
      // size): the closest file already made, else coarser steps.
      if (closest) return std::move(*closest);
      if (attempt >= 60 || best.coefficient_step >= kMaxStep) return bytes.error();
      best.coefficient_step = std::min(kMaxStep, best.coefficient_step * 2.0);
      best.basis_step = std::min(kMaxStep, best.basis_step * 2.0);
      continue;
    }
    GeometryParams params{best.basis_count, best.coefficient_step, best.basis_step};
    auto result = finish_encoding(frames, *plan, std::move(*bytes), params, pca.period, denominator, threads);
    if (!result) return result;
    if (result->kg_error_percent <= target_kg_error_percent) {
      // The search aimed under the budget (kBudgetShare): once the exact error is known, grow
      // both steps towards the target (the error grows at most in proportion to the steps, less
      // where truncation is part of it), a few times, while that still fits and is smaller.
      for (int round = 0; round < kGrowthRounds; ++round) {
        const double grow = std::min(kMaxGrowth, 0.999 * target_kg_error_percent / result->kg_error_percent);
        if (!(grow > 1.001) || best.coefficient_step >= kMaxStep) break;
        const double coefficient_step = std::min(kMaxStep, best.coefficient_step * grow);
        const double basis_step = std::min(kMaxStep, best.basis_step * grow);
        auto grown_bytes = search->encode(best.basis_count, coefficient_step, basis_step);
        if (!grown_bytes || grown_bytes->size() >= result->bytes.size()) break;
        GeometryParams grown_params{best.basis_count, coefficient_step, basis_step};
        auto grown =
            finish_encoding(frames, *plan, std::move(*grown_bytes), grown_params, pca.period, denominator, threads);
        if (!grown || grown->kg_error_percent > target_kg_error_percent) break;
        result = std::move(grown);
        best.coefficient_step = coefficient_step;
        best.basis_step = basis_step;
      }
      return result;
    }
    if (attempt >= 30 || best.coefficient_step <= kMinStep) return result;
    closest = std::move(result);
    double shrink = std::clamp(target_kg_error_percent / (*closest)->kg_error_percent, 0.5, 0.97);
    best.coefficient_step = std::max(kMinStep, best.coefficient_step * shrink);
    best.basis_step = std::max(kMinStep, best.basis_step * shrink);
  }
}

}  // namespace coddyac::cooker
