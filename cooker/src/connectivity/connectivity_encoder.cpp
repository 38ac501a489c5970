// Connectivity encoder: any triangle list to the Edgebreaker stream described in
// runtime/src/connectivity/connectivity_decoder.cpp.
//
// The mesh is first made a closed manifold (manifold_cut.h); then the decoder's own
// TraversalBuilder is run with a Source that answers from the real mesh (Rossignac's CLERS rules:
// C when the tip vertex is new, else L/R/E/S by which neighbours were visited), so the encoder
// knows exactly which decoder corner stands for which mesh corner, and can check every zip.
#include <coddyac/cooker/connectivity_encoder.h>

#include "connectivity/connectivity_format.h"
#include "connectivity/edgebreaker_core.h"
#include "connectivity/manifold_cut.h"
#include "entropy/range_coder.h"

#include <algorithm>
#include <memory>
#include <string>

namespace coddyac::cooker {
namespace {

using coddyac::connectivity::MapRankModel;
using coddyac::connectivity::StreamModels;
using coddyac::connectivity::TraversalBuilder;
using connectivity::ClosedMesh;

// One decision of the traversal as the encoder took it; coded after the traversal, when it is
// known whether the stream can be "plain" (no veto, skip or explicit-partner decisions at all).
enum class Decision : uint8_t { start, symbol, skip, veto, veto_split_left, glue };
struct LoggedDecision {
  Decision kind;
  uint8_t value;  // the bit, or the CLERS symbol (+ 8 when its C makes a dummy vertex)
};
// An explicit partner (glue with value 1), in log order: the corner, coded below `limit`.
struct LoggedPartner {
  uint32_t partner;
  uint32_t limit;
};

// Answers the traversal's questions from the closed mesh and logs each answer.
class MeshSource {
 public:
  explicit MeshSource(const ClosedMesh& mesh)
      : mesh_(mesh),
        mesh_corner_(size_t(mesh.triangle_count) * 3),
        decoder_corner_(size_t(mesh.triangle_count) * 3),
        triangle_done_(mesh.triangle_count, 0),
        vertex_done_(mesh.vertex_input.size(), 0) {
    log_.reserve(size_t(mesh.triangle_count) * 2);
  }

  bool done(uint32_t mesh_triangle) const { return triangle_done_[mesh_triangle] != 0; }
  void set_next_start(uint32_t mesh_triangle) { next_start_ = mesh_triangle; }
  void set_hard_edges(const std::vector<uint8_t>* hard_edges) { hard_edges_ = hard_edges; }
  // Decoder corner -> mesh corner, complete once every triangle is traversed.
  const std::vector<uint32_t>& mesh_corner() const { return mesh_corner_; }
  // Mesh corner -> decoder corner, the inverse.
  const std::vector<uint32_t>& decoder_corner() const { return decoder_corner_; }
  const std::vector<LoggedDecision>& log() const { return log_; }
  const std::vector<LoggedPartner>& partners() const { return partners_; }
  uint32_t symbol_count(int symbol) const { return counts_[symbol]; }
  uint32_t vetoes() const { return vetoes_; }
  // True when every answer is the one a plain stream implies (see connectivity_decoder.cpp).
  bool plain() const { return !irregular_; }

  void start_run(uint32_t t) {
    triangle_done_[next_start_] = 1;
    for (uint32_t k = 0; k < 3; ++k) {
      mesh_corner_[3 * t + k] = 3 * next_start_ + k;
      decoder_corner_[3 * next_start_ + k] = 3 * t + k;
      vertex_done_[mesh_.corner_vertex[3 * next_start_ + k]] = 1;
    }
  }

  bool traverse_from_start(uint32_t t) {
    const bool go = !triangle_done_[mesh_.opposite[mesh_corner_[3 * t]] / 3];
    log_.push_back({Decision::start, uint8_t(go ? 1 : 0)});
    return go;
  }

