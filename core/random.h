#pragma once
// Seeded random numbers: every random result of plavis is reproducible from a stated seed.

#include <cmath>
#include <cstdint>
#include <random>
#include <string_view>

namespace plavis::core {

/// The default seed of every command that draws random numbers (bootstrap, noise, orders).
inline constexpr std::uint64_t kDefaultSeed = 20050704;

/// The project's generator. std::mt19937_64 is specified bit for bit by the C++ standard, so
/// the same seed gives the same stream on every platform; the distributions used on top are
/// the project's own where cross-platform equality matters (UniformIndex below).
using Rng = std::mt19937_64;

/// Uniform integer in [0, n) without the implementation-defined std::uniform_int_distribution
/// (Lemire's nearly-divisionless method), so results do not change with the standard library.
inline std::uint64_t UniformIndex(Rng& rng, std::uint64_t n) {
  std::uint64_t x = rng();
  __uint128_t m = static_cast<__uint128_t>(x) * n;
  std::uint64_t low = static_cast<std::uint64_t>(m);
  if (low < n) {
    const std::uint64_t threshold = -n % n;
    while (low < threshold) {
      x = rng();
      m = static_cast<__uint128_t>(x) * n;
      low = static_cast<std::uint64_t>(m);
    }
  }
  return static_cast<std::uint64_t>(m >> 64);
}

/// Uniform double in [0, 1) from the top 53 bits.
inline double UniformUnit(Rng& rng) { return (rng() >> 11) * 0x1.0p-53; }

/// Standard normal deviate by Box-Muller on UniformUnit (platform-independent, unlike
/// std::normal_distribution). Needs <cmath>.
inline double Gaussian(Rng& rng) {
  const double u1 = 1.0 - UniformUnit(rng);  // in (0, 1]: log is finite
  const double u2 = UniformUnit(rng);
  return std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
}

/// 2^64 / φ, odd: SplitMix64's increment (Steele, Lea and Flood 2014, "Fast splittable
/// pseudorandom number generators").
inline constexpr std::uint64_t kGoldenGamma = 0x9e3779b97f4a7c15ULL;

/// SplitMix64's finaliser (Steele, Lea and Flood 2014): a bijective 64-bit mix, to derive
/// unrelated seeds from neighbouring ones (a participant's index, a frame's).
inline constexpr std::uint64_t SplitMix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

/// The 64-bit FNV offset basis, 14695981039346656037 (Fowler, Noll and Vo; the usual start
/// of Fnv1a).
inline constexpr std::uint64_t kFnv1aBasis = 0xcbf29ce484222325ULL;
/// The 64-bit FNV prime, 2^40 + 2^8 + 0xb3.
inline constexpr std::uint64_t kFnv1aPrime = 1099511628211ULL;
/// 64-bit FNV-1a of `text` from `basis`: derives reproducible seeds from names (a token, an
/// SNR) and a design seed, the same on every platform.
inline std::uint64_t Fnv1a(std::string_view text, std::uint64_t basis = kFnv1aBasis) {
  for (unsigned char c : text) {
    basis ^= c;
    basis *= kFnv1aPrime;
  }
  return basis;
}

}  // namespace plavis::core
