// Point-data names written per method (ARCHITECTURE.md; the same in VTU, HDF5 and ParaView states).
#pragma once

#include <string_view>
#include <vector>

namespace spsph {

/// Fields every method has.
inline std::vector<std::string_view> common_output_fields() {
  return {"density",          "pressure",    "internal_energy", "velocity",    "mass",
          "smoothing_length", "material_id", "particle_id",     "sound_speed", "neighbour_count"};
}

}  // namespace spsph