  int symbol(uint32_t t, uint32_t gate) {
    using namespace coddyac::connectivity;
    const uint32_t tip = mesh_.opposite[mesh_corner_[gate]];
    mesh_corner_[3 * t] = tip;
    mesh_corner_[3 * t + 1] = next_corner(tip);
    mesh_corner_[3 * t + 2] = prev_corner(tip);
    decoder_corner_[tip] = 3 * t;
    decoder_corner_[next_corner(tip)] = 3 * t + 1;
    decoder_corner_[prev_corner(tip)] = 3 * t + 2;
    triangle_done_[tip / 3] = 1;
    int symbol;
    uint8_t dummy = 0;
    const uint32_t v = mesh_.corner_vertex[tip];
    if (!vertex_done_[v]) {
      vertex_done_[v] = 1;
      symbol = kSymbolC;
      dummy = mesh_.vertex_input[v] == connectivity::kHoleVertex ? 8 : 0;
    } else {
      const bool right_done = triangle_done_[mesh_.opposite[next_corner(tip)] / 3] != 0;
      const bool left_done = triangle_done_[mesh_.opposite[prev_corner(tip)] / 3] != 0;
      symbol = right_done ? (left_done ? kSymbolE : kSymbolR) : (left_done ? kSymbolL : kSymbolS);
    }
    log_.push_back({Decision::symbol, uint8_t(symbol + dummy)});
    ++counts_[symbol];
    return symbol;
  }

  bool skip_left(uint32_t gate) {
    const bool skip = triangle_done_[mesh_.opposite[mesh_corner_[gate]] / 3] != 0;
    log_.push_back({Decision::skip, uint8_t(skip ? 1 : 0)});
    irregular_ |= skip;
    return skip;
  }

  bool accept_zip(uint32_t free_zip, uint32_t passive, bool split_left) {
    const bool right = mesh_.opposite[mesh_corner_[free_zip]] == mesh_corner_[passive];
    log_.push_back({split_left ? Decision::veto_split_left : Decision::veto, uint8_t(right ? 0 : 1)});
    vetoes_ += right ? 0u : 1u;
    irregular_ |= right == split_left;
    return right;
  }

  // The real partner, if its triangle exists already (it is then necessarily still free).
  // Only offered for edges that plain zipping left unglued in a first pass (`hard_edges`): on a
  // genus-0 surface zipping finds every edge sooner or later.
  bool explicit_partner(uint32_t free_zip, uint32_t corner_limit, uint32_t& partner) {
    const uint32_t mesh_partner = mesh_.opposite[mesh_corner_[free_zip]];
    const bool known = hard_edges_ && triangle_done_[mesh_partner / 3] != 0 &&
                       ((*hard_edges_)[free_zip] || (*hard_edges_)[decoder_corner_[mesh_partner]]);
    irregular_ |= hard_edges_ != nullptr;
    if (!known) {
      log_.push_back({Decision::glue, 0});
      return false;
    }
    partner = decoder_corner_[mesh_partner];
    log_.push_back({Decision::glue, 1});
    partners_.push_back({partner, corner_limit});
    ++explicit_;
    return true;
  }
  uint32_t early_gluings() const { return explicit_; }

