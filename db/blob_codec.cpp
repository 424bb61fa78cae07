#include "db/blob_codec.hpp"

#include <cstring>

#include "db/sqlite.hpp"

namespace runout::db {

namespace {

std::string encode_words(const std::vector<std::uint32_t>& words) {
  std::string bytes(words.size() * kBlobBytesPerValue, '\0');
  for (std::size_t k = 0; k < words.size(); ++k)
    for (std::size_t b = 0; b < kBlobBytesPerValue; ++b)
      bytes[k * kBlobBytesPerValue + b] = static_cast<char>((words[k] >> (8 * b)) & 0xffu);
  return bytes;
}

std::vector<std::uint32_t> decode_words(std::string_view bytes, const std::string& shown, const char* type) {
  if (bytes.size() % kBlobBytesPerValue != 0)
    throw DbError(shown, std::string("decode ") + type,
                  std::to_string(bytes.size()) + " bytes, not a multiple of 4");
  std::vector<std::uint32_t> words(bytes.size() / kBlobBytesPerValue, 0);
  for (std::size_t k = 0; k < words.size(); ++k)
    for (std::size_t b = 0; b < kBlobBytesPerValue; ++b)
      words[k] |= static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[k * kBlobBytesPerValue + b]))
                  << (8 * b);
  return words;
}

// The bit patterns, by memcpy (the only portable type pun before C++20's bit_cast).
template <typename To, typename From>
To bits_as(From value) {
  static_assert(sizeof(To) == sizeof(From));
  To out;
  std::memcpy(&out, &value, sizeof out);
  return out;
}

}  // namespace

std::string encode_float32(const std::vector<float>& values) {
  std::vector<std::uint32_t> words;
  words.reserve(values.size());
  for (const float v : values) words.push_back(bits_as<std::uint32_t>(v));
  return encode_words(words);
}

std::string encode_int32(const std::vector<std::int32_t>& values) {
  std::vector<std::uint32_t> words;
  words.reserve(values.size());
  for (const std::int32_t v : values) words.push_back(bits_as<std::uint32_t>(v));
  return encode_words(words);
}

std::vector<float> decode_float32(std::string_view bytes, const std::string& shown) {
  std::vector<float> values;
  for (const std::uint32_t w : decode_words(bytes, shown, "float32")) values.push_back(bits_as<float>(w));
  return values;
}

std::vector<std::int32_t> decode_int32(std::string_view bytes, const std::string& shown) {
  std::vector<std::int32_t> values;
  for (const std::uint32_t w : decode_words(bytes, shown, "int32"))
    values.push_back(bits_as<std::int32_t>(w));
  return values;
}

}  // namespace runout::db
