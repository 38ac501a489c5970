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
// the decoder never needs vertex offsets for S triangles. The builder tracks those orbits as it
// glues: each corner gets a provisional vertex id (copied from the gate for the two gate corners,
// new for the tip), and each later gluing of two edges unites the ids at both ends (union-find),
// which is cheaper than walking every orbit afterwards. Likewise the zip never swings around a
// vertex to find the next free edge: the builder keeps the free edges in boundary loops (linked
// both ways, updated at every gluing), and the edge the swing would reach is the next one there.
//
// Corner c of triangle t = c / 3; next(c) and prev(c) go around the triangle; the edge opposite c
// runs from vertex(next(c)) to vertex(prev(c)). A new triangle t glued to gate corner g has its
// tip at 3t (opposite the gate), 3t + 1 on the gate vertex at prev(g) (the "left" gate vertex) and
// 3t + 2 on the one at next(g). Its right edge is opposite 3t + 1, its left edge opposite 3t + 2.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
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
  // At most `capacity` triangles (checked by the caller against its limits), room for `initial`
  // of them at first. Memory grows with the triangles actually built beyond that, so that a
  // stream that claims many triangles but fails early costs little.
  explicit TraversalBuilder(uint32_t capacity, uint32_t initial = 0xFFFFFFFFu) : capacity_(capacity) {
    grow(std::min(capacity, initial));
  }

  uint32_t triangle_count() const { return triangle_count_; }
  uint32_t capacity() const { return capacity_; }
  // Per corner (3 * triangle_count() entries in use; the table may be longer): negative while its edge is free (kFree..., kGatePending), else a corner of the
  // triangle across the edge: next_corner(opposite corner), stored that way because the zip's
  // walk around a vertex steps to exactly that corner. Its triangle is the neighbour triangle.
  const std::vector<int32_t>& glue_table() const { return opposite_; }
  // The provisional-id buffer (id_space entries), free for other use after resolve_vertices.
  std::vector<uint32_t>& id_buffer() { return parent_; }
  // First triangle of every run, in order.
  const std::vector<uint32_t>& run_starts() const { return run_starts_; }
  // True once every edge of every triangle is glued.
  bool complete() const { return 2 * uint64_t(glued_pairs_) == 3 * uint64_t(triangle_count_); }

  // Glues the free edges opposite c and b (explicit gluings after the traversal). False when one
  // of them is not a free edge of an existing triangle, or c == b.
  bool glue_free(uint32_t c, uint32_t b) {
    const uint32_t limit = 3 * triangle_count_;
    if (c >= limit || b >= limit || c == b || opposite_[c] >= 0 || opposite_[b] >= 0) return false;
    glue(c, b);
    return true;
  }

  // Vertex of every corner once the table is complete: two corners get the same value iff they
  // are in one swing orbit. Values are below `id_space` (not dense: each vertex is named by its
  // smallest provisional id); `vertex_count` is the number of vertices. Call once, after the last
  // gluing.
  const std::vector<uint32_t>& resolve_vertices(uint32_t& id_space, uint32_t& vertex_count) {
    links_.reset();  // no more gluing: the room goes to what the caller allocates next
    const uint32_t ids = uint32_t(parent_.size());
    uint32_t roots = 0;
    for (uint32_t i = 0; i < ids; ++i) {
      // Roots are the smallest id of their set, so parent_[parent_[i]] is already final here.
      parent_[i] = parent_[parent_[i]];
      roots += parent_[i] == i ? 1u : 0u;
    }
    const size_t corners = size_t(triangle_count_) * 3;
    corner_vertex_.resize(corners);
    for (size_t c = 0; c < corners; ++c) corner_vertex_[c] = parent_[corner_vertex_[c]];
    id_space = ids;
    vertex_count = roots;
    return corner_vertex_;
  }

  // One run: a start triangle and the traversal from it. False when the Source gives an invalid
  // symbol or the run needs more triangles than the capacity (corrupt input).
  template <class Source>
  bool run(Source& source) {
    if (triangle_count_ >= capacity_) return false;
    if (triangle_count_ >= allocated_) grow(allocated_ * 2);
    const uint32_t start = triangle_count_++;
    run_starts_.push_back(start);
    for (uint32_t k = 0; k < 3; ++k) corner_vertex_[3 * start + k] = new_vertex();
    // Its three free edges form one boundary loop.
    link(3 * start, 3 * start + 1);
    link(3 * start + 1, 3 * start + 2);
    link(3 * start + 2, 3 * start);
    source.start_run(start);
    if (!source.traverse_from_start(start)) return true;
    uint32_t gate = 3 * start;
    // prev_corner(gate) and next_corner(gate), known without arithmetic after C, L, R, S.
    uint32_t gate_prev = gate + 2, gate_next = gate + 1;
    opposite_[gate] = kGatePending;
    stack_.clear();
    for (;;) {
      if (triangle_count_ >= capacity_) return false;
      if (triangle_count_ >= allocated_) grow(allocated_ * 2);
      const uint32_t t = triangle_count_++;
      const uint32_t tip = 3 * t;
      opposite_[gate] = int32_t(tip + 1);
      opposite_[tip] = int32_t(gate_next);
      ++glued_pairs_;
      // The boundary loop through the gate now runs through the right and left edges instead
      // (glue_links for a gate glued to a new triangle: `tip` is never free).
      {
        const uint32_t before = links_[gate].prev, after = links_[gate].next;
        if (before != gate) {
          link(before, tip + 1);
          link(tip + 1, tip + 2);
          link(tip + 2, after);
        } else {  // the gate was a loop of its own
          link(tip + 1, tip + 2);
          link(tip + 2, tip + 1);
        }
      }
      corner_vertex_[tip] = new_vertex();
      corner_vertex_[tip + 1] = corner_vertex_[gate_prev];
      corner_vertex_[tip + 2] = corner_vertex_[gate_next];
      switch (source.symbol(t, gate)) {
        case kSymbolC:
          opposite_[tip + 2] = kFreePassive;
          opposite_[tip + 1] = kGatePending;
          gate = tip + 1, gate_prev = tip, gate_next = tip + 2;
          continue;
        case kSymbolL:
          opposite_[tip + 1] = kGatePending;
          opposite_[tip + 2] = kFreeZip;
          if (!zip(tip + 2, source)) return false;
          gate = tip + 1, gate_prev = tip, gate_next = tip + 2;
          continue;
        case kSymbolR:
          opposite_[tip + 1] = kFreeZip;
          opposite_[tip + 2] = kGatePending;
          gate = tip + 2, gate_prev = tip + 1, gate_next = tip;
          continue;
        case kSymbolS:
          opposite_[tip + 1] = kGatePending;
          // The left edge stays zippable while the right branch runs: on a surface with handles
          // the right branch can reach the left side, and then the left branch is skipped.
          opposite_[tip + 2] = kFreeSplitLeft;
          stack_.push_back(tip + 2);
          gate = tip + 1, gate_prev = tip, gate_next = tip + 2;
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
      gate_prev = prev_corner(gate), gate_next = next_corner(gate);
    }
  }

 private:
  // Folds the free edge opposite c (which ends at vertex(prev(c))) onto the free edge that leaves
  // that vertex on the other side of its fan, then goes on at the far end of the glued edge.
  // False when an explicit partner is invalid (corrupt input). Both free edges come from the
  // boundary links: exactly the ones the swings through glued edges around those vertices reach
  // (as Rossignac's zip walks), in constant time.
  template <class Source>
  bool zip(uint32_t c, Source& source) {
    for (;;) {
      // The free edge met by swinging around vertex(prev(c)) from next(c) through glued edges.
      uint32_t b = links_[c].next;
      const int32_t kind = opposite_[b];
      if ((kind != kFreePassive && kind != kFreeSplitLeft) || !source.accept_zip(c, b, kind == kFreeSplitLeft)) {
        const uint32_t limit = 3 * triangle_count_;
        if (!source.explicit_partner(c, limit, b)) return true;
        if (b >= limit || b == c || opposite_[b] >= 0 || opposite_[b] == kGatePending) return false;
      }
      // The free edge met by swinging around the other end, vertex(next(c)), from prev(c) the
      // other way (through c and on around b's end when c is a loop of its own); b stops it.
      uint32_t back = links_[c].prev;
      if (back == c) back = links_[b].prev;
      glue(c, b);
      if (back == b || opposite_[back] != kFreeZip) return true;
      c = back;
    }
  }

  void grow(uint64_t triangles) {
    allocated_ = uint32_t(std::min<uint64_t>(std::max<uint64_t>(triangles, 1), capacity_ > 0 ? capacity_ : 1));
    opposite_.resize(size_t(allocated_) * 3, kFreePassive);
    corner_vertex_.resize(size_t(allocated_) * 3);
    // Uninitialised (every corner is linked when its triangle is made): only the links in use move.
    std::unique_ptr<Link[]> links(new Link[size_t(allocated_) * 3]);
    if (links_) std::copy(links_.get(), links_.get() + size_t(triangle_count_) * 3, links.get());
    links_ = std::move(links);
    parent_.reserve(size_t(allocated_) + 16);
  }

  uint32_t new_vertex() {
    const uint32_t id = uint32_t(parent_.size());
    parent_.push_back(id);
    return id;
  }
  uint32_t find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  void unite(uint32_t a, uint32_t b) {
    if (a == b) return;  // common: both corners got their id copied from one corner
    a = find(a);
    b = find(b);
    if (a < b) {
      parent_[b] = a;
    } else if (b < a) {
      parent_[a] = b;
    }
  }
  // The edge opposite c runs from vertex(next(c)) to vertex(prev(c)); the one opposite b the other
  // way round.
  void glue(uint32_t c, uint32_t b) {
    glue_links(c, b);
    opposite_[c] = int32_t(next_corner(b));
    opposite_[b] = int32_t(next_corner(c));
    ++glued_pairs_;
    unite(corner_vertex_[next_corner(c)], corner_vertex_[prev_corner(b)]);
    unite(corner_vertex_[prev_corner(c)], corner_vertex_[next_corner(b)]);
  }

  void link(uint32_t from, uint32_t to) {
    links_[from].next = to;
    links_[to].prev = from;
  }
  // Takes the free edges opposite c and b out of their boundary loops: the swing that reached c
  // now goes on through c's new neighbour across to where the swing from next(b) went, and the
  // one that reached b on to where the swing from next(c) went (past c or b themselves when
  // either was a loop of its own; nothing is left when they were a loop of two).
  void glue_links(uint32_t c, uint32_t b) {
    const uint32_t c_next = links_[c].next, c_prev = links_[c].prev;
    const uint32_t b_next = links_[b].next, b_prev = links_[b].prev;
    if (c_prev != c && c_prev != b) link(c_prev, b_next == b ? c_next : b_next);
    if (b_prev != b && b_prev != c) link(b_prev, c_next == c ? b_next : c_next);
  }

  uint32_t capacity_ = 0;
  uint32_t allocated_ = 0;  // triangles the tables have room for
  uint32_t triangle_count_ = 0;
  uint32_t glued_pairs_ = 0;
  std::vector<int32_t> opposite_;
  std::vector<uint32_t> corner_vertex_;
  // The boundary loops of the free edges: for a free corner c, links_[c].next is the free corner
  // whose edge the swing around vertex(prev(c)) meets first, starting at next(c) and stepping
  // through glued edges (the zip's partner), and .prev the inverse. Kept up to date at every
  // gluing so that zipping never walks around a vertex (meaningless for glued corners).
  struct Link {
    uint32_t next;
    uint32_t prev;
  };
  std::unique_ptr<Link[]> links_;
  std::vector<uint32_t> parent_;
  std::vector<uint32_t> stack_;
  std::vector<uint32_t> run_starts_;
};

