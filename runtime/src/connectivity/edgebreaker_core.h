// The Edgebreaker traversal shared by the connectivity encoder (cooker) and decoder (runtime).
//
// Both sides run the same code: TraversalBuilder grows a forest of triangles in Edgebreaker order
// and builds their opposite-corner table (Rossignac, Safonova, Szymczak, "Edgebreaker on a
// corner table"): each new triangle is glued to its gate, and the free edges left by L, R and E
// triangles are "zipped" to the neighbouring free edge around a vertex. A Source decides every
// step: the decoder reads the decisions from the bitstream, the encoder derives them from the
// real mesh. Because the encoder runs the very same builder, it also checks each proposed zip
// against the real mesh and vetoes wrong ones (meshes with handles); edges still free at the end
// are glued by explicit pairs in the stream. Vertex identities then follow from the finished
// opposite table alone (the corners around a vertex are one orbit of the swing permutation), so
// the decoder never needs vertex offsets for S triangles.
//
// Corner c of triangle t = c / 3; next(c) and prev(c) go around the triangle; the edge opposite c
// runs from vertex(next(c)) to vertex(prev(c)). A new triangle t glued to gate corner g has its
// tip at 3t (opposite the gate), 3t + 1 on the gate vertex at prev(g) (the "left" gate vertex) and
// 3t + 2 on the one at next(g). Its right edge is opposite 3t + 1, its left edge opposite 3t + 2.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace coddyac::connectivity {

inline uint32_t next_corner(uint32_t c) { return c % 3 == 2 ? c - 2 : c + 1; }
inline uint32_t prev_corner(uint32_t c) { return c % 3 == 0 ? c + 2 : c - 1; }

// CLERS symbols, numbered in the order of the binary decisions that code them.
enum Clers : int { kSymbolC = 0, kSymbolR = 1, kSymbolL = 2, kSymbolE = 3, kSymbolS = 4, kSymbolInvalid = 5 };

// Opposite-table values of corners whose edge is not glued yet.
constexpr int32_t kFreePassive = -1;    // left edge of C, edges of a start triangle
constexpr int32_t kFreeZip = -2;        // bounding edge of L, R, E: zips onto a passive neighbour
constexpr int32_t kGatePending = -3;    // the gate the traversal attaches to next
constexpr int32_t kFreeSplitLeft = -4;  // left edge of S, waiting on the stack: passive too, but a
                                        // zip onto it is right only across a handle

// A Source must provide:
//   void start_run(uint32_t triangle);                  a run begins with this (unglued) triangle
//   bool traverse_from_start(uint32_t triangle);         whether the run goes on past it
//   int  symbol(uint32_t triangle, uint32_t gate);      CLERS of the triangle just glued to gate
//   bool skip_left(uint32_t gate);                       an unglued S left gate whose triangle came already
//   bool accept_zip(uint32_t free_zip, uint32_t passive, bool split_left);  whether to glue these
//        two edges (`split_left`: the passive edge is an S left edge still on the stack)
//   bool explicit_partner(uint32_t free_zip, uint32_t corner_limit, uint32_t& partner);
//        when a zip fails: whether the edge is glued now to `partner` (< corner_limit) instead
// Explicit partners are how handles are coded: the zip cannot see across a handle, and one early
// explicit gluing there lets the zips that follow work again.
class TraversalBuilder {
 public:
  // Reserves room for `capacity` triangles (checked by the caller against its limits).
  explicit TraversalBuilder(uint32_t capacity) : capacity_(capacity), opposite_(size_t(capacity) * 3, kFreePassive) {}

  uint32_t triangle_count() const { return triangle_count_; }
  uint32_t capacity() const { return capacity_; }
  std::vector<int32_t>& opposite() { return opposite_; }
  const std::vector<int32_t>& opposite() const { return opposite_; }
  // First triangle of every run, in order.
  const std::vector<uint32_t>& run_starts() const { return run_starts_; }

