"""netCDF output: units are mandatory (coordinates too), NaN never reaches a file,
provenance is attached, and a failed write leaves nothing behind."""

import numpy as np
import pytest
import xarray as xr

from emrigas.io import NonFiniteOutputError, write_netcdf


def _dataset():
    return xr.Dataset({"r": ("t", np.arange(3.0), {"units": "M1"})},
                      coords={"t": ("t", np.arange(3.0), {"units": "s"})})


def test_provenance_attributes(tmp_path):
    """The file records code version, commit, libraries, the config values and the inputs it
    was made from (a provenance() that drops one of them fails)."""
    path = write_netcdf(_dataset(), tmp_path / "ok.nc", config={"q": 1e-3},
                        inputs={"table": "x.nc"})
    with xr.open_dataset(path) as back:
        assert back.attrs["config_json"] == '{"q": 0.001}'
        assert back.attrs["inputs_json"] == '{"table": "x.nc"}'
        assert '"numpy"' in back.attrs["library_versions"]
        assert back.attrs["code"] == "emrigas" and back.attrs["git_commit"]


def test_the_commit_recorded_is_the_one_the_job_imported(tmp_path, monkeypatch):
    """A job that runs while the work tree moves to another commit records the commit of the
    code it imported: with the repository's commit changed after import (``git_commit`` now
    answering another hash), the file still names the import's. Fails if the commit is
    looked up when the file is written, as it was until 2026-12-24."""
    import emrigas.io as io

    assert io.COMMIT_AT_IMPORT.removesuffix("-dirty") == io.git_commit().removesuffix("-dirty")
    monkeypatch.setattr(io, "git_commit", lambda root=None: "f" * 40)
    path = write_netcdf(_dataset(), tmp_path / "ok.nc")
    with xr.open_dataset(path) as back:
        assert back.attrs["git_commit"] == io.COMMIT_AT_IMPORT != "f" * 40


@pytest.mark.parametrize("where", ["variable", "coordinate"])
def test_units_required_on_variables_and_coordinates(tmp_path, where):
    ds = _dataset()
    if where == "variable":
        ds = ds.assign(Phi=("t", np.zeros(3)))
    else:
        ds = ds.assign_coords(k=("t", np.zeros(3)))
    with pytest.raises(ValueError, match="units"):
        write_netcdf(ds, tmp_path / "bad.nc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("bad", ["nan_variable", "inf_coordinate", "nan_attribute"])
def test_nonfinite_values_never_reach_a_file(tmp_path, bad):
    """NaN or infinity in a variable, a coordinate or a numeric attribute raises and writes
    nothing (the issue's NaN vacuum trajectory with t_end_s = nan would fail here)."""
    ds = _dataset()
    if bad == "nan_variable":
        ds["r"][1] = np.nan
    elif bad == "inf_coordinate":
        ds = ds.assign_coords(t=("t", [0.0, np.inf, 2.0], {"units": "s"}))
    else:
        ds.attrs["t_end_s"] = float("nan")
    with pytest.raises(NonFiniteOutputError, match="nothing written"):
        write_netcdf(ds, tmp_path / "bad.nc")
    assert list(tmp_path.iterdir()) == []
    # where -inf has a meaning it can be allowed by name
    if bad == "nan_variable":
        ds["r"][1] = -np.inf
        write_netcdf(ds, tmp_path / "allowed.nc", allow_nonfinite=("r",))


def test_failed_write_leaves_no_partial_file(tmp_path, monkeypatch):
    """The write goes to a temporary name and is renamed only when complete: a crash after
    part of the file is on disk leaves neither the file nor the temporary."""
    def crash(self, path, **_):
        with open(path, "wb") as fh:
            fh.write(b"CDF\x01 partial")
        raise OSError("disk full")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", crash)
    with pytest.raises(OSError, match="disk full"):
        write_netcdf(_dataset(), tmp_path / "out.nc")
    assert list(tmp_path.iterdir()) == []
