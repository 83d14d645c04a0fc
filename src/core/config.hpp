// Run configuration: every parameter the solver takes, with its name, default and meaning.
// The same table drives the command line (--end-time), the run file (/Parameters attribute
// end_time) and run.json, so that a parameter is declared exactly once.
#pragma once

#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace spsph {

/// One material: a name and its equation of state by name with its parameters (see src/eos).
struct Material {
  std::string name = "gas";
  std::string eos = "ideal_gas";
  std::map<std::string, double> parameters{{"gamma", 5.0 / 3.0}};
};

struct RunConfig {
  std::string method = "ssph";
  std::string kernel = "cubic_spline";
  double eta = 1.2348;
  double cfl = 0.1;
  double start_time = 0.0;
  double end_time = 1.0;
  double output_interval = 0.1;
  double checkpoint_interval = 0.0;
  double viscosity_alpha = 1.0;
  double viscosity_beta = 3.0;
  std::string viscosity_switch = "balsara";
  double diffusion_alpha = 0.0;
  std::string spsph_variant = "summed";
  double diffusion_cfl = 0.1;
  double h_tolerance = 1e-4;
  double h_min = 0.0;
  double h_max = 0.0;
  double dt_min = 0.0;
  int grad_h = 1;
  int threads = 0;
  double gravity_x = 0.0;
  double gravity_y = 0.0;
  double gravity_z = 0.0;
  double wcsph_delta = 0.1;
  std::string wall_slip = "no_slip";
  double acceleration_cfl = 0.25;
  double viscous_cfl = 0.125;
  std::string mass_calibration = "barotropic";
  std::string pseudo_mass_start = "number_density";
  std::vector<Material> materials{Material{}};
};

/// Description of one parameter for help texts.
struct ParameterInfo {
  std::string_view name;
  std::string_view help;
};

/// Calls f(name, reference, help) for every scalar parameter of the run, in a fixed order.
/// f is called with a double&, int& or std::string& reference.
template <class Config, class F>
void for_each_parameter(Config& c, F&& f) {
  f("method", c.method, "SPH formulation (see --list-methods)");
  f("kernel", c.kernel, "smoothing kernel: cubic_spline, wendland_c2, wendland_c4");
  f("eta", c.eta, "resolution eta: n_i h_i^D = eta^D (1.2348 ~ 15 neighbours in 2D with M4)");
  f("cfl", c.cfl, "Courant factor C: dt = 2 C gamma_K h / v_sig");
  f("start_time", c.start_time, "physical time of the initial conditions");
  f("end_time", c.end_time, "physical time at which the run stops");
  f("output_interval", c.output_interval, "physical time between VTU frames");
  f("checkpoint_interval", c.checkpoint_interval,
    "physical time between HDF5 checkpoints (0: at the end and when stopped only)");
  f("viscosity_alpha", c.viscosity_alpha, "artificial viscosity alpha (Monaghan 1997)");
  f("viscosity_beta", c.viscosity_beta, "artificial viscosity beta (signal velocity)");
  f("viscosity_switch", c.viscosity_switch,
    "viscosity switch: none, balsara, cullen_dehnen (alpha: its maximum)");
  f("diffusion_alpha", c.diffusion_alpha, "SPSPH pseudo-density diffusion alpha_D: D = alpha_D h c");
  f("spsph_variant", c.spsph_variant,
    "SPSPH variant: summed (seed eq. 9), integrated (continuity + diffusion), printed_sign");
  f("diffusion_cfl", c.diffusion_cfl, "explicit diffusion limit: dt <= C_D h^2 / D");
  f("h_tolerance", c.h_tolerance, "relative tolerance of the smoothing-length iteration");
  f("h_min", c.h_min, "smallest allowed smoothing length (0: 1e-6 of the box)");
  f("h_max", c.h_max, "largest allowed smoothing length (0: from the box)");
  f("dt_min", c.dt_min, "time-step floor below which the run is unstable (0: 1e-9 end_time)");
  f("grad_h", c.grad_h, "1: include the grad-h correction terms, 0: omit them");
  f("threads", c.threads, "OpenMP threads (0: all cores)");
  f("gravity_x", c.gravity_x, "uniform gravitational acceleration, x component");
  f("gravity_y", c.gravity_y, "uniform gravitational acceleration, y component");
  f("gravity_z", c.gravity_z, "uniform gravitational acceleration, z component");
  f("wcsph_delta", c.wcsph_delta, "WCSPH delta-SPH density diffusion delta (Antuono et al. 2010; 0: off)");
  f("wall_slip", c.wall_slip, "wall boundary particles: no_slip or free_slip (Adami, Hu & Adams 2012)");
  f("acceleration_cfl", c.acceleration_cfl, "acceleration limit: dt <= C_a sqrt(h / |a|) (0: off)");
  f("viscous_cfl", c.viscous_cfl,
    "viscous limit: dt <= C_v h^2 / nu, nu = alpha h v_sig / (2 (D + 2)) of the artificial viscosity (0: "
    "off)");
  f("mass_calibration", c.mass_calibration,
    "at the start, scale each material's masses so that the summed density of its median particle is the run "
    "file's density (summation methods): barotropic (Tait materials only), all, none");
  f("pseudo_mass_start", c.pseudo_mass_start,
    "SPSPH's Z where the run file has no PseudoMass: mass_weighted (Z = m / rho, rho = sum m W) or "
    "number_density (Z = 1 / sum W, Hu & Adams 2006)");
}

}  // namespace spsph
