// Artificial viscosity: Monaghan (1997) signal-velocity form with the Balsara (1995) switch, and the
// time-dependent alpha_i of Cullen & Dehnen (2010) in the simplified form of SWIFT's SPHENIX.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>

#include "methods/pair.hpp"

namespace spsph::viscosity {

/// B_i = |div v| / (|div v| + |curl v| + 1e-4 c_i / h_i)   (Balsara 1995, J. Comput. Phys. 121, 357)
inline double balsara(double divergence, double curl, double sound_speed, double smoothing_length) {
  const double abs_div = std::abs(divergence);
  return abs_div / (abs_div + curl + 1e-4 * sound_speed / smoothing_length);
}

/// Decay length l of alpha_i in units of the sound-crossing time H/c (SWIFT SPHENIX viscosity_length)
inline constexpr double alpha_decay_length = 0.25;

/// alpha_loc = alpha_max S / (c^2 + S), S = H^2 max(0, -d(div v)/dt) where div v < 0, else 0
/// (Cullen & Dehnen 2010, MNRAS 408, 669, sec. 3, simplified as in SWIFT SPHENIX, Borrow et al. 2022,
/// MNRAS 511, 2367)
inline double local_alpha(double divergence, double divergence_rate, double support, double sound_speed,
                          double alpha_max) {
  if (!(divergence < 0.0)) return 0.0;
  const double shock = support * support * std::max(0.0, -divergence_rate);
  return alpha_max * shock / (sound_speed * sound_speed + shock);
}

/// alpha_i rises to alpha_loc at once and otherwise decays towards it as d alpha/dt = (alpha_loc - alpha)
/// / tau, tau = H / (l c), integrated exactly over dt (SWIFT SPHENIX, Borrow et al. 2022)
inline double evolved_alpha(double alpha, double alpha_loc, double dt, double support, double sound_speed) {
  if (alpha_loc >= alpha) return alpha_loc;
  const double tau = support / (alpha_decay_length * sound_speed);
  return alpha_loc + (alpha - alpha_loc) * std::exp(-dt / tau);
}

/// After particle k's density pass dt after its previous one: alpha_k from local_alpha and evolved_alpha,
/// with d(div v)/dt = (div v - div v_previous) / dt; then div v_previous = div v. Needs velocity_divergence,
/// sound_speed and smoothing_length of this pass; support = gamma_K h.
template <class Particles>
void update_alpha_of(Particles& p, std::size_t k, double dt, double support_over_h, double alpha_max) {
  const double support = support_over_h * p.smoothing_length[k];
  const double rate = (p.velocity_divergence[k] - p.previous_velocity_divergence[k]) / dt;
  const double alpha_loc = local_alpha(p.velocity_divergence[k], rate, support, p.sound_speed[k], alpha_max);
  p.viscosity_alpha[k] = evolved_alpha(p.viscosity_alpha[k], alpha_loc, dt, support, p.sound_speed[k]);
  p.previous_velocity_divergence[k] = p.velocity_divergence[k];
}

/// update_alpha_of for every particle, dt after the previous density pass of all.
template <class Particles>
void update_alpha(Particles& p, double dt, double support_over_h, double alpha_max) {
  const auto n = p.viscosity_alpha.size();
#pragma omp parallel for schedule(static)
  for (std::size_t k = 0; k < n; ++k) update_alpha_of(p, k, dt, support_over_h, alpha_max);
}

/// At the start of a run: alpha_i = 0 and d(div v)/dt = 0 (no previous pass), as SPHENIX starts from
/// its minimum alpha.
template <class Particles>
void start_alpha(Particles& p) {
  std::fill(p.viscosity_alpha.begin(), p.viscosity_alpha.end(), 0.0);
  p.previous_velocity_divergence = p.velocity_divergence;
}

/// Pi_ij = -1/2 alpha B_ij v_sig mu_ij / rho_ij, mu_ij = min(v_ij . r^_ij, 0), v_sig = c_i + c_j - beta
/// mu_ij; dv_i/dt -= sum_j m_j Pi_ij gradW_ij, du_i/dt += 1/2 sum_j m_j Pi_ij v_ij . gradW_ij, with the mean
/// gradient (Monaghan 1997, J. Comput. Phys. 136, 298, in SWIFT's form; docs/method.md "Dissipation");
/// with the time-dependent switch alpha B_ij = (alpha_i B_i + alpha_j B_j) / 2 (SWIFT SPHENIX). For i and for
/// j at once: j's terms are bit for bit those of the mirrored pair (mu_ij, v_sig and Pi_ij are symmetric, the
/// mean gradient changes sign).
template <int Dim>
[[gnu::always_inline]] inline void viscosity_pair_symmetric(const ForceView<Dim>& view,
                                                            const PairGeom<Dim>& g, ForceAcc<Dim>& acc_i,
                                                            ForceAcc<Dim>& acc_j) {
  const auto& p = view.particles;
  const auto i = static_cast<std::size_t>(g.i);
  const auto j = static_cast<std::size_t>(g.j);
  const double mu_ij = std::min(g.v_dot_r * g.inverse_r, 0.0);
  const double v_sig = p.sound_speed[i] + p.sound_speed[j] - view.parameters.viscosity_beta * mu_ij;
  acc_i.signal_velocity = std::max(acc_i.signal_velocity, v_sig);
  acc_j.signal_velocity = std::max(acc_j.signal_velocity, v_sig);
  // Against a wall particle the viscous term sees the wall's no-slip velocity v~_w = 2 v_w - <v_f> (Adami,
  // Hu & Adams 2012, J. Comput. Phys. 231, 7057, eq. 23); a free-slip wall has no viscous term.
  double v_dot_r = g.v_dot_r;
  if (!p.wall_velocity.empty() && p.is_wall(i) != p.is_wall(j)) {
    if (!view.parameters.no_slip_walls) return;
    const Vec<Dim>& v_i = p.is_wall(i) ? p.wall_velocity[i] : p.velocity[i];
    const Vec<Dim>& v_j = p.is_wall(j) ? p.wall_velocity[j] : p.velocity[j];
    v_dot_r = (v_i - v_j).dot(g.r_ij);
  }
  const double mu_viscous = std::min(v_dot_r * g.inverse_r, 0.0);
  // No branch on mu_ij < 0: a receding pair has mu_ij = 0, hence pi_ij = 0 and adds exactly nothing,
  // and the loop avoids a mispredicted jump on half of the pairs.
  const double alpha_ij =
      view.parameters.time_dependent_alpha
          ? 0.5 * (p.viscosity_alpha[i] * p.balsara[i] + p.viscosity_alpha[j] * p.balsara[j])
          : view.parameters.viscosity_alpha * 0.5 * (p.balsara[i] + p.balsara[j]);
  const double rho_ij = 0.5 * (p.density[i] + p.density[j]);
  const double pi_ij = -0.5 * alpha_ij * v_sig * mu_viscous / rho_ij;
  // Radial kernels: the mean gradient is gradient_mean r_ij, so v_ij . gradW_ij = gradient_mean v_dot_r.
  const double gradient_mean = 0.5 * (g.gradient_i + g.gradient_j);
  acc_i.acceleration -= (p.mass[j] * pi_ij * gradient_mean) * g.r_ij;
  acc_j.acceleration += (p.mass[i] * pi_ij * gradient_mean) * g.r_ij;
  const double work = gradient_mean * v_dot_r;
  acc_i.du_dt += 0.5 * p.mass[j] * pi_ij * work;
  acc_j.du_dt += 0.5 * p.mass[i] * pi_ij * work;
}

/// viscosity_pair_symmetric for i alone (j's terms go to a local that nothing reads, so the compiler drops
/// their arithmetic).
template <int Dim>
[[gnu::always_inline]] inline void viscosity_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                  ForceAcc<Dim>& acc) {
  ForceAcc<Dim> discarded;
  viscosity_pair_symmetric(view, g, acc, discarded);
}

}  // namespace spsph::viscosity
