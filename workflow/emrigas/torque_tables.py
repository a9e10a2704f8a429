r"""Tabulated disk torques: one format for simulated and surrogate series, and their mapping
onto a Kerr inspiral (paper Sec. III A).

Table format (netCDF, or CSV with ``# key: value`` header lines; ``resources/torques/README.md``):

* coordinate ``radius``: strictly increasing, ``units`` one of ``r_inner`` (simulation radius in
  units of the disk's inner-edge radius, so the inner edge is at 1), ``code`` (simulation
  units, with the inner-edge radius in the attribute ``r_inner_code``) or ``M1``;
* variable ``torque_ratio`` [1]: the torque on the secondary divided by the Type I value of
  Eq. 1 at the same radius, for the simulation's own disk (sign: positive = same direction as
  Type I, i.e. inward migration); or instead ``torque_code`` [code units] with the attribute
  ``type_I_code_at_r_inner``, the (positive) Type I torque at the inner edge in the same units,
  from which ratio = torque_code / (type_I_code_at_r_inner (r / r_inner)^{1 + sigma_slope})
  (Eq. 1 with Sigma ~ r^sigma_slope and Kepler Omega);
* attributes ``q``, ``alpha``, ``Mach``, ``sigma_slope`` (the simulation's parameters),
  ``source`` (``simulation`` or ``surrogate``), ``reference``, and for surrogates
  ``generator`` (the model's parameters as JSON).

Mapping (``preprocess``): radii in units of the inner edge are rescaled so that the inner edge
sits at r_isco(a); the ratio is resampled on a uniform grid in r and multiplied by the Newtonian
Type I torque of the case, which is the power law of Eq. 6 with amplitude A_I (``torques``):
Ldot_env(r) = ratio(r) * A_I (r/10)^4 Ldot_N(r). The expected template parameters follow the
paper: n = 4 and A_expected = A_I * <ratio>, the ratio averaged over the simulated range.
"""

import json
from pathlib import Path

import numpy as np

REQUIRED_ATTRS = ("q", "alpha", "Mach", "sigma_slope", "source", "reference")
SOURCES = ("simulation", "surrogate")
RADIUS_UNITS = ("r_inner", "code", "M1")


class TorqueTableError(ValueError):
    """A torque table that cannot be used; the message names the file and the problem."""


def read_table(path):
    """Load a torque table (``.nc`` or ``.csv``) as an xarray Dataset and validate its format.

    Every way a file can be unusable (missing, empty, truncated or not netCDF, a CSV cell
    that is not a number, a broken attribute, NaN) raises one TorqueTableError that names the
    file and the problem; a missing file raises FileNotFoundError.
    """
    import xarray as xr

    path = Path(path)
    if not path.exists():
        raise FileNotFoundError(path)
    if path.suffix not in (".nc", ".csv"):
        raise TorqueTableError(f"{path}: unknown extension {path.suffix!r} (allowed: .nc, .csv)")
    if path.stat().st_size == 0:
        raise TorqueTableError(f"{path}: the file is empty")
    if path.suffix == ".csv":
        ds = _read_csv(path)
    else:
        try:
            with xr.open_dataset(path, engine="netcdf4") as f:
                ds = f.load()
        except (OSError, ValueError, RuntimeError) as err:
            first = (str(err).splitlines() or [""])[0][:200]
            raise TorqueTableError(f"{path}: cannot be read as netCDF (truncated or not a "
                                   f"netCDF file: {type(err).__name__}: {first})") from None
    check_format(ds, path)
    return _normalised(ds)


def _normalised(ds):
    """The table with radius in ``r_inner`` or ``M1`` units and a ``torque_ratio`` variable."""
    if ds["radius"].attrs["units"] == "code":
        rho = ds["radius"].values / float(ds.attrs["r_inner_code"])
        ds = ds.assign_coords(radius=("radius", rho, {"units": "r_inner"}))
    if "torque_ratio" not in ds:
        rho = ds["radius"].values
        type_I = float(ds.attrs["type_I_code_at_r_inner"]) * rho ** (1.0 + float(ds.attrs["sigma_slope"]))
        ds = ds.assign(torque_ratio=("radius", ds["torque_code"].values / type_I, {"units": "1"}))
    return ds


