// The one registration point for methods: the solver's --method choices, --list-methods (which the
// pipeline reads), the output fields and the typed tests all derive from this list.
#pragma once

#include <tuple>

#include "methods/disph/disph.hpp"
#include "methods/spsph/spsph.hpp"
#include "methods/ssph/ssph.hpp"
#include "methods/wcsph/wcsph.hpp"

namespace spsph {

using AllMethods = std::tuple<Ssph, Disph, Spsph, Wcsph>;

}  // namespace spsph
