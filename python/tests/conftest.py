"""What the Python tests share: the repository, this build's `pathsafe` executable (the CLI the
module is compared with) and the committed scenarios. ctest sets PYTHONPATH to the build's
python/ folder, PATHSAFE_CLI and PATHSAFE_SOURCE_DIR (python/CMakeLists.txt)."""

import json
import os
import pathlib
import subprocess

import pytest

import pathsafe

ROOT = pathlib.Path(os.environ.get("PATHSAFE_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
CLI = os.environ.get("PATHSAFE_CLI", str(ROOT / "build" / "tools" / "pathsafe"))

# Every committed scenario: the examples and the reference set.
SCENARIOS = sorted((ROOT / "data" / "scenarios").glob("*.json")) + sorted(
    (ROOT / "data" / "reference" / "scenarios").glob("*.json"))


def run_cli(*args, check=True):
    """Runs `pathsafe ARGS` from the repository root; returns (exit code, stdout, stderr)."""
    done = subprocess.run([CLI, *map(str, args)], cwd=ROOT, capture_output=True, text=True)
    if check and done.returncode != 0:
        raise AssertionError(f"pathsafe {' '.join(map(str, args))} exited {done.returncode}: {done.stderr}")
    return done.returncode, done.stdout, done.stderr


def cli_error(*args):
    """The one-line message of a command that must fail with exit 2 (without 'pathsafe: ')."""
    code, _, err = run_cli(*args, check=False)
    assert code == 2, f"expected exit 2, got {code}: {err}"
    line = err.strip()
    assert line.startswith("pathsafe: "), line
    return line[len("pathsafe: "):]


def eval_json(scenario, formulation, solver, *extra):
    return json.loads(run_cli("eval", scenario, "--formulation", formulation, "--solver", solver, *extra, "--json")[1])


@pytest.fixture(scope="session")
def fig3():
    return pathsafe.load_scenario(ROOT / "data" / "scenarios" / "fig3.json")
