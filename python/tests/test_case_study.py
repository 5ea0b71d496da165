"""run_case_study() is `pathsafe case-study`: the same laws by name give the same summary rows
(summary.json) and histories (<law>.csv), as arrays or as pandas DataFrames; and the benchmark
states have the shapes they state."""

import csv
import json

import numpy as np
import pytest

import pathsafe
from conftest import ROOT, run_cli

pytestmark = pytest.mark.skipif(not pathsafe.BUILD["ceres"], reason="the case study needs pathsafe::sim (Ceres)")

LAWS = ["nominal", "eq14-nearest", "exact", "eq14-iso"]
ISO_TERMS = ["--human-speed", "1.2", "--sensing-uncertainty", "0.1"]  # the -iso law's terms, as options


@pytest.fixture(scope="module")
def cli_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("case_study")
    run_cli("case-study", "--out", out, "--law", ",".join(LAWS), *ISO_TERMS, "--quiet")
    return out


@pytest.fixture(scope="module")
def module_run():
    return pathsafe.run_case_study(laws=LAWS, path_file=str(ROOT / "data" / "case_study" / "path.json"),
                                   human_speed=1.2, sensing_uncertainty=0.1, dataframe=False)


def test_summary_rows_are_summary_json(cli_run, module_run):
    expected = json.loads((cli_run / "summary.json").read_text())
    got = module_run["summary"]
    assert [r["law"] for r in got] == LAWS
    for mine, theirs in zip(got, expected):
        assert mine.keys() == theirs.keys()
        for key, value in theirs.items():
            if key.startswith("compute_us"):
                continue  # timing: reported, not compared
            if isinstance(value, float):
                assert mine[key] == pytest.approx(value, rel=1e-12, abs=1e-12), key
            else:
                assert mine[key] == value, key


def test_histories_are_the_csv_files(cli_run, module_run):
    for law in LAWS:
        with open(cli_run / f"{law}.csv", newline="") as f:
            rows = list(csv.DictReader(f))
        h = module_run["histories"][law]
        assert len(h["t"]) == len(rows)
        for column in ("t", "delta_applied", "delta_computed", "tau", "q1", "q6"):
            expected = np.array([float(r[column]) for r in rows])
            # the CSV prints 6 significant digits (t: 3 decimals)
            np.testing.assert_allclose(h[column], expected, rtol=1e-5, atol=1e-3 if column == "t" else 1e-6)


def test_dataframes_when_pandas_is_there():
    pd = pytest.importorskip("pandas")
    run = pathsafe.run_case_study(laws="eq14-nearest", path_file=str(ROOT / "data" / "case_study" / "path.json"))
    assert isinstance(run["summary"], pd.DataFrame) and list(run["summary"]["law"]) == ["eq14-nearest"]
    history = run["histories"]["eq14-nearest"]
    assert isinstance(history, pd.DataFrame)
    assert {"t", "delta_applied", "min_clearance", "criterion_margin", "q1"} <= set(history.columns)


def test_unknown_law_is_the_clis_error(tmp_path):
    code, _, err = run_cli("case-study", "--out", tmp_path / "unused", "--law", "eq99", check=False)
    assert code == 2
    with pytest.raises(pathsafe.OptionError) as caught:
        pathsafe.run_case_study(laws=["eq99"])
    assert err.strip() == "pathsafe: " + str(caught.value)


@pytest.mark.parametrize("robot,capsules", [("irb140", 15), ("iiwa14", 15), ("chain12", 30)])
def test_benchmark_states(robot, capsules):
    s = pathsafe.benchmark_states(robot=robot, count=20, capsules=capsules)
    n = s["robot"].dof
    assert s["robot_label"] == robot
    assert s["t"].shape == (20,) and s["q"].shape == (20, n) and s["qdot_nom"].shape == (20, n)
    assert np.all(np.diff(s["t"]) == pytest.approx(0.004))
    assert all(len(o) == capsules for o in s["obstacles"])
    assert s["pose_task"][0].size == 6 and s["position_task"][0].size == 3
    with pytest.raises(ValueError, match="robot"):
        pathsafe.benchmark_states(robot="puma")
