// Pseudo-density diffusion of SPSPH, carried by the pseudo-mass Z (seed eqs. 6-8; docs/method.md "SPSPH").
#pragma once

#include "methods/pair.hpp"

namespace spsph::diffusion {

/// Pair-symmetric coefficient D_ij = alpha_D h_ij c_ij with arithmetic means (docs/method.md "The choices";
/// cf. the delta-SPH coefficient delta h c0 of Antuono et al. 2010, Comput. Phys. Commun. 181, 532).
inline double coefficient(double alpha, double h_i, double h_j, double c_i, double c_j) {
  return alpha * 0.5 * (h_i + h_j) * 0.5 * (c_i + c_j);
}

/// One pair's term of D (lap y)_i with Brookshaw's Laplacian over V_j = Z_j / y_j:
///   (lap y)_i = 2 sum_j V_j (y_i - y_j) (r_ij . gradW_ij) / (r_ij^2 + 0.01 h_ij^2)   (Brookshaw 1985, PASA
///   6, 207)
/// with the mean gradient and D_ij, so that the matching Z_i-rate (Z_i/y_i) D (lap y)_i is antisymmetric in
/// i, j.
template <int Dim>
[[gnu::always_inline]] inline double laplacian_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                    double d_ij) {
  const auto& p = view.particles;
  const auto i = static_cast<std::size_t>(g.i);
  const auto j = static_cast<std::size_t>(g.j);
  const double h_ij = 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
  const Vec<Dim> grad_w_mean = 0.5 * (g.grad_w_i() + g.grad_w_j());
  const double f_ij = g.r_ij.dot(grad_w_mean) / (g.r * g.r + 0.01 * h_ij * h_ij);
  const double y_i = p.pseudo_density[i];
  const double y_j = p.pseudo_density[j];
  return 2.0 * d_ij * (p.pseudo_mass[j] / y_j) * (y_i - y_j) * f_ij;
}

}  // namespace spsph::diffusion
