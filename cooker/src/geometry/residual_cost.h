// Bit costs of residuals under the coder's current adaptive models (geometry/residual_coding.h),
// for the rate-distortion choices of the quantizer. The cost sink reads the same probabilities
// the range coder would use; the update sink moves the models exactly as coding would.
#pragma once

#include "geometry/residual_coding.h"

#include <array>
#include <cmath>
#include <cstdint>

namespace coddyac::cooker::geometry_detail {

// -log2(p / 2^16) for p in steps of 16 (the models' probabilities never reach 0 or 2^16).
inline const std::array<float, 4097>& bit_cost_table() {
  static const std::array<float, 4097> table = [] {
    std::array<float, 4097> t{};
    for (int i = 0; i <= 4096; ++i) t[size_t(i)] = float(-std::log2(std::max(i, 1) * 16.0 / 65536.0));
    return t;
  }();
  return table;
}

struct CostSink {
  const std::array<float, 4097>& table = bit_cost_table();
  float bits = 0.0f;
  void bit(entropy::BitModel& model, int b) {
    uint32_t p0 = model.probability_of_zero();
    bits += table[(b ? (65536u - p0) : p0) >> 4];
  }
  void direct(uint32_t, int count) { bits += float(count); }
};

struct UpdateSink {
  void bit(entropy::BitModel& model, int b) { model.update(b); }
  void direct(uint32_t, int) {}
};

// Cost in bits of coding `r` now; the models are not changed (code_residual only reads them
// through CostSink, the const_cast never writes).
inline float residual_cost(const geometry::ResidualModel& model, int context, int32_t r, int shift,
                           int sign_context = 0) {
  CostSink sink;
  geometry::code_residual(sink, const_cast<geometry::ResidualModel&>(model), context, r, shift, sign_context);
  return sink.bits;
}

inline void update_residual_model(geometry::ResidualModel& model, int context, int32_t r, int shift,
                                  int sign_context = 0) {
  UpdateSink sink;
  geometry::code_residual(sink, model, context, r, shift, sign_context);
}

}  // namespace coddyac::cooker::geometry_detail
