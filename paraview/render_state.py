"""Render every layout of a spsph ParaView state to PNG, headlessly.

    xvfb-run -a -s "-screen 0 1280x1024x24 -noreset" pvbatch paraview/render_state.py STATE OUT_DIR
        [--data-directory DIR] [--time first|last|T] [--frames] [--view NAME] [--scale S]

The state's data files are looked up in DIR (default: the state's folder) with
LoadState(..., data_directory=DIR, restrict_to_data_directory=True), so a moved run folder still loads.
Writes OUT_DIR/<layout>.png at the chosen time (default: the last frame), and with --frames
OUT_DIR/<layout>/frame_000000.png ... at every time step. With --view NAME it writes OUT_DIR/<NAME>.png of
that one view instead (non-alphanumerics in NAME become '_'). Prints 'wrote: PATH' per image.
Exit codes: 0 done, 2 bad arguments or state, 3 the state's data could not be found or is empty (a state
whose data moved renders blank with exit code 0 in plain ParaView: refuse instead).
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from paraview import simple

sys.path.insert(0, str(Path(__file__).resolve().parent))

from spsph_views import exit_process  # noqa: E402

FILE_PROPERTIES = ("FileName", "FileNames")


def data_files(source) -> list[str] | None:
    """The file names a reader proxy holds ('' where LoadState found no file); None for other proxies."""
    for name in FILE_PROPERTIES:
        if source.GetProperty(name) is not None:
            value = source.GetPropertyValue(name)
            return [value] if isinstance(value, str) else [str(item) for item in value]
    return None


def check_data(sources: dict) -> list[str]:
    """Problems with the loaded state's data: files not found, readers that produce nothing."""
    problems = []
    for (name, _), source in sources.items():
        files = data_files(source)
        if files is None:
            continue
        missing = [path for path in files if not path or not Path(path).is_file()]
        if missing or not files:
            problems.append(f"{name}: data file not found in the data directory")
            continue
        source.UpdatePipeline(simple.GetAnimationScene().AnimationTime)
        information = source.GetDataInformation()
        if information.GetNumberOfPoints() == 0 and information.GetNumberOfRows() == 0:
            problems.append(f"{name}: {', '.join(files)} holds no data")
    return problems


def load(state: Path, data_directory: Path) -> None:
    """Load the state with its data files taken from data_directory; exit 3 if they are not all there."""
    simple.LoadState(str(state), data_directory=str(data_directory), restrict_to_data_directory=True)
    problems = check_data(simple.GetSources())
    if problems:
        print(f"render_state: {state} with data directory {data_directory}:\n  " + "\n  ".join(problems),
              file=sys.stderr)
        exit_process(3)


def choose_time(text: str, times: list[float]) -> float:
    if not times:
        return 0.0
    if text in ("first", "last"):
        return times[0] if text == "first" else times[-1]
    return float(text)


def layouts_by_name() -> dict[str, object]:
    return {name: layout for (name, _), layout in simple.GetLayouts().items()}


def save(target, path: Path, size: list[int], scale: float) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    resolution = [max(1, round(scale * length)) for length in size]
    simple.SaveScreenshot(str(path), target, ImageResolution=resolution, TransparentBackground=0)
    print(f"wrote: {path}", flush=True)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("state", type=Path)
    parser.add_argument("out_dir", type=Path)
    parser.add_argument("--data-directory", type=Path, default=None, help="default: the state's folder")
    parser.add_argument("--time", default="last", help="first, last (default) or a physical time")
    parser.add_argument("--frames", action="store_true", help="also write a frame sequence per layout")
    parser.add_argument("--view", default=None, help="render only this view (by its name in the state)")
    parser.add_argument("--scale", type=float, default=1.0, help="image size over the layout's size (default 1)")
    args = parser.parse_args()
    if not args.state.is_file():
        print(f"render_state: {args.state}: no such state file", file=sys.stderr)
        return 2
    load(args.state.resolve(), (args.data_directory or args.state.parent).resolve())
    scene = simple.GetAnimationScene()
    times = list(simple.GetTimeKeeper().TimestepValues or [])
    scene.AnimationTime = choose_time(args.time, times)
    if args.view is not None:
        view = find_view(args.view)
        save(view, args.out_dir / f"{file_stem(args.view)}.png", list(view.ViewSize), args.scale)
        return 0
    layouts = layouts_by_name()
    if not layouts:
        print(f"render_state: {args.state}: the state has no layouts", file=sys.stderr)
        return 2
    for name, layout in layouts.items():
        save(layout, args.out_dir / f"{name}.png", list(layout.GetSize()), args.scale)
    if args.frames:
        for index, time in enumerate(times):
            scene.AnimationTime = time
            for name, layout in layouts.items():
                save(layout, args.out_dir / name / f"frame_{index:06d}.png", list(layout.GetSize()), args.scale)
    return 0


def file_stem(name: str) -> str:
    """A view name as a file name: 'interfaces: density' -> 'interfaces_density'."""
    return "_".join("".join(c if c.isalnum() else " " for c in name).split())


def find_view(name: str):
    """The view registered under `name`; exit 2 listing the state's views when there is none."""
    views = {key[0]: view for key, view in simple.servermanager.ProxyManager().GetProxiesInGroup("views").items()}
    if name not in views:
        print(f"render_state: no view '{name}'; the state has {sorted(views)}", file=sys.stderr)
        exit_process(2)
    return views[name]


if __name__ == "__main__":
    exit_process(main())
