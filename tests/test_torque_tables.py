"""Torque tables: format, surrogate statistics, mapping onto the Kerr inspiral (paper Sec. III A)."""

import copy

import numpy as np
import pytest
import xarray as xr

from emrigas.io import write_netcdf
from emrigas.orbits import r_isco
from emrigas.surrogate import surrogate_ratio
from emrigas.torque_tables import (TorqueTableError, mapped_radius, preprocess, read_table,
                                   surrogate_dataset)
from emrigas.torques import amplitude_type_I, ldot_newtonian

PAPER_A = {"case1": 2e-5, "case2": -9.0e-5, "case3": -2.8e-5}


def _table_for(cfg, case_name):
    name = cfg["cases"][case_name]["torque"]["table"]
    entry = cfg["torque_tables"][name]
    return surrogate_dataset(name, entry["surrogate"], entry["simulation"])


@pytest.fixture(scope="module")
def preprocessed(paper_config, teukolsky):
    return {c: preprocess(_table_for(paper_config, c), c, paper_config["cases"][c], teukolsky)
            for c in PAPER_A}


@pytest.mark.parametrize("case", sorted(PAPER_A))
def test_A_expected_matches_paper(preprocessed, case):
    """A_expected = A_I(Sigma0, Mach, M1) * <ratio>, with n = 4, is within 10% of the paper's
    2e-5, -9.0e-5, -2.8e-5. With surrogate tables <ratio> is the configured mean, so this checks
    the Sigma0 -> A conversion and the averaging, not the hydrodynamics."""
    at = preprocessed[case].attrs
    assert at["n_expected"] == 4.0
    assert at["A_expected"] == pytest.approx(PAPER_A[case], rel=0.10)


@pytest.mark.parametrize("case", sorted(PAPER_A))
def test_disk_torque_subdominant_to_gw(preprocessed, case):
    """Over each case's range the environmental torque stays below the GW torque (paper Fig. 2)."""
    ds = preprocessed[case]
    assert np.all(np.abs(ds["ldot_env"]) < np.abs(ds["ldot_gw"]))
    assert np.all(ds["ldot_gw"] < 0)


def test_surrogate_is_bit_reproducible(paper_config, tmp_path):
    """Same seed and parameters: the same netCDF file, byte for byte; another seed differs."""
    entry = paper_config["torque_tables"]["q1e-3_alpha0.03"]
    paths = []
    for i, seed in enumerate((entry["surrogate"]["seed"],) * 2 + (1,)):
        params = dict(entry["surrogate"], seed=seed)
        ds = surrogate_dataset("t", params, entry["simulation"])
        paths.append(write_netcdf(ds, tmp_path / f"s{i}.nc", config={"surrogate": params}))
    assert paths[0].read_bytes() == paths[1].read_bytes()
    assert paths[0].read_bytes() != paths[2].read_bytes()


def test_surrogate_statistics():
    """A long series has the configured mean (exactly), rms, a flat noise spectrum below k_max,
    and an oscillation whose spectrum is centred on k_peak with the configured width, within
    sampling error."""
    p = dict(mean=-0.2, drift=0.0, osc_rms=0.3, k_peak=800.0, peak_width=0.05, noise_rms=1.0,
             k_max=2000.0, rho_max=9.0, n_samples=2**18 + 1, seed=7)
    rho, ratio = surrogate_ratio(p)
    assert np.mean(ratio) == pytest.approx(-0.2, abs=1e-12)
    assert np.std(ratio) == pytest.approx(np.hypot(0.3, 1.0), rel=0.01)
    k = np.fft.rfftfreq(rho.size, d=rho[1] - rho[0])

    def power(**changes):
        series = surrogate_ratio(dict(p, **changes))[1]
        return np.abs(np.fft.rfft(series - series.mean())) ** 2

    noise = power(osc_rms=0.0)
    band = lambda lo, hi: noise[(k > lo) & (k < hi)].mean()  # noqa: E731
    assert band(100, 500) / band(1100, 1900) == pytest.approx(1.0, rel=0.1)  # flat
    assert band(3000, 5000) < 1e-6 * band(100, 500)  # band-limited
    osc = power(noise_rms=0.0)
    k_mean = np.sum(k * osc) / np.sum(osc)
    k_std = np.sqrt(np.sum((k - k_mean) ** 2 * osc) / np.sum(osc))
    assert k_mean == pytest.approx(800.0, rel=0.01)
    assert k_std == pytest.approx(0.05 * 800.0 / np.sqrt(2), rel=0.1)  # power: width / sqrt 2
    drift = surrogate_ratio(dict(p, osc_rms=0.0, noise_rms=0.0, drift=0.5))[1]
    assert drift[0] == pytest.approx(-0.1) and drift[-1] == pytest.approx(-0.3)