  // One run: a start triangle and the traversal from it. False when the Source gives an invalid
  // symbol or the run needs more triangles than the capacity (corrupt input).
  template <class Source>
  bool run(Source& source) {
    if (triangle_count_ >= capacity_) return false;
    const uint32_t start = triangle_count_++;
    run_starts_.push_back(start);
    source.start_run(start);
    if (!source.traverse_from_start(start)) return true;
    uint32_t gate = 3 * start;
    opposite_[gate] = kGatePending;
    stack_.clear();
    for (;;) {
      if (triangle_count_ >= capacity_) return false;
      const uint32_t t = triangle_count_++;
      const uint32_t tip = 3 * t;
      opposite_[gate] = int32_t(tip);
      opposite_[tip] = int32_t(gate);
      switch (source.symbol(t, gate)) {
        case kSymbolC:
          opposite_[tip + 2] = kFreePassive;
          opposite_[tip + 1] = kGatePending;
          gate = tip + 1;
          continue;
        case kSymbolL:
          opposite_[tip + 1] = kGatePending;
          opposite_[tip + 2] = kFreeZip;
          if (!zip(tip + 2, source)) return false;
          gate = tip + 1;
          continue;
        case kSymbolR:
          opposite_[tip + 1] = kFreeZip;
          opposite_[tip + 2] = kGatePending;
          gate = tip + 2;
          continue;
        case kSymbolS:
          opposite_[tip + 1] = kGatePending;
          // The left edge stays zippable while the right branch runs: on a surface with handles
          // the right branch can reach the left side, and then the left branch is skipped.
          opposite_[tip + 2] = kFreeSplitLeft;
          stack_.push_back(tip + 2);
          gate = tip + 1;
          continue;
        case kSymbolE:
          opposite_[tip + 1] = kFreeZip;
          opposite_[tip + 2] = kFreeZip;
          if (!zip(tip + 2, source)) return false;
          break;
        default:
          return false;
      }
      // E closed the current loop: resume at the latest S left gate that is still open.
      for (;;) {
        if (stack_.empty()) return true;
        gate = stack_.back();
        stack_.pop_back();
        if (opposite_[gate] >= 0) continue;  // glued meanwhile: the left side is done
        if (!source.skip_left(gate)) break;
      }
    }
  }

 private:
  // Folds the free edge opposite c (which ends at vertex(prev(c))) onto the free edge that leaves
  // that vertex on the other side of its fan, then goes on at the far end of the glued edge.
  // False when an explicit partner is invalid (corrupt input).
  template <class Source>
  bool zip(uint32_t c, Source& source) {
    for (;;) {
      uint32_t b = next_corner(c);
      while (opposite_[b] >= 0) b = next_corner(uint32_t(opposite_[b]));
      const int32_t kind = opposite_[b];
      if ((kind != kFreePassive && kind != kFreeSplitLeft) || !source.accept_zip(c, b, kind == kFreeSplitLeft)) {
        const uint32_t limit = 3 * triangle_count_;
        if (!source.explicit_partner(c, limit, b)) return true;
        if (b >= limit || b == c || opposite_[b] >= 0 || opposite_[b] == kGatePending) return false;
      }
      opposite_[c] = int32_t(b);
      opposite_[b] = int32_t(c);
      c = prev_corner(c);
      while (opposite_[c] >= 0 && c != b) c = prev_corner(uint32_t(opposite_[c]));
      if (opposite_[c] != kFreeZip) return true;
    }
  }

  uint32_t capacity_ = 0;
  uint32_t triangle_count_ = 0;
  std::vector<int32_t> opposite_;
  std::vector<uint32_t> stack_;
  std::vector<uint32_t> run_starts_;
};

// Numbers the vertices of a complete opposite table: corners around one vertex form one orbit of
// swing(c) = next(opposite(next(c))); orbits are numbered in order of their smallest corner.
// Returns false (corrupt) when some corner is unglued or an orbit does not close.
inline bool number_vertices(const std::vector<int32_t>& opposite, uint32_t corner_count,
                            std::vector<uint32_t>& vertex_of_corner, uint32_t& vertex_count) {
  constexpr uint32_t kUnset = 0xFFFFFFFFu;
  vertex_of_corner.assign(corner_count, kUnset);
  vertex_count = 0;
  for (uint32_t c = 0; c < corner_count; ++c) {
    if (opposite[c] < 0 || uint32_t(opposite[c]) >= corner_count) return false;
  }
  for (uint32_t start = 0; start < corner_count; ++start) {
    if (vertex_of_corner[start] != kUnset) continue;
    const uint32_t id = vertex_count++;
    uint32_t c = start;
    uint32_t steps = 0;
    do {
      if (vertex_of_corner[c] != kUnset || ++steps > corner_count) return false;
      vertex_of_corner[c] = id;
      c = next_corner(uint32_t(opposite[next_corner(c)]));
    } while (c != start);
  }
  return true;
}

}  // namespace coddyac::connectivity