// Output order of the traversal's triangles without the hole fans: traversal order, except that a
// triangle none of whose neighbours is out yet waits until one is (only triangles entered from a
// hole's fan ever wait), so that every triangle but a component's first shares an edge with an
// earlier one. `state` has one entry per triangle, kHoleFan for fan triangles and kPending for
// the others on entry (it is scratch afterwards); `emit(t)` is called for each triangle out, in
// order. Needs a complete table (TraversalBuilder::glue_table).
enum OutputState : uint8_t { kPending = 0, kWaiting = 1, kOut = 2, kHoleFan = 3 };
// Inlined (with `emit`) so that a caller's local state, such as a decoder, can stay in registers.
template <class Emit>
[[gnu::always_inline]] inline void output_order(const std::vector<int32_t>& glued,
                                                const std::vector<uint32_t>& run_starts, std::vector<uint8_t>& state,
                                                Emit&& emit) {
  const uint32_t triangles = uint32_t(state.size());
  std::vector<uint32_t> release;
  uint32_t waiting = 0;  // triangles in kWaiting: while none, nothing is released
  auto put_out = [&](uint32_t t) __attribute__((always_inline)) {
    state[t] = kOut;
    emit(t);
    if (waiting == 0) return;
    release.push_back(t);
    while (!release.empty()) {
      const uint32_t x = release.back();
      release.pop_back();
      for (uint32_t k = 0; k < 3; ++k) {
        const uint32_t u = uint32_t(glued[3 * x + k]) / 3;
        if (state[u] == kWaiting) {
          state[u] = kOut;
          --waiting;
          emit(u);
          release.push_back(u);
        }
      }
    }
  };
  for (size_t r = 0; r < run_starts.size(); ++r) {
    const uint32_t begin = run_starts[r];
    const uint32_t end = r + 1 < run_starts.size() ? run_starts[r + 1] : triangles;
    bool started = false;
    for (uint32_t t = begin; t < end; ++t) {
      if (state[t] != kPending) continue;
      bool ready = !started;
      for (uint32_t k = 0; k < 3 && !ready; ++k) ready = state[uint32_t(glued[3 * t + k]) / 3] == kOut;
      if (ready) {
        put_out(t);
        started = true;
      } else {
        state[t] = kWaiting;
        ++waiting;
      }
    }
    for (uint32_t t = begin; t < end && waiting > 0; ++t) {
      if (state[t] == kWaiting) {
        --waiting;
        put_out(t);
      }
    }
  }
}

