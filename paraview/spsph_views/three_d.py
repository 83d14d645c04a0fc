"""What a 3D run needs to show its inside: a clip through the middle, an iso-surface of an SPH-interpolated volume,
and the outline of the particles' box around both.

The particles of a 3D box hide everything inside it (only the outer faces show), so the 3D views show the half
below the plane z = centre (the plane of sampling.sph_plane: the cut face and the interpolated plane coincide), a
material on its own, or a surface contoured from ParaView's SPH Volume Interpolator.
"""

from __future__ import annotations

from paraview import simple

from .run_info import SUPPORT_OVER_H, RunInfo
from .sampling import NOT_INTERPOLATED, iso_line, volume_arrays

# One sample per particle spacing: the interpolated field is smoothed over the kernel's support H (2-4 spacings),
# so marching cubes on this lattice follows its iso-surfaces; vtkSPHInterpolator costs about 40 us per sample
# with ~240 neighbours (torus_3d at n = 32, 2 cores), so finer lattices cost seconds at every time step.
SAMPLES_PER_SPACING = 1.0
MAX_SAMPLES = 150_000  # beyond this the lattice coarsens: a few seconds per time step at most
OUTLINE_COLOUR = [0.45, 0.45, 0.45]


def middle_clip(name: str, source, run: RunInfo):
    """The particles of `source` below the plane z = run.center[2] (the half away from the camera's side)."""
    clip = simple.Clip(registrationName=name, Input=source)
    clip.ClipType = "Plane"
    clip.ClipType.Origin = list(run.center)
    clip.ClipType.Normal = [0.0, 0.0, 1.0]
    clip.Invert = 1  # keep the side opposite the normal: z < centre
    return clip


def support(run: RunInfo) -> float:
    """The kernel's compact support H = gamma_K h at the median smoothing length."""
    return SUPPORT_OVER_H[run.kernel][run.dimension] * run.smoothing_length


def sph_volume(name: str, particles, run: RunInfo, bounds: tuple[float, ...], arrays: list[str]):
    """Interpolate `arrays` of `particles` onto a lattice spanning `bounds` (x0, x1, y0, y1, z0, z1) widened by the
    kernel's support (where any interpolated field falls to 0), with the kernel of sampling.sph_plane."""
    volume = simple.SPHVolumeInterpolator(registrationName=name, Input=particles, Source="Bounded Volume")
    kernel_name, spatial_step = run.paraview_kernel
    volume.Kernel = kernel_name
    volume.Kernel.SpatialStep = spatial_step
    volume.Kernel.Dimension = run.dimension
    volume.DensityArray, volume.MassArray = volume_arrays(run)
    volume.ComputeShepardSum = 1
    # Only the contoured arrays: every other array costs as much again per sample.
    kept = set(arrays) | set(volume_arrays(run))
    volume.ExcludedArrays = [array for array in run.point_arrays if array not in kept] + \
        [array for array in NOT_INTERPOLATED if array in run.point_arrays and array not in kept]
    pad = support(run)
    lower = [bounds[2 * axis] - pad for axis in range(3)]
    upper = [bounds[2 * axis + 1] + pad for axis in range(3)]
    lengths = [max(high - low, run.particle_spacing) for low, high in zip(lower, upper)]
    step = run.particle_spacing / SAMPLES_PER_SPACING
    step = max(step, (lengths[0] * lengths[1] * lengths[2] / MAX_SAMPLES) ** (1.0 / 3.0))
    volume.Source.Origin = lower
    volume.Source.Scale = lengths
    volume.Source.Resolution = [max(2, round(length / step)) for length in lengths]
    return volume


def iso_surface(name: str, volume, array: str, value: float):
    """The surface `array` = value of an interpolated volume."""
    contour = iso_line(name, volume, array, value)  # the same contour filter, lit: with normals
    contour.ComputeNormals = 1
    return contour


def show_surface(source, view, colour: list[float]):
    """A lit surface in one solid colour."""
    display = simple.Show(source, view, "GeometryRepresentation")
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = colour
    display.DiffuseColor = colour
    display.Specular = 0.2
    return display


def outline(source):
    """The bounding box of `source` (the reader: the whole run)."""
    return simple.Outline(registrationName="outline of the particles", Input=source)


def show_outline(box, view):
    """The outline `box` in grey: where the rest of the run lies."""
    display = simple.Show(box, view, "GeometryRepresentation")
    display.ColorArrayName = ["POINTS", ""]
    display.AmbientColor = OUTLINE_COLOUR
    display.DiffuseColor = OUTLINE_COLOUR
    display.LineWidth = 1.5
    return display


def middle_z(run: RunInfo) -> float:
    """The plane's height, 0 where it is within 1e-6 of the box height of 0 (a jittered lattice's centre)."""
    z = run.center[2]
    return 0.0 if abs(z) <= 1e-6 * (run.bounds[5] - run.bounds[4]) else z


def cut_caption(run: RunInfo) -> str:
    return f"clipped at z = {middle_z(run):.3g}"


def plane_caption(run: RunInfo) -> str:
    """' (z = ...)' naming the interpolated plane's height in 3D, '' in 2D (the plane is the run's plane)."""
    return f" (z = {middle_z(run):.3g})" if run.dimension == 3 else ""

