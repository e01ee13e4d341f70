#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>

namespace gd::benchmarks {

// Draws that are the same on every platform: std::mt19937_64's sequence is
// fixed by the standard, its distributions are not, so the generators of the
// embedded suite make their own from it.
class PortableRandom {
 public:
  explicit PortableRandom(uint64_t seed) : engine_(seed) {}
  double Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }  // [0, 1)
  size_t Index(size_t n) { return static_cast<size_t>(Uniform() * static_cast<double>(n)); }
  int Noise(int amplitude) { return static_cast<int>(Index(2 * amplitude + 1)) - amplitude; }
  double Normal() {  // Box–Muller
    const double u = 1 - Uniform(), v = Uniform();
    return std::sqrt(-2 * std::log(u)) * std::cos(2 * M_PI * v);
  }

 private:
  std::mt19937_64 engine_;
};

}  // namespace gd::benchmarks
