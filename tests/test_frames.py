"""Results in pandas and xarray (issue 12, item 3): sweeps, bifurcation
diagrams and trajectories as DataFrames and Datasets, with their units and
descriptions, round trips through netCDF and Zarr, failed points in their
place, and one clear error when pandas or xarray is missing."""

from __future__ import annotations

import csv
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import granosc
from granosc.analysis import frames
from granosc.analysis.columns import BIFURCATION_COLUMNS, SWEEP_COLUMNS, TRAJECTORY_COLUMNS, column
from granosc.analysis.store import CATEGORIES
from granosc.analysis.sweep import RESULT_COLUMNS, SweepPoint, SweepResult, grid_columns
from granosc.errors import GranoscError, ParameterError, UnknownNameError

pd = pytest.importorskip("pandas")
xr = pytest.importorskip("xarray")

K = "linear_contact.K"
NAN = float("nan")


@pytest.fixture(scope="module")
def fig6():
    return granosc.scenario_model("fig6").model


@pytest.fixture(scope="module")
def line(fig6):
    """A 1-D sweep of K (N/m)."""
    return granosc.sweep(fig6, {"K": [41.0, 410.9, 4109.0]}, nu=0.6007)


@pytest.fixture(scope="module")
def grid(fig6):
    """A 4 x 2 grid nu0 x K started at nu0 + 0.39: periodic, unbounded, and failed
    (nu = 1.01 past the physical range) at nu0 = 0.62."""
    return granosc.sweep(fig6, {"nu0": [0.56, 0.58, 0.6, 0.62], "K": [41.0, 4109.0]}, nu1=0.39)


