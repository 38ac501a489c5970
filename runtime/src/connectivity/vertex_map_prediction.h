// Vertex map prediction, shared by the connectivity encoder and decoder. The vertex map says which
// input vertex each decoded (output) vertex is.
//
// Stream version 6 walks the output vertices in input order (FrontierWalk): input meshes are
// numbered along strips, rows or patches, so the next input vertex is almost always a mesh
// neighbour of one numbered shortly before it. The candidates are the frontier: the unused
// vertices next to a used one, most recently reached first (when a vertex is used, its unused
// neighbours move to the front, those with more used neighbours first: the next vertex of a
// strip sits between the previous one and the row before). An entry is its rank in the frontier
// (MapRankModel) or "none of them" and its output id minus (the previous one + 1); the input
// index advances by a step that is 1 almost always (InputStepModel). Measured against version 5
// (below) with the same models (connectivity_bench): horse 4.13 -> 3.74, cow 3.59 -> 2.83,
// chicken 4.83 -> 4.52 bits per vertex, a 200k-triangle irregular sphere 4.55 -> 3.69, a UV
// sphere 0.08 -> 0.006; the frontier misses only vertices with no used neighbour (horse: 451 of
// 8,431). In simulation, a bounded history instead of the whole frontier (the neighbours of the
// last 8 or 40 vertices) missed 20 or 13 % of horse's entries and cost 4 and 2 % more; the
// neighbours in output id order instead of by their used neighbours, 8 % more. The price is
// decoding time, as for version 5: walking the list and touching each neighbour's record are
// dependent loads from memory (AMD EPYC, M triangles/s: horse 10.2 -> 7.1, cow 14.4 -> 10.4,
// chicken 9.1 -> 7.8, the irregular sphere 11.5 -> 5.4); the topology is decoded once per asset.
//
// Stream version 5 (still decoded) coded the entries in output order, each vertex's input index
// from those of vertices numbered before it: it is usually a few steps away from the input
// index of the previous new vertex or of one of its mesh neighbours numbered before it (on the
// horse, a quarter of the vertices sit at a neighbour's index - 1, a fifth at + 1, a sixth at the
// previous vertex's + 1, most of the rest within a few steps). The candidates of an entry are
// therefore, for d = 1 .. kMapMaxDistance, every reference + d, then every reference - d, where
// the references are the previous first copy and the input indices of up to kMapMaxNeighbours
// earlier neighbours (the first met in the output triangles); indices out of range, used already
// or offered before are skipped. An entry is coded as its rank among the candidates
// (MapRankModel) or as "none of them" and a residual.
//
// Measured against version 4 (candidates: previous + 1 and the triangle's two other corners + 1):
// horse 5.9 -> 4.1, chicken 5.9 -> 4.8, cow 4.7 -> 3.6 bits per vertex. Six neighbours instead
// of four gain under 0.01 bit, a distance of 16 instead of 32 loses 0.1 (chicken 0.2). The price
// is decoding time: connectivity decodes at 9-14 instead of 17-23 M triangles/s on an AMD EPYC
// (the neighbour lists and each entry's runs below; per candidate only a used bit is left).
// Cost bound: an entry offers at most 2 * kMapMaxDistance * (kMapMaxNeighbours + 1) candidates,
// whatever the stream says, so a hostile stream cannot make the decoder search further.
#pragma once

#include "entropy/range_coder.h"

#include <algorithm>
#include <bit>
#include <cstdint>
#include <span>
#include <vector>

namespace coddyac::connectivity {

inline constexpr uint32_t kMapMaxDistance = 32;
inline constexpr uint32_t kMapMaxNeighbours = 4;
inline constexpr uint32_t kMapMaxReferences = kMapMaxNeighbours + 1;
inline constexpr uint32_t kMapMaxRank = 2 * kMapMaxDistance * kMapMaxReferences;  // exclusive

// Each output vertex's neighbours with lower output ids: the first kMapMaxNeighbours met in the
// output triangles, in that order.
class EarlierNeighbours {
 public:
  // `triangles`: output ids, every one below `vertex_count`.
  EarlierNeighbours(std::span<const uint32_t> triangles, uint32_t vertex_count)
      : ids_(size_t(vertex_count) * kMapMaxNeighbours), counts_(vertex_count, 0) {
    for (size_t t = 0; t + 2 < triangles.size(); t += 3) {
      const uint32_t a = triangles[t], b = triangles[t + 1], c = triangles[t + 2];
      const uint32_t low = std::min(a, std::min(b, c)), high = std::max(a, std::max(b, c));
      const uint32_t middle = a ^ b ^ c ^ low ^ high;
      add(high, low);
      add(high, middle);
      add(middle, low);
    }
  }
  std::span<const uint32_t> of(uint32_t v) const { return {&ids_[size_t(v) * kMapMaxNeighbours], counts_[v]}; }

