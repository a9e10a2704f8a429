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
    """Load a torque table (``.nc`` or ``.csv``) as an xarray Dataset and validate its format."""
    import xarray as xr

    path = Path(path)
    if path.suffix == ".csv":
        ds = _read_csv(path)
    else:
        with xr.open_dataset(path) as f:
            ds = f.load()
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
    import xarray as xr

    attrs, units = {}, {}
    rows = []
    header = None
    for line in path.read_text().splitlines():
        if line.startswith("#"):
            key, _, value = line[1:].partition(":")
            key, value = key.strip(), value.strip()
            if key.startswith("units."):
                units[key[6:]] = value
            elif key:
                try:
                    attrs[key] = float(value)
                except ValueError:
                    attrs[key] = value
        elif line.strip():
            if header is None:
                header = [h.strip() for h in line.split(",")]
            else:
                rows.append([float(v) for v in line.split(",")])
    if header is None or "radius" not in header or not {"torque_ratio", "torque_code"} & set(header):
        raise TorqueTableError(f"{path}: CSV needs columns 'radius' and 'torque_ratio' (or 'torque_code')")
    data = np.array(rows, dtype=float).reshape(-1, len(header))
    col = {h: data[:, i] for i, h in enumerate(header)}
    name = "torque_ratio" if "torque_ratio" in col else "torque_code"
    return xr.Dataset(
        {name: ("radius", col[name], {"units": units.get(name, "1" if name == "torque_ratio" else "code")})},
        coords={"radius": ("radius", col["radius"], {"units": units.get("radius", "")})},
        attrs=attrs)


def check_format(ds, path):
    """Raise TorqueTableError naming ``path`` for a table that breaks the format."""
    if "radius" not in ds.coords or not ("torque_ratio" in ds or "torque_code" in ds):
        raise TorqueTableError(f"{path}: needs coordinate 'radius' and variable 'torque_ratio' "
                               "(or 'torque_code')")
    required = list(REQUIRED_ATTRS)
    if "torque_ratio" not in ds:
        required.append("type_I_code_at_r_inner")
    if ds["radius"].attrs.get("units") == "code":
        required.append("r_inner_code")
    missing = [k for k in required if k not in ds.attrs]
    if missing:
        raise TorqueTableError(f"{path}: missing attributes {missing}")
    if ds.attrs["source"] not in SOURCES:
        raise TorqueTableError(f"{path}: attribute source = {ds.attrs['source']!r}, allowed {SOURCES}")
    unit = ds["radius"].attrs.get("units")
    if unit not in RADIUS_UNITS:
        raise TorqueTableError(f"{path}: radius units {unit!r}, allowed {RADIUS_UNITS}")
    if unit == "M1" and "torque_ratio" not in ds:
        raise TorqueTableError(f"{path}: raw 'torque_code' needs simulation radii (units r_inner "
                               "or code) to scale the Type I normalisation; give 'torque_ratio'")
    r = ds["radius"].values
    y = (ds["torque_ratio"] if "torque_ratio" in ds else ds["torque_code"]).values
    if r.size < 4:
        raise TorqueTableError(f"{path}: only {r.size} radii")
    if not (np.all(np.isfinite(r)) and np.all(np.isfinite(y))):
        raise TorqueTableError(f"{path}: NaN or infinite values in radius or torque_ratio")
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
