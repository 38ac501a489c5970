#include "entropy/range_coder.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace coddyac::entropy {
namespace {

// The bits through one adaptive model.
std::vector<uint8_t> encode_bits(const std::vector<int>& bits) {
  RangeEncoder encoder;
  BitModel model;
  for (int bit : bits) encoder.encode_bit(model, bit);
  return encoder.finish();
}

TEST(RangeCoder, BitsRoundTripExactlyWithSkewedAndUniformStatistics) {
  std::mt19937 rng(1234);
  std::vector<int> bits(200000);
  for (size_t i = 0; i < bits.size(); ++i) bits[i] = (rng() % 100) < (i < 100000 ? 3 : 50);
  const std::vector<uint8_t> bytes = encode_bits(bits);

  RangeDecoder decoder(bytes);
  BitModel decode_model;
  for (size_t i = 0; i < bits.size(); ++i) ASSERT_EQ(decoder.decode_bit(decode_model), bits[i]) << "bit " << i;
  EXPECT_FALSE(decoder.failed());
  EXPECT_EQ(decoder.bytes_consumed(), bytes.size());
}

TEST(RangeCoder, SkewedBitsCompressNearTheirEntropy) {
  // 3% ones: entropy is 0.194 bits per bit; an adaptive coder should stay within 12% of it (the
  // rates are set for the non-stationary statistics of real streams: faster adaptation costs a
  // little on a stationary source like this one).
  std::mt19937 rng(7);
  const int count = 100000;
  RangeEncoder encoder;
  BitModel model;
  for (int i = 0; i < count; ++i) encoder.encode_bit(model, (rng() % 100) < 3);
  double bits_per_symbol = encoder.finish().size() * 8.0 / count;
  EXPECT_LT(bits_per_symbol, 0.194 * 1.12);
}

TEST(RangeCoder, MixedModelsDirectBitsAndIntegersRoundTrip) {
  std::mt19937 rng(99);
  std::geometric_distribution<int> small(0.3);
  struct Item { int kind; int64_t value; };
  std::vector<Item> items;
  for (int i = 0; i < 50000; ++i) {
    int kind = int(rng() % 4);
    int64_t value = 0;
    if (kind == 0) value = small(rng) * ((rng() & 1) ? -1 : 1);
    if (kind == 1) value = int64_t(rng() % 32);                   // 5-bit tree symbol
    if (kind == 2) value = int64_t(rng());                        // 32 direct bits
    if (kind == 3) value = (rng() & 1) ? int64_t(rng() >> 1) : int64_t(small(rng));  // unsigned
    items.push_back({kind, value});
  }
  items.push_back({0, 2147483647});
  items.push_back({0, -2147483647});
  items.push_back({3, 0xFFFFFFFFll});

  RangeEncoder encoder;
  IntegerModel integers;
  BitTreeModel<5> tree;
  UnsignedModel unsigneds;
  for (const Item& item : items) {
    switch (item.kind) {
      case 0: integers.encode(encoder, int32_t(item.value)); break;
      case 1: tree.encode(encoder, uint32_t(item.value)); break;
      case 2: encoder.encode_direct_bits(uint32_t(item.value), 32); break;
      case 3: unsigneds.encode(encoder, uint32_t(item.value)); break;
    }
  }
  std::vector<uint8_t> bytes = encoder.finish();

  RangeDecoder decoder(bytes);
  IntegerModel d_integers;
  BitTreeModel<5> d_tree;
  UnsignedModel d_unsigneds;
  for (size_t i = 0; i < items.size(); ++i) {
    int64_t got = 0;
    switch (items[i].kind) {
      case 0: got = d_integers.decode(decoder); break;
      case 1: got = d_tree.decode(decoder); break;
      case 2: got = decoder.decode_direct_bits(32); break;
      case 3: got = d_unsigneds.decode(decoder); break;
    }
    ASSERT_EQ(got, items[i].value) << "item " << i << " kind " << items[i].kind;
  }
  EXPECT_FALSE(decoder.failed());
}

TEST(RangeCoder, TruncatedStreamIsReportedAsOverrunNeverReadOutOfBounds) {
  RangeEncoder encoder;
  IntegerModel model;
  for (int i = 0; i < 1000; ++i) model.encode(encoder, i * 37 - 5000);
  std::vector<uint8_t> bytes = encoder.finish();
  for (size_t cut : {size_t(0), size_t(1), size_t(5), bytes.size() / 2, bytes.size() - 1}) {
    std::vector<uint8_t> truncated(bytes.begin(), bytes.begin() + cut);  // ASan sees any overread
    RangeDecoder decoder(truncated);
    IntegerModel decode_model;
    for (int i = 0; i < 1000; ++i) (void)decode_model.decode(decoder);
    EXPECT_TRUE(decoder.failed()) << "cut at " << cut;
  }
}

// The adaptation rule as specified (branchy, with a clamp to [48, 2^16 - 48]): the bitstream of
// every stream depends on exactly these probabilities. Rates 1/8 and 1/64; the fast estimate
// between 7 and 2^16 - 7, the slow one between 89 and 2^16 - 89.
struct ReferenceModel {
  uint32_t fast = 1u << 15, slow = 1u << 15;
  uint32_t probability() const {
    uint32_t p = (fast + slow) >> 1;
    return p < 48 ? 48 : p > 65536 - 48 ? 65536 - 48 : p;
  }
  void update(int bit) {
    if (bit) {
      fast -= fast >> 3;
      slow -= (slow - 89 + 63) >> 6;  // towards 89: at least 1 while above it
    } else {
      fast += (65536 - fast) >> 3;
      slow += (65536 - 89 + 63 - slow) >> 6;  // towards 2^16 - 26: stops at 2^16 - 89
    }
  }
};

TEST(RangeCoder, BranchFreeModelUpdateEqualsTheReferenceRuleAndStaysInBounds) {
  // Long runs drive the estimates to their floors and ceilings (where the reference clamp would
  // act if it ever could); random bits with drifting skew cover the rest.
  std::mt19937 rng(11);
  BitModel model;
  ReferenceModel reference;
  uint32_t lowest = 1u << 16, highest = 0;
  auto step = [&](int bit) {
    ASSERT_EQ(model.probability_of_zero(), reference.probability());
    lowest = std::min(lowest, model.probability_of_zero());
    highest = std::max(highest, model.probability_of_zero());
    model.update(bit);
    reference.update(bit);
  };
  for (int i = 0; i < 5000; ++i) step(0);
  for (int i = 0; i < 5000; ++i) step(1);
  for (int i = 0; i < 200000; ++i) {
    const double p1 = 0.5 + 0.5 * std::sin(i * 1e-4);
    step(std::uniform_real_distribution<double>(0, 1)(rng) < p1 ? 1 : 0);
  }
  for (int i = 0; i < 5000; ++i) step(0);
  EXPECT_GE(lowest, BitModel::kMinProbability);
  EXPECT_LE(highest, (1u << BitModel::kPrecisionBits) - BitModel::kMinProbability);
  EXPECT_EQ(lowest, BitModel::kMinProbability);  // the bound is reached: it is the true floor
}

TEST(RangeCoder, DecoderCopiedMidStreamContinuesIdentically) {
  // Decoders are copied into locals for hot loops and written back: a copy is a full decoder.
  std::mt19937 rng(5);
  std::vector<int> bits(20000);
  for (int& b : bits) b = (rng() % 7) == 0;
  const std::vector<uint8_t> bytes = encode_bits(bits);
  RangeDecoder original(bytes);
  BitModel decode_model;
  for (size_t i = 0; i < 10000; ++i) ASSERT_EQ(original.decode_bit(decode_model), bits[i]);
  RangeDecoder copy = original;
  BitModel copy_model = decode_model;
  for (size_t i = 10000; i < bits.size(); ++i) {
    ASSERT_EQ(copy.decode_bit(copy_model), bits[i]) << "bit " << i;
    ASSERT_EQ(original.decode_bit(decode_model), bits[i]) << "bit " << i;
  }
  EXPECT_EQ(copy.bytes_consumed(), bytes.size());
  EXPECT_FALSE(copy.failed());
}

}  // namespace
}  // namespace coddyac::entropy