def _power_law_table(amp, n, case, units="M1", r=None):
    """A table whose disk torque is exactly A (r/10)^n Ldot_N: ratio = (A / A_I) (r/10)^(n-4)."""
    amp_I = amplitude_type_I(case["Sigma0"], case["Mach"], case["M1"])
    r = np.linspace(2.0, 20.0, 4001) if r is None else r
    r_m1 = r * r_isco(case["a"]) if units == "r_inner" else r
    ratio = amp / amp_I * (r_m1 / 10.0) ** (n - 4.0)
    return xr.Dataset({"torque_ratio": ("radius", ratio, {"units": "1"})},
                      coords={"radius": ("radius", r, {"units": units})},
                      attrs={"q": 1e-3, "alpha": 0.03, "Mach": 20.0, "sigma_slope": -0.5,
                             "source": "simulation", "reference": "synthetic power law"})


@pytest.mark.parametrize("amp, n", [(3e-5, 4.0), (-7e-5, 3.2), (1e-4, 5.5)])
def test_power_law_table_recovers_A_and_n(paper_config, teukolsky, amp, n):
    case = paper_config["cases"]["case2"]
    out = preprocess(_power_law_table(amp, n, case), "synthetic", case, teukolsky)
    assert out.attrs["A_fit"] == pytest.approx(amp, rel=1e-6)
    assert out.attrs["n_fit"] == pytest.approx(n, abs=1e-6)
    r = out["r"].values
    ref = amp * (r / 10) ** n * ldot_newtonian(case["q"], r)
    assert np.allclose(out["ldot_env"].values, ref, rtol=1e-6)
    if n == 4.0:
        assert out.attrs["A_expected"] == pytest.approx(amp, rel=1e-9)


def test_inner_edge_mapping_and_interpolation(paper_config, teukolsky):
    """Radii in inner-edge units map so the edge (radius 1) sits at r_isco(a); values between
    table nodes are interpolated linearly in r."""
    case = paper_config["cases"]["case2"]
    tab = _power_law_table(3e-5, 4.0, case, units="r_inner", r=np.linspace(1.0, 8.0, 29))
    r = mapped_radius(tab, case["a"])
    assert r[0] == pytest.approx(r_isco(case["a"]))
    assert r[4] == pytest.approx(2.0 * r_isco(case["a"]))
    tab["torque_ratio"][:] = np.arange(29.0)  # a linear ramp in r is reproduced exactly
    out = preprocess(tab, "ramp", case, teukolsky)
    expected = (out["r"] / r_isco(case["a"]) - 1.0) * 4.0
    assert np.allclose(out["ratio"], expected, atol=1e-9)


def test_csv_import_matches_netcdf(tmp_path, paper_config):
    case = paper_config["cases"]["case2"]
    tab = _power_law_table(3e-5, 4.0, case, r=np.linspace(2.0, 20.0, 50))
    lines = [f"# {k}: {v}" for k, v in tab.attrs.items()] + [
        "# units.radius: M1", "# units.torque_ratio: 1", "radius,torque_ratio"]
    lines += [f"{float(r)!r},{float(y)!r}" for r, y in zip(tab["radius"].values, tab["torque_ratio"].values)]
    (tmp_path / "t.csv").write_text("\n".join(lines) + "\n")
    back = read_table(tmp_path / "t.csv")
    assert np.array_equal(back["torque_ratio"].values, tab["torque_ratio"].values)
    assert back.attrs["q"] == 1e-3 and back.attrs["source"] == "simulation"


