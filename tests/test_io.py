"""netCDF output: units are mandatory, provenance is attached, writes are atomic."""

import numpy as np
import pytest
import xarray as xr

from emrigas.io import write_netcdf


def test_units_required_and_provenance(tmp_path):
    ds = xr.Dataset({"r": ("t", np.arange(3.0), {"units": "M1"})},
                    coords={"t": ("t", np.arange(3.0), {"units": "s"})})
    path = write_netcdf(ds, tmp_path / "ok.nc", config={"q": 1e-3}, inputs={"table": "x.nc"})
    with xr.open_dataset(path) as back:
        for key in ("code_version", "git_commit", "config_json", "inputs_json"):
            assert key in back.attrs
        assert back["r"].attrs["units"] == "M1"

    bad = ds.assign(Phi=("t", np.zeros(3)))
    with pytest.raises(ValueError, match="units"):
        write_netcdf(bad, tmp_path / "bad.nc")
    assert list(tmp_path.iterdir()) == [tmp_path / "ok.nc"]
