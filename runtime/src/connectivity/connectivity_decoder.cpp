// Connectivity decoder: Edgebreaker (CLERS) bitstream to triangles in traversal order.
//
// Stream layout (version 6; 5, still decoded, coded the vertex map in output order, as in 3
// below; 4 predicted it from the triangle of first appearance only, 3 had the range coder's
// earlier adaptation rates, 2 a two-tree residual class)
// -------------------------------------------------------------------------------------
//   bytes 0..2   magic "EBK"
//   byte  3      version (6, or 5)
//   bytes 4..7   input vertex count n            (little-endian u32)
//   bytes 8..11  traversal triangle count T      (real triangles + hole fan triangles)
//   bytes 12..15 degenerate triangle count D     (triangles with a repeated index, kept aside)
//   bytes 16..   one range-coded payload (entropy/range_coder.h), in this order:
//     0. one direct bit "plain": the traversal needs no zip vetoes (except onto S left edges,
//        which are then always refused), no skips and no explicit gluings (every mesh without
//        handles); then the number H of hole dummy vertices and, when H > 0, the number of C
//        symbols before the first dummy.
//     1. runs, until T triangles exist. Each run: its start triangle, one bit "traverse"
//        (StreamModels::traverse_start), then the Edgebreaker traversal as the decisions of
//        TraversalBuilder (edgebreaker_core.h) in the order it asks for them: a CLERS symbol per
//        triangle (context: the two previous symbols); after the C that creates a dummy vertex
//        (the vertex that closes a hole: the encoder fans every boundary loop to one dummy; its
//        triangles are dropped here), the count of C symbols to the next dummy. Unless "plain":
//        a veto bit per proposed zip (context: onto an S left edge or not), per failed zip a bit
//        "explicit partner" and then the partner corner (index_bits(3 * triangles so far) direct
//        bits: this is how handles are coded), a skip bit per S left gate taken from the stack
//        while still unglued.
//     2. unless "plain": explicit gluings of the edges still free after the traversal (handles
//        the zips could not find): count P, then P pairs (first corner as gap from the previous
//        first corner + 1, second corner in index_bits(3T) direct bits).
//     3. the vertex map (decoded vertex -> input vertex) of the vertices of the output triangles
//        (numbered as below; each triangle's corners 1, 2, 0), as a walk through them in input
//        order (cut copies of an input vertex by output id): per vertex, the step of the input
//        index from the previous one (InputStepModel: 1, 0 for another copy, 2 or more past input
//        vertices in no output triangle; the first from -1), then the vertex: its rank in the
//        frontier of vertex_map_prediction.h (FrontierWalk), or "none of them" (MapRankModel) and
//        its output id minus (the previous vertex's + 1) (ResidualModel).
//        Version 5: one entry per vertex in output order: the count of cut copies, then per
//        vertex, when that count is not 0, a bit "cut copy" (then the input index in
//        index_bits(n) direct bits); a first copy of an input vertex is its rank among the
//        candidates of vertex_map_prediction.h (from the previous first copy and the vertex's
//        neighbours numbered before it), or "none of them" (MapRankModel) and its index minus
//        (previous first copy + 1) (ResidualModel).
//     4. D degenerate triangles: first index (index_bits(n) direct bits), one direct bit "second
//        equals first" (else its index), two direct bits for the third (0: equals first, 1: equals
//        second, 2: own index follows).
//     5. one direct bit 1 per isolated input vertex (in no triangle): they are implied, but this
//        makes each cost a bit, so the vertex count is bounded by the bytes present.
// Output: the real triangles in traversal order (a triangle whose neighbours all come later is
// held back until one of them is out, so every triangle but a component's first shares an edge
// with an earlier one), then the degenerate triangles; vertices numbered by first appearance;
// input vertices used by no triangle last, in increasing order.
#include "connectivity/connectivity_format.h"
#include "connectivity/edgebreaker_core.h"
#include "entropy/range_coder.h"

#include <coddyac/connectivity.h>