def _read_csv(path):
    """A CSV table: ``# key: value`` header lines (``# units.<column>: ...`` give units), a
    header row with ``radius`` and ``torque_ratio`` (or ``torque_code``), then numbers."""
    import csv

    import xarray as xr

    attrs, units, rows, header = {}, {}, [], None
    with open(path, newline="") as fh:
        text = fh.read()
    data_lines = []
    for number, line in enumerate(text.splitlines(), start=1):
        if line.startswith("#"):
            key, sep, value = line[1:].partition(":")
            key, value = key.strip(), value.strip()
            if not sep or not key:
                raise TorqueTableError(f"{path}: line {number}: header line {line!r} is not "
                                       "'# key: value'")
            if key.startswith("units."):
                units[key[6:]] = value
            else:
                try:
                    attrs[key] = float(value)
                except ValueError:
                    attrs[key] = value
        elif line.strip():
            data_lines.append((number, line))
    for (number, _), cells in zip(data_lines, csv.reader(line for _, line in data_lines)):
        cells = [c.strip() for c in cells]
        if header is None:
            header = cells
            continue
        if len(cells) != len(header):
            raise TorqueTableError(f"{path}: line {number}: {len(cells)} values for "
                                   f"{len(header)} columns {header}")
        try:
            rows.append([float(c) for c in cells])
        except ValueError:
            bad = next(c for c in cells if not _is_float(c))
            col = header[cells.index(bad)]
            raise TorqueTableError(f"{path}: line {number}: value {bad!r} in column {col!r} "
                                   "is not a number") from None
    if header is None or "radius" not in header or not {"torque_ratio", "torque_code"} & set(header):
        raise TorqueTableError(f"{path}: CSV needs columns 'radius' and 'torque_ratio' "
                               "(or 'torque_code')")
    if not rows:
        raise TorqueTableError(f"{path}: no data rows after the header {header}")
    col = {h: [r[i] for r in rows] for i, h in enumerate(header)}
    name = "torque_ratio" if "torque_ratio" in col else "torque_code"
    var_attrs = {"units": units[name]} if name in units else {}
    rad_attrs = {"units": units["radius"]} if "radius" in units else {}
    return xr.Dataset({name: ("radius", np.array(col[name]), var_attrs)},
                      coords={"radius": ("radius", np.array(col["radius"]), rad_attrs)},
                      attrs=attrs)


def _is_float(text):
    try:
        float(text)
    except ValueError:
        return False
    return True


# simulation attributes and the open ranges they must lie in
SIMULATION_RANGES = {"q": (0.0, 1.0), "alpha": (0.0, 1.0), "Mach": (1.0, 1e4),
                     "sigma_slope": (-3.0, 3.0)}


def _positive_attr(ds, path, key):
    value = ds.attrs[key]
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise TorqueTableError(f"{path}: attribute {key} = {value!r} is not a number") from None
    if not (np.isfinite(value) and value > 0):
        raise TorqueTableError(f"{path}: attribute {key} = {value!r} (allowed: finite and > 0)")