 private:
  const ClosedMesh& mesh_;
  std::vector<uint32_t> mesh_corner_;
  std::vector<uint32_t> decoder_corner_;
  std::vector<uint8_t> triangle_done_;
  std::vector<uint8_t> vertex_done_;
  std::vector<LoggedDecision> log_;
  std::vector<LoggedPartner> partners_;
  uint32_t next_start_ = 0;
  const std::vector<uint8_t>* hard_edges_ = nullptr;
  uint32_t counts_[5] = {};
  uint32_t vetoes_ = 0;
  uint32_t explicit_ = 0;
  bool irregular_ = false;
};

// Codes the logged traversal (stream parts 0 and 1): `plain` leaves out every decision that a
// plain stream implies.
void code_traversal(const std::vector<LoggedDecision>& log, const std::vector<LoggedPartner>& partners, bool plain, uint32_t holes, entropy::RangeEncoder& encoder,
                    StreamModels& models) {
  using namespace coddyac::connectivity;
  // C symbols between dummies, in stream order.
  std::vector<uint32_t> hole_gaps;
  uint32_t gap = 0;
  for (const LoggedDecision& d : log) {
    if (d.kind != Decision::symbol || (d.value & 7) != kSymbolC) continue;
    if (d.value & 8) {
      hole_gaps.push_back(gap);
      gap = 0;
    } else {
      ++gap;
    }
  }
  encoder.encode_direct_bits(plain ? 1 : 0, 1);
  models.hole_count.encode(encoder, holes);
  size_t next_gap = 0;
  size_t next_partner = 0;
  if (holes > 0) models.hole_gap.encode(encoder, hole_gaps[next_gap++]);
  for (const LoggedDecision& d : log) {
    switch (d.kind) {
      case Decision::start: encoder.encode_bit(models.traverse_start, d.value); break;
      case Decision::symbol:
        models.clers.encode(encoder, d.value & 7);
        if ((d.value & 8) && next_gap < hole_gaps.size()) models.hole_gap.encode(encoder, hole_gaps[next_gap++]);
        break;
      case Decision::skip:
        if (!plain) encoder.encode_bit(models.skip_left, d.value);
        break;
      case Decision::veto:
      case Decision::veto_split_left:
        if (!plain) encoder.encode_bit(models.zip_veto[d.kind == Decision::veto_split_left ? 1 : 0], d.value);
        break;
      case Decision::glue:
        if (plain) break;
        encoder.encode_bit(models.explicit_glue, d.value);
        if (d.value) {
          const LoggedPartner& p = partners[next_partner++];
          encoder.encode_direct_bits(p.partner, index_bits(p.limit));
        }
        break;
    }
  }
}

void put_u32(std::vector<uint8_t>& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(uint8_t(value >> (8 * i)));
}

Error internal(const std::string& what) {
  return make_error(ErrorCode::internal, "connectivity encoder: " + what);
}

}  // namespace

Result<std::vector<uint8_t>> encode_connectivity(std::span<const uint32_t> triangles, uint32_t vertex_count,
                                                 ConnectivityStats* stats) {
  using namespace coddyac::connectivity;
  const ConnectivityLimits limits;
  if (triangles.size() % 3 != 0) {
    return make_error(ErrorCode::invalid_argument,
                      "connectivity encoder: " + std::to_string(triangles.size()) + " indices is not whole triangles");
  }
  if (vertex_count > limits.max_vertices || triangles.size() / 3 > limits.max_triangles) {
    return make_error(ErrorCode::limit_exceeded, "connectivity encoder: mesh beyond ConnectivityLimits");
  }
  for (size_t i = 0; i < triangles.size(); ++i) {
    if (triangles[i] >= vertex_count) {
      return make_error(ErrorCode::invalid_argument, "connectivity encoder: index " + std::to_string(triangles[i]) +
                                                         " at " + std::to_string(i) + " is not below the vertex count " +
                                                         std::to_string(vertex_count));
    }
  }

  const ClosedMesh mesh = connectivity::build_closed_mesh(triangles, vertex_count);
  const uint32_t degenerates = uint32_t(mesh.degenerate.size() / 3);
  // The vertices the decoder will give: the cut mesh's (cut copies included, hole dummies not),
  // then every input vertex in no real triangle (isolated, or only in degenerate ones).
  std::vector<uint8_t> in_real_triangle(vertex_count, 0);
  uint64_t in_real_count = 0;
  for (uint32_t input : mesh.vertex_input) {
    if (input == connectivity::kHoleVertex || in_real_triangle[input]) continue;
    in_real_triangle[input] = 1;
    ++in_real_count;
  }
  const uint64_t decoded_vertices = (mesh.vertex_input.size() - mesh.holes) + (vertex_count - in_real_count);
  if (uint64_t(mesh.triangle_count) + degenerates > limits.max_triangles || decoded_vertices > limits.max_vertices) {
    return make_error(ErrorCode::limit_exceeded, "connectivity encoder: closing holes / cutting exceeds the limits");
  }

  // The traversal, run a second time when plain zipping leaves edges unglued (handles): then an
  // explicit partner is offered at the first failed zip of each of those edges.
  struct Pass {
    std::unique_ptr<MeshSource> source;
    std::unique_ptr<TraversalBuilder> builder;
  };
  auto traverse = [&](const std::vector<uint8_t>* hard_edges) -> std::unique_ptr<Pass> {
    auto pass = std::make_unique<Pass>();
    pass->source = std::make_unique<MeshSource>(mesh);
    pass->builder = std::make_unique<TraversalBuilder>(mesh.triangle_count);
    pass->source->set_hard_edges(hard_edges);
    // Runs start at the first untraversed triangle: real triangles come first in the closed mesh.
    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
      if (pass->source->done(t)) continue;
      pass->source->set_next_start(t);
      if (!pass->builder->run(*pass->source)) return nullptr;
    }
    if (pass->builder->triangle_count() != mesh.triangle_count) return nullptr;
    return pass;
  };
  std::unique_ptr<Pass> pass = traverse(nullptr);
  if (!pass) return internal("traversal does not cover the mesh");
  std::vector<uint8_t> hard_edges;
  const bool any_hard = !pass->builder->complete();
  if (any_hard) {
    const std::vector<int32_t>& glued = pass->builder->glue_table();
    for (uint32_t c = 0; c < 3 * mesh.triangle_count; ++c) hard_edges.push_back(glued[c] < 0 ? 1 : 0);
    pass = traverse(&hard_edges);
    if (!pass) return internal("traversal does not cover the mesh");
  }
  MeshSource& source = *pass->source;
  TraversalBuilder& builder = *pass->builder;
  const bool plain = !any_hard && source.plain();
  entropy::RangeEncoder encoder;
  StreamModels models;
  code_traversal(source.log(), source.partners(), plain, mesh.holes, encoder, models);

