// Instantiates the driver for 2D (all methods and kernels).
#include "app/run_dimension.hpp"

namespace spsph {
template int run_dimension<2>(const CommandLine&, const std::atomic<int>*);
}  // namespace spsph
