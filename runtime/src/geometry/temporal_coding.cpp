#include "geometry/geometry_format.h"

namespace coddyac::geometry {

void encode_temporal_vector(entropy::RangeEncoder& encoder, entropy::BitModel& predictor_model,
                            entropy::IntegerModel& model, std::span<const int32_t> values,
                            TemporalPredictor predictor) {
  encoder.encode_bit(predictor_model, predictor == TemporalPredictor::linear ? 1 : 0);
  for (size_t i = 0; i < values.size(); ++i)
    model.encode(encoder, int32_t(int64_t(values[i]) - predict_in_time(values.data(), i, predictor)));
}

void decode_temporal_vector(entropy::RangeDecoder& decoder, entropy::BitModel& predictor_model,
                            entropy::IntegerModel& model, std::span<int32_t> values) {
  TemporalPredictor predictor =
      decoder.decode_bit(predictor_model) ? TemporalPredictor::linear : TemporalPredictor::previous;
  for (size_t i = 0; i < values.size(); ++i) {
    int64_t value = predict_in_time(values.data(), i, predictor) + model.decode(decoder);
    if (value > kMaxQuantized || value < -kMaxQuantized) {
      decoder.mark_corrupt();
      value = 0;
    }
    values[i] = int32_t(value);
  }
}

}  // namespace coddyac::geometry