def _write_broken(kind, case, tmp_path):
    """A torque table file broken in one way; returns its path."""
    tab = _power_law_table(3e-5, 4.0, case, r=np.linspace(2.0, 20.0, 50))
    path = tmp_path / f"{kind.replace(' ', '_')}.nc"
    if kind == "non-monotonic":
        r = tab["radius"].values.copy()
        r[10], r[11] = r[11], r[10]
        tab = tab.assign_coords(radius=("radius", r, {"units": "M1"}))
    elif kind == "NaN":
        tab["torque_ratio"][5] = np.nan
    elif kind == "missing attribute":
        del tab.attrs["alpha"]
    elif kind == "bad source":
        tab.attrs["source"] = "guess"
    elif kind == "no units":
        del tab["torque_ratio"].attrs["units"]
    elif kind == "wrong ratio units":
        tab["torque_ratio"].attrs["units"] = "N m"
    elif kind == "radius units":
        tab["radius"].attrs["units"] = "km"
    elif kind == "text attribute":
        tab.attrs["q"] = "one in a thousand"
    elif kind == "Mach below 1":
        tab.attrs["Mach"] = 0.5
    elif kind == "negative r_inner_code":
        tab = tab.assign_coords(radius=("radius", tab["radius"].values, {"units": "code"}))
        tab.attrs["r_inner_code"] = -2.0
    elif kind == "three rows":
        tab = tab.isel(radius=slice(0, 3))
    elif kind in ("empty", "truncated", "extension", "csv n/a", "csv ragged", "csv no columns"):
        if kind == "empty":
            path.write_bytes(b"")
        elif kind == "truncated":
            tab.to_netcdf(path)
            path.write_bytes(path.read_bytes()[:300])
        elif kind == "extension":
            path = tmp_path / "table.txt"
            path.write_text("radius,torque_ratio\n1,0.3\n")
        else:
            path = tmp_path / f"{kind.replace(' ', '_').replace('/', '')}.csv"
            header = [f"# {k}: {v}" for k, v in tab.attrs.items()] + [
                "# units.radius: M1", "# units.torque_ratio: 1"]
            rows = ["radius,torque_ratio"] + [f"{r},{y}" for r, y in
                                              zip(tab["radius"].values, tab["torque_ratio"].values)]
            if kind == "csv n/a":
                rows[7] = rows[7].split(",")[0] + ",n/a"
            elif kind == "csv ragged":
                rows[7] += ",0.5"
            else:
                rows[0] = "r,value"
            path.write_text("\n".join(header + rows) + "\n")
        return path
    tab.to_netcdf(path)
    return path


BROKEN = [
    ("non-monotonic", "not strictly increasing"), ("NaN", "NaN"),
    ("missing attribute", "missing attributes ['alpha']"), ("bad source", "source"),
    ("no units", "no 'units' attribute"), ("wrong ratio units", "torque_ratio units"),
    ("radius units", "radius units 'km'"), ("text attribute", "q = 'one in a thousand'"),
    ("Mach below 1", "Mach = 0.5"), ("negative r_inner_code", "r_inner_code = -2.0"),
    ("three rows", "only 3 radii"), ("empty", "the file is empty"),
    ("truncated", "cannot be read as netCDF"), ("extension", "unknown extension '.txt'"),
    ("csv n/a", "value 'n/a' in column 'torque_ratio' is not a number"),
    ("csv ragged", "3 values for 2 columns"), ("csv no columns", "needs columns 'radius'"),
]


@pytest.mark.parametrize("kind, message", BROKEN, ids=[k for k, _ in BROKEN])
def test_bad_tables_are_rejected_naming_file(tmp_path, paper_config, kind, message):
    """Every malformed table gives one TorqueTableError naming the file and the problem (a
    reader that lets xarray's or float()'s own error escape names neither)."""
    path = _write_broken(kind, paper_config["cases"]["case2"], tmp_path)
    with pytest.raises(TorqueTableError) as err:
        read_table(path)
    assert str(path) in str(err.value) and message in str(err.value)


def test_table_not_covering_the_inspiral_is_rejected(paper_config, teukolsky):
    case = paper_config["cases"]["case2"]
    short = _power_law_table(3e-5, 4.0, case, r=np.linspace(2.0, 12.0, 50))
    with pytest.raises(TorqueTableError, match=r"short.nc: mapped radii .* do not cover"):
        preprocess(short, "short.nc", case, teukolsky)
    late = _power_law_table(3e-5, 4.0, case, r=np.linspace(3.0, 20.0, 50))
    with pytest.raises(TorqueTableError, match="do not cover"):
        preprocess(late, "late.nc", case, teukolsky)