// Output numbering: vertices in order of first appearance in the output triangles, each written
// as its corners 1, 2, 0 (the tip last). `output_vertex` (indexed by the values of
// TraversalBuilder::resolve_vertices, below `id_space`) gets the output id, kNoOutputId for ids
// of no vertex in an output triangle (dummies, merged ids); returns the count. When `order` is
// null, the output is every triangle in traversal order.
constexpr uint32_t kNoOutputId = 0xFFFFFFFFu;
inline uint32_t number_output_vertices(const std::vector<uint32_t>& corner_vertex, uint32_t id_space,
                                       const std::vector<uint32_t>* order, std::vector<uint32_t>& output_vertex) {
  output_vertex.assign(id_space, kNoOutputId);
  uint32_t next = 0;
  auto visit = [&](uint32_t t) {
    const uint32_t* v = &corner_vertex[size_t(t) * 3];
    for (uint32_t k : {1u, 2u, 0u}) {
      uint32_t& id = output_vertex[v[k]];
      if (id == kNoOutputId) id = next++;
    }
  };
  if (order) {
    for (uint32_t t : *order) visit(t);
  } else {
    const uint32_t triangles = uint32_t(corner_vertex.size() / 3);
    for (uint32_t t = 0; t < triangles; ++t) visit(t);
  }
  return next;
}

}  // namespace coddyac::connectivity
