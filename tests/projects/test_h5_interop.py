"""Result files other tools understand: `time` and the label axes are HDF5 dimension scales,
every array with a single unit carries CF `units`; xarray (h5netcdf engine) opens a result with
time as the coordinate and labelled axes; the pandas recipe of docs/file-format.md works."""
import shutil

import h5py
import numpy as np
import pytest

from mbmap.examples import example_path
from mbmap.projects import h5file

xr = pytest.importorskip("xarray")
pytest.importorskip("h5netcdf")
pd = pytest.importorskip("pandas")


def test_dimension_scales_and_cf_units(t3_file):
    with h5py.File(t3_file, "r") as f:
        g = f["results/default"]
        assert g["time"].is_scale
        effort = g["effort"]
        assert effort.dims[0][0] == g["time"]
        joints = effort.dims[1][0]
        assert joints.name.endswith("/active_joint")
        assert list(joints.asstr()[()]) == list(effort.attrs["columns"])
        assert g["pin_force"].dims[2][0].name.endswith("/pin_force_component")
        assert list(g["pin_force"].dims[2][0].asstr()[()]) == ["x", "z"]
        assert effort.attrs["units"] == "N m" and g["time"].attrs["units"] == "s"
        assert g["closure_condition"].attrs["units"] == "1"
        assert g["tool_rotation"].dims[1][0] != g["tool_rotation"].dims[2][0]   # row, column
    result = h5file.read_result(t3_file, "default")       # MBMAP's reader is unaffected
    assert "active_joint" not in result.arrays and "time" in result.arrays


def test_xarray_opens_a_result_with_time_as_coordinate(t3_file):
    stored = h5file.read_result(t3_file, "default")
    with xr.open_dataset(t3_file, engine="h5netcdf", group="results/default") as ds:
        assert "time" in ds.coords and ds.effort.dims == ("time", "active_joint")
        assert np.array_equal(ds.time.values, stored["time"])
        a = ds.effort.sel(active_joint="2_seven_bar/A")
        k = stored.labels["active"].index("2_seven_bar/A")
        assert np.array_equal(a.values, stored["effort"][:, k])
        assert ds.body_rotation.dims == ("time", "body", "row", "column")
        assert ds.effort.attrs["units"] == "N m"


def test_pandas_recipe(t3_file):
    """The two lines of docs/file-format.md, verbatim but for the file name."""
    g = h5py.File(t3_file, "r")["results/default"]
    efforts = pd.DataFrame(g["effort"][()], index=pd.Index(g["time"][()], name="time [s]"), columns=g["effort"].attrs["columns"])
    stored = h5file.read_result(t3_file, "default")
    assert list(efforts.columns) == stored.labels["active"]
    assert np.array_equal(efforts.index.values, stored["time"])
    assert np.array_equal(efforts["2_seven_bar/C"].values, stored["effort"][:, 2])
    g.file.close()


def test_scales_survive_copies_between_files(tmp_path, cli):
    """A run of one trajectory carries the others' results into the new file, and `export
    --h5` copies results: their scales are rebuilt there, not left pointing into the source."""
    t3_file = tmp_path / "t3.h5"
    shutil.copy(example_path("t3_776.h5"), t3_file)
    assert cli("run", t3_file, "-q")[0] == 0
    assert cli("run", t3_file, "-t", "default", "-q")[0] == 0      # 'reach' is copied over
    out = tmp_path / "results.h5"
    assert cli("export", t3_file, "--h5", out, "-q")[0] == 0
    for path, name in ((t3_file, "reach"), (out, "default"), (out, "reach")):
        with xr.open_dataset(path, engine="h5netcdf", group=f"results/{name}") as ds:
            assert ds.effort.dims == ("time", "active_joint") and ds.time.size > 1
