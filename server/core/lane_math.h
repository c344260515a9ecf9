// log and exp written so that a loop over vector lanes compiles to vector code (no library
// calls): the return mappings of constitutive/hencky_lanes.h take them for a batch of
// particles at once. For T = float or double (mpm::Real).
//
// Log(x), x positive and finite (a subnormal x is scaled up first): x = 2^e m with m in
// [sqrt(1/2), sqrt(2)), log m = 2 atanh(t) = 2 (t + t^3 / 3 + ...) with t = (m - 1) / (m + 1),
// |t| <= 0.172 (5 terms in float, 12 in double; written around the exact m - 1 as fdlibm
// does), plus e log 2 in two parts. Exp(x): x = n log 2 + r, |r| <= log(2) / 2, exp(r) by its
// Taylor polynomial (degree 7 in float, 13 in double), times 2^n built from its bits, for x
// where the result is normal (float [-87, 88], double [-708, 709]; beyond: +inf or 0). Both
// within 1 ulp of std::log and std::exp (tests/core/lane_math_test.cc); zero, infinity,
// negative x and NaN give what std's give. Selects, not branches: with -fno-trapping-math
// (transfer.cc) the loops vectorise for AVX2 as well as AVX-512.
#pragma once

#include <bit>
#include <cstdint>
#include <limits>

namespace mpm::lanes {

template <typename T>
struct FloatFormat;
template <>
struct FloatFormat<float> {
  using Bits = std::int32_t;
  static constexpr int kMantissaBits = 23, kBias = 127;
  static constexpr float kLn2Hi = 0.693145751953125f, kLn2Lo = 1.42860682030941723212e-6f;
  static constexpr float kExpMin = -87, kExpMax = 88;
  static constexpr int kLogTerms = 5, kExpDegree = 7;
};
template <>
struct FloatFormat<double> {
  using Bits = std::int64_t;
  static constexpr int kMantissaBits = 52, kBias = 1023;
  static constexpr double kLn2Hi = 6.93147180369123816490e-01, kLn2Lo = 1.90821492927058770002e-10;
  static constexpr double kExpMin = -708, kExpMax = 709;
  static constexpr int kLogTerms = 12, kExpDegree = 13;
};

// 1 / (2 k + 1) and 1 / k, k < 16, rounded to T.
template <typename T>
inline constexpr T kOddReciprocal[16] = {T(1) / 1,  T(1) / 3,  T(1) / 5,  T(1) / 7,  T(1) / 9,  T(1) / 11,
                                         T(1) / 13, T(1) / 15, T(1) / 17, T(1) / 19, T(1) / 21, T(1) / 23,
                                         T(1) / 25, T(1) / 27, T(1) / 29, T(1) / 31};
template <typename T>
inline constexpr T kReciprocal[16] = {0,          T(1) / 1,  T(1) / 2,  T(1) / 3,  T(1) / 4,  T(1) / 5,
                                      T(1) / 6,  T(1) / 7,  T(1) / 8,  T(1) / 9,  T(1) / 10, T(1) / 11,
                                      T(1) / 12, T(1) / 13, T(1) / 14, T(1) / 15};

// Natural logarithm; 0, infinity, negative x and NaN as std::log.
template <typename T>
inline T Log(T x) {
  using F = FloatFormat<T>;
  using Bits = typename F::Bits;
  // A subnormal x is scaled into the normal range first (2^(mantissa bits + 2)).
  constexpr int kScaleBits = F::kMantissaBits + 2;
  const bool tiny = x < std::numeric_limits<T>::min();
  const T scaled = x * T(Bits(1) << kScaleBits);
  const Bits bits = std::bit_cast<Bits>(tiny ? scaled : x);
  std::int32_t e = static_cast<std::int32_t>(bits >> F::kMantissaBits) - F::kBias - (tiny ? kScaleBits : 0);
  constexpr Bits kMantissa = (Bits(1) << F::kMantissaBits) - 1;
  T m = std::bit_cast<T>((bits & kMantissa) | (Bits(F::kBias) << F::kMantissaBits));  // [1, 2)
  // Both sides computed, then selected: a product inside a conditional keeps the branch (it
  // might trap) and the loop from vectorising.
  const bool high = m > T(1.41421356237309504880);
  const T half = m * T(0.5);
  m = high ? half : m;
  e += static_cast<std::int32_t>(high);
  // log m = 2 atanh(t) = 2 t + t R, t = f / (2 + f), f = m - 1, R = 2 t^2 / 3 + 2 t^4 / 5 + ...,
  // written f - t (f - R) (2 t + t f = f): the large part f is exact.
  const T f = m - 1;
  const T t = f / (2 + f);
  const T t2 = t * t;
  T r = kOddReciprocal<T>[F::kLogTerms - 1];
#pragma GCC unroll 16
  for (int k = F::kLogTerms - 2; k >= 1; --k) r = kOddReciprocal<T>[k] + t2 * r;
  r *= 2 * t2;
  const T n = static_cast<T>(e);
  const T result = n * F::kLn2Hi + ((f - t * (f - r)) + n * F::kLn2Lo);
  // Elsewhere what std::log gives (so faults stay visible downstream): log 0 = -inf,
  // log(+inf) = +inf, NaN for a negative x or NaN.
  const T special = x == 0 ? -std::numeric_limits<T>::infinity() : x > 0 ? x : std::numeric_limits<T>::quiet_NaN();
  return x > 0 && x < std::numeric_limits<T>::infinity() ? result : special;
}

// e^x (clamped into the normal range, see above).
template <typename T>
inline T Exp(T x) {
  using F = FloatFormat<T>;
  using Bits = typename F::Bits;
  // Value selects (std::clamp's branches would stop the loop from vectorising).
  const T y = x < F::kExpMin ? F::kExpMin : x > F::kExpMax ? F::kExpMax : x;
  // n = round(x / log 2): adding and taking away 1.5 2^mantissa rounds to an integer (a call
  // to floor would stop the loop from vectorising).
  constexpr T kRound = T(1.5) * T(Bits(1) << F::kMantissaBits);
  const T n = (y * T(1.44269504088896340736) + kRound) - kRound;
  const T r = (y - n * F::kLn2Hi) - n * F::kLn2Lo;
  // 1 + r + r^2 / 2! + ... + r^d / d! = 1 + r (1 + r / 2 (1 + r / 3 (...))).
  T p = 1;
#pragma GCC unroll 16
  for (int k = F::kExpDegree; k >= 1; --k) p = T(1) + (r * kReciprocal<T>[k]) * p;
  const auto scale = std::bit_cast<T>(Bits(static_cast<std::int32_t>(n) + F::kBias) << F::kMantissaBits);
  const T result = p * scale;
  // Beyond the normal range: +inf and 0, as std::exp; NaN stays NaN.
  return x > F::kExpMax ? std::numeric_limits<T>::infinity() : x < F::kExpMin ? T(0) : result;
}

}  // namespace mpm::lanes
