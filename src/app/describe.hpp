// spsph-solver --describe: the solver described from its registries and tables, as JSON, for the pipeline.
#pragma once

#include <string>

namespace spsph {

/// The description: the methods (name, description, traits, output fields), the kernels (gamma_K per
/// dimension), the parameters (type, default, range, choices), the per-particle fields and the exit codes.
/// Everything in it comes from the one declaration of each (methods/registry.hpp, kernels/kernels.hpp,
/// core/config.hpp, core/particles.hpp, core/errors.hpp).
std::string solver_description();

}  // namespace spsph