def check_format(ds, path):
    """Raise TorqueTableError naming ``path`` for a table that breaks the format."""
    if "radius" not in ds.coords or not ("torque_ratio" in ds or "torque_code" in ds):
        raise TorqueTableError(f"{path}: needs coordinate 'radius' and variable 'torque_ratio' "
                               "(or 'torque_code')")
    var = "torque_ratio" if "torque_ratio" in ds else "torque_code"
    if "units" not in ds[var].attrs:
        allowed = "'1' (a ratio to Type I)" if var == "torque_ratio" else "the code's units"
        raise TorqueTableError(f"{path}: variable {var!r} has no 'units' attribute "
                               f"(allowed: {allowed})")
    if var == "torque_ratio" and str(ds[var].attrs["units"]) != "1":
        raise TorqueTableError(f"{path}: torque_ratio units {ds[var].attrs['units']!r} "
                               "(allowed: '1', the torque divided by the Type I torque)")
    required = list(REQUIRED_ATTRS)
    if var == "torque_code":
        required.append("type_I_code_at_r_inner")
    if ds["radius"].attrs.get("units") == "code":
        required.append("r_inner_code")
    missing = [k for k in required if k not in ds.attrs]
    if missing:
        raise TorqueTableError(f"{path}: missing attributes {missing}")
    for key, (lo, hi) in SIMULATION_RANGES.items():
        try:
            value = float(ds.attrs[key])
        except (TypeError, ValueError):
            raise TorqueTableError(f"{path}: attribute {key} = {ds.attrs[key]!r} is not a "
                                   "number") from None
        if not (np.isfinite(value) and lo < value < hi):
            raise TorqueTableError(f"{path}: attribute {key} = {value!r} (allowed: "
                                   f"{lo} < {key} < {hi})")
    for key in ("r_inner_code", "type_I_code_at_r_inner"):
        if key in required:
            _positive_attr(ds, path, key)
    if ds.attrs["source"] not in SOURCES:
        raise TorqueTableError(f"{path}: attribute source = {ds.attrs['source']!r}, allowed {SOURCES}")
    unit = ds["radius"].attrs.get("units")
    if unit not in RADIUS_UNITS:
        raise TorqueTableError(f"{path}: radius units {unit!r}, allowed {RADIUS_UNITS}")
    if unit == "M1" and var == "torque_code":
        raise TorqueTableError(f"{path}: raw 'torque_code' needs simulation radii (units r_inner "
                               "or code) to scale the Type I normalisation; give 'torque_ratio'")
    r = np.asarray(ds["radius"].values, float)
    y = np.asarray(ds[var].values, float)
    if r.ndim != 1 or y.shape != r.shape:
        raise TorqueTableError(f"{path}: {var} must be one value per radius")
    if r.size < 4:
        raise TorqueTableError(f"{path}: only {r.size} radii (allowed: at least 4)")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(y))):
        i = int(np.argmax(~(np.isfinite(r) & np.isfinite(y))))
        raise TorqueTableError(f"{path}: NaN or infinite values in radius or {var} "
                               f"(first at index {i})")
    if r[0] <= 0:
        raise TorqueTableError(f"{path}: radius starts at {r[0]} (allowed: > 0)")
    if np.any(np.diff(r) <= 0):
        i = int(np.argmax(np.diff(r) <= 0))
        raise TorqueTableError(f"{path}: radius is not strictly increasing (at index {i + 1})")


def mapped_radius(ds, a):
    """Table radii in M1: radii in inner-edge units are rescaled so the edge is at r_isco(a)."""
    from .orbits import r_isco

    r = ds["radius"].values.astype(float)
    return r * r_isco(a) if ds["radius"].attrs["units"] == "r_inner" else r


def fit_power_law(r, ldot, q):
    """Least-squares (A, n) of Ldot_env = A (r/10)^n Ldot_N(r) (Eq. 6) and their 1-sigma errors."""
    from scipy.optimize import curve_fit

    from .torques import ldot_newtonian

    scale = np.max(np.abs(ldot))
    model = lambda rr, amp, n: amp * (rr / 10.0) ** n * ldot_newtonian(q, rr) / scale  # noqa: E731
    p0 = (np.mean(ldot / ldot_newtonian(q, r)), 4.0)
    popt, pcov = curve_fit(model, r, ldot / scale, p0=p0, maxfev=20000)
    return popt, np.sqrt(np.diag(pcov))


