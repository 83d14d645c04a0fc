// The time bins of individual steps (integrators/individual_steps.hpp): a step's bin in a block, the smallest
// bin a step may start at a given tick, and the drift's exp.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>

#include "integrators/individual_steps.hpp"

namespace spsph {
namespace {

TEST(TimeBins, ABinIsTheSmallestWhoseStepFitsTheParticles) {
  // A block of length 1: bin b steps 2^-b; the bin of dt is the smallest b with 2^-b <= dt.
  EXPECT_EQ(time_bin_for(1.0, 1.0), 0);
  EXPECT_EQ(time_bin_for(2.0, 1.0), 0);  // a step longer than the block takes the whole block
  EXPECT_EQ(time_bin_for(0.5, 1.0), 1);  // exactly a power of two: that bin
  EXPECT_EQ(time_bin_for(0.4999999, 1.0), 2);
  EXPECT_EQ(time_bin_for(0.3, 1.0), 2);
  EXPECT_EQ(time_bin_for(0.25, 1.0), 2);
  EXPECT_EQ(time_bin_for(0.2, 1.0), 3);
  EXPECT_EQ(time_bin_for(3e-3, 0.05), 5);  // 0.05 / 32 = 1.56e-3 <= 3e-3 < 0.05 / 16
  for (int b = 0; b <= block_depth; ++b) {
    const double step = std::ldexp(1.0, -b);
    EXPECT_EQ(time_bin_for(step, 1.0), b) << "bin " << b;
    EXPECT_LE(std::ldexp(1.0, -time_bin_for(0.7 * step, 1.0)), 0.7 * step) << "never longer than asked";
  }
}

TEST(TimeBins, StepsBelowTheDeepestBinOrNotANumberHaveNoBin) {
  EXPECT_EQ(time_bin_for(std::ldexp(1.0, -block_depth - 1), 1.0), block_depth + 1);
  EXPECT_EQ(time_bin_for(0.0, 1.0), block_depth + 1);
  EXPECT_EQ(time_bin_for(-1.0, 1.0), block_depth + 1);
  EXPECT_EQ(time_bin_for(std::nan(""), 1.0), block_depth + 1);
}

TEST(TimeBins, AStepStartsOnlyAtAMultipleOfItsLength) {
  EXPECT_EQ(smallest_bin_at(0), 0);  // the block's start: any bin
  EXPECT_EQ(smallest_bin_at(block_ticks / 2), 1);
  EXPECT_EQ(smallest_bin_at(block_ticks / 4 * 3), 2);
  EXPECT_EQ(smallest_bin_at(1), block_depth);  // an odd tick: only the deepest bin
  for (int b = 1; b <= block_depth; ++b) {
    const std::int64_t tick = std::int64_t{1} << (block_depth - b);  // the first step end of bin b
    EXPECT_EQ(smallest_bin_at(tick), b);
    EXPECT_EQ(tick % (std::int64_t{1} << (block_depth - smallest_bin_at(tick))), 0);
  }
}

TEST(TimeBins, TheDriftsExpIsExpToRoundOff) {
  // The Taylor polynomial to x^4 where |x| <= 0.05: relative error below x^5 / 120 = 2.6e-9 there.
  for (double x = -0.2; x <= 0.2; x += 0.001) {
    EXPECT_NEAR(drift_exp(x), std::exp(x), 3e-9 * std::exp(x)) << "x = " << x;
  }
}

}  // namespace
}  // namespace spsph