 private:
  // u <= v.
  void add(uint32_t v, uint32_t u) {
    uint8_t& count = counts_[v];
    if (u == v || count == kMapMaxNeighbours) return;
    uint32_t* list = &ids_[size_t(v) * kMapMaxNeighbours];
    for (uint32_t i = 0; i < count; ++i) {
      if (list[i] == u) return;
    }
    list[count++] = u;
  }

  std::vector<uint32_t> ids_;
  std::vector<uint8_t> counts_;
};

// The candidates of one entry in order, and which input indices are used (a bit each).
class MapCandidates {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  explicit MapCandidates(uint32_t input_count)
      : input_count_(input_count), used_((size_t(input_count) >> 6) + 1, 0) {}

  bool used(uint32_t index) const { return ((used_[index >> 6] >> (index & 63)) & 1u) != 0; }
  void use(uint32_t index) { used_[index >> 6] |= uint64_t(1) << (index & 63); }

  // The rank of `target` (an unused input index) among the candidates, or kNone. References are
  // used input indices.
  uint32_t rank_of(const uint32_t* references, uint32_t reference_count, uint32_t target) const {
    uint32_t rank = 0;
    const int64_t found = scan(references, reference_count, [&](int64_t candidate, uint32_t fresh) {
      if (candidate == int64_t(target)) return true;  // unused: fresh the first time it is offered
      rank += fresh;
      return false;
    });
    return found >= 0 ? rank : kNone;
  }

  // The candidate of rank `rank`, or kNone when there are not that many (references as above).
  [[gnu::always_inline]] uint32_t at_rank(const uint32_t* references, uint32_t reference_count, uint32_t rank) const {
    uint32_t left = rank;
    const int64_t found = scan(references, reference_count, [&](int64_t, uint32_t fresh) {
      const uint32_t stop = fresh & uint32_t(left == 0);
      left -= fresh;
      return stop != 0;
    });
    return found >= 0 ? uint32_t(found) : kNone;
  }

 private:
  // Offers the candidates as (index, fresh: unused and not offered before) until `stop` says so;
  // returns the index it stopped at, or -1. Which were offered before is known up front, so the
  // scan writes nothing and skips them: with distinct references, r_i + d was offered in an
  // earlier round (or is another reference) iff the next reference above r_i is less than 2d
  // away, and r_i - d iff the next one below is at most 2d away (2d: its + side of this round).
  // So each side of each reference offers a run of d = 1 .. its limit, also cut at the ends of
  // the index range; within those runs only the used bits remain to test. Branch-free per
  // candidate: whether one is used is as unpredictable as the input order.
  template <class Stop>
  [[gnu::always_inline]] int64_t scan(const uint32_t* references, uint32_t reference_count, Stop&& stop) const {
    int64_t ref[kMapMaxReferences];
    uint32_t count = 0;
    for (uint32_t i = 0; i < reference_count; ++i) {
      bool repeated = false;
      for (uint32_t j = 0; j < count; ++j) repeated |= ref[j] == int64_t(references[i]);
      if (!repeated) ref[count++] = int64_t(references[i]);
    }
    const int64_t n = int64_t(input_count_);
    const uint64_t* const used = used_.data();
    auto unused = [&](int64_t index) __attribute__((always_inline)) {
      return uint32_t(~(used[uint64_t(index) >> 6] >> (uint64_t(index) & 63)) & 1u);
    };
    // Round 1's + side needs no runs: r_i + 1 is covered only by being a reference (used anyway).
    // It holds most hits (previous + 1, a neighbour + 1), so the runs are computed after it.
    for (uint32_t i = 0; i < count; ++i) {
      const int64_t candidate = ref[i] + 1;
      const int64_t slot = candidate < n ? candidate : ref[i];  // a reference is used: never fresh
      if (stop(candidate, unused(slot))) return candidate;
    }
    // The nearest other reference above and below each (at most 2D and 2D + 1 away: beyond
    // that they do not limit the runs).
    int64_t gap_up[kMapMaxReferences], gap_down[kMapMaxReferences];
    for (uint32_t i = 0; i < count; ++i) {
      gap_up[i] = 2 * int64_t(kMapMaxDistance);
      gap_down[i] = 2 * int64_t(kMapMaxDistance) + 1;
    }
    for (uint32_t i = 0; i < count; ++i) {
      for (uint32_t j = i + 1; j < count; ++j) {
        const uint32_t above = ref[i] > ref[j] ? i : j, below = i + j - above;
        const int64_t gap = ref[above] - ref[below];
        gap_down[above] = std::min(gap_down[above], gap);
        gap_up[below] = std::min(gap_up[below], gap);
      }
    }
    int64_t up[kMapMaxReferences], down[kMapMaxReferences];
    int64_t longest = 0;
    for (uint32_t i = 0; i < count; ++i) {
      up[i] = std::min(gap_up[i] / 2, n - 1 - ref[i]);
      down[i] = std::min((gap_down[i] - 1) / 2, ref[i]);
      longest = std::max(longest, std::max(up[i], down[i]));
    }
    for (int64_t d = 1; d <= longest; ++d) {
      if (d > 1) {
        for (uint32_t i = 0; i < count; ++i) {
          const int64_t candidate = ref[i] + d;
          const int64_t slot = d <= up[i] ? candidate : ref[i];
          if (stop(candidate, unused(slot))) return candidate;
        }
      }
      for (uint32_t i = 0; i < count; ++i) {
        const int64_t candidate = ref[i] - d;
        const int64_t slot = d <= down[i] ? candidate : ref[i];
        if (stop(candidate, unused(slot))) return candidate;
      }
    }
    return -1;
  }

