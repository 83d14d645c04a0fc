// VTU particle frames (VTK XML UnstructuredGrid, one VTK_VERTEX per particle) and the .pvd index.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/particles.hpp"

namespace spsph::io {

/// Point-data names, the same in VTU, HDF5 and ParaView states (the field table, core/particles.hpp).
/// `fields` selects which of them to write; unknown names throw std::invalid_argument.
/// Inline binary (base64), zlib, UInt64 headers, TimeValue in the field data; written atomically.
template <int Dim>
void write_vtu_frame(const std::string& path, const ParticleSet<Dim>& particles, double time,
                     const std::vector<std::string_view>& fields);

/// Writes `<dir>/particles.pvd` listing `particles_%06d.vtu` for every time in `frame_times`,
/// with the physical time in `timestep`; written atomically.
void write_pvd(const std::string& directory, const std::vector<double>& frame_times);

/// The file name of frame k: particles_%06d.vtu.
std::string frame_file_name(std::int64_t frame);

}  // namespace spsph::io