  // Edges the zips could not glue: explicit pairs.
  const uint32_t corners = 3 * mesh.triangle_count;
  const std::vector<uint32_t>& mesh_corner = source.mesh_corner();
  const std::vector<int32_t>& opposite = builder.glue_table();
  std::vector<uint32_t> pairs;
  if (!builder.complete()) {
    const std::vector<uint32_t>& decoder_corner = source.decoder_corner();
    for (uint32_t c = 0; c < corners; ++c) {
      if (opposite[c] >= 0) continue;
      const uint32_t d = decoder_corner[mesh.opposite[mesh_corner[c]]];
      if (d > c) pairs.insert(pairs.end(), {c, d});
    }
  }
  if (plain && !pairs.empty()) return internal("plain stream with explicit gluings");
  if (!plain) models.pair_count.encode(encoder, uint32_t(pairs.size() / 2));
  const int corner_bits = index_bits(corners);
  uint32_t previous_first = 0;
  for (size_t i = 0; i < pairs.size(); i += 2) {
    models.pair_gap.encode(encoder, pairs[i] - previous_first - (i > 0 ? 1u : 0u));
    encoder.encode_direct_bits(pairs[i + 1], corner_bits);
    previous_first = pairs[i];
    if (!builder.glue_free(pairs[i], pairs[i + 1])) return internal("explicit gluing of a glued edge");
  }
  if (!builder.complete()) return internal("edges left unglued");

  const size_t traversal_bytes = encoder.bytes_so_far();

  // Vertex map, in the decoder's output numbering (same functions as the decoder).
  uint32_t id_space = 0, vertex_total = 0;
  const std::vector<uint32_t>& corner_vertex = builder.resolve_vertices(id_space, vertex_total);
  if (vertex_total != mesh.vertex_input.size()) return internal("decoded corner table differs from the mesh");
  std::vector<uint32_t> mesh_vertex(id_space, 0xFFFFFFFFu);
  for (uint32_t c = 0; c < corners; ++c) {
    uint32_t& v = mesh_vertex[corner_vertex[c]];
    const uint32_t actual = mesh.corner_vertex[mesh_corner[c]];
    if (v == 0xFFFFFFFFu) v = actual;
    if (v != actual) return internal("decoded vertex spans two mesh vertices");
  }
  std::vector<uint32_t> order;
  if (mesh.holes > 0) {
    std::vector<uint8_t> state(mesh.triangle_count);
    for (uint32_t t = 0; t < mesh.triangle_count; ++t) {
      state[t] = mesh_corner[3 * t] / 3 >= mesh.real_triangle_count ? kHoleFan : kPending;
    }
    order.reserve(mesh.real_triangle_count);
    output_order(opposite, builder.run_starts(), state, [&](uint32_t t) { order.push_back(t); });
  }
  std::vector<uint32_t> output_vertex;
  const uint32_t output_vertices =
      number_output_vertices(corner_vertex, id_space, mesh.holes > 0 ? &order : nullptr, output_vertex);
  std::vector<uint32_t> output_input(output_vertices);
  for (uint32_t v = 0; v < id_space; ++v) {
    if (output_vertex[v] != kNoOutputId) output_input[output_vertex[v]] = mesh.vertex_input[mesh_vertex[v]];
  }
  std::vector<uint8_t> input_seen(vertex_count, 0);
  for (uint32_t input : output_input) {
    if (input == connectivity::kHoleVertex) return internal("dummy vertex in a real triangle");
  }
  const int input_bits = index_bits(vertex_count);
  // The output triangles (output ids, corners 1, 2, 0 as the decoder writes them), for the walk's
  // frontier.
  std::vector<uint32_t> output_triangles;
  output_triangles.reserve(size_t(mesh.real_triangle_count) * 3);
  auto add_output_triangle = [&](uint32_t t) {
    const uint32_t* v = &corner_vertex[size_t(t) * 3];
    for (uint32_t k : {1u, 2u, 0u}) output_triangles.push_back(output_vertex[v[k]]);
  };
  if (mesh.holes > 0) {
    for (uint32_t t : order) add_output_triangle(t);
  } else {
    for (uint32_t t = 0; t < mesh.triangle_count; ++t) add_output_triangle(t);
  }
  // The walk: output vertices in input order, copies of one input vertex by output id.
  std::vector<uint32_t> walk_order(output_vertices);
  for (uint32_t v = 0; v < output_vertices; ++v) walk_order[v] = v;
  std::stable_sort(walk_order.begin(), walk_order.end(),
                   [&](uint32_t a, uint32_t b) { return output_input[a] < output_input[b]; });
  coddyac::connectivity::FrontierWalk walk(output_triangles, output_vertices);
  int64_t walked_input = -1, previous = -1;
  for (uint32_t v : walk_order) {
    models.input_step.encode(encoder, uint32_t(int64_t(output_input[v]) - walked_input));
    walked_input = output_input[v];
    const uint32_t rank = walk.rank_of(v);
    models.vertex_rank.encode(encoder, rank);
    if (rank == MapRankModel::kMiss) models.vertex_step.encode(encoder, int32_t(int64_t(v) - previous - 1));
    walk.use(v);
    input_seen[output_input[v]] = 1;
    previous = v;
  }

