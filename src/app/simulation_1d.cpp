// Instantiates the driver for 1D (all methods and kernels).
#include "app/run_dimension.hpp"

namespace spsph {
template int run_dimension<1>(const CommandLine&, const std::atomic<int>*);
}  // namespace spsph