  uint64_t input_count_;
  std::vector<uint64_t> used_;
};

// The references of an entry: the previous first copy (when there is one), then the input
// indices of its earlier neighbours. Returns their number (<= kMapMaxReferences).
inline uint32_t map_references(int64_t previous, std::span<const uint32_t> earlier, const uint32_t* input_of,
                               uint32_t* references) {
  uint32_t count = 0;
  if (previous >= 0) references[count++] = uint32_t(previous);
  for (uint32_t u : earlier) references[count++] = input_of[u];
  return count;
}

// Version 6: the frontier of a walk through the output vertices (see the top of this file), as a
// doubly linked list in frontier order. Each use() costs the vertex's incident corners plus
// sorting its newly reached neighbours (n log n in their number), and a rank at most kMapMaxRank steps along the list,
// whatever the stream says. (The batches each use() reached, appended to one array and walked
// back past the entries of vertices used or reached again since, decoded 10 to 20 % more slowly.)
class FrontierWalk {
 public:
  static constexpr uint32_t kNone = 0xFFFFFFFFu;

  // `triangles`: output ids, every one below `vertex_count`; they must outlive the walk.
  FrontierWalk(std::span<const uint32_t> triangles, uint32_t vertex_count)
      : triangles_(triangles), first_(size_t(vertex_count) + 1, 0), nodes_(vertex_count) {
    // Incident triangles of each vertex (counting sort).
    const size_t corners = triangles.size() - triangles.size() % 3;
    for (size_t c = 0; c < corners; ++c) ++first_[triangles[c] + 1];
    for (uint32_t v = 0; v < vertex_count; ++v) first_[v + 1] += first_[v];
    incident_.resize(corners);
    std::vector<uint32_t> fill(first_.begin(), first_.end() - 1);
    for (size_t c = 0; c < corners; ++c) incident_[fill[triangles[c]]++] = uint32_t(c / 3);
  }

  bool used(uint32_t v) const { return nodes_[v].state == kUsed; }

  // v's rank in the frontier, or kNone when it is not among the first kMapMaxRank.
  uint32_t rank_of(uint32_t v) const {
    if (nodes_[v].state != kInFrontier) return kNone;
    uint32_t rank = 0;
    for (uint32_t at = head_; at != kNone && rank < kMapMaxRank; at = nodes_[at].next, ++rank) {
      if (at == v) return rank;
    }
    return kNone;
  }

  // The vertex of rank `rank`, or kNone when the frontier is shorter (or rank >= kMapMaxRank).
  uint32_t at_rank(uint32_t rank) const {
    if (rank >= kMapMaxRank) return kNone;
    uint32_t at = head_;
    for (; at != kNone && rank > 0; --rank) at = nodes_[at].next;
    return at;
  }

  // Marks v used (it must not be) and moves its unused neighbours to the front: more used
  // neighbours first, then lower ids.
  void use(uint32_t v) {
    if (nodes_[v].state == kInFrontier) unlink(v);
    nodes_[v].state = kUsed;
    batch_.clear();
    for (uint32_t i = first_[v]; i < first_[v + 1]; ++i) {
      const uint32_t* corner = &triangles_[size_t(incident_[i]) * 3];
      for (int k = 0; k < 3; ++k) {
        const uint32_t w = corner[k];
        Node& node = nodes_[w];
        if (node.state == kUsed || node.stamp == v + 1) continue;  // v itself, used, or met already
        node.stamp = v + 1;
        ++node.touches;
        if (node.state == kInFrontier) unlink(w);
        batch_.push_back(w);
      }
    }
    // `before` is a total order, so any sort gives the same batch. Insertion sort for the usual
    // handful of neighbours; a vertex of huge valence (a hostile stream can declare one) must not
    // cost the square of it.
    auto by_order = [this](uint32_t a, uint32_t b) { return before(a, b); };
    if (batch_.size() <= 32) {
      for (size_t i = 1; i < batch_.size(); ++i) {
        const uint32_t w = batch_[i];
        size_t at = i;
        for (; at > 0 && before(w, batch_[at - 1]); --at) batch_[at] = batch_[at - 1];
        batch_[at] = w;
      }
    } else {
      std::sort(batch_.begin(), batch_.end(), by_order);
    }
    for (size_t i = batch_.size(); i-- > 0;) push_front(batch_[i]);
  }