def test_real_table_errors_stop_the_config(paper_config, root, tmp_path):
    """A configured real table is checked when the DAG is built: a bad file fails validation
    with the config key and the file's problem, before any job."""
    from emrigas.config import ConfigError, validate_config

    cfg = copy.deepcopy(paper_config)
    bad = _write_broken("NaN", cfg["cases"]["case2"], tmp_path)
    cfg["torque_tables"]["q1e-3_alpha0.03"] = {"file": str(bad),
                                               "simulation": cfg["torque_tables"]["q1e-3_alpha0.03"]["simulation"]}
    with pytest.raises(ConfigError, match=r"torque_tables.q1e-3_alpha0.03.file: .*NaN.nc: NaN"):
        validate_config(cfg, root / "config/schemas/config.schema.yaml", root=root)
    short = tmp_path / "short.nc"
    _power_law_table(3e-5, 4.0, cfg["cases"]["case2"], r=np.linspace(2.0, 12.0, 50)).to_netcdf(short)
    cfg["torque_tables"]["q1e-3_alpha0.03"]["file"] = str(short)
    with pytest.raises(ConfigError, match=r"cases.case2.torque.table: .* short of r0"):
        validate_config(cfg, root / "config/schemas/config.schema.yaml", root=root)


def test_raw_code_units_are_normalised_like_ratios(tmp_path, paper_config):
    """A table in simulation code units (radius with r_inner_code, raw torque with the Type I
    value at the inner edge) reads back as the same ratio table: ratio = torque /
    (T_I(r_in) (r / r_in)^(1 + sigma_slope))."""
    rho = np.linspace(1.0, 8.0, 40)
    ratio = 0.3 + 0.1 * np.sin(rho)
    r_in, t_in, slope = 2.5, 7.0e-3, -0.5
    raw = xr.Dataset({"torque_code": ("radius", ratio * t_in * rho ** (1 + slope), {"units": "code"})},
                     coords={"radius": ("radius", rho * r_in, {"units": "code"})},
                     attrs={"q": 1e-3, "alpha": 0.03, "Mach": 20.0, "sigma_slope": slope,
                            "source": "simulation", "reference": "synthetic",
                            "r_inner_code": r_in, "type_I_code_at_r_inner": t_in})
    raw.to_netcdf(tmp_path / "raw.nc")
    back = read_table(tmp_path / "raw.nc")
    assert back["radius"].attrs["units"] == "r_inner"
    assert np.allclose(back["radius"].values, rho, rtol=1e-14)
    assert np.allclose(back["torque_ratio"].values, ratio, rtol=1e-12)
    del raw.attrs["type_I_code_at_r_inner"]
    raw.to_netcdf(tmp_path / "raw_missing.nc")
    with pytest.raises(TorqueTableError, match="raw_missing.nc: missing attributes"):
        read_table(tmp_path / "raw_missing.nc")


def test_table_of_another_simulation_is_rejected(paper_config, root, tmp_path):
    """A file whose simulation attributes differ from its config entry (here alpha 0.03
    against the entry's 0.01) is a mix-up of tables: rejected naming both values."""
    from emrigas.config import ConfigError, validate_config

    cfg = copy.deepcopy(paper_config)
    path = tmp_path / "other.nc"
    _power_law_table(3e-5, 4.0, cfg["cases"]["case3"], r=np.linspace(2.0, 20.0, 50)).to_netcdf(path)
    cfg["torque_tables"]["q1e-3_alpha0.01"] = {
        "file": str(path), "simulation": cfg["torque_tables"]["q1e-3_alpha0.01"]["simulation"]}
    with pytest.raises(ConfigError, match=r"q1e-3_alpha0.01.file: .*alpha = 0.03 but .*"
                                          r"simulation.alpha = 0.01"):
        validate_config(cfg, root / "config/schemas/config.schema.yaml", root=root)


def test_torque_stronger_than_gw_is_rejected(paper_config, teukolsky):
    """A table whose disk torque exceeds the GW torque leaves the regime the paper and the
    template assume: preprocessing fails naming the radius, instead of integrating it."""
    case = paper_config["cases"]["case2"]
    strong = _power_law_table(0.5, 4.0, case, r=np.linspace(2.0, 20.0, 50))
    with pytest.raises(TorqueTableError, match=r"strong.nc: the disk torque reaches .* times the GW"):
        preprocess(strong, "strong.nc", case, teukolsky)
