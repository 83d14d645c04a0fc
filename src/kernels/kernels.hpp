// Smoothing kernels in the SWIFT convention (SWIFT src/kernel_hydro.h; docs/method.md "Kernels"):
//   W(r, h) = C_D / H^D f(q),  q = r / H,  H = gamma_K h  (H is the compact support radius).
// Kernels are stateless values; h is always passed in.
#pragma once

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>
#include <tuple>

namespace spsph {

/// Value and radial derivative of a kernel at one separation.
struct KernelValue {
  double w = 0.0;      // W(r, h)
  double dw_dr = 0.0;  // dW/dr
  /// dW/dh = -(1/h) (D W + r dW/dr)  (Price 2012, J. Comput. Phys. 231, 759, eq. 32 with h-derivative)
  template <int Dim>
  [[nodiscard]] double dw_dh(double r, double h) const {
    return -(Dim * w + r * dw_dr) / h;
  }
  /// The same with 1/h given, for pair loops that should not divide.
  template <int Dim>
  [[nodiscard]] double dw_dh_from_inverse_h(double r, double inverse_h) const {
    return -(Dim * w + r * dw_dr) * inverse_h;
  }
};

/// The factors of W(r, h) = norm f(q) and dW/dr = norm_gradient f'(q), q = r inverse_support, that depend
/// on h only: computed once per particle so that the pair loops multiply instead of divide.
struct KernelScale {
  double inverse_support = 0.0;  // 1 / H
  double norm = 0.0;             // C_D / H^D
  double norm_gradient = 0.0;    // C_D / H^(D+1)
};

/// CRTP base: evaluation from f(q), f'(q), C_D and gamma_K of the concrete kernel.
template <class Derived>
struct KernelBase {
  template <int Dim>
  [[nodiscard]] static constexpr double support(double h) {
    return Derived::template gamma<Dim>() * h;
  }

  /// The h-dependent factors from 1/H (so that a stored 1/H_j gives them without a division).
  template <int Dim>
  [[nodiscard]] static KernelScale scale_from_inverse_support(double inverse_support) {
    double power = inverse_support;
    for (int d = 1; d < Dim; ++d) power *= inverse_support;
    const double norm = Derived::template normalisation<Dim>() * power;
    return {inverse_support, norm, norm * inverse_support};
  }

  template <int Dim>
  [[nodiscard]] static KernelScale scale(double h) {
    return scale_from_inverse_support<Dim>(1.0 / support<Dim>(h));
  }

  /// W and dW/dr at distance r with the factors of one h; zero beyond the support. q = r / H comes from
  /// a product with 1 / H here, so it may fall one rounding below 1 at r = H (where W ~ 1e-48 W(0)).
  template <int Dim>
  [[nodiscard]] static KernelValue evaluate(double r, const KernelScale& s) {
    return at_q<Dim>(r * s.inverse_support, s);
  }

  /// W and dW/dr at distance r for smoothing length h; zero at and beyond the support (q = r / H exactly).
  template <int Dim>
  [[nodiscard]] static KernelValue evaluate(double r, double h) {
    const KernelScale s = scale<Dim>(h);
    return at_q<Dim>(r / support<Dim>(h), s);
  }

  template <int Dim>
  [[nodiscard]] static double value(double r, double h) {
    return evaluate<Dim>(r, h).w;
  }

  /// W(0, h), the self contribution.
  template <int Dim>
  [[nodiscard]] static double self_value(double h) {
    return evaluate<Dim>(0.0, h).w;
  }

 private:
  template <int Dim>
  [[nodiscard]] static KernelValue at_q(double q, const KernelScale& s) {
    if (q >= 1.0) return {};
    double f = 0.0;
    double df = 0.0;
    Derived::template shape<Dim>(q, f, df);
    return {s.norm * f, s.norm_gradient * df};
  }
};

/// M4 cubic spline: f(q) = (1-q)^3 - 4 (1/2-q)^3_+  (Monaghan & Lattanzio 1985; SWIFT kernel_hydro.h)
struct CubicSpline : KernelBase<CubicSpline> {
  static constexpr std::string_view name = "cubic_spline";
  template <int Dim>
  static constexpr double gamma() {
    return Dim == 1 ? 1.732051 : (Dim == 2 ? 1.778002 : 1.825742);
  }
  template <int Dim>
  static constexpr double normalisation() {
    return Dim == 1 ? 8.0 / 3.0 : (Dim == 2 ? 80.0 / (7.0 * std::numbers::pi) : 16.0 / std::numbers::pi);
  }
  template <int Dim>
  static void shape(double q, double& f, double& df) {
    // Without a branch on q < 1/2 (half of the pairs each way): b = 0 beyond it adds exactly nothing.
    const double a = 1.0 - q;
    const double b = std::max(0.5 - q, 0.0);
    f = a * a * a - 4.0 * b * b * b;
    df = -3.0 * a * a + 12.0 * b * b;
  }
};

/// Wendland C2: f = (1-q)^4 (1+4q) in 2D/3D, (1-q)^3 (1+3q) in 1D  (Wendland 1995; Dehnen & Aly 2012, table
/// 1)
struct WendlandC2 : KernelBase<WendlandC2> {
  static constexpr std::string_view name = "wendland_c2";
  template <int Dim>
  static constexpr double gamma() {
    return Dim == 1 ? 1.620185 : (Dim == 2 ? 1.897367 : 1.936492);
  }
  template <int Dim>
  static constexpr double normalisation() {
    return Dim == 1 ? 5.0 / 4.0 : (Dim == 2 ? 7.0 / std::numbers::pi : 21.0 / (2.0 * std::numbers::pi));
  }
  template <int Dim>
  static void shape(double q, double& f, double& df) {
    const double a = 1.0 - q;
    if constexpr (Dim == 1) {
      f = a * a * a * (1.0 + 3.0 * q);
      df = -12.0 * q * a * a;
    } else {
      f = a * a * a * a * (1.0 + 4.0 * q);
      df = -20.0 * q * a * a * a;
    }
  }
};

/// Wendland C4: f = (1-q)^6 (1+6q+35q^2/3) in 2D/3D, (1-q)^5 (1+5q+8q^2) in 1D  (Dehnen & Aly 2012, table 1)
struct WendlandC4 : KernelBase<WendlandC4> {
  static constexpr std::string_view name = "wendland_c4";
  template <int Dim>
  static constexpr double gamma() {
    return Dim == 1 ? 1.936492 : (Dim == 2 ? 2.171239 : 2.207940);
  }
  template <int Dim>
  static constexpr double normalisation() {
    return Dim == 1 ? 3.0 / 2.0 : (Dim == 2 ? 9.0 / std::numbers::pi : 495.0 / (32.0 * std::numbers::pi));
  }
  template <int Dim>
  static void shape(double q, double& f, double& df) {
    const double a = 1.0 - q;
    if constexpr (Dim == 1) {
      const double a4 = a * a * a * a;
      f = a4 * a * (1.0 + 5.0 * q + 8.0 * q * q);
      df = -14.0 * q * a4 * (1.0 + 4.0 * q);
    } else {
      const double a5 = a * a * a * a * a;
      f = a5 * a * (1.0 + 6.0 * q + 35.0 / 3.0 * q * q);
      df = -56.0 / 3.0 * q * a5 * (1.0 + 5.0 * q);
    }
  }
};

/// The one registration point for kernels: CLI choices, run-time lookup and typed tests derive from it.
using AllKernels = std::tuple<CubicSpline, WendlandC2, WendlandC4>;

}  // namespace spsph
