// Explicit little-endian packing for the HSES codec (internal). Nothing here copies a struct onto
// the wire: every field is written and read byte by byte, so the layout is the tables' and not the
// compiler's. The reader never reads past its span: a read that would returns 0 and clears ok(),
// which the decoders check after reading (they check the sizes first, so this is a second guard).
#pragma once

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace seamtrack::yaskawa {

class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}

  void u8(std::uint8_t v) { out_.push_back(v); }
  void u16(std::uint16_t v) {
    u8(static_cast<std::uint8_t>(v));
    u8(static_cast<std::uint8_t>(v >> 8));
  }
  void u32(std::uint32_t v) {
    u16(static_cast<std::uint16_t>(v));
    u16(static_cast<std::uint16_t>(v >> 16));
  }
  void i16(std::int16_t v) { u16(static_cast<std::uint16_t>(v)); }
  void i32(std::int32_t v) { u32(static_cast<std::uint32_t>(v)); }
  void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
  void bytes(std::span<const std::uint8_t> v) { out_.insert(out_.end(), v.begin(), v.end()); }
  // `text` NUL-padded to `width` bytes; the caller has checked that it fits.
  void fixed_string(std::string_view text, std::size_t width) {
    const std::size_t n = std::min(text.size(), width);
    out_.insert(out_.end(), text.begin(), text.begin() + static_cast<std::ptrdiff_t>(n));
    out_.insert(out_.end(), width - n, std::uint8_t{0});
  }

 private:
  std::vector<std::uint8_t>& out_;
};

class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in) : in_(in) {}

  std::uint8_t u8() {
    if (!take(1)) return 0;
    return in_[pos_ - 1];
  }
  std::uint16_t u16() {
    if (!take(2)) return 0;
    return static_cast<std::uint16_t>(in_[pos_ - 2] | (in_[pos_ - 1] << 8));
  }
  std::uint32_t u32() {
    if (!take(4)) return 0;
    const std::size_t p = pos_ - 4;
    return static_cast<std::uint32_t>(in_[p]) | (static_cast<std::uint32_t>(in_[p + 1]) << 8) |
           (static_cast<std::uint32_t>(in_[p + 2]) << 16) |
           (static_cast<std::uint32_t>(in_[p + 3]) << 24);
  }
  std::int16_t i16() { return static_cast<std::int16_t>(u16()); }
  std::int32_t i32() { return static_cast<std::int32_t>(u32()); }
  float f32() { return std::bit_cast<float>(u32()); }
  void skip(std::size_t n) { take(n); }
  // A NUL-padded field of `width` bytes: the text up to the first NUL (bytes kept as they are, in
  // the pendant's encoding).
  std::string fixed_string(std::size_t width) {
    if (!take(width)) return {};
    const auto field = in_.subspan(pos_ - width, width);
    const auto end = std::find(field.begin(), field.end(), std::uint8_t{0});
    return std::string(field.begin(), end);
  }

  [[nodiscard]] bool ok() const { return ok_; }
  [[nodiscard]] std::size_t remaining() const { return in_.size() - pos_; }

 private:
  bool take(std::size_t n) {
    if (!ok_ || n > in_.size() - pos_) {
      ok_ = false;
      return false;
    }
    pos_ += n;
    return true;
  }

  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace seamtrack::yaskawa
