// What a method's start hook (MethodBase::start) is given at the start of a fresh run.
#pragma once

#include <vector>

#include "core/box.hpp"
#include "core/config.hpp"
#include "core/hydro.hpp"
#include "core/method_parameters.hpp"
#include "core/particles.hpp"
#include "eos/eos.hpp"
#include "methods/ssph/ssph.hpp"
#include "physics/liquid_start.hpp"

namespace spsph {

/// The particles (h set, nothing else computed yet), what the run file provided, and the density passes a
/// method may need to start its own fields.
template <SphMethod Method, int Dim, class Kernel>
class RunStart {
 public:
  struct Provided {
    bool pseudo_mass = false;  // /PartType0/PseudoMass
    bool density = false;      // /PartType0/Density
  };

  /// Which density a mass calibration compares the run file's with.
  enum class SummedDensity {
    own,            // the method's density pass with y summed (SPSPH's m y / Z, SSPH's sum)
    mass_weighted,  // rho = sum_j m_j W(r_ij, h_i) (estimate_density_with_mass_weights)
  };

  /// file_density: the run file's density, before any estimate replaced it (meaningful where provided).
  RunStart(ParticleSet<Dim>& particles, const Box<Dim>& box, const RunConfig& config,
           const Hydro<Method, Dim, Kernel>& hydro, Provided provided,
           const std::vector<double>& file_density)
      : particles_(particles),
        box_(box),
        config_(config),
        hydro_(hydro),
        provided_(provided),
        file_density_(file_density) {}

  [[nodiscard]] ParticleSet<Dim>& particles() { return particles_; }
  [[nodiscard]] const EosTable& eos() const { return hydro_.eos(); }
  [[nodiscard]] const RunConfig& config() const { return config_; }
  [[nodiscard]] const MethodParameters& parameters() const { return hydro_.parameters(); }
  [[nodiscard]] bool has_pseudo_mass() const { return provided_.pseudo_mass; }
  [[nodiscard]] bool has_density() const { return provided_.density; }
  /// The run file's /PartType0/Density (with has_density()).
  [[nodiscard]] const std::vector<double>& file_density() const { return file_density_; }
  /// The factor each material's masses were scaled by (calibrate_masses); empty where none was.
  [[nodiscard]] const std::vector<double>& mass_factors() const { return mass_factors_; }

  /// rho_i = sum_j m_j W(r_ij, h_i) with converged h (SSPH's density pass), to start a method's own fields
  /// from when the file has none.
  void estimate_density_with_mass_weights() {
    Hydro<Ssph, Dim, Kernel>(particles_, box_, config_).compute_density();
  }

  /// The method's density pass with another configuration (e.g. another variant).
  void density_pass(const RunConfig& config) {
    Hydro<Method, Dim, Kernel>(particles_, box_, config).compute_density();
  }

  /// mass_calibration (physics/liquid_start.hpp): scales the masses of each barotropic material (barotropic)
  /// or of every material (all) so that the summed density of its median fluid particle is the run file's.
  /// Nothing where mass_calibration is none, the run file has no density or no material is to be calibrated.
  void calibrate_masses(SummedDensity summed) {
    const auto calibration = choice_value("mass_calibration", mass_calibrations, config_.mass_calibration);
    if (calibration == MassCalibration::none || !provided_.density) return;
    const bool every_material = calibration == MassCalibration::all;
    bool any_calibrated = every_material;
    for (std::size_t m = 0; m < eos().size(); ++m)
      any_calibrated = any_calibrated || eos().is_barotropic(static_cast<int>(m));
    if (!any_calibrated) return;
    if (summed == SummedDensity::mass_weighted) {
      estimate_density_with_mass_weights();
    } else {
      RunConfig summed_config = config_;
      summed_config.spsph_variant = "summed";
      density_pass(summed_config);
    }
    mass_factors_ =
        liquid_start::mass_factors(particles_, file_density_, particles_.density, eos(), every_material);
    liquid_start::scale_masses(particles_, mass_factors_);
  }

 private:
  ParticleSet<Dim>& particles_;
  const Box<Dim>& box_;
  const RunConfig& config_;
  const Hydro<Method, Dim, Kernel>& hydro_;
  Provided provided_;
  const std::vector<double>& file_density_;
  std::vector<double> mass_factors_;
};

}  // namespace spsph
