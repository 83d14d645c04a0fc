// HDF5 run files and checkpoints (SWIFT/Gadget layout plus our additions; README "Run file"): reading
// (io/run_file_reader.cpp) and atomic checkpoint writing (io/checkpoint_writer.cpp) over the HDF5 layer
// (io/hdf5_layer.hpp); io/child_read.hpp reads a file in a child process first.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/box.hpp"
#include "core/config.hpp"
#include "core/particles.hpp"

namespace spsph::io {

/// Where the integration stands; all zero for a fresh run file.
struct RunState {
  double time = 0.0;
  std::int64_t step = 0;
  std::int64_t next_frame = 0;  // index of the next VTU frame to write
  double next_output_time = 0.0;
  double next_checkpoint_time = 0.0;
  std::vector<double> frame_times;  // physical time of every frame written so far
  bool from_checkpoint = false;     // true when read from a checkpoint (/Checkpoint present)
  // Individual time steps (integrators/individual_steps.hpp): the block [block_start, block_end] being
  // integrated, at tick block_tick of its 2^52; no block (every particle synchronised at `time`) when false.
  bool in_block = false;
  double block_start = 0.0;
  double block_end = 0.0;
  std::int64_t block_tick = 0;
  std::int64_t updates_since_sort = 0;  // particle updates since the last sort of the particles
};

template <int Dim>
struct RunData {
  ParticleSet<Dim> particles;
  Box<Dim> box;
  RunConfig config;
  RunState state;
  bool has_pseudo_mass = false;  // /PartType0/PseudoMass present
  bool has_smoothing_length = false;
  bool has_density = false;  // /PartType0/Density present
  std::string scene_text;    // /Provenance scene, empty when absent
};

/// /Header attribute Dimension (1, 2 or 3; 3 when absent, as in SWIFT). Throws InputError.
int read_dimension(const std::string& path);

/// Reads a run file or checkpoint. Values in /Parameters and /Materials override `defaults`.
/// Throws InputError naming the file, the dataset or attribute, and what was expected.
template <int Dim>
RunData<Dim> read_run_file(const std::string& path, const RunConfig& defaults);

/// Reads the file at the dimension its header names (read_dimension) and discards the result: a check that it
/// loads. Throws InputError as read_run_file does, std::logic_error if the fields read have unequal lengths.
void read_at_its_dimension(const std::string& path);

/// Writes a restartable checkpoint atomically (temporary file, then rename).
template <int Dim>
void write_checkpoint(const std::string& path, const RunData<Dim>& data, const std::string& code_version);

}  // namespace spsph::io