  for (uint32_t i = 0; i < degenerates; ++i) {
    const uint32_t* d = &mesh.degenerate[size_t(i) * 3];
    encoder.encode_direct_bits(d[0], input_bits);
    encoder.encode_direct_bits(d[1] == d[0] ? 1 : 0, 1);
    if (d[1] != d[0]) encoder.encode_direct_bits(d[1], input_bits);
    const uint32_t third = d[2] == d[0] ? 0 : d[2] == d[1] ? 1 : 2;
    encoder.encode_direct_bits(third, 2);
    if (third == 2) encoder.encode_direct_bits(d[2], input_bits);
    input_seen[d[0]] = input_seen[d[1]] = input_seen[d[2]] = 1;
  }
  uint32_t isolated = 0;
  for (uint32_t i = 0; i < vertex_count; ++i) isolated += input_seen[i] ? 0u : 1u;
  for (uint32_t left = isolated; left > 0;) {
    const int chunk = int(std::min<uint32_t>(left, 32));
    encoder.encode_direct_bits(uint32_t((uint64_t(1) << chunk) - 1), chunk);
    left -= uint32_t(chunk);
  }

  std::vector<uint8_t> out;
  out.reserve(kHeaderSize + encoder.bytes_so_far() + 8);
  out.insert(out.end(), {kMagic[0], kMagic[1], kMagic[2], kVersion});
  put_u32(out, vertex_count);
  put_u32(out, mesh.triangle_count);
  put_u32(out, degenerates);
  const std::vector<uint8_t> payload = encoder.finish();
  out.insert(out.end(), payload.begin(), payload.end());

  if (stats) {
    *stats = ConnectivityStats{};
    stats->components = uint32_t(builder.run_starts().size());
    stats->handles = uint32_t(pairs.size() / 2) + source.early_gluings();
    stats->holes = mesh.holes;
    stats->cut_vertices = mesh.cut_vertices;
    std::vector<uint8_t> used(vertex_count, 0);
    for (uint32_t input : mesh.vertex_input) {
      if (input != connectivity::kHoleVertex) used[input] = 1;
    }
    for (uint32_t input : mesh.degenerate) used[input] = 1;
    for (uint32_t i = 0; i < vertex_count; ++i) stats->isolated_vertices += used[i] ? 0u : 1u;
    const int symbol_order[5] = {kSymbolC, kSymbolL, kSymbolE, kSymbolR, kSymbolS};
    for (int i = 0; i < 5; ++i) stats->clers_counts[i] = source.symbol_count(symbol_order[i]);
    stats->bytes = out.size();
    stats->traversal_bytes = traversal_bytes;
    stats->vertex_map_bytes = payload.size() - traversal_bytes;
    stats->zip_vetoes = source.vetoes();
    stats->explicit_gluings = uint32_t(pairs.size() / 2) + source.early_gluings();
    const size_t input_triangles = triangles.size() / 3;
    stats->total_bits_per_triangle = input_triangles ? double(out.size()) * 8.0 / double(input_triangles) : 0.0;
    stats->bits_per_triangle = input_triangles ? double(traversal_bytes) * 8.0 / double(input_triangles) : 0.0;
    stats->vertex_map_bits_per_vertex = vertex_count ? double(stats->vertex_map_bytes) * 8.0 / double(vertex_count) : 0.0;
  }
  return out;
}

}  // namespace coddyac::cooker
