// Particle sets compared bit for bit, field by field (restarts, kept candidate lists).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "core/particles.hpp"

namespace spsph::testing_support {

/// Field names in ParticleSet::for_each_field order (for failure messages).
constexpr std::array<const char*, 29> field_names{"position",
                                                  "velocity",
                                                  "mass",
                                                  "internal_energy",
                                                  "smoothing_length",
                                                  "pseudo_mass",
                                                  "pseudo_density",
                                                  "particle_id",
                                                  "material_id",
                                                  "particle_kind",
                                                  "acceleration",
                                                  "internal_energy_rate",
                                                  "pseudo_mass_rate",
                                                  "pseudo_density_rate",
                                                  "density",
                                                  "pressure",
                                                  "sound_speed",
                                                  "number_density",
                                                  "grad_h_term",
                                                  "velocity_divergence",
                                                  "velocity_curl",
                                                  "balsara",
                                                  "signal_velocity",
                                                  "diffusion_coefficient",
                                                  "neighbour_count",
                                                  "pressure_clamped",
                                                  "wall_velocity",
                                                  "viscosity_alpha",
                                                  "previous_velocity_divergence"};

/// The bytes of every field, in for_each_field order: equal bytes mean bit-identical fields.
template <int Dim>
std::vector<std::string> field_bytes(ParticleSet<Dim> particles) {
  std::vector<std::string> bytes;
  particles.for_each_field([&bytes](auto& field) {
    bytes.emplace_back(reinterpret_cast<const char*>(field.data()), field.size() * sizeof(field.front()));
  });
  return bytes;
}

/// The names of the fields whose bytes differ between a and b (empty: the sets are bit-identical).
template <int Dim>
std::vector<std::string> differing_fields(const ParticleSet<Dim>& a, const ParticleSet<Dim>& b) {
  const auto bytes_a = field_bytes(a);
  const auto bytes_b = field_bytes(b);
  std::vector<std::string> differing;
  for (std::size_t k = 0; k < field_names.size() && k < bytes_a.size(); ++k) {
    if (bytes_a[k] != bytes_b[k]) differing.emplace_back(field_names[k]);
  }
  if (bytes_a.size() != field_names.size()) differing.emplace_back("(field count differs from field_names)");
  return differing;
}

}  // namespace spsph::testing_support
