// The error every codec is judged by: the cooker's KG error (same definition as the cook tool
// reports) and the largest single vertex displacement.
#include "bench_run.h"

#include <coddyac/cooker/geometry_encoder.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace coddyac::bench {

ErrorMeasure measure_error(const BenchInput& input, std::span<const float> decoded) {
  // Coded order: expand to source order first (a gather, as a renderer of the peers would do).
  std::vector<float> expanded;
  const size_t S = input.source_vertex_count, V = input.vertex_count;
  if (decoded.size() != input.source_positions.size()) {
    expanded.resize(input.source_positions.size());
    for (size_t f = 0; f < input.frame_count; ++f) {
      for (size_t s = 0; s < S; ++s) {
        for (size_t k = 0; k < 3; ++k) expanded[(f * S + s) * 3 + k] = decoded[(f * V + input.source_to_coded[s]) * 3 + k];
      }
    }
    decoded = expanded;
  }
  ErrorMeasure measure;
  measure.kg_error_percent = cooker::kg_error_percent(input.source_positions, decoded, input.source_vertex_count,
                                                      input.frame_count);
  double max_squared = 0.0;
  for (size_t i = 0; i + 2 < input.source_positions.size(); i += 3) {
    double squared = 0.0;
    for (size_t k = 0; k < 3; ++k) {
      double d = double(input.source_positions[i + k]) - double(decoded[i + k]);
      squared += d * d;
    }
    max_squared = std::max(max_squared, squared);
  }
  measure.max_error = std::sqrt(max_squared);
  return measure;
}

}  // namespace coddyac::bench
