// Kernel normalisation, gradient and h-derivative, typed over every registered kernel and dimension.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "kernels/kernels.hpp"
#include "support/typed.hpp"

namespace spsph {
namespace {

template <class P>
class KernelTest : public ::testing::Test {};
TYPED_TEST_SUITE(KernelTest, testing_support::KernelsAcrossDims);

/// Surface of the unit sphere in D dimensions: 2, 2 pi, 4 pi.
constexpr double unit_sphere_surface(int dim) {
  return dim == 1 ? 2.0 : (dim == 2 ? 2.0 * std::numbers::pi : 4.0 * std::numbers::pi);
}

TYPED_TEST(KernelTest, IntegratesToOne) {
  using K = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const double h = 0.37;
  const double support = K::template support<D>(h);
  // Composite Simpson in r on 4000 intervals: the kernels are piecewise polynomials of degree <= 9 with a
  // kink at most at q = 1/2, so the quadrature error is far below 1e-9; the normalisations in
  // docs/method.md are given to 6-7 digits (gamma_K), which the 1e-6 tolerance allows.
  const int intervals = 4000;
  const double dr = support / intervals;
  double sum = 0.0;
  for (int k = 0; k <= intervals; ++k) {
    const double r = k * dr;
    const double weight = (k == 0 || k == intervals) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    sum += weight * K::template value<D>(r, h) * unit_sphere_surface(D) * std::pow(r, D - 1);
  }
  EXPECT_NEAR(sum * dr / 3.0, 1.0, 1e-6);
}

TYPED_TEST(KernelTest, GradientIntegratesToZeroAndMatchesFiniteDifference) {
  using K = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  const double h = 0.5;
  const double support = K::template support<D>(h);
  // The first moment of dW/dr over the radial line: integral of dW/dr dr = W(H) - W(0) = -W(0) (a check of
  // the derivative against the values); the vector integral of grad W vanishes by symmetry of the radial
  // form.
  const int intervals = 4000;
  const double dr = support / intervals;
  double sum = 0.0;
  for (int k = 0; k <= intervals; ++k) {
    const double weight = (k == 0 || k == intervals) ? 1.0 : (k % 2 == 1 ? 4.0 : 2.0);
    sum += weight * K::template evaluate<D>(k * dr, h).dw_dr;
  }
  const double w0 = K::template self_value<D>(h);
  EXPECT_NEAR(sum * dr / 3.0, -w0, 1e-8 * w0);
  // Central differences at points away from the kink: O(eps^2) truncation, relative 1e-6 is ample.
  for (double q : {0.1, 0.3, 0.62, 0.8, 0.95}) {
    const double r = q * support;
    const double eps = 1e-6 * support;
    const double fd = (K::template value<D>(r + eps, h) - K::template value<D>(r - eps, h)) / (2 * eps);
    EXPECT_NEAR(K::template evaluate<D>(r, h).dw_dr, fd, 1e-6 * std::abs(fd) + 1e-9 * w0);
    const double eps_h = 1e-6 * h;
    const double fd_h =
        (K::template value<D>(r, h + eps_h) - K::template value<D>(r, h - eps_h)) / (2 * eps_h);
    EXPECT_NEAR(K::template evaluate<D>(r, h).template dw_dh<D>(r, h), fd_h,
                1e-6 * std::abs(fd_h) + 1e-9 * w0 / h);
  }
  // Compact support: zero at and beyond H.
  EXPECT_EQ(K::template value<D>(support, h), 0.0);
  EXPECT_EQ(K::template evaluate<D>(1.5 * support, h).dw_dr, 0.0);
}

TYPED_TEST(KernelTest, GradientVolumeIntegralVanishes) {
  using K = typename TypeParam::Type;
  constexpr int D = TypeParam::dim;
  // Midpoint rule of integral grad W dV on a grid of spacing H/40 offset from the origin by an irrational-ish
  // fraction of a cell (so no cancellation by lattice symmetry): the error is O((dx/H)^2) ~ 6e-4 of the
  // absolute integral; 2e-3 allows it, while a wrong sign or a missing factor in dW/dr gives O(1).
  const double h = 0.3;
  const double support = K::template support<D>(h);
  const int side = 80;
  const double dx = 2.0 * support / side;
  double cell = 1.0;
  for (int a = 0; a < D; ++a) cell *= dx;
  Eigen::Matrix<double, D, 1> sum = Eigen::Matrix<double, D, 1>::Zero();
  double scale = 0.0;
  double integral_w = 0.0;
  int total = 1;
  for (int a = 0; a < D; ++a) total *= side;
  for (int k = 0; k < total; ++k) {
    Eigen::Matrix<double, D, 1> x;
    int rest = k;
    for (int a = 0; a < D; ++a) {
      x[a] = -support + (rest % side + 0.5) * dx + 0.2371 * dx;
      rest /= side;
    }
    const double r = x.norm();
    const auto kv = K::template evaluate<D>(r, h);
    integral_w += kv.w * cell;
    if (r == 0.0) continue;
    sum += (kv.dw_dr / r) * x * cell;
    scale += std::abs(kv.dw_dr) * cell;
  }
  EXPECT_LT(sum.norm(), 2e-3 * scale);
  // The same grid integrates W to 1 within the midpoint rule's O((dx/H)^2) error (and the offset grid
  // cuts the support boundary unevenly: 1e-3 covers both).
  EXPECT_NEAR(integral_w, 1.0, 1e-3);
}

}  // namespace
}  // namespace spsph
