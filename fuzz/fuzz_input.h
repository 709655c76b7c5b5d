#pragma once
//! @file fuzz_input.h
//! @brief Reads structured values off a fuzzer's byte string (libFuzzer targets in fuzz/). Past
//! the end every read returns zero, so any input is a complete one.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <limits>
#include <string>

namespace ceiling_lamp_nav::fuzz
{

class FuzzInput
{
public:
  FuzzInput(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  bool empty() const { return pos_ >= size_; }
  size_t remaining() const { return empty() ? 0 : size_ - pos_; }

  uint8_t byte()
  {
    return empty() ? 0 : data_[pos_++];
  }
  uint16_t u16() { return static_cast<uint16_t>(byte() | (byte() << 8)); }
  uint32_t u32() { return static_cast<uint32_t>(u16()) | (static_cast<uint32_t>(u16()) << 16); }
  //! @brief An integer in [lo, hi].
  int range(int lo, int hi)
  {
    const uint32_t span = static_cast<uint32_t>(hi - lo) + 1u;
    return lo + static_cast<int>(u32() % span);
  }
  //! @brief A double around `scale`: mostly a 16-bit fraction of [-scale, scale], sometimes a
  //! special value (NaN, +-inf, 0, huge, tiny, negative), which is what a broken message carries.
  double number(double scale)
  {
    const uint8_t kind = byte();
    switch (kind % 16)
    {
      case 0:
        return std::numeric_limits<double>::quiet_NaN();
      case 1:
        return (kind & 0x10) ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
      case 2:
        return 0.0;
      case 3:
        return (kind & 0x10) ? 1e300 : -1e-300;
      case 4:
      {
        double d = 0.0;
        uint64_t bits = static_cast<uint64_t>(u32()) | (static_cast<uint64_t>(u32()) << 32);
        std::memcpy(&d, &bits, sizeof d);
        return d;
      }
      default:
        return scale * (static_cast<double>(static_cast<int16_t>(u16())) / 32768.0);
    }
  }
  //! @brief The rest of the input as bytes.
  std::string rest()
  {
    std::string s;
    if (!empty())
      s.assign(reinterpret_cast<const char*>(data_ + pos_), size_ - pos_);
    pos_ = size_;
    return s;
  }

private:
  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
};

}  // namespace ceiling_lamp_nav::fuzz