def preprocess(ds, path, case, flux, n_grid=None, margin=1.0):
    """Map a validated table onto a case's inspiral; returns the ``results/torques`` Dataset.

    The table must cover [r_isco(a), r0 + margin] once mapped. ``n_grid`` defaults to the
    table's own sampling density over that range.
    """
    import xarray as xr

    from .orbits import omega_phi, r_isco
    from .torques import amplitude_type_I, ldot_newtonian

    a, q, r0 = case["a"], case["q"], case["r0"]
    r_tab = mapped_radius(ds, a)
    lo, hi = r_isco(a), r0 + margin
    if r_tab[0] > lo * (1 + 1e-12) or r_tab[-1] < hi:
        raise TorqueTableError(
            f"{path}: mapped radii [{r_tab[0]:.4f}, {r_tab[-1]:.4f}] M1 do not cover "
            f"[r_isco, r0 + margin] = [{lo:.4f}, {hi:.4f}] M1 for a = {a}")
    ratio_tab = ds["torque_ratio"].values.astype(float)
    if n_grid is None:
        n_grid = int(np.ceil((hi - lo) / np.min(np.diff(r_tab)))) + 1
    r = np.linspace(lo, hi, n_grid)
    ratio = np.interp(r, r_tab, ratio_tab)
    amp_I = amplitude_type_I(case["Sigma0"], case["Mach"], case["M1"])
    ldot_I = amp_I * (r / 10.0) ** 4 * ldot_newtonian(q, r)
    ldot_env = ratio * ldot_I
    ldot_gw = -q * flux.edot(np.full_like(r, a), r) / omega_phi(a, r)
    # the paper's average over the simulated range (trapezoidal, uniform weight in radius)
    mean_ratio = float(np.trapezoid(ratio_tab, r_tab) / (r_tab[-1] - r_tab[0]))
    (A_fit, n_fit), (dA_fit, dn_fit) = fit_power_law(r, ldot_env, q)
    ratio_gw = np.abs(ldot_env / ldot_gw)
    if not np.all(ratio_gw < 1.0):
        worst = int(np.argmax(ratio_gw))
        raise TorqueTableError(f"{path}: the disk torque reaches {ratio_gw[worst]:.3g} times the "
                               f"GW torque at r = {r[worst]:.4f} M1 for this case (allowed: "
                               "below the GW torque, the regime of the paper and the template)")
    k = np.fft.rfftfreq(r.size, d=r[1] - r[0])
    fft_abs = np.abs(np.fft.rfft(ratio)) / r.size
    per_m2 = "1 (per unit M2, G = c = M1 = 1)"
    out = xr.Dataset(
        {
            "ldot_env": ("r", ldot_env, {"units": per_m2, "long_name": "disk torque dL/dt"}),
            "ldot_gw": ("r", ldot_gw, {"units": per_m2, "long_name": "GW torque dL/dt"}),
            "ldot_type_I": ("r", ldot_I, {"units": per_m2, "long_name": "Type I torque, Eq. 1"}),
            "ratio": ("r", ratio, {"units": "1", "long_name": "disk torque / Type I torque"}),
            "fft_abs": ("k_r", fft_abs, {"units": "1", "long_name": "|FFT(ratio)| / N"}),
        },
        coords={"r": ("r", r, {"units": "M1"}),
                "k_r": ("k_r", k, {"units": "1/M1", "long_name": "radial wavenumber (cycles per M1)"})},
    )
    out.attrs.update({
        "source": ds.attrs["source"], "table_file": str(path), "table_reference": ds.attrs["reference"],
        "table_generator": ds.attrs.get("generator", "none"),
        "A_type_I": amp_I, "mean_ratio": mean_ratio,
        "A_expected": amp_I * mean_ratio, "n_expected": 4.0,
        "A_fit": A_fit, "A_fit_err": dA_fit, "n_fit": n_fit, "n_fit_err": dn_fit,
        "max_abs_env_over_gw": float(np.max(np.abs(ldot_env / ldot_gw))),
        "table_q": ds.attrs["q"], "table_alpha": ds.attrs["alpha"], "table_Mach": ds.attrs["Mach"],
        "table_sigma_slope": ds.attrs["sigma_slope"],
    })
    return out


def surrogate_dataset(name, params, sim):
    """A surrogate table in the standard format: ``params`` for ``surrogate.surrogate_ratio``,
    ``sim`` the simulation parameters it stands in for (q, alpha, Mach, sigma_slope)."""
    import xarray as xr

    from .surrogate import surrogate_ratio

    rho, ratio = surrogate_ratio(params)
    return xr.Dataset(
        {"torque_ratio": ("radius", ratio, {"units": "1", "long_name":
                                             "SURROGATE torque / Type I torque"})},
        coords={"radius": ("radius", rho, {"units": "r_inner",
                                           "long_name": "radius / disk inner-edge radius"})},
        attrs={"q": sim["q"], "alpha": sim["alpha"], "Mach": sim["Mach"],
               "sigma_slope": sim["sigma_slope"], "source": "surrogate", "table": name,
               "reference": "SURROGATE standing in for Derdzinski et al. 2021 (not public); "
                            "emrigas.surrogate model",
               "generator": json.dumps(dict(params), sort_keys=True)},
    )
