// Weakly-compressible SPH for liquids as in DualSPHysics (Dominguez et al. 2022, Comput. Part. Mech. 9, 867):
// density by the continuity equation with delta-SPH density diffusion, constant smoothing length,
// artificial viscosity, fixed wall particles (src/physics/walls.hpp) and usually the Tait EoS.
#pragma once

#include <algorithm>
#include <string_view>

#include "methods/method.hpp"

namespace spsph {

/// x_i = m_i (MethodBase's), so that rho_i = m_i y_i / x_i = y_i, the integrated density.
struct Wcsph : MethodBase<Wcsph> {
  static constexpr std::string_view name = "wcsph";
  static constexpr std::string_view description =
      "weakly-compressible SPH: continuity density, delta-SPH, constant h (DualSPHysics-style)";
  /// y = rho is integrated from the run file's density, never summed; h keeps its initial value: an
  /// isolated splash particle does not need a converged h.
  static constexpr MethodTraits traits{.density_by_continuity = true, .fixed_smoothing_length = true};

  /// The continuity density starts from the run file's density (hydrostatic under gravity), else the sum.
  template <class RunStart>
  static void start(RunStart& run) {
    if (!run.has_density()) run.estimate_density_with_mass_weights();
    run.particles().pseudo_density = run.particles().density;
  }

  /// One pair, with the mean kernel gradient gradW_ij = (gradW(h_i) + gradW(h_j)) / 2:
  ///   dv_i/dt = -sum_j m_j [(P_i + P_j) / (rho_i rho_j) + Pi_ij] gradW_ij   (Dominguez et al. 2022, sec. 2,
  ///   momentum) du_i/dt = 1/2 sum_j m_j [(P_i + P_j) / (rho_i rho_j) + Pi_ij] v_ij . gradW_ij (the matching
  ///   energy) drho_i/dt = rho_i sum_j (m_j / rho_j) v_ij . gradW_ij + delta-SPH term   (ibid., continuity)
  template <int Dim>
  [[gnu::always_inline]] static void force_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                ForceAcc<Dim>& acc) {
    const auto& p = view.particles;
    const auto& prm = view.parameters;
    const auto i = static_cast<std::size_t>(g.i);
    const auto j = static_cast<std::size_t>(g.j);
    const bool wall_j = p.is_wall(j);
    const Vec<Dim> grad_w = 0.5 * (g.grad_w_i() + g.grad_w_j());
    const double rho_i = p.density[i];
    const double rho_j = p.density[j];
    const double m_j = p.mass[j];
    const Vec<Dim> v_ij = p.velocity[i] - p.velocity[j];
    const double h_ij = 0.5 * (p.smoothing_length[i] + p.smoothing_length[j]);
    const double c_ij = 0.5 * (p.sound_speed[i] + p.sound_speed[j]);
    const double rho_mean = 0.5 * (rho_i + rho_j);
    const double r2_regular = g.r * g.r + 0.01 * h_ij * h_ij;

    const double mu_signal = std::min(g.v_dot_r / g.r, 0.0);
    acc.signal_velocity =
        std::max(acc.signal_velocity, p.sound_speed[i] + p.sound_speed[j] - prm.viscosity_beta * mu_signal);

    // Artificial viscosity Pi_ij = -alpha c_ij mu_ij / rho_ij, mu_ij = h_ij v_ij . r_ij / (r^2 + 0.01 h^2)
    // where v_ij . r_ij < 0 (Monaghan 1992, Annu. Rev. Astron. Astrophys. 30, 543, sec. 4, as in
    // DualSPHysics). Against a wall the viscous term sees the wall's no-slip velocity (Adami et al. 2012, eq.
    // 23), and free-slip walls have none.
    double pi_ij = 0.0;
    const Vec<Dim> v_viscous = wall_j ? Vec<Dim>(p.velocity[i] - p.wall_velocity[j]) : v_ij;
    const double v_dot_r_viscous = v_viscous.dot(g.r_ij);
    if (v_dot_r_viscous < 0.0 && (!wall_j || prm.no_slip_walls)) {
      const double mu_ij = h_ij * v_dot_r_viscous / r2_regular;
      pi_ij = -prm.viscosity_alpha * c_ij * mu_ij / rho_mean;
    }
    const double pressure_term = (p.pressure[i] + p.pressure[j]) / (rho_i * rho_j);
    acc.acceleration -= m_j * (pressure_term + pi_ij) * grad_w;
    acc.du_dt += 0.5 * m_j * (pressure_term * v_ij.dot(grad_w) + pi_ij * v_viscous.dot(grad_w));

    acc.pseudo_density_rate += rho_i * (m_j / rho_j) * v_ij.dot(grad_w);
    // The diffusive term smooths a density that is continuous; across the contact of two materials (water and
    // air: 1000 to 1) it would carry one into the other, so it acts within one material only.
    if (wall_j || prm.density_diffusion_delta <= 0.0 || p.material_id[i] != p.material_id[j]) return;
    acc.pseudo_density_rate += density_diffusion_pair(view, g, grad_w, h_ij, c_ij, rho_mean, r2_regular);
  }

  /// delta-SPH density diffusion between fluid particles (Molteni & Colagrossi 2009, Comput. Phys. Commun.
  /// 180, 861, the diffusive term psi_ij; delta h c as Antuono et al. 2010, Comput. Phys. Commun. 181, 532)
  /// with the hydrostatic part removed (Fourtakas et al. 2019, Comput. Fluids 190, 346):
  ///   D_i = 2 delta h c sum_j (rho_j - rho_i - rho^H_ji) (r_ji . gradW_ij) / (r^2 + 0.01 h^2) m_j / rho_j
  ///   rho^H_ji = rho_ij g . (r_j - r_i) / c_ij^2, the hydrostatic density difference (Fourtakas et al. use
  ///   the Tait form rho0 [(1 + rho0 g z_ji / B)^(1/gamma) - 1]; to first order in r_ij both are this one,
  ///   which holds for any barotropic EoS: drho = rho g . dr / c^2)
  template <int Dim>
  static double density_diffusion_pair(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                       const Vec<Dim>& grad_w, double h_ij, double c_ij, double rho_mean,
                                       double r2_regular) {
    const auto& p = view.particles;
    const auto i = static_cast<std::size_t>(g.i);
    const auto j = static_cast<std::size_t>(g.j);
    double g_dot_r_ji = 0.0;
    for (int a = 0; a < Dim; ++a)
      g_dot_r_ji -= view.parameters.gravity[static_cast<std::size_t>(a)] * g.r_ij[a];
    const double hydrostatic = rho_mean * g_dot_r_ji / (c_ij * c_ij);
    const double difference = p.density[j] - p.density[i] - hydrostatic;
    return 2.0 * view.parameters.density_diffusion_delta * h_ij * c_ij * difference * (-g.r_ij.dot(grad_w)) /
           r2_regular * p.mass[j] / p.density[j];
  }

  /// Both sides of a pair: force_pair from each side (its terms share nothing worth sharing).
  template <int Dim>
  [[gnu::always_inline]] static void force_pair_symmetric(const ForceView<Dim>& view, const PairGeom<Dim>& g,
                                                          ForceAcc<Dim>& acc_i, ForceAcc<Dim>& acc_j) {
    force_pair_from_each_side(view, g, acc_i, acc_j);
  }
};

}  // namespace spsph
