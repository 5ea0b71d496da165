"""Plumbing shared by the notebooks: where the repository, the built tools and the output
folder are, how to run a tool or import the Python module, and where figures go. Nothing here
computes a result; every number a notebook shows comes from a pathsafe tool it runs or from the
pathsafe module (python/) it calls.

Environment:
  PATHSAFE_BUILD_DIR     build folder with tools/pathsafe, python/ and benchmarks/ (default: build)
  PATHSAFE_BIN           the pathsafe executable (default: $PATHSAFE_BUILD_DIR/tools/pathsafe)
  PATHSAFE_NOTEBOOK_OUT  folder for the data the notebooks write (default: $PATHSAFE_BUILD_DIR/notebooks)
  PATHSAFE_FIGURES_DIR   when set, key figures are also written there as PNG (docs/figures)
  PATHSAFE_BENCH_JSON    benchmarks.ipynb: draw this saved `pathsafe-bench --json` run instead of running one
  CI                     set (and not "false"/"0"): small sizes, so the notebooks run in seconds
"""

import os
import pathlib
import shlex
import subprocess
import sys


def _find_root() -> pathlib.Path:
    here = pathlib.Path.cwd().resolve()
    for candidate in [here, *here.parents]:
        if (candidate / "data" / "robots").is_dir() and (candidate / "CMakeLists.txt").is_file():
            return candidate
    raise RuntimeError(f"pathsafe_nb: no pathsafe repository above {here}")


ROOT = _find_root()
BUILD = pathlib.Path(os.environ.get("PATHSAFE_BUILD_DIR", ROOT / "build"))
if not BUILD.is_absolute():
    BUILD = ROOT / BUILD
SMALL = os.environ.get("CI", "") not in ("", "false", "0")


def tool_path(name: str = "pathsafe") -> pathlib.Path:
    """A built executable: pathsafe (tools/) or a benchmark (benchmarks/)."""
    if name == "pathsafe" and os.environ.get("PATHSAFE_BIN"):
        path = pathlib.Path(os.environ["PATHSAFE_BIN"])
    else:
        path = BUILD / ("tools" if name == "pathsafe" else "benchmarks") / name
    if not path.is_file():
        raise FileNotFoundError(f"{path} is not built: run scripts/build.sh first (or set PATHSAFE_BUILD_DIR)")
    return path


def import_pathsafe():
    """The `pathsafe` Python module of this build ($PATHSAFE_BUILD_DIR/python), imported."""
    path = BUILD / "python"
    if not any(path.glob("pathsafe*.so")):
        raise FileNotFoundError(f"{path} has no pathsafe module: run scripts/build.sh first (needs pybind11-dev)")
    if str(path) not in sys.path:
        sys.path.insert(0, str(path))
    import pathsafe
    return pathsafe


def out_dir(notebook: str) -> pathlib.Path:
    """This notebook's output folder (created)."""
    base = pathlib.Path(os.environ.get("PATHSAFE_NOTEBOOK_OUT", BUILD / "notebooks"))
    path = base / notebook
    path.mkdir(parents=True, exist_ok=True)
    return path


def run(name: str, *args, quiet: bool = False) -> str:
    """Runs a built tool with `args` (paths relative to the repository root) and returns its
    stdout; a non-zero exit raises with the tool's stderr, so a failing tool fails the cell."""
    command = [str(tool_path(name)), *map(str, args)]
    if not quiet:
        print("$", " ".join(shlex.quote(c) for c in command), file=sys.stderr)
    done = subprocess.run(command, cwd=ROOT, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"{name} exited {done.returncode}: {done.stderr.strip()}")
    return done.stdout


def save_figure(fig, stem: str, notebook: str) -> None:
    """Writes the figure as PNG to the notebook's output folder and, with PATHSAFE_FIGURES_DIR
    set, to that folder too (the README shows docs/figures/)."""
    fig.savefig(out_dir(notebook) / f"{stem}.png", dpi=110, bbox_inches="tight")
    figures = os.environ.get("PATHSAFE_FIGURES_DIR")
    if figures:
        target = pathlib.Path(figures)
        if not target.is_absolute():
            target = ROOT / target
        target.mkdir(parents=True, exist_ok=True)
        fig.savefig(target / f"{stem}.png", dpi=110, bbox_inches="tight")
