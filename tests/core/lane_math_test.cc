// core/lane_math.h: log and exp within 1 ulp of std::log and std::exp over their ranges, in
// float and double; exact at 1 and 0; zero, subnormals, negative numbers, infinity, NaN and
// the ends of exp's range as std's.
#include "core/lane_math.h"

#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

namespace mpm::lanes {
namespace {

template <typename T>
class LaneMathTest : public ::testing::Test {};
using Types = ::testing::Types<float, double>;
TYPED_TEST_SUITE(LaneMathTest, Types);

// |a - b| in units of the spacing of T next to b.
template <typename T>
double Ulps(T a, T b) {
  const T spacing = std::nextafter(std::fabs(b), std::numeric_limits<T>::infinity()) - std::fabs(b);
  return std::fabs(double(a) - double(b)) / double(spacing);
}

TYPED_TEST(LaneMathTest, LogIsWithinOneUlpOfStdLog) {
  using T = TypeParam;
  std::mt19937 rng(3);
  const T range = sizeof(T) == 4 ? T(80) : T(700);
  std::uniform_real_distribution<T> log_x(-range, range);
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const T x = std::exp(log_x(rng));
    worst = std::max(worst, Ulps(Log(x), std::log(x)));
  }
  // Around 1, where log is small and the relative error shows most.
  std::uniform_real_distribution<T> near_one(T(0.9), T(1.1));
  for (int i = 0; i < 200000; ++i) {
    const T x = near_one(rng);
    if (x != 1) worst = std::max(worst, Ulps(Log(x), std::log(x)));
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_EQ(Log(T(1)), T(0));
  EXPECT_EQ(Log(T(2)), std::log(T(2)));
}

TYPED_TEST(LaneMathTest, ExpIsWithinOneUlpOfStdExp) {
  using T = TypeParam;
  std::mt19937 rng(4);
  std::uniform_real_distribution<T> x_of(FloatFormat<T>::kExpMin, FloatFormat<T>::kExpMax);
  std::uniform_real_distribution<T> small(-4, 4);  // the strains of the return mappings
  double worst = 0;
  for (int i = 0; i < 200000; ++i) {
    const T x = x_of(rng), y = small(rng);
    worst = std::max({worst, Ulps(Exp(x), std::exp(x)), Ulps(Exp(y), std::exp(y))});
  }
  EXPECT_LE(worst, 1.0);
  EXPECT_EQ(Exp(T(0)), T(1));
}

TYPED_TEST(LaneMathTest, InfinityNanAndRangeEndsAsStd) {
  using T = TypeParam;
  const T inf = std::numeric_limits<T>::infinity(), nan = std::numeric_limits<T>::quiet_NaN();
  EXPECT_EQ(Log(inf), inf);
  EXPECT_TRUE(std::isnan(Log(nan)));
  EXPECT_TRUE(std::isnan(Log(T(-1))));
  EXPECT_TRUE(std::isnan(Log(-inf)));
  EXPECT_EQ(Log(T(0)), -inf);
  EXPECT_EQ(Log(-T(0)), -inf);
  // Subnormals, as std::log.
  for (const T x : {std::numeric_limits<T>::denorm_min(), std::numeric_limits<T>::min() / 3,
                    std::numeric_limits<T>::min() * T(0.999)})
    EXPECT_LE(Ulps(Log(x), std::log(x)), 1.0) << x;
  EXPECT_EQ(Exp(inf), inf);
  EXPECT_EQ(Exp(-inf), T(0));
  EXPECT_TRUE(std::isnan(Exp(nan)));
  EXPECT_EQ(Exp(FloatFormat<T>::kExpMax + 1), inf);
  EXPECT_EQ(Exp(FloatFormat<T>::kExpMin - 1), T(0));
  EXPECT_TRUE(std::isfinite(Exp(FloatFormat<T>::kExpMax)));
  EXPECT_GT(Exp(FloatFormat<T>::kExpMin), T(0));
}

}  // namespace
}  // namespace mpm::lanes
