#include "geometry/vertex_prediction.h"

#include <bit>
#include <string>

namespace coddyac::geometry {

namespace {

constexpr uint32_t kNone = ~0u;

// Undirected edge -> opposite vertex of the first triangle seen on it (open addressing; the
// traversal needs one lookup and up to three inserts per triangle).
class EdgeOppositeTable {
 public:
  explicit EdgeOppositeTable(size_t edge_capacity) {
    size_t slots = std::bit_ceil(edge_capacity * 2 + 16);
    mask_ = slots - 1;
    keys_.assign(slots, kEmpty);
    opposite_.resize(slots);
  }

  void insert_if_absent(uint32_t a, uint32_t b, uint32_t opposite) {
    uint64_t key = make_key(a, b);
    for (size_t slot = hash(key);; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return;
      if (keys_[slot] == kEmpty) {
        keys_[slot] = key;
        opposite_[slot] = opposite;
        return;
      }
    }
  }

  uint32_t find(uint32_t a, uint32_t b) const {
    uint64_t key = make_key(a, b);
    for (size_t slot = hash(key);; slot = (slot + 1) & mask_) {
      if (keys_[slot] == key) return opposite_[slot];
      if (keys_[slot] == kEmpty) return kNone;
    }
  }

 private:
  static constexpr uint64_t kEmpty = ~0ull;
  static uint64_t make_key(uint32_t a, uint32_t b) {
    return a < b ? (uint64_t(a) << 32) | b : (uint64_t(b) << 32) | a;
  }
  size_t hash(uint64_t key) const { return size_t((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_; }

  size_t mask_ = 0;
  std::vector<uint64_t> keys_;
  std::vector<uint32_t> opposite_;
};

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

  VertexPredictionPlan plan;
  plan.row_count = row_count;
  plan.entries.reserve(row_count);

  std::vector<uint8_t> known(decoded_count, 0);       // decoded vertex whose value is available
  std::vector<uint8_t> row_coded(row_count, 0);
  std::vector<uint32_t> neighbour(decoded_count, kNone);  // some earlier neighbour, for edge chains
  EdgeOppositeTable opposite(triangles.size());
  const auto& row_of = connectivity.input_vertex;

  auto add = [&](uint32_t v, PredictorKind kind, uint32_t r0, uint32_t r1, uint32_t r2) {
    known[v] = 1;
    uint32_t row = row_of[v];
    if (row_coded[row]) return;  // a cut copy: its row is already known
    row_coded[row] = 1;
    VertexPrediction entry;
    entry.row = row;
    entry.kind = kind;
    entry.ref[0] = r0 == kNone ? 0 : row_of[r0];
    entry.ref[1] = r1 == kNone ? 0 : row_of[r1];
    entry.ref[2] = r2 == kNone ? 0 : row_of[r2];
    plan.entries.push_back(entry);
  };

  for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
    const uint32_t corner[3] = {triangles[t], triangles[t + 1], triangles[t + 2]};
    for (int i = 0; i < 3; ++i) {
      uint32_t v = corner[i];
      if (known[v]) continue;
      uint32_t x = corner[(i + 1) % 3], y = corner[(i + 2) % 3];
      bool x_known = x != v && known[x], y_known = y != v && known[y];
      if (x_known && y_known && x != y) {
        uint32_t z = opposite.find(x, y);
        if (z != kNone && known[z] && z != v)
          add(v, PredictorKind::parallelogram, x, y, z);
        else
          add(v, PredictorKind::midpoint, x, y, kNone);
      } else if (x_known || y_known) {
        uint32_t c1 = x_known ? x : y;
        uint32_t c2 = neighbour[c1];
        if (c2 != kNone)
          add(v, PredictorKind::linear, c1, c2, kNone);
        else
          add(v, PredictorKind::copy, c1, kNone, kNone);
      } else {
        add(v, PredictorKind::zero, kNone, kNone, kNone);
      }
    }
    for (int i = 0; i < 3; ++i) {
      uint32_t a = corner[i], b = corner[(i + 1) % 3], c = corner[(i + 2) % 3];
      if (a != b) opposite.insert_if_absent(a, b, c);
      if (neighbour[b] == kNone && a != b) neighbour[b] = a;
    }
  }
  // Isolated decoded vertices, then input vertices the connectivity never mentions.
  for (uint32_t v = 0; v < decoded_count; ++v)
    if (!known[v]) add(v, PredictorKind::zero, kNone, kNone, kNone);
  for (uint32_t row = 0; row < row_count; ++row) {
    if (row_coded[row]) continue;
    row_coded[row] = 1;
    VertexPrediction entry;
    entry.row = row;
    plan.entries.push_back(entry);
  }
  return plan;
}

}  // namespace coddyac::geometry
