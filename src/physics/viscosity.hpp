// Artificial viscosity: Monaghan (1997) signal-velocity form with the Balsara (1995) switch.
#pragma once

#include <algorithm>
#include <cmath>

#include "methods/pair.hpp"

namespace spsph::viscosity {

/// B_i = |div v| / (|div v| + |curl v| + 1e-4 c_i / h_i)   (Balsara 1995, J. Comput. Phys. 121, 357;
/// REFERENCES.md "Dissipation")
inline double balsara(double divergence, double curl, double sound_speed, double smoothing_length) {
  const double abs_div = std::abs(divergence);
  return abs_div / (abs_div + curl + 1e-4 * sound_speed / smoothing_length);
}

/// Pi_ij = -1/2 alpha B_ij v_sig mu_ij / rho_ij, mu_ij = min(v_ij . r^_ij, 0), v_sig = c_i + c_j - beta
/// mu_ij; dv_i/dt -= sum_j m_j Pi_ij gradW_ij, du_i/dt += 1/2 sum_j m_j Pi_ij v_ij . gradW_ij, with the mean
/// gradient (Monaghan 1997, J. Comput. Phys. 136, 298, in the SWIFT form of REFERENCES.md "Dissipation")
template <int Dim>
inline void viscosity_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g, ForceAcc<Dim>& acc) {
  const auto& p = view.particles;
  const auto i = static_cast<std::size_t>(g.i);
  const auto j = static_cast<std::size_t>(g.j);
  const Vec<Dim> v_ij = p.velocity[i] - p.velocity[j];
  const double mu_ij = std::min(v_ij.dot(g.r_ij) * g.inverse_r, 0.0);
  const double v_sig = p.sound_speed[i] + p.sound_speed[j] - view.parameters.viscosity_beta * mu_ij;
  acc.signal_velocity = std::max(acc.signal_velocity, v_sig);
  // No branch on mu_ij < 0: a receding pair has mu_ij = 0, hence pi_ij = 0 and adds exactly nothing,
  // and the loop avoids a mispredicted jump on half of the pairs.
  const double balsara_ij = 0.5 * (p.balsara[i] + p.balsara[j]);
  const double rho_ij = 0.5 * (p.density[i] + p.density[j]);
  const double pi_ij = -0.5 * view.parameters.viscosity_alpha * balsara_ij * v_sig * mu_ij / rho_ij;
  const Vec<Dim> grad_w_mean = 0.5 * (g.grad_w_i + g.grad_w_j);
  acc.acceleration -= p.mass[j] * pi_ij * grad_w_mean;
  acc.du_dt += 0.5 * p.mass[j] * pi_ij * v_ij.dot(grad_w_mean);
}

}  // namespace spsph::viscosity
