#include "geometry/vertex_prediction.h"

#include "connectivity/edgebreaker_core.h"

#include <algorithm>
#include <bit>
#include <string>

namespace coddyac::geometry {

namespace {

using connectivity::next_corner;
using connectivity::prev_corner;

constexpr uint32_t kNone = ~0u;

// Compressed lists: for each of `count` keys, the values given by `each(add)`.
struct Lists {
  std::vector<uint32_t> offsets, values;
  template <class Fill>
  void build(size_t count, Fill fill) {
    offsets.assign(count + 1, 0);
    fill([&](uint32_t key, uint32_t) { ++offsets[key + 1]; });
    for (size_t i = 0; i < count; ++i) offsets[i + 1] += offsets[i];
    values.resize(offsets[count]);
    std::vector<uint32_t> at(offsets.begin(), offsets.end() - 1);
    fill([&](uint32_t key, uint32_t value) { values[at[key]++] = value; });
  }
  const uint32_t* begin(uint32_t key) const { return values.data() + offsets[key]; }
  const uint32_t* end(uint32_t key) const { return values.data() + offsets[key + 1]; }
};

// The greedy order's queue: the rows waiting to be coded, popped by highest score (known
// triangles), ties to the lowest traversal position. Scores only grow, by one at a time. Each
// score below kBucketScores has a bucket: a two-level bitset over traversal positions, whose
// lowest set bit is the tie-break's winner; the rare rows with higher scores (a vertex in at least
// kBucketScores known triangles) wait in a binary heap above every bucket. Push, raise and pop cost
// a few word operations where the binary heap of (score, position) pairs it replaces cost log n
// unpredictable steps per pop (building horse's plan: about 40 % of the time).
class GreedyQueue {
 public:
  static constexpr uint32_t kBucketScores = 64;

  explicit GreedyQueue(uint32_t positions) : positions_(positions) {}

  // Queues the row at `position` (not queued) with score `score`.
  void push(uint32_t position, uint32_t score) {
    if (score >= kBucketScores) {
      push_high(position, score);
      return;
    }
    while (buckets_.size() <= score) buckets_.emplace_back(positions_);
    buckets_[score].insert(position);
    if (score + 1 > bucket_top_) bucket_top_ = score + 1;
  }
  // The queued row at `position` goes from score - 1 to `score`.
  void raise(uint32_t position, uint32_t score) {
    if (score <= kBucketScores) buckets_[score - 1].erase(position);
    push(position, score);
  }
  // Removes the position with the highest score, the lowest of those, into `position`; false
  // when empty. `score_of(position)` is that row's current score: a row raised past the buckets
  // leaves its lower entries in the heap, skipped here (scores only grow, so only its latest
  // entry, the one popped, carries its current score).
  template <class ScoreOf>
  bool pop(uint32_t& position, ScoreOf score_of) {
    while (!high_.empty()) {
      std::pop_heap(high_.begin(), high_.end());
      const uint64_t top = high_.back();
      high_.pop_back();
      const uint32_t p = ~uint32_t(top);
      if (uint32_t(top >> 32) != score_of(p)) continue;
      position = p;
      return true;
    }
    while (bucket_top_ > 0 && buckets_[bucket_top_ - 1].empty()) --bucket_top_;
    if (bucket_top_ == 0) return false;
    position = buckets_[bucket_top_ - 1].take_lowest();
    return true;
  }

 private:
  // A set of positions below n: a bit per position, and a bit per non-zero word of those.
  class PositionSet {
   public:
    explicit PositionSet(uint32_t n) : words_((size_t(n) + 63) / 64, 0), summary_((words_.size() + 63) / 64, 0) {}
    bool empty() const { return count_ == 0; }
    void insert(uint32_t p) {
      if ((p >> 12) < lowest_summary_) lowest_summary_ = p >> 12;
      words_[p >> 6] |= uint64_t(1) << (p & 63);
      summary_[p >> 12] |= uint64_t(1) << ((p >> 6) & 63);
      ++count_;
    }
    void erase(uint32_t p) {
      uint64_t& word = words_[p >> 6];
      word &= ~(uint64_t(1) << (p & 63));
      if (word == 0) summary_[p >> 12] &= ~(uint64_t(1) << ((p >> 6) & 63));
      --count_;
    }
    // Not empty.
    uint32_t take_lowest() {
      size_t s = lowest_summary_;
      while (summary_[s] == 0) ++s;
      lowest_summary_ = s;  // the summary words below it are zero (insert() lowers it)
      const size_t w = s * 64 + size_t(std::countr_zero(summary_[s]));
      const uint32_t p = uint32_t(w * 64 + size_t(std::countr_zero(words_[w])));
      erase(p);
      return p;
    }

   private:
    std::vector<uint64_t> words_, summary_;
    size_t lowest_summary_ = 0;
    uint32_t count_ = 0;
  };

  void push_high(uint32_t position, uint32_t score) {
    high_.push_back((uint64_t(score) << 32) | uint64_t(~position));
    std::push_heap(high_.begin(), high_.end());
  }

