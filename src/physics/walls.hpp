// Fixed wall boundary particles (ParticleKind wall) and uniform gravity: the hooks the driver calls after
// its density pass (wall states from the fluid) and after its force pass (body force, walls held fixed).
#pragma once

#include <cmath>

#include "core/active_set.hpp"
#include "core/box.hpp"
#include "core/particles.hpp"
#include "eos/eos.hpp"
#include "methods/pair.hpp"

namespace spsph::walls {

template <int Dim>
Vec<Dim> gravity_vector(const MethodParameters& parameters) {
  Vec<Dim> g;
  for (int a = 0; a < Dim; ++a) g[a] = parameters.gravity[static_cast<std::size_t>(a)];
  return g;
}

/// Wall states from the fluid within each wall particle's support (Adami, Hu & Adams 2012, J. Comput. Phys.
/// 231, 7057):
///   P_w = [sum_f P_f W_wf + (g - a_w) . sum_f rho_f r_wf W_wf] / sum_f W_wf   (eq. 27; fixed walls: a_w = 0)
///   rho_w = rho(P_w) through the wall material's EoS where it is barotropic (eq. 28); a gas wall keeps its
///   density and takes u_w = u(rho_w, P_w), so that its EoS gives P_w (and DISPH's x = (gamma-1) m u sees it)
///   v~_w = 2 v_w - sum_f v_f W_wf / sum_f W_wf   (eqs. 22-23; the no-slip velocity, for the viscous term)
/// A wall particle with no fluid in reach keeps the state of the density pass.
/// for_each_candidate(w, f) calls f(j) for every j within reach of wall particle w (its support at least).
/// pressure_weight: also set a non-ideal wall's Y = m P_w / rho_w (general-EoS DISPH's volume weight) where
/// the fluid gives it a positive pressure; a wall out of the fluid's reach keeps its Y.
/// Only the wall particles of `active` are updated.
template <int Dim, class Kernel, class ForEachCandidate>
void extrapolate_wall_states(ParticleSet<Dim>& p, const Box<Dim>& box,
                             const ForEachCandidate& for_each_candidate, const EosTable& eos,
                             const MethodParameters& parameters, const ActiveSet& active,
                             bool pressure_weight = false) {
  const Index count = active.count(p.size());
  const Vec<Dim> g = gravity_vector<Dim>(parameters);
#pragma omp parallel for schedule(dynamic, 64)
  for (Index position = 0; position < count; ++position) {
    const Index w = active[position];
    const auto k = static_cast<std::size_t>(w);
    if (!p.is_wall(k)) continue;
    const Vec<Dim> r_w = p.position[k];
    const double h = p.smoothing_length[k];
    const double support = Kernel::template support<Dim>(h);
    double weight = 0.0;
    double pressure_sum = 0.0;
    Vec<Dim> weighted_offset = Vec<Dim>::Zero();
    Vec<Dim> velocity_sum = Vec<Dim>::Zero();
    for_each_candidate(w, [&](Index f) {
      const auto l = static_cast<std::size_t>(f);
      if (p.is_wall(l)) return;
      const Vec<Dim> r_wf = box.separation(r_w, p.position[l]);
      const double r = r_wf.norm();
      if (r >= support) return;
      const double w_wf = Kernel::template value<Dim>(r, h);
      weight += w_wf;
      pressure_sum += p.pressure[l] * w_wf;
      weighted_offset += p.density[l] * w_wf * r_wf;
      velocity_sum += p.velocity[l] * w_wf;
    });
    if (!(weight > 0.0)) {
      p.wall_velocity[k] = p.velocity[k];
      continue;
    }
    const double pressure = (pressure_sum + g.dot(weighted_offset)) / weight;
    const int material = p.material_id[k];
    if (const auto rho = eos.barotropic_density(material, pressure)) {
      p.density[k] = *rho;
    } else if (const auto u = eos.gas_internal_energy(material, p.density[k], pressure)) {
      p.internal_energy[k] = *u;
    }
    p.pressure[k] = pressure;
    p.sound_speed[k] = eos.sound_speed(material, p.density[k], p.internal_energy[k]);
    if (pressure_weight && !eos.is_ideal_gas(material) && pressure > 0.0) {
      p.pseudo_mass[k] = p.mass[k] * pressure / p.density[k];
    }
    p.wall_velocity[k] = parameters.no_slip_walls ? Vec<Dim>(2.0 * p.velocity[k] - velocity_sum / weight)
                                                  : Vec<Dim>(p.velocity[k]);
  }
}

/// After the force pass: fluid particles feel uniform gravity g; wall particles are held fixed (no
/// acceleration, no rates), so the integrator leaves them where they are. Only the particles of `active`.
template <int Dim>
void finish_forces(ParticleSet<Dim>& p, const MethodParameters& parameters,
                   const ActiveSet& active = ActiveSet::everyone()) {
  const Vec<Dim> g = gravity_vector<Dim>(parameters);
  const Index count = active.count(p.size());
  const bool has_pseudo_mass_rate = !p.pseudo_mass_rate.empty();
  const bool has_pseudo_density_rate = !p.pseudo_density_rate.empty();
#pragma omp parallel for schedule(static)
  for (Index position = 0; position < count; ++position) {
    const auto k = static_cast<std::size_t>(active[position]);
    if (p.is_wall(k)) {
      p.acceleration[k].setZero();
      p.internal_energy_rate[k] = 0.0;
      if (has_pseudo_mass_rate) p.pseudo_mass_rate[k] = 0.0;
      if (has_pseudo_density_rate) p.pseudo_density_rate[k] = 0.0;
    } else {
      p.acceleration[k] += g;  // dv/dt = ... + g
    }
  }
}

}  // namespace spsph::walls