 private:
  static constexpr uint8_t kUntouched = 0, kInFrontier = 1, kUsed = 2;
  // One record per vertex (a use() reads and writes all of a neighbour's fields).
  struct Node {
    uint32_t next = kNone, previous = kNone;
    uint32_t touches = 0;  // used neighbours
    uint32_t stamp = 0;    // 1 + the vertex whose use() met it last (0: never)
    uint8_t state = kUntouched;
  };

  bool before(uint32_t a, uint32_t b) const {
    return nodes_[a].touches != nodes_[b].touches ? nodes_[a].touches > nodes_[b].touches : a < b;
  }
  void unlink(uint32_t v) {
    const uint32_t before = nodes_[v].previous, after = nodes_[v].next;
    (before == kNone ? head_ : nodes_[before].next) = after;
    if (after != kNone) nodes_[after].previous = before;
    nodes_[v].state = kUntouched;
  }
  void push_front(uint32_t v) {
    nodes_[v].previous = kNone;
    nodes_[v].next = head_;
    if (head_ != kNone) nodes_[head_].previous = v;
    head_ = v;
    nodes_[v].state = kInFrontier;
  }

  std::span<const uint32_t> triangles_;
  std::vector<uint32_t> first_;     // V + 1: offsets into incident_
  std::vector<uint32_t> incident_;  // triangles around each vertex
  std::vector<Node> nodes_;
  uint32_t head_ = kNone;
  std::vector<uint32_t> batch_;
};

// An entry's outcome: rank 0, another rank, or none of the candidates; the previous entry's is
// the context of the next.
class MapRankModel {
 public:
  static constexpr uint32_t kMiss = MapCandidates::kNone;  // what rank_of returns for it

  // rank < kMapMaxRank, or kMiss.
  void encode(entropy::RangeEncoder& encoder, uint32_t rank) {
    encoder.encode_bit(hit_[context_], rank != kMiss);
    if (rank != kMiss) {
      encoder.encode_bit(zero_[context_], rank != 0);
      if (rank != 0) {
        encoder.encode_bit(one_[context_], rank != 1);
        if (rank != 1) {
          const uint32_t value = rank - 2;
          const int width = int(std::bit_width(value));
          width_[context_].encode(encoder, uint32_t(width));
          if (width > 1) {
            encoder.encode_bit(mantissa_[width], int((value >> (width - 2)) & 1u));
            if (width > 2) encoder.encode_direct_bits(value & ((1u << (width - 2)) - 1u), width - 2);
          }
        }
      }
    }
    context_ = next_context(rank);
  }

  // A rank (unchecked against the candidates: at_rank fails beyond them) or kMiss.
  [[gnu::always_inline]] uint32_t decode(entropy::RangeDecoder& decoder) {
    uint32_t rank = kMiss;
    if (decoder.decode_bit(hit_[context_])) {
      rank = 0;
      if (decoder.decode_bit(zero_[context_])) {
        rank = 1;
        if (decoder.decode_bit(one_[context_])) {
          const int width = int(width_[context_].decode(decoder));
          uint32_t value = width == 0 ? 0u : 1u;
          if (width > 1) {
            value = (value << 1) | uint32_t(decoder.decode_bit(mantissa_[width]));
            if (width > 2) value = (value << (width - 2)) | decoder.decode_direct_bits(width - 2);
          }
          rank = 2 + value;
        }
      }
    }
    context_ = next_context(rank);
    return rank;
  }

 private:
  static constexpr int kContexts = 3;
  static constexpr int kWidthBits = 4;  // widths 0..15; ranks below kMapMaxRank need at most 10
  static_assert(kMapMaxRank <= (1u << 15));
  static uint32_t next_context(uint32_t rank) { return rank == 0 ? 0u : rank == kMiss ? 2u : 1u; }

  uint32_t context_ = 2;
  entropy::BitModel hit_[kContexts];
  entropy::BitModel zero_[kContexts];
  entropy::BitModel one_[kContexts];
  entropy::BitTreeModel<kWidthBits> width_[kContexts];
  entropy::BitModel mantissa_[1u << kWidthBits];
};

}  // namespace coddyac::connectivity
