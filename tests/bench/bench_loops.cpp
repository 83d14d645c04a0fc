// Density and force loop rates, reported as pair interactions per second (counter "pairs/s"), whole steps
// (particle-steps per second) and the VTU frame writer (frames per second).
#include <benchmark/benchmark.h>
#include <omp.h>

#include <filesystem>
#include <random>

#include "core/hydro.hpp"
#include "integrators/leapfrog.hpp"
#include "io/vtu_writer.hpp"
#include "methods/registry.hpp"
#include "support/lattice.hpp"

namespace spsph {
namespace {

/// The seed's square test set-up at n^Dim (jittered lattice, masses 4:1 inside the central square or cube of
/// half the box's width), cubic spline, eta = 1.2348, with small random velocities as in a running test:
/// without them every pair would recede or approach alike and the viscosity's work and branches would not be
/// those of a real run.
template <int Dim>
ParticleSet<Dim> square_test(int n) {
  auto p = testing_support::lattice<Dim>(n, 1.0, 2.5 / (2.0 / 3.0), 0.01, 1u);
  std::mt19937 random(7u);
  std::uniform_real_distribution<double> velocity(-1e-3, 1e-3);
  for (std::size_t k = 0; k < p.position.size(); ++k) {
    bool inside = true;
    for (int a = 0; a < Dim; ++a) {
      p.velocity[k][a] = velocity(random);
      inside = inside && std::abs(p.position[k][a] - 0.5) <= 0.25;
    }
    if (inside) {
      p.mass[k] *= 4.0;
      p.internal_energy[k] /= 4.0;
    }
  }
  return p;
}

/// The square test with converged h, sorted by cell, ready for timed passes.
template <class Method, int Dim = 2>
struct SquareFixture {
  explicit SquareFixture(const benchmark::State& state)
      : particles(square_test<Dim>(static_cast<int>(state.range(0)))), hydro(particles, box, config) {
    omp_set_num_threads(static_cast<int>(state.range(1)));
    hydro.compute_density();
    hydro.sort_particles();
    hydro.compute_density();
  }
  /// Pairs within the support of h_i (with or without the particle itself).
  [[nodiscard]] double pairs(bool with_self) const {
    double sum = 0.0;
    for (auto c : particles.neighbour_count) sum += with_self ? c : c - 1;
    return sum;
  }
  ParticleSet<Dim> particles;
  Box<Dim> box = testing_support::periodic_unit_box<Dim>();
  RunConfig config;
  Hydro<Method, Dim, CubicSpline> hydro;
};

/// The density pass at fixed positions: the candidate lists are kept (as in most steps of a run; 1D, 2D), the
/// support grid walked (3D).
template <class Method, int Dim = 2>
void density_loop(benchmark::State& state) {
  SquareFixture<Method, Dim> fixture(state);
  double pairs = 0.0;
  for (auto _ : state) {
    fixture.hydro.compute_density();
    pairs += fixture.pairs(true);
  }
  state.counters["pairs/s"] = benchmark::Counter(pairs, benchmark::Counter::kIsRate);
}

template <class Method, int Dim = 2>
void force_loop(benchmark::State& state) {
  SquareFixture<Method, Dim> fixture(state);
  double pairs = 0.0;
  for (auto _ : state) {
    fixture.hydro.compute_forces();
    pairs += fixture.pairs(false);
  }
  state.counters["pairs/s"] = benchmark::Counter(pairs, benchmark::Counter::kIsRate);
}

/// Whole time steps as the solver takes them (a sort every sort_interval_steps steps, kick-drift, density,
/// forces, kick) at the CFL step, so with the candidate lists built as often as in a run. Counter:
/// particle-steps per second.
template <class Method>
void step_loop(benchmark::State& state) {
  SquareFixture<Method> fixture(state);
  fixture.hydro.compute_forces();
  Leapfrog<Method, 2, CubicSpline> leapfrog(fixture.hydro);
  double particle_steps = 0.0;
  std::int64_t step = 0;
  for (auto _ : state) {
    const double dt = time_step<CubicSpline>(fixture.particles, fixture.config);
    if (step++ % sort_interval_steps == 0) fixture.hydro.sort_particles();
    leapfrog.step(fixture.particles, fixture.box, dt);
    particle_steps += static_cast<double>(fixture.particles.size());
  }
  state.counters["particle-steps/s"] = benchmark::Counter(particle_steps, benchmark::Counter::kIsRate);
}

/// One VTU frame of the square with SSPH's output fields, as the solver writes it (zlib level 1, inline
/// base64), into the system's temporary folder. Counter: frames per second.
void frame_write(benchmark::State& state) {
  SquareFixture<Ssph> fixture(state);
  const auto path = (std::filesystem::temp_directory_path() / "spsph-bench-frame.vtu").string();
  const auto fields = Ssph::output_fields();
  for (auto _ : state) io::write_vtu_frame(path, fixture.particles, 0.0, fields);
  std::filesystem::remove(path);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

BENCHMARK_TEMPLATE(density_loop, Ssph)->Args({128, 1})->Args({128, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(force_loop, Ssph)->Args({128, 1})->Args({128, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(force_loop, Disph)->Args({128, 1})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(force_loop, Spsph)->Args({128, 1})->Unit(benchmark::kMillisecond);
// 3D at 32^3 (about 2.3x the 2D pairs per particle): the cost per pair against 2D's (issue 25).
BENCHMARK_TEMPLATE2(density_loop, Ssph, 3)->Args({32, 1})->Args({32, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE2(force_loop, Ssph, 3)->Args({32, 1})->Args({32, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(step_loop, Ssph)->Args({128, 1})->Args({128, 2})->Unit(benchmark::kMillisecond);
BENCHMARK_TEMPLATE(step_loop, Spsph)->Args({128, 1})->Unit(benchmark::kMillisecond);
BENCHMARK(frame_write)->Args({128, 1})->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace spsph

BENCHMARK_MAIN();
