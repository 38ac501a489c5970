// CRC-32C (Castagnoli polynomial 0x1EDC6F41, reflected 0x82F63B78): the checksum of every chunk,
// the table of contents and the header of a .cmp file. Chosen over CRC-32 for its better error
// detection on short bursts and over a non-CRC hash because every single-bit (and single-byte)
// change is guaranteed to be caught.
#pragma once

#include <cstdint>
#include <span>

namespace coddyac::format {

// CRC of `bytes` continued from `crc` (0 to start); crc32c(b, crc32c(a)) == crc32c(a ++ b).
uint32_t crc32c(std::span<const uint8_t> bytes, uint32_t crc = 0);

}  // namespace coddyac::format