def assert_same(a, b):
    """Equal arrays, exactly, NaN where NaN (texts as lists)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.dtype == object or b.dtype == object:
        assert list(a.ravel()) == list(b.ravel())
    else:
        np.testing.assert_array_equal(a, b, strict=False)


# -- the table of columns -----------------------------------------------------------------------


def test_the_csv_header_is_the_table_of_columns(line, tmp_path):
    assert RESULT_COLUMNS == tuple(c.name for c in SWEEP_COLUMNS)
    line.write_csv(tmp_path / "s.csv")
    assert (tmp_path / "s.csv").read_text().splitlines()[0].split(",") == [K, *RESULT_COLUMNS]
    assert {c.dtype for c in SWEEP_COLUMNS} <= set(granosc.analysis.columns.DTYPES)
    with pytest.raises(UnknownNameError, match="'frequency_hz'"):
        column("frequency")


# -- sweeps as DataFrames -----------------------------------------------------------------------


def test_a_1d_sweep_as_a_dataframe(line):
    frame = line.to_pandas()
    assert frame.index.name == K and frame.index.dtype == np.float64
    assert_same(frame.index.to_numpy(), line.column(K))
    assert list(frame.columns) == list(RESULT_COLUMNS)
    for key in RESULT_COLUMNS:
        if key == "equilibria":
            assert_same(frame[key].to_numpy(dtype=np.int64), line.column(key))
        else:
            assert_same(frame[key].to_numpy(), line.column(key))
    for key in ("frequency_hz", "period_s", "amplitude", "nu_min", "nu_max"):
        assert frame[key].dtype == np.float64
    assert frame["near_separatrix"].dtype == bool and str(frame["equilibria"].dtype) == "Int64"
    for key in ("kind", "orbit"):
        assert isinstance(frame[key].dtype, pd.CategoricalDtype)
        assert tuple(frame[key].cat.categories) == CATEGORIES[key]  # the same in every sweep
    assert frame.attrs["units"][K] == "N/m" and frame.attrs["units"]["frequency_hz"] == "Hz"
    assert frame.attrs["units"]["period_s"] == "s" and "kind" not in frame.attrs["units"]
    assert frame.attrs["descriptions"]["period_s"] == column("period_s").description
    assert frame.attrs["method"] == "exact" and frame.attrs["start"]["nu"] == 0.6007
    # a copy: changing the frame leaves the (frozen) result as it was
    frame.iloc[0, frame.columns.get_loc("frequency_hz")] = -1.0
    assert line.column("frequency_hz")[0] > 0


def test_a_2d_sweep_as_a_dataframe_keeps_failed_and_unbounded_points_in_place(grid):
    frame = grid.to_pandas()
    assert list(frame.index.names) == ["nu0", K] and len(frame) == len(grid) == 8
    for i, name in enumerate(grid.names):
        assert_same(frame.index.get_level_values(i).to_numpy(), grid.column(name))
    for key in RESULT_COLUMNS:
        if key != "equilibria":
            assert_same(frame[key].to_numpy(), grid.column(key))
    failed = frame.loc[(0.62, 41.0)]
    assert failed["kind"] == "failed" and failed["orbit"] == "failed"
    assert "outside the physical range" in failed["error"]
    assert np.isnan(failed["frequency_hz"]) and np.isnan(failed["period_s"])
    unbounded = frame.loc[(0.56, 4109.0)]
    assert unbounded["kind"] == "unbounded" and unbounded["error"] == ""
    assert frame.loc[(0.56, 41.0), "kind"] == "periodic" and frame.loc[(0.56, 41.0), "frequency_hz"] > 0
    assert frame.attrs["units"]["nu0"] == "1" and frame.attrs["units"][K] == "N/m"


def test_an_unknown_count_is_missing_in_pandas_and_minus_one_in_xarray():
    points = [
        SweepPoint({"nu0": 0.6}, "periodic", 26.08, 0.0383, 1.3e-4, 0.6007, 0.60096, equilibria=3),
        SweepPoint({"nu0": 0.61}, "failed", NAN, NAN, NAN, NAN, NAN, error="left the range"),
    ]
    result = SweepResult.of_points(("nu0",), points, "exact", {"nu": 0.6007, "nu1": None, "rate": 0.0})
    frame = result.to_pandas()
    assert frame["equilibria"].iloc[0] == 3 and frame["equilibria"].isna().tolist() == [False, True]
    assert frame.attrs["units"]["nu0"] == "1"  # a layer quantity's unit, known without the model
    ds = result.to_xarray()
    assert ds["equilibria"].values.tolist() == [3, -1] and ds["equilibria"].dtype == np.int64
    assert ds["error"].values.tolist() == ["", "left the range"] and ds["nu0"].attrs["units"] == "1"


# -- sweeps as Datasets -------------------------------------------------------------------------


def test_a_1d_sweep_as_a_dataset(line):
    ds = line.to_xarray()
    assert ds["frequency_hz"].dims == (K,) and list(ds.coords) == [K]
    assert_same(ds[K].values, line.column(K))
    for key in RESULT_COLUMNS:
        assert_same(ds[key].values, line.column(key))
    assert ds[K].attrs == {
        "units": "N/m",
        "long_name": granosc.scenario_model("fig6").model.quantity(K).parameter.description,
    }
    assert ds["frequency_hz"].attrs == {"units": "Hz", "long_name": column("frequency_hz").description}
    assert "units" not in ds["kind"].attrs and ds["kind"].attrs["long_name"] == column("kind").description
    assert ds.attrs["method"] == "exact" and ds.attrs["start_nu"] == 0.6007 and "start_nu1" not in ds.attrs


def test_a_2d_sweep_as_a_dataset_on_the_grid_axes(grid):
    ds = grid.to_xarray()
    assert dict(ds.sizes) == {"nu0": 4, K: 2}
    assert ds["frequency_hz"].dims == ("nu0", K)
    assert ds["nu0"].values.tolist() == [0.56, 0.58, 0.6, 0.62] and ds[K].values.tolist() == [41.0, 4109.0]
    for key in RESULT_COLUMNS:  # grid order is C order: the last name fastest
        assert_same(ds[key].values.ravel(), grid.column(key))
    for key in ("frequency_hz", "period_s", "amplitude", "nu_min", "nu_max"):
        assert ds[key].dtype == np.float64
    assert ds["near_separatrix"].dtype == bool
    assert ds["nu0"].attrs["units"] == "1" and ds[K].attrs["units"] == "N/m" and ds["period_s"].attrs["units"] == "s"
    failed = ds.sel({"nu0": 0.62, K: 41.0})
    assert failed["kind"].item() == "failed" and "outside the physical range" in failed["error"].item()
    assert np.isnan(failed["frequency_hz"].item())
    assert ds.sel({"nu0": 0.56, K: 4109.0})["kind"].item() == "unbounded"


def test_points_that_are_no_grid_have_one_dimension():
    points = [SweepPoint({"nu0": v}, "periodic", 26.0, 0.038, 1e-4, 0.6, 0.61) for v in (0.6, 0.61, 0.6)]
    ds = SweepResult.of_points(("nu0",), points, "exact").to_xarray()  # 0.6 twice: no axis
    assert ds["frequency_hz"].dims == (frames.POINT_DIM,) and ds["nu0"].dims == (frames.POINT_DIM,)
    assert ds["nu0"].values.tolist() == [0.6, 0.61, 0.6]


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.lists(st.floats(-1e6, 1e6, allow_nan=False), min_size=1, max_size=4, unique=True), min_size=1, max_size=3
    )
)
def test_the_axes_of_any_grid_are_found_again(axes):
    axes = [np.array(a) for a in axes]
    names = tuple(f"q{i}" for i in range(len(axes)))
    total = int(np.prod([len(a) for a in axes]))
    columns = dict(zip(names, grid_columns(axes, 0, total), strict=True))
    found = frames.grid_of(names, columns)
    assert found is not None and [f.tolist() for f in found] == [a.tolist() for a in axes]
    backwards = frames.grid_of(names, {n: c[::-1] for n, c in columns.items()})  # the grid of the axes reversed
    assert [f.tolist() for f in backwards] == [a[::-1].tolist() for a in axes]
    if total > 1:  # two points swapped: axes are found only where they make those very points
        swapped = {n: c[[1, 0, *range(2, total)]] for n, c in columns.items()}
        found = frames.grid_of(names, swapped)
        if found is not None:
            for made, name in zip(grid_columns(found, 0, total), names, strict=True):
                assert np.array_equal(made, swapped[name])


# -- files through xarray -----------------------------------------------------------------------


def test_a_sweep_through_netcdf_reads_back_identical(grid, tmp_path):
    ds = grid.to_xarray()
    ds.to_netcdf(tmp_path / "grid.nc", engine="scipy")  # netCDF3: no package beyond scipy
    with xr.open_dataset(tmp_path / "grid.nc", engine="scipy") as opened:
        back = opened.load()
    xr.testing.assert_identical(back, ds)  # values, coordinates, and every attribute
    for name, var in ds.variables.items():
        assert var.attrs == back[name].attrs
        if name == "equilibria":  # netCDF3 has no 64-bit integers: the same counts as int32
            assert back[name].dtype == np.int32
        else:
            assert back[name].dtype == var.dtype, name
    assert back.sel({"nu0": 0.62, K: 41.0})["error"].item() == ds.sel({"nu0": 0.62, K: 41.0})["error"].item()


def test_a_sweep_through_zarr_reads_back_identical(grid, tmp_path):
    pytest.importorskip("zarr")
    ds = grid.to_xarray()
    ds.to_zarr(tmp_path / "grid.zarr", consolidated=False)
    back = xr.open_zarr(tmp_path / "grid.zarr", consolidated=False).load()
    xr.testing.assert_identical(back, ds)
    assert back["equilibria"].dtype == np.int64 and back["frequency_hz"].dtype == np.float64


# -- a sweep streamed to its CSV ----------------------------------------------------------------


def test_a_streamed_sweep_reads_back_as_the_sweep_in_memory(fig6, grid, tmp_path):
    params = {"nu0": [0.56, 0.58, 0.6, 0.62], "K": [41.0, 4109.0]}
    streamed = granosc.sweep(fig6, params, nu1=0.39, out=tmp_path / "g.csv", memory_points=3)
    assert streamed.quantities.keys() == {"nu0", K}
    result = streamed.result()
    for key, values in grid.columns.items():  # 17 digits: every float read back exactly
        assert_same(result.column(key), values)
        assert result.column(key).dtype == values.dtype, key
    pd.testing.assert_frame_equal(streamed.to_pandas(), grid.to_pandas())
    assert streamed.to_pandas().attrs == grid.to_pandas().attrs
    xr.testing.assert_identical(streamed.to_xarray(), grid.to_xarray())


def test_a_file_that_is_no_sweep_of_those_names_is_refused(tmp_path):
    path = tmp_path / "other.csv"
    path.write_text("t_s,nu\n0,0.6\n")
    with pytest.raises(ParameterError, match=r"other\.csv: header 't_s,nu': expected a sweep's, nu0,kind,orbit"):
        frames.read_sweep_csv(path, ("nu0",))


# -- bifurcation diagrams -----------------------------------------------------------------------


@pytest.fixture(scope="module")
def diagram(fig6):
    """The cubic of fig. 6 alone against nu0: a fold and two exchanges."""
    cubic = fig6.with_laws(fig6.laws[:1])
    return granosc.bifurcation(cubic, "nu0", np.linspace(0.55, 0.66, 12))


def test_a_bifurcation_diagram_as_a_dataframe_is_its_csv(diagram, tmp_path):
    frame = diagram.to_pandas()
    diagram.write_csv(tmp_path / "b.csv")
    with open(tmp_path / "b.csv", newline="") as fh:
        header, *rows = list(csv.reader(fh))
    assert header == ["nu0", *(c.name for c in BIFURCATION_COLUMNS)] == [frame.index.names[0], *frame.columns]
    assert frame.index.names[1] == frames.EQUILIBRIUM_DIM and len(frame) == len(rows) == diagram.count().sum()
    assert_same(frame.index.get_level_values(0).to_numpy(), [float(r[0]) for r in rows])
    assert_same(frame["nu"].to_numpy(), [float(r[1]) for r in rows])
    assert frame["kind"].tolist() == [r[2] for r in rows]
    assert_same(frame["dp1_dnu_Pa"].to_numpy(), [float(r[3]) for r in rows])
    assert isinstance(frame["kind"].dtype, pd.CategoricalDtype)
    assert frame.attrs["units"] == {"nu0": "1", "nu": "1", "dp1_dnu_Pa": "Pa"}
    # the equilibria of the second value, in order of nu
    assert_same(frame.xs(diagram.values[1], level="nu0")["nu"].to_numpy(), diagram.nu[1][: diagram.count()[1]])


def test_a_bifurcation_diagrams_folds_as_a_dataframe(diagram):
    folds = diagram.to_pandas(folds=True)
    assert folds.index.name == frames.FOLD_DIM and len(folds) == len(diagram.folds) == 3
    assert_same(folds["fold_value"].to_numpy(), [f.value for f in diagram.folds])
    assert_same(folds["fold_nu"].to_numpy(), [f.nu for f in diagram.folds])
    assert folds["fold_kind"].tolist() == ["fold", "exchange", "exchange"]
    assert folds.attrs["units"] == {"fold_value": "1", "fold_nu": "1"}


def test_a_bifurcation_diagram_as_a_dataset_through_netcdf(diagram, fig6, tmp_path):
    ds = diagram.to_xarray()
    assert dict(ds.sizes) == {"nu0": 12, frames.EQUILIBRIUM_DIM: diagram.nu.shape[1], frames.FOLD_DIM: 3}
    assert_same(ds["nu"].values, diagram.nu)
    assert_same(ds["dp1_dnu_Pa"].values, diagram.slope)
    assert ds["kind"].values.tolist() == diagram.kind.tolist()
    assert_same(ds["equilibria"].values, diagram.count())
    assert ds["dp1_dnu_Pa"].attrs["units"] == "Pa" and ds["nu0"].attrs["units"] == "1"
    ds.to_netcdf(tmp_path / "b.nc", engine="scipy")
    with xr.open_dataset(tmp_path / "b.nc", engine="scipy") as opened:
        xr.testing.assert_identical(opened.load(), ds)
    # K's folds (none here) carry K's unit
    k = granosc.bifurcation(fig6, "K", [41.0, 410.9]).to_xarray()
    assert k["fold_value"].attrs["units"] == "N/m" and k[K].attrs["units"] == "N/m" and k.sizes["fold"] == 0


# -- trajectories -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def run(fig6):
    return granosc.solve(fig6, nu=0.6007, duration=0.05, samples=50)


def test_a_trajectory_as_a_dataframe_is_its_csv(run, tmp_path):
    frame = run.to_pandas()
    run.write_csv(tmp_path / "r.csv")
    with open(tmp_path / "r.csv", newline="") as fh:
        header, *rows = list(csv.reader(fh))
    assert header == [c.name for c in TRAJECTORY_COLUMNS] == [frame.index.name, *frame.columns]
    assert_same(frame.index.to_numpy(), run.sample_t)
    assert_same(frame["nu"].to_numpy(), run.sample_nu)
    assert_same(frame["nu1"].to_numpy(), run.sample_nu - run.nu0)
    assert_same(frame["rate_per_s"].to_numpy(), run.sample_rate)
    assert_same(frame.to_numpy(), np.array(rows, dtype=float)[:, 1:])
    assert frame.attrs["units"] == {"t_s": "s", "nu": "1", "nu1": "1", "rate_per_s": "1/s"}


def test_a_trajectorys_steps_as_a_dataframe(run, fig6):
    steps = run.to_pandas(samples=False)
    assert list(steps.columns) == ["nu", "nu1", "rate_per_s", "branch"] and len(steps) == len(run.t)
    assert_same(steps.index.to_numpy(), run.t)
    assert_same(steps["branch"].to_numpy(), run.branch) and steps["branch"].dtype == np.int64
    unsampled = granosc.solve(fig6, nu=0.6007, duration=0.01)
    assert len(unsampled.to_pandas()) == len(unsampled.t)  # no samples: the steps, as the CSV
    with pytest.raises(ParameterError, match="samples = True: this run took no samples"):
        unsampled.to_pandas(samples=True)


# -- pandas and xarray are optional -------------------------------------------------------------


@pytest.mark.parametrize("package", ["pandas", "xarray"])
def test_a_missing_package_is_one_error_naming_it_and_its_install(monkeypatch, package, line, diagram, run, tmp_path):
    monkeypatch.setitem(sys.modules, package, None)  # import pandas/xarray now raises ModuleNotFoundError
    calls = {
        "pandas": [line.to_pandas, diagram.to_pandas, run.to_pandas],
        "xarray": [line.to_xarray, diagram.to_xarray],
    }[package]
    for call in calls:
        with pytest.raises(GranoscError) as caught:
            call()
        message = str(caught.value)
        assert f"needs {package}, which is not installed: pip install 'granosc[{package}]'" in message
        assert "to_" in message and "\n" not in message


def test_a_package_that_fails_to_import_is_named_with_why(monkeypatch, line):
    def broken(name):
        raise ImportError("libstdc++ too old")

    monkeypatch.setattr(frames.importlib, "import_module", broken)
    with pytest.raises(
        GranoscError,
        match=r"SweepResult.to_pandas\(\) needs pandas, which fails to import "
        r"\(libstdc\+\+ too old\): pip install 'granosc\[pandas\]'",
    ):
        line.to_pandas()


def test_pandas_and_xarray_are_imported_only_when_asked():
    code = (
        "import sys, granosc, granosc.analysis.sweep, granosc.analysis.bifurcation, "
        "granosc.analysis.trajectory, granosc.analysis.frames, granosc.analysis.columns; "
        "print([m for m in ('pandas', 'xarray') if m in sys.modules])"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
