// SPH with a general volume element dV_i = x_i / y_i, y_i = sum_j x_j W(r_ij, h_i)
// (Hopkins 2013, MNRAS 428, 2840; docs/method.md "The general volume element"). SSPH (x = m),
// DISPH (x = (gamma-1) m u) and SPSPH (x = Z) are its instances; only x differs.
#pragma once

#include "methods/pair.hpp"

namespace spsph::general_volume {

/// Grad-h factor psi_i of f_ij = 1 - psi_i / x_j with h from the number density n_i h_i^D = eta^D:
/// psi_i = (h_i / (D n_i)) (dy_i/dh_i) / (1 + (h_i / (D n_i)) dn_i/dh_i)   (Hopkins 2013, h from x~ = 1)
template <int Dim>
inline double grad_h_term(double h, const DensityAcc<Dim>& s) {
  const double a = h / (Dim * s.number_density);
  return a * s.dy_dh / (1.0 + a * s.dn_dh);
}

/// (div v)_i = -(1/y_i) sum_j x_j v_ij . grad_i W_ij   (Saitoh & Makino 2013, ApJ 768, 44, weighted as DISPH)
template <int Dim>
inline double velocity_divergence(const DensityAcc<Dim>& s) {
  return -s.divergence_sum / s.weighted_density;
}

/// |curl v|_i = |(1/y_i) sum_j x_j v_ij x grad_i W_ij|
template <int Dim>
inline double velocity_curl(const DensityAcc<Dim>& s) {
  return s.curl_sum.norm() / s.weighted_density;
}

/// Pressure force and compressional heating of one pair, for i and for j at once:
///   m_i dv_i/dt = -sum_j x_i x_j [f_ij P_i/y_i^2 grad_i W(h_i) + f_ji P_j/y_j^2 grad_i W(h_j)]
///   m_i du_i/dt =  sum_j x_i x_j f_ij (P_i/y_i^2) v_ij . grad_i W(h_i)        (Hopkins 2013, general x)
/// For SPSPH this is the seed's eq. (10) with its matching energy equation (docs/method.md "SPSPH"). The
/// kernels are radial, grad_i W(h) = gradient r_ij, so the force is radial_force r_ij with radial_force =
/// term_i gradient_i + term_j gradient_j, and v_ij . grad_i W(h) = gradient v_ij . r_ij. j's terms are bit
/// for bit those of the mirrored pair: radial_force and v_ij . r_ij are common to both sides.
template <int Dim>
[[gnu::always_inline]] inline void pressure_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                           ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
  const auto& p = view.particles;
  const auto i = static_cast<std::size_t>(g.i);
  const auto j = static_cast<std::size_t>(g.j);
  const ParticleFactors& factors_i = view.factors[i];
  const ParticleFactors& factors_j = view.factors[j];
  const double x_i = view.volume_weight[i];
  const double x_j = view.volume_weight[j];
  const double f_ij = view.parameters.grad_h ? 1.0 - p.grad_h_term[i] * factors_j.inverse_volume_weight : 1.0;
  const double f_ji = view.parameters.grad_h ? 1.0 - p.grad_h_term[j] * factors_i.inverse_volume_weight : 1.0;
  const double term_i = f_ij * factors_i.pressure_term;
  const double term_j = f_ji * factors_j.pressure_term;
  const double x_ij = x_i * x_j;
  const double weight_i = x_ij * factors_i.inverse_mass;
  const double weight_j = x_ij * factors_j.inverse_mass;
  const double radial_force = term_i * g.gradient_i + term_j * g.gradient_j;
  acc_i.acceleration -= (weight_i * radial_force) * g.r_ij;
  acc_j.acceleration += (weight_j * radial_force) * g.r_ij;
  acc_i.du_dt += weight_i * term_i * g.gradient_i * g.v_dot_r;
  acc_j.du_dt += weight_j * term_j * g.gradient_j * g.v_dot_r;
}

/// pressure_pair_symmetric for i alone (j's terms go to a local that nothing reads, so the compiler drops
/// their arithmetic).
template <int Dim>
[[gnu::always_inline]] inline void pressure_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                 ForceAcc<Dim>& acc) {
  ForceAcc<Dim> discarded;
  pressure_pair_symmetric(view, g, acc, discarded);
}

/// Continuity equation in the general volume element, for the integrated pseudo-density:
///   dy_i/dt = sum_j x_j v_ij . grad_i W(h_i)  (= -y_i (div v)_i)   (Yamamoto, Saitoh & Makino 2015, PASJ 67,
///   37)
template <int Dim>
[[gnu::always_inline]] inline double continuity_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g) {
  const auto& p = view.particles;
  const Vec<Dim> v_ij = p.velocity[static_cast<std::size_t>(g.i)] - p.velocity[static_cast<std::size_t>(g.j)];
  return view.volume_weight[static_cast<std::size_t>(g.j)] * v_ij.dot(g.grad_w_i());
}

}  // namespace spsph::general_volume
