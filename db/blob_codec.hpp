// Arrays as SQLite BLOBs: IEEE 754 binary32 floats and two's-complement int32, 4 bytes each, little-endian
// whatever the host (numpy: frombuffer(blob, "<f4") and "<i4"). The compact snapshot tables (db/SCHEMA.md,
// schema version 3) store their per-block and per-grain values this way.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace runout::db {

/// Bytes per stored value (float32 or int32).
inline constexpr std::size_t kBlobBytesPerValue = 4;

std::string encode_float32(const std::vector<float>& values);
std::string encode_int32(const std::vector<std::int32_t>& values);
/// The inverses; throw DbError (naming `shown`) when the size is not a multiple of 4.
std::vector<float> decode_float32(std::string_view bytes, const std::string& shown);
std::vector<std::int32_t> decode_int32(std::string_view bytes, const std::string& shown);

}  // namespace runout::db
