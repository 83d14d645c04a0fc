"""pvbatch smoke test script: open a run's particles.pvd, render its last frame as points, save a PNG.

    pvbatch tests/paraview/smoke_render.py RUN_DIR OUT_PNG

Prints the physical times ParaView found ('times: [...]'). The caller counts the image's non-background pixels
(white background). Works on any run folder (synthetic or the solver's).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

from paraview import simple


def main() -> int:
    run_dir, png = Path(sys.argv[1]), Path(sys.argv[2])
    reader = simple.PVDReader(FileName=str(run_dir / "particles.pvd"))
    times = list(reader.TimestepValues or [0.0])
    reader.UpdatePipeline(times[-1])
    view = simple.CreateView("RenderView")
    view.ViewSize = [400, 400]
    view.UseColorPaletteForBackground = 0
    view.Background = [1.0, 1.0, 1.0]
    view.OrientationAxesVisibility = 0
    view.ViewTime = times[-1]
    display = simple.Show(reader, view)
    display.SetRepresentationType("Points")
    display.PointSize = 3
    display.AmbientColor = display.DiffuseColor = [0.1, 0.1, 0.6]
    simple.ResetCamera(view)
    simple.SaveScreenshot(str(png), view, ImageResolution=[400, 400], TransparentBackground=0)
    print(f"times: {times}")
    print(f"points: {reader.GetDataInformation().GetNumberOfPoints()}")
    return 0


if __name__ == "__main__":
    status = main()
    sys.stdout.flush()
    os._exit(status)  # sys.exit() with a view alive ends in an X error and status 1 (paraview/spsph_views)
