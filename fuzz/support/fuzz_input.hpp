#pragma once
// Reading a fuzzer's bytes as typed values, and the checks every target shares.
//
// FuzzInput hands out bytes, small integers and doubles from the front of the data and zeros
// once it runs out, so every byte string is a valid input (libFuzzer's FuzzedDataProvider
// idea, written here because Debian's clang-14 ships no header for it). A double is either a
// raw 8-byte pattern (NaN, Inf and subnormals included) or a value in a caller's range, as a
// selector byte decides: the fuzzer reaches both the non-finite edge and the feasible middle.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace pathsafe::fuzz {

class FuzzInput {
 public:
  FuzzInput(const std::uint8_t* data, std::size_t size) noexcept : data_(data), size_(size) {}

  std::size_t remaining() const noexcept { return size_ - pos_; }
  std::uint8_t byte() noexcept { return pos_ < size_ ? data_[pos_++] : 0; }
  /// An integer in [lo, hi] (hi − lo < 256).
  int integer(int lo, int hi) noexcept { return lo + byte() % (hi - lo + 1); }

  /// Raw bits one time in eight (any double, NaN and Inf included), else lo + (hi − lo) · u.
  double number(double lo, double hi) noexcept {
    if (byte() % 8 == 0) {
      std::uint64_t bits = 0;
      for (int i = 0; i < 8; ++i) bits = (bits << 8) | byte();
      double x;
      std::memcpy(&x, &bits, sizeof x);
      return x;
    }
    const std::uint16_t u = static_cast<std::uint16_t>((byte() << 8) | byte());
    return lo + (hi - lo) * (static_cast<double>(u) / 65535.0);
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// A failed property: print it and abort, which libFuzzer records as a crash with its input.
[[noreturn]] inline void fail(const char* what) {
  std::fprintf(stderr, "pathsafe fuzz: %s\n", what);
  std::abort();
}

}  // namespace pathsafe::fuzz