  uint32_t positions_;
  std::vector<PositionSet> buckets_;
  uint32_t bucket_top_ = 0;  // buckets at or above it are empty
  std::vector<uint64_t> high_;  // (score, ~position): the max-heap's top is the one to pop
};

// For each corner of the proper triangles (`proper(t)`), the decoded vertex across the edge
// opposite it: of the first two proper triangles on that edge (in triangle order; a non-manifold
// edge's others are left out), the third corner that is not this corner's vertex, else kNone.
// The corners are sorted by edge, low vertex then high, in two stable counting-sort passes, so
// each edge's corners stay in triangle order: O(T + V) whatever the mesh, with mostly sequential
// memory access (with a hash table of the edges, whose lookups were mostly cache misses, building
// horse's plan took 11 ms; 7.7 ms with this, best of 200 on the 2 GHz Xeon).
template <class Proper>
std::vector<uint32_t> vertices_across_edges(const std::vector<uint32_t>& triangles, uint32_t vertex_count,
                                            Proper proper) {
  const size_t corners = triangles.size();
  // The proper corners, and the low and high vertex of the edge opposite each.
  std::vector<uint32_t> order, low(corners), high(corners);
  order.reserve(corners);
  for (size_t t = 0; 3 * t < corners; ++t) {
    if (!proper(t)) continue;
    for (uint32_t c = uint32_t(3 * t); c < 3 * t + 3; ++c) {
      const uint32_t a = triangles[next_corner(c)], b = triangles[prev_corner(c)];
      low[c] = std::min(a, b);
      high[c] = std::max(a, b);
      order.push_back(c);
    }
  }
  std::vector<uint32_t> sorted(order.size());
  // Stable counting sort of `from` into `to` by `key` (a vertex per corner).
  std::vector<uint32_t> start(size_t(vertex_count) + 1);
  auto pass = [&](const std::vector<uint32_t>& from, std::vector<uint32_t>& to, const std::vector<uint32_t>& key) {
    std::fill(start.begin(), start.end(), 0u);
    for (uint32_t c : from) ++start[size_t(key[c]) + 1];
    for (size_t v = 0; v < vertex_count; ++v) start[v + 1] += start[v];
    for (uint32_t c : from) to[start[key[c]]++] = c;
  };
  pass(order, sorted, high);
  pass(sorted, order, low);
  std::vector<uint32_t> across(corners, kNone);
  for (size_t first = 0; first < order.size();) {
    const uint32_t l = low[order[first]], h = high[order[first]];
    size_t end = first + 1;
    while (end < order.size() && low[order[end]] == l && high[order[end]] == h) ++end;
    const uint32_t o0 = triangles[order[first]], o1 = end - first > 1 ? triangles[order[first + 1]] : kNone;
    for (size_t j = first; j < end; ++j) across[order[j]] = o0 != triangles[order[j]] ? o0 : o1;
    first = end;
  }
  return across;
}

}  // namespace

Result<VertexPredictionPlan> build_vertex_prediction(const DecodedConnectivity& connectivity) {
  const uint32_t decoded_count = connectivity.decoded_vertex_count();
  const uint32_t row_count = connectivity.input_vertex_count;
  const std::vector<uint32_t>& triangles = connectivity.triangles;
  if (triangles.size() % 3 != 0)
    return make_error(ErrorCode::invalid_argument, "connectivity: triangle index count is not a multiple of 3");
  for (uint32_t row : connectivity.input_vertex)
    if (row >= row_count)
      return make_error(ErrorCode::invalid_argument, "connectivity: input vertex " + std::to_string(row) +
                                                         " beyond input_vertex_count " + std::to_string(row_count));
  for (uint32_t v : triangles)
    if (v >= decoded_count)
      return make_error(ErrorCode::invalid_argument, "connectivity: triangle index " + std::to_string(v) +
                                                         " beyond the " + std::to_string(decoded_count) +
                                                         " decoded vertices");

  // Coding order: greedy over the whole (already known) mesh, always the vertex with the most
  // triangles whose two other corners are known, ties to the earliest in the traversal. Such a
  // vertex is predicted by the average of up to kMaxParallelograms parallelograms (one per known
  // triangle across one of those edges), which halves the noise of a single parallelogram. Rows
  // (input vertices) are the unit: a row is known once any of its decoded copies is.
  const auto& row_of = connectivity.input_vertex;
  const size_t T = triangles.size() / 3;
  // The row of each corner (one array, read in place of two lookups).
  std::vector<uint32_t> corner_row(triangles.size());
  for (size_t c = 0; c < triangles.size(); ++c) corner_row[c] = row_of[triangles[c]];
  auto proper = [&](size_t t) {
    const uint32_t a = corner_row[3 * t], b = corner_row[3 * t + 1], c = corner_row[3 * t + 2];
    return a != b && b != c && a != c;
  };
  Lists row_corners;  // each row's corners in the proper triangles (through any of its copies)
  row_corners.build(row_count, [&](auto add) {
    for (size_t t = 0; t < T; ++t)
      if (proper(t))
        for (uint32_t c = uint32_t(3 * t); c < 3 * t + 3; ++c) add(corner_row[c], c);
  });
  // For each corner, the decoded vertex across the edge opposite it (vertices_across_edges).
  const std::vector<uint32_t> across = vertices_across_edges(triangles, decoded_count, proper);
  // Traversal position of each row (first appearance), the tie-break.
  std::vector<uint32_t> first_seen(row_count, kNone);
  uint32_t seen = 0;
  for (uint32_t v : triangles)
    if (first_seen[row_of[v]] == kNone) first_seen[row_of[v]] = seen++;
  for (uint32_t v = 0; v < decoded_count; ++v)
    if (first_seen[row_of[v]] == kNone) first_seen[row_of[v]] = seen++;
  std::vector<uint32_t> by_first(seen);
  for (uint32_t row = 0; row < row_count; ++row)
    if (first_seen[row] != kNone) by_first[first_seen[row]] = row;

  VertexPredictionPlan plan;
  plan.row_count = row_count;
  plan.entries.reserve(row_count);
  std::vector<uint8_t> known(row_count, 0);
  std::vector<uint32_t> score(row_count, 0);
  std::vector<uint8_t> queued(row_count, 0);
  GreedyQueue queue(seen);

  // A neighbour of a newly coded row, across a triangle whose third corner is `triangle_known`
  // or not: queued the first time, raised when its score grows.
  auto gain = [&](uint32_t row, bool triangle_known) {
    if (known[row]) return;
    if (triangle_known) {
      ++score[row];
      if (queued[row]) {
        queue.raise(first_seen[row], score[row]);
        return;
      }
    } else if (queued[row]) {
      return;
    }
    queued[row] = 1;
    queue.push(first_seen[row], score[row]);
  };

  auto code = [&](uint32_t row) {
    VertexPrediction entry;
    entry.row = row;
    entry.regressors = uint32_t(plan.regressor_rows.size());
    uint32_t found = 0, pair_a = kNone, pair_b = kNone, neighbour = kNone;
    for (const uint32_t* c = row_corners.begin(row); c != row_corners.end(row); ++c) {
      const uint32_t x = corner_row[next_corner(*c)], y = corner_row[prev_corner(*c)];
      const bool x_known = known[x], y_known = known[y];
      if (x_known && neighbour == kNone) neighbour = x;
      if (y_known && neighbour == kNone) neighbour = y;
      if (!x_known || !y_known) continue;
      if (pair_a == kNone) pair_a = x, pair_b = y;
      const uint32_t z = across[*c];
      if (z == kNone || !known[row_of[z]] || row_of[z] == row || found == kMaxParallelograms) continue;
      const uint32_t triple[3] = {x, y, row_of[z]};
      // The row fit's regressors: the parallelograms' first distinct rows.
      for (uint32_t r : triple)
        if (plan.regressor_rows.size() - entry.regressors < RowFit::kMaxRegressors &&
            std::find(plan.regressor_rows.begin() + entry.regressors, plan.regressor_rows.end(), r) ==
                plan.regressor_rows.end())
          plan.regressor_rows.push_back(r);
      if (found == 0) {
        for (int j = 0; j < 3; ++j) entry.ref[j] = triple[j];
        entry.more = uint32_t(plan.more_refs.size());
      } else {
        plan.more_refs.insert(plan.more_refs.end(), triple, triple + 3);
      }
      ++found;
    }
    if (found > 0) {
      entry.kind = PredictorKind::parallelogram;
      entry.parallelograms = found;
      entry.regressor_count = uint32_t(plan.regressor_rows.size()) - entry.regressors;
    } else if (pair_a != kNone) {
      entry.kind = PredictorKind::midpoint;
      entry.ref[0] = pair_a;
      entry.ref[1] = pair_b;
    } else if (neighbour != kNone) {
      entry.kind = PredictorKind::copy;
      entry.ref[0] = neighbour;
    }
    plan.entries.push_back(entry);
    known[row] = 1;
    // Neighbours gain a known triangle where their other corner was already known.
    for (const uint32_t* c = row_corners.begin(row); c != row_corners.end(row); ++c) {
      const uint32_t x = corner_row[next_corner(*c)], y = corner_row[prev_corner(*c)];
      gain(x, known[y]);
      gain(y, known[x]);
    }
  };

  for (uint32_t next = 0; next < seen; ++next) {
    if (known[by_first[next]]) continue;
    code(by_first[next]);  // a new component (or an isolated vertex): nothing known around it
    uint32_t position;
    while (queue.pop(position, [&](uint32_t p) { return score[by_first[p]]; })) code(by_first[position]);
  }
  for (uint32_t row = 0; row < row_count; ++row) {
    if (known[row]) continue;
    known[row] = 1;
    VertexPrediction entry;
    entry.row = row;
    plan.entries.push_back(entry);
  }
  plan.neighbours = build_row_neighbours(connectivity);
  return plan;
}

}  // namespace coddyac::geometry
