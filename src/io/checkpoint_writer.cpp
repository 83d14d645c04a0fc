// Writing checkpoints atomically (a temporary file, then a rename), every failure an OutputError naming the
// file and what could not be written (see run_file.hpp).
#include <hdf5.h>

#include <array>
#include <cstdint>
#include <filesystem>
#include <string_view>
#include <type_traits>

#include "core/errors.hpp"
#include "io/hdf5_layer.hpp"
#include "io/run_file.hpp"

namespace spsph::io {
namespace {

using namespace hdf5;

// ------------------------------------------------------------------------------------------------
// Writing
// ------------------------------------------------------------------------------------------------

/// The checkpoint being written; every failure names it.
struct Target {
  std::string path;
  template <class Id>
  Id check(Id status, const std::string& what) const {
    if (status < 0) throw OutputError(path + ": cannot write " + what + ": " + hdf5_error_text());
    return status;
  }
};

Handle create_group(const Target& target, const Location& at, const std::string& name) {
  const std::string path = child_path(at, name);
  return {target.check(H5Gcreate2(at.id, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), path),
          H5Gclose};
}

/// A rank-1 dataset (columns == 0) or a (rows, columns) dataset of T.
template <class T>
void write_dataset(const Target& target, const Location& at, const std::string& name, const T* values,
                   std::size_t count, std::size_t columns) {
  const std::string label = child_path(at, name);
  const std::array<hsize_t, 2> dims{columns == 0 ? count : count / columns, columns};
  const Handle space(target.check(H5Screate_simple(columns == 0 ? 1 : 2, dims.data(), nullptr), label),
                     H5Sclose);
  const Handle dataset(target.check(H5Dcreate2(at.id, name.c_str(), file_type<T>(), space.get(), H5P_DEFAULT,
                                               H5P_DEFAULT, H5P_DEFAULT),
                                    label),
                       H5Dclose);
  if (count > 0) {
    target.check(H5Dwrite(dataset.get(), memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, values), label);
  }
}

template <class T>
void write_dataset(const Target& target, const Location& at, const std::string& name,
                   const std::vector<T>& values, std::size_t columns) {
  write_dataset(target, at, name, values.data(), values.size(), columns);
}

/// A per-particle field, checked against the particle count first.
template <class T>
void write_field(const Target& target, const Location& at, const std::string& name,
                 const std::vector<T>& values, std::size_t n) {
  if (values.size() != n) {
    throw OutputError(target.path + ": cannot write " + child_path(at, name) + ": the field has " +
                      std::to_string(values.size()) + " entries for " + std::to_string(n) + " particles");
  }
  write_dataset(target, at, name, values, 0);
}

template <int Dim>
void write_vectors(const Target& target, const Location& at, const std::string& name,
                   const std::vector<Vec<Dim>>& vectors, std::size_t n, std::size_t columns) {
  if (vectors.size() != n) {
    throw OutputError(target.path + ": cannot write " + child_path(at, name) + ": the field has " +
                      std::to_string(vectors.size()) + " entries for " + std::to_string(n) + " particles");
  }
  if (columns == static_cast<std::size_t>(Dim)) {  // Vec<Dim> entries are Dim contiguous doubles: no copy
    static_assert(sizeof(Vec<Dim>) == Dim * sizeof(double));
    write_dataset(target, at, name, vectors.empty() ? nullptr : vectors.front().data(), n * columns, columns);
    return;
  }
  std::vector<double> flat(n * columns, 0.0);
  for (std::size_t i = 0; i < n; ++i) {
    for (int a = 0; a < Dim; ++a) flat[i * columns + static_cast<std::size_t>(a)] = vectors[i][a];
  }
  write_dataset(target, at, name, flat, columns);
}

/// A numeric attribute: scalar when `scalar`, else a 1-D array.
template <class T>
void write_attribute(const Target& target, const Location& at, const std::string& name,
                     const std::vector<T>& values, bool scalar) {
  const std::string label = attribute_label(at, name);
  const hsize_t count = values.size();
  const Handle space(
      target.check(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &count, nullptr), label), H5Sclose);
  const Handle attribute(
      target.check(H5Acreate2(at.id, name.c_str(), file_type<T>(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                   label),
      H5Aclose);
  target.check(H5Awrite(attribute.get(), memory_type<T>(), values.data()), label);
}

template <class T>
void write_scalar(const Target& target, const Location& at, const std::string& name, T value) {
  write_attribute(target, at, name, std::vector<T>{value}, true);
}

/// A variable-length UTF-8 string attribute, as h5py writes a Python str.
void write_string(const Target& target, const Location& at, const std::string& name,
                  const std::string& value) {
  const std::string label = attribute_label(at, name);
  const Handle type(target.check(H5Tcopy(H5T_C_S1), label), H5Tclose);
  target.check(H5Tset_size(type.get(), H5T_VARIABLE), label);
  target.check(H5Tset_cset(type.get(), H5T_CSET_UTF8), label);
  const Handle space(target.check(H5Screate(H5S_SCALAR), label), H5Sclose);
  const Handle attribute(
      target.check(H5Acreate2(at.id, name.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), label),
      H5Aclose);
  const char* text = value.c_str();
  target.check(H5Awrite(attribute.get(), type.get(), static_cast<const void*>(&text)), label);
}

template <int Dim>
void write_header(const Target& target, const Location& file, const RunData<Dim>& data, std::size_t n) {
  const Handle group = create_group(target, file, "Header");
  const Location at{group.get(), "/Header"};
  // Axes beyond Dim: unit size, zero origin, periodic (the run-file defaults).
  std::vector<double> size(3, 1.0);
  std::vector<double> origin(3, 0.0);
  std::vector<std::int32_t> periodic(3, 1);
  for (int a = 0; a < Dim; ++a) {
    const auto k = static_cast<std::size_t>(a);
    size[k] = data.box.size[a];
    origin[k] = data.box.lower[a];
    periodic[k] = data.box.periodic[k] ? 1 : 0;
  }
  write_attribute(target, at, "BoxSize", size, false);
  write_attribute(target, at, "BoxOrigin", origin, false);
  write_attribute(target, at, "Periodic", periodic, false);
  write_scalar<std::int32_t>(target, at, "Dimension", Dim);
  write_scalar(target, at, "Time", data.state.time);
  write_attribute(target, at, "NumPart_Total",
                  std::vector<std::int64_t>{static_cast<std::int64_t>(n), 0, 0, 0, 0, 0}, false);
}

/// A field of the field table as dataset `name`: scalars of its type, or vectors of `columns` components.
template <int Dim, class T>
void write_table_field(const Target& target, const Location& at, const std::string& name,
                       const std::vector<T>& values, std::size_t n, std::size_t columns) {
  if constexpr (std::is_same_v<T, Vec<Dim>>) {
    write_vectors<Dim>(target, at, name, values, n, columns);
  } else {
    write_field(target, at, name, values, n);
  }
}

/// /PartType0: every field of the field table with a /PartType0 dataset (vectors as (N, 3), as SWIFT).
template <int Dim>
void write_particles(const Target& target, const Location& file, const ParticleSet<Dim>& p, std::size_t n) {
  const Handle group = create_group(target, file, "PartType0");
  const Location at{group.get(), "/PartType0"};
  p.for_each_field([&](const FieldInfo& field, const auto& values) {
    if (!field.run_file.empty())
      write_table_field<Dim>(target, at, std::string(field.run_file), values, n, 3);
  });
}

void write_materials(const Target& target, const Location& file, const std::vector<Material>& materials) {
  const Handle group = create_group(target, file, "Materials");
  const Location at{group.get(), "/Materials"};
  for (std::size_t k = 0; k < materials.size(); ++k) {
    const Handle material_group = create_group(target, at, std::to_string(k));
    const Location material_at{material_group.get(), child_path(at, std::to_string(k))};
    write_string(target, material_at, "name", materials[k].name);
    write_string(target, material_at, "eos", materials[k].eos);
    for (const auto& [name, value] : materials[k].parameters) write_scalar(target, material_at, name, value);
  }
}

void write_parameters(const Target& target, const Location& file, const RunConfig& config) {
  const Handle group = create_group(target, file, "Parameters");
  const Location at{group.get(), "/Parameters"};
  for_each_parameter(config, [&target, &at](const ParameterSpec& spec, const auto& value) {
    const std::string name(spec.name);
    using Value = std::decay_t<decltype(value)>;
    if constexpr (std::is_same_v<Value, std::string>) {
      write_string(target, at, name, value);
    } else if constexpr (std::is_same_v<Value, double>) {
      write_scalar(target, at, name, value);
    } else {
      static_assert(std::is_same_v<Value, int>);
      write_scalar<std::int32_t>(target, at, name, value);
    }
  });
}

template <int Dim>
void write_checkpoint_group(const Target& target, const Location& file, const RunData<Dim>& data,
                            std::size_t n) {
  const Handle group = create_group(target, file, "Checkpoint");
  const Location at{group.get(), "/Checkpoint"};
  // Every field of the field table stored in checkpoints (vectors as (N, Dim)); a released one only if sized.
  data.particles.for_each_field([&](const FieldInfo& field, const auto& values) {
    if (!field.checkpoint() || (field.optional() && values.empty())) return;
    write_table_field<Dim>(target, at, std::string(field.name), values, n, static_cast<std::size_t>(Dim));
  });

  const RunState& state = data.state;
  write_scalar(target, at, "time", state.time);
  write_scalar(target, at, "step", state.step);
  write_scalar(target, at, "next_frame", state.next_frame);
  write_scalar(target, at, "next_output_time", state.next_output_time);
  write_scalar(target, at, "next_checkpoint_time", state.next_checkpoint_time);
  write_scalar<std::int32_t>(target, at, "has_smoothing_length", data.has_smoothing_length ? 1 : 0);
  write_scalar<std::int32_t>(target, at, "has_pseudo_mass", data.has_pseudo_mass ? 1 : 0);
  write_dataset(target, at, "frame_times", state.frame_times, 0);
  write_scalar<std::int32_t>(target, at, "in_block", state.in_block ? 1 : 0);
  write_scalar(target, at, "block_start", state.block_start);
  write_scalar(target, at, "block_end", state.block_end);
  write_scalar(target, at, "block_tick", state.block_tick);
  write_scalar(target, at, "updates_since_sort", state.updates_since_sort);
}

template <int Dim>
void write_checkpoint_file(const Target& target, const std::string& file_path, const RunData<Dim>& data,
                           const std::string& code_version) {
  const auto n = static_cast<std::size_t>(data.particles.size());
  Handle file(target.check(H5Fcreate(file_path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), file_path),
              H5Fclose);
  const Location root{file.get(), "/"};
  write_header(target, root, data, n);
  write_particles(target, root, data.particles, n);
  write_materials(target, root, data.config.materials);
  write_parameters(target, root, data.config);
  {
    const Handle group = create_group(target, root, "Provenance");
    const Location at{group.get(), "/Provenance"};
    write_string(target, at, "scene", data.scene_text);
    write_string(target, at, "code_version", code_version);
  }
  write_checkpoint_group(target, root, data, n);
  if (!file.close())
    throw OutputError(target.path + ": cannot finish " + file_path + ": " + hdf5_error_text());
}

}  // namespace

template <int Dim>
void write_checkpoint(const std::string& path, const RunData<Dim>& data, const std::string& code_version) {
  const QuietHdf5Errors quiet;
  const Target target{path};
  const std::string temporary = path + ".tmp";
  std::error_code ignored;
  try {
    write_checkpoint_file(target, temporary, data, code_version);
  } catch (...) {
    std::filesystem::remove(temporary, ignored);
    throw;
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) {
    std::filesystem::remove(temporary, ignored);
    throw OutputError(path + ": cannot move " + temporary + " into place: " + error.message());
  }
}

template void write_checkpoint<1>(const std::string&, const RunData<1>&, const std::string&);
template void write_checkpoint<2>(const std::string&, const RunData<2>&, const std::string&);
template void write_checkpoint<3>(const std::string&, const RunData<3>&, const std::string&);

}  // namespace spsph::io