#include <algorithm>
#include <string>

namespace coddyac {
namespace {

using connectivity::StreamModels;
using connectivity::TraversalBuilder;

uint32_t read_u32(std::span<const uint8_t> bytes, size_t offset) {
  return uint32_t(bytes[offset]) | uint32_t(bytes[offset + 1]) << 8 | uint32_t(bytes[offset + 2]) << 16 |
         uint32_t(bytes[offset + 3]) << 24;
}

// The decisions of the traversal, read from the stream.
struct StreamSource {
  entropy::RangeDecoder& decoder;
  StreamModels& models;
  bool plain = false;
  uint32_t holes_left = 0;
  uint32_t c_until_hole = 0;
  std::vector<uint32_t> dummy_corners;  // tip corner of each C that made a dummy vertex

  void start_run(uint32_t) {}
  bool traverse_from_start(uint32_t) { return decoder.decode_bit(models.traverse_start) != 0; }
  int symbol(uint32_t triangle, uint32_t) {
    const int symbol = models.clers.decode(decoder);
    if (symbol == connectivity::kSymbolC && holes_left > 0) {
      if (c_until_hole == 0) {
        dummy_corners.push_back(3 * triangle);
        if (--holes_left > 0) c_until_hole = models.hole_gap.decode(decoder);
      } else {
        --c_until_hole;
      }
    }
    return symbol;
  }
  bool skip_left(uint32_t) { return !plain && decoder.decode_bit(models.skip_left) != 0; }
  bool accept_zip(uint32_t, uint32_t, bool split_left) {
    if (plain) return !split_left;
    return decoder.decode_bit(models.zip_veto[split_left ? 1 : 0]) == 0;
  }
  bool explicit_partner(uint32_t, uint32_t corner_limit, uint32_t& partner) {
    if (plain || !decoder.decode_bit(models.explicit_glue)) return false;
    partner = decoder.decode_direct_bits(connectivity::index_bits(corner_limit));
    return true;
  }
};

Error corrupt(const std::string& what) { return make_error(ErrorCode::corrupt, "connectivity: " + what); }

constexpr uint32_t kUnset = 0xFFFFFFFFu;
constexpr uint32_t kDummyId = 0xFFFFFFFEu;

// What the output numbering reads: the finished traversal.
struct MapInput {
  const uint32_t* corner_vertex;  // resolved vertex of every corner
  uint32_t* output_vertex;        // per resolved vertex: kNoOutputId, kDummyId; gets the output ids
  const std::vector<int32_t>* glued;  // the glue table when there are hole fans (else null)
  const std::vector<uint32_t>* run_starts;
  std::vector<uint8_t>* state;    // per triangle: kHoleFan or kPending (hole fans only)
  uint32_t triangles;
};

// 3a. Writes the output triangles (corners 1, 2, 0) at `written` (advanced past them), numbering
// vertices by first appearance (output_vertex). Returns the number of output vertices, at most the
// number of resolved vertices (each is numbered once).
uint32_t number_output(const MapInput& in, uint32_t*& written) {
  using namespace connectivity;
  const uint32_t* const corner_vertex = in.corner_vertex;
  uint32_t* const output_vertex = in.output_vertex;
  uint32_t mapped = 0;
  uint32_t* out = written;
  // Branch-free: whether a corner brings a new vertex is about as unpredictable as the CLERS symbols.
  auto number = [&](uint32_t v) __attribute__((always_inline)) {
    const uint32_t id = output_vertex[v];
    const uint32_t fresh = id == kNoOutputId ? 1u : 0u;
    output_vertex[v] = fresh ? mapped : id;
    mapped += fresh;
    return output_vertex[v];
  };
  auto write_triangle = [&](uint32_t t) __attribute__((always_inline)) {
    const uint32_t* v = &corner_vertex[size_t(t) * 3];
    out[0] = number(v[1]);
    out[1] = number(v[2]);
    out[2] = number(v[0]);
    out += 3;
  };
  if (in.glued) {
    output_order(*in.glued, *in.run_starts, *in.state, write_triangle);
  } else {
    for (uint32_t t = 0; t < in.triangles; ++t) write_triangle(t);
  }
  written = out;
  return mapped;
}

// 3b. The vertex map entries of the `count` output vertices (input_of), predicted from their
// earlier neighbours. `seen` marks the input vertices used. Returns the index of the first invalid
// entry, or `count`. The decoder is copied into a local whose address never leaves this function,
// so that its state stays in registers.
[[gnu::noinline]] uint32_t decode_map_entries(entropy::RangeDecoder& shared_decoder, StreamModels& models,
                                              const connectivity::EarlierNeighbours& neighbours, uint32_t count,
                                              uint32_t input_vertices, uint32_t cuts, uint8_t* const seen,
                                              uint32_t* const input_of, uint32_t& cuts_seen) {
  using namespace connectivity;
  entropy::RangeDecoder decoder = shared_decoder;
  const int input_bits = index_bits(input_vertices);
  MapCandidates candidates(input_vertices);
  int64_t previous = -1;
  uint32_t i = 0;
  for (; i < count; ++i) {
    if (cuts != 0 && decoder.decode_bit(models.vertex_cut)) {
      const uint32_t index = decoder.decode_direct_bits(input_bits);
      if (index >= input_vertices || !seen[index] || ++cuts_seen > cuts) break;
      input_of[i] = index;
      continue;
    }
    const uint32_t rank = models.vertex_rank.decode(decoder);
    int64_t index;
    if (rank != MapRankModel::kMiss) {
      // Neighbours have lower output ids: their entries are decoded already.
      uint32_t references[kMapMaxReferences];
      const uint32_t reference_count = map_references(previous, neighbours.of(i), input_of, references);
      const uint32_t found = candidates.at_rank(references, reference_count, rank);
      if (found == MapCandidates::kNone) break;
      index = found;
    } else {
      index = previous + 1 + models.vertex_step.decode(decoder);
    }
    if (index < 0 || index >= int64_t(input_vertices) || candidates.used(uint32_t(index))) break;
    candidates.use(uint32_t(index));
    seen[size_t(index)] = 1;
    previous = index;
    input_of[i] = uint32_t(index);
  }
  shared_decoder = decoder;
  return i;
}

// 3b, version 6. The walk through the `count` output vertices in input order (input_of), each from
// the frontier of those before it. `seen` marks the input vertices used. Returns the number of
// steps decoded (`count` unless a step was invalid); `copies` counts the steps that stayed on
// the same input vertex.
[[gnu::noinline]] uint32_t decode_map_walk(entropy::RangeDecoder& shared_decoder, StreamModels& models,
                                           connectivity::FrontierWalk& walk, uint32_t count, uint32_t input_vertices,
                                           uint8_t* const seen, uint32_t* const input_of, uint32_t& copies) {
  using namespace connectivity;
  entropy::RangeDecoder decoder = shared_decoder;
  int64_t input = -1, previous = -1;
  uint32_t i = 0;
  for (; i < count; ++i) {
    const uint64_t step = models.input_step.decode(decoder);
    if (step == 0 && i == 0) break;
    input += int64_t(step);
    if (input >= int64_t(input_vertices)) break;
    const uint32_t rank = models.vertex_rank.decode(decoder);
    int64_t vertex;
    if (rank != MapRankModel::kMiss) {
      const uint32_t found = walk.at_rank(rank);
      if (found == FrontierWalk::kNone) break;
      vertex = found;
    } else {
      vertex = previous + 1 + models.vertex_step.decode(decoder);
      if (vertex < 0 || vertex >= int64_t(count) || walk.used(uint32_t(vertex))) break;
    }
    walk.use(uint32_t(vertex));
    copies += step == 0 ? 1u : 0u;
    seen[size_t(input)] = 1;
    input_of[size_t(vertex)] = uint32_t(input);
    previous = vertex;
  }
  shared_decoder = decoder;
  return i;
}

}  // namespace

Result<ConnectivityHeader> read_connectivity_header(std::span<const uint8_t> bytes, const ConnectivityLimits& limits) {
  using namespace connectivity;
  if (bytes.size() < kHeaderSize) {
    return make_error(ErrorCode::truncated, "connectivity: " + std::to_string(bytes.size()) +
                                                " bytes, the header alone needs " + std::to_string(kHeaderSize));
  }
  if (bytes[0] != kMagic[0] || bytes[1] != kMagic[1] || bytes[2] != kMagic[2]) return corrupt("bad magic");
  if (bytes[3] < kOldestVersion || bytes[3] > kVersion) {
    return make_error(ErrorCode::unsupported, "connectivity: stream version " + std::to_string(bytes[3]));
  }
  ConnectivityHeader header;
  header.input_vertex_count = read_u32(bytes, 4);
  header.traversal_triangles = read_u32(bytes, 8);
  header.degenerate_triangles = read_u32(bytes, 12);
  const uint32_t input_vertices = header.input_vertex_count;
  const uint32_t triangles = header.traversal_triangles;
  const uint32_t degenerates = header.degenerate_triangles;
  const uint64_t payload_bytes = bytes.size() - kHeaderSize + 8;
  if (input_vertices > limits.max_vertices) {
    return make_error(ErrorCode::limit_exceeded, "connectivity: " + std::to_string(input_vertices) +
                                                     " vertices, limit " + std::to_string(limits.max_vertices));
  }
  if (header.max_triangle_count() > limits.max_triangles) {
    return make_error(ErrorCode::limit_exceeded, "connectivity: " + std::to_string(header.max_triangle_count()) +
                                                     " triangles, limit " + std::to_string(limits.max_triangles));
  }
  if (uint64_t(triangles) > payload_bytes * kMaxTrianglesPerByte || uint64_t(degenerates) > payload_bytes * 4) {
    return make_error(ErrorCode::truncated, "connectivity: " + std::to_string(bytes.size() - kHeaderSize) +
                                                " payload bytes cannot hold the declared triangle counts");
  }
  // Vertices are in triangles or isolated, and each isolated vertex costs a bit.
  if (uint64_t(input_vertices) > 3 * (uint64_t(triangles) + degenerates) + payload_bytes * kMaxIsolatedPerByte) {
    return make_error(ErrorCode::truncated, "connectivity: " + std::to_string(bytes.size() - kHeaderSize) +
                                                " payload bytes cannot hold " + std::to_string(input_vertices) +
                                                " vertices over " + std::to_string(header.max_triangle_count()) +
                                                " triangles");
  }
  if (triangles > 0 && input_vertices < 3) return corrupt("triangles over fewer than 3 vertices");
  if (degenerates > 0 && input_vertices == 0) return corrupt("degenerate triangles without vertices");
  return header;
}

Result<DecodedConnectivity> decode_connectivity(std::span<const uint8_t> bytes, const ConnectivityLimits& limits) {
  using namespace connectivity;
  auto header = read_connectivity_header(bytes, limits);
  if (!header) return header.error();
  const uint32_t input_vertices = header->input_vertex_count;
  const uint32_t triangles = header->traversal_triangles;
  const uint32_t degenerates = header->degenerate_triangles;
  const std::span<const uint8_t> payload = bytes.subspan(kHeaderSize);

  entropy::RangeDecoder decoder(payload);
  StreamModels models;

  StreamSource source{decoder, models, false, 0, 0, {}};
  source.plain = decoder.decode_direct_bits(1) != 0;
  source.holes_left = models.hole_count.decode(decoder);
  if (source.holes_left > triangles) return corrupt("more holes than triangles");
  if (source.holes_left > 0) source.c_until_hole = models.hole_gap.decode(decoder);
  if (decoder.failed()) return corrupt("stream ends in its flags");

  // 1. The traversal.
  // Room up front for the triangles of streams down to 1/16 bit per triangle (more only as they
  // are decoded): allocation stays proportional to the bytes for streams that fail early, and
  // regular meshes (the UV sphere takes 1/12 bit) do not pay for moving the tables while they
  // grow (on every decode glibc then hands the heap back to the system and faults it in again).
  TraversalBuilder builder(triangles, uint32_t(std::min<uint64_t>(triangles, 128 * uint64_t(payload.size()) + 1024)));
  while (builder.triangle_count() < triangles) {
    if (!builder.run(source) || decoder.failed()) return corrupt("traversal needs more triangles than declared");
  }
  if (decoder.failed()) return corrupt("traversal symbols run past the end of the data");
  if (source.holes_left > 0) return corrupt("fewer dummy vertices than declared holes");
  const uint32_t corners = 3 * triangles;

  // 2. Explicit gluings.
  const uint32_t pairs = source.plain ? 0 : models.pair_count.decode(decoder);
  if (decoder.failed() || pairs > corners / 2) return corrupt("bad count of explicit edge gluings");
  const int corner_bits = index_bits(corners);
  uint64_t first = 0;
  for (uint32_t i = 0; i < pairs; ++i) {
    first += models.pair_gap.decode(decoder) + (i > 0 ? 1u : 0u);
    const uint32_t second = decoder.decode_direct_bits(corner_bits);
    if (decoder.failed() || first >= corners || !builder.glue_free(uint32_t(first), second)) {
      return corrupt("explicit gluing " + std::to_string(i) + " is invalid");
    }
  }
  if (!builder.complete()) return corrupt("edges left unglued after the traversal");
  const std::vector<int32_t>& opposite = builder.glue_table();
  uint32_t id_space = 0, vertex_count = 0;
  const std::vector<uint32_t>& corner_vertex = builder.resolve_vertices(id_space, vertex_count);

  // Output ids of the vertices, in the id buffer: kNoOutputId until numbered, kDummyId for the
  // hole dummies (any triangle on one is a hole fan triangle, dropped).
  std::vector<uint32_t>& output_vertex = builder.id_buffer();
  std::fill(output_vertex.begin(), output_vertex.end(), kNoOutputId);
  const bool has_hole_fans = !source.dummy_corners.empty();
  std::vector<uint8_t> state;
  uint32_t real_triangles = triangles;
  if (has_hole_fans) {
    for (uint32_t corner : source.dummy_corners) output_vertex[corner_vertex[corner]] = kDummyId;
    state.resize(triangles);
    for (uint32_t t = 0; t < triangles; ++t) {
      const uint32_t* v = &corner_vertex[size_t(t) * 3];
      // Bitwise on purpose: no branch per corner.
      const bool fan = (int(output_vertex[v[0]] == kDummyId) | int(output_vertex[v[1]] == kDummyId) |
                        int(output_vertex[v[2]] == kDummyId)) != 0;
      state[t] = fan ? kHoleFan : kPending;
      real_triangles -= fan ? 1u : 0u;
    }
  }

  // 3. The output triangles and the vertex map.
  const bool walk_map = bytes[3] >= 6;
  const uint32_t cuts = walk_map ? 0 : models.cut_count.decode(decoder);
  if (decoder.failed() || cuts > vertex_count) return corrupt("bad count of cut vertex copies");
  DecodedConnectivity out;
  out.input_vertex_count = input_vertices;
  out.triangles.resize((size_t(real_triangles) + degenerates) * 3);
  std::vector<uint8_t> input_seen(input_vertices, 0);
  const int input_bits = index_bits(input_vertices);
  const MapInput map{corner_vertex.data(), output_vertex.data(), has_hole_fans ? &opposite : nullptr,
                     &builder.run_starts(), &state, triangles};
  uint32_t* written = out.triangles.data();
  const uint32_t mapped = number_output(map, written);
  out.input_vertex.resize(mapped);
  uint32_t cuts_seen = 0;
  if (walk_map) {
    connectivity::FrontierWalk walk({out.triangles.data(), written}, mapped);
    const uint32_t decoded = decode_map_walk(decoder, models, walk, mapped, input_vertices, input_seen.data(),
                                             out.input_vertex.data(), cuts_seen);
    if (decoded < mapped) return corrupt("vertex map step " + std::to_string(decoded) + " is invalid");
    if (decoder.failed()) return corrupt("vertex map runs past the end of the data");
  } else {
    const connectivity::EarlierNeighbours neighbours({out.triangles.data(), written}, mapped);
    const uint32_t decoded = decode_map_entries(decoder, models, neighbours, mapped, input_vertices, cuts,
                                                input_seen.data(), out.input_vertex.data(), cuts_seen);
    if (decoded < mapped) return corrupt("vertex map entry " + std::to_string(decoded) + " is invalid");
    if (decoder.failed()) return corrupt("vertex map runs past the end of the data");
    if (cuts_seen != cuts) return corrupt("fewer cut vertex copies than declared");
  }
  const uint32_t output_vertices = uint32_t(out.input_vertex.size());
  // Input vertices marked in input_seen: each first copy marked one (cut copies name marked ones).
  uint32_t seen_count = mapped - cuts_seen;

  // 4. Degenerate triangles, over the first decoded copy of each input vertex.
  std::vector<uint32_t> decoded_of_input;
  if (degenerates > 0) {
    decoded_of_input.assign(input_vertices, kUnset);
    for (uint32_t d = output_vertices; d-- > 0;) decoded_of_input[out.input_vertex[d]] = d;
  }
  auto decoded_of = [&](uint32_t input) {
    seen_count += input_seen[input] ? 0u : 1u;
    input_seen[input] = 1;
    if (decoded_of_input[input] == kUnset) {
      decoded_of_input[input] = uint32_t(out.input_vertex.size());
      out.input_vertex.push_back(input);
    }
    return decoded_of_input[input];
  };
  for (uint32_t i = 0; i < degenerates; ++i) {
    uint32_t d[3];
    d[0] = decoder.decode_direct_bits(input_bits);
    d[1] = decoder.decode_direct_bits(1) ? d[0] : decoder.decode_direct_bits(input_bits);
    const uint32_t third = decoder.decode_direct_bits(2);
    d[2] = third == 0 ? d[0] : third == 1 ? d[1] : decoder.decode_direct_bits(input_bits);
    if (third == 3 || d[0] >= input_vertices || d[1] >= input_vertices || d[2] >= input_vertices) {
      return corrupt("degenerate triangle " + std::to_string(i) + " is invalid");
    }
    if (decoder.failed()) return corrupt("degenerate triangles run past the end of the data");
    for (uint32_t k = 0; k < 3; ++k) *written++ = decoded_of(d[k]);
  }

  // 5. Isolated vertices: one bit each, then in increasing order at the end of the map.
  const uint32_t isolated = input_vertices - seen_count;
  for (uint32_t left = isolated; left > 0;) {
    const int chunk = int(std::min<uint32_t>(left, 32));
    if (decoder.decode_direct_bits(chunk) != uint32_t((uint64_t(1) << chunk) - 1) || decoder.failed()) {
      return corrupt("isolated vertices missing from the data");
    }
    left -= uint32_t(chunk);
  }
  if (isolated > 0) {
    out.input_vertex.reserve(out.input_vertex.size() + isolated);
    for (uint32_t i = 0; i < input_vertices; ++i) {
      if (!input_seen[i]) out.input_vertex.push_back(i);
    }
  }
  if (out.input_vertex.size() > limits.max_vertices) {
    return make_error(ErrorCode::limit_exceeded, "connectivity: " + std::to_string(out.input_vertex.size()) +
                                                     " decoded vertices, limit " + std::to_string(limits.max_vertices));
  }
  // The decoder reads exactly the bytes the encoder wrote: anything else is a damaged stream.
  if (decoder.bytes_consumed() != payload.size())
    return corrupt(std::to_string(payload.size() - std::min(payload.size(), decoder.bytes_consumed())) +
                   " bytes after the stream");
  return out;
}

}  // namespace coddyac
