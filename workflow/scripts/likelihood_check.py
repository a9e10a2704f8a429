"""Rule script: fast versus exact ln L for a case's data. Noise-free data: at points inside
the 3-sigma likelihood region of the torque model around its best fit (fit_torque.nc:
directions from its whitened Fisher basis, radii where ln L has fallen by rho^2 / 2, rho
uniform in [0, 3]). Noisy data (input ``noise``): at the best fit and at samples drawn from
the model's posterior (input ``posterior``), where the heterodyned noise term must hold."""

import time

import numpy as np
import xarray as xr
from scipy.stats import kendalltau

from emrigas.fisher import contour_points
from emrigas.io import rule_logging, write_netcdf
from emrigas.likelihood import case_likelihood_from_files
from emrigas.parameters import INDEX, PARAMETERS, UNITS

sm = snakemake  # noqa: F821
log = rule_logging(sm)

case, opts = dict(sm.params.case), dict(sm.params.likelihood)
with xr.open_dataset(sm.input.fit) as fit:
    center, truth = fit["theta_best"].values, fit["theta_injection"].values
    basis = np.zeros((len(PARAMETERS), fit.sizes["parameter"]))
    basis[[INDEX[p] for p in fit["parameter"].values]] = fit["whitening_basis"].values
noise = sm.input.get("noise")
like = case_likelihood_from_files(case, sm.input.trajectory, sm.input.distance, sm.params.flux,
                                  sm.params.trajectory, sm.params.waveform, truth[10:],
                                  noise=noise)
if noise:
    with xr.open_dataset(sm.input.posterior) as post:
        samples = post["samples"].values
    pick = np.random.default_rng(opts["seed"]).choice(samples.shape[0], opts["check_points"],
                                                       replace=False)
    points = np.vstack([center, samples[pick]])
    center_kind = "best fit on the noisy data, then posterior samples"
else:
    points = contour_points(like.fast, center, basis, opts["check_points"],
                            opts["check_radius"], opts["seed"])
    center_kind = "best fit of the torque model (fit_torque.nc)"
like.fast(center)  # compiled kernels loaded before timing
fast, exact, t_fast, t_exact = [], [], 0.0, 0.0
for theta in points:
    t0 = time.perf_counter()
    fast.append(like.fast(theta))
    t1 = time.perf_counter()
    exact.append(like.exact(theta))
    t_exact += time.perf_counter() - t1
    t_fast += t1 - t0
    log.info("ln L fast %.5f exact %.5f", fast[-1], exact[-1])
fast, exact = np.array(fast), np.array(exact)
# points outside the template's domain are -inf in both
outside = np.isneginf(fast) & np.isneginf(exact)
if np.any(np.isneginf(fast) != np.isneginf(exact)):
    raise SystemExit(f"case {sm.wildcards.case}: the fast and exact ln L disagree on the domain")
diff = np.where(outside, 0.0, fast - exact)
ok = ~outside
tau = float(kendalltau(fast[ok], exact[ok]).statistic)
same_order = bool(np.array_equal(np.argsort(fast[ok]), np.argsort(exact[ok])))
log.info("max |fast - exact| = %.4g; Kendall tau %.4f", np.max(np.abs(diff)), tau)
ds = xr.Dataset(
    {"theta": (("point", "parameter"), points, {"units": "see parameter_units"}),
     "center": ("parameter", center, {"units": "see parameter_units"}),
     "parameter_units": ("parameter", list(UNITS), {"units": "1"}),
     "lnL_fast": ("point", fast, {"units": "1"}),
     "lnL_exact": ("point", exact, {"units": "1"}),
     "difference": ("point", diff, {"units": "1", "long_name": "lnL_fast - lnL_exact"})},
    coords={"point": ("point", np.arange(points.shape[0]), {"units": "1"}),
            "parameter": ("parameter", list(PARAMETERS), {"units": "1"})})
ds.attrs.update({"center_kind": center_kind,
                 "points": ("posterior samples" if noise else
                            "inside the likelihood region of radius_sigma (fisher.contour_points)"),
                 "noise_seed": int(sm.wildcards.seed) if noise else -1,
                 "n_outside_domain": int(outside.sum()),
                 "max_abs_difference": float(np.max(np.abs(diff))),
                 "kendall_tau": tau, "same_order": same_order,
                 "radius_sigma": opts["check_radius"],
                 "fast_s_per_call": t_fast / len(points), "exact_s_per_call": t_exact / len(points),
                 "noise_curve": like.noise.label, "taper": sm.params.waveform["taper"],
                 "D_L_Gpc": like.d_l_gpc})
write_netcdf(ds, sm.output.check, config={"case": case, "likelihood": opts,
                                          "waveform": sm.params.waveform,
                                          "trajectory": sm.params.trajectory},
             inputs={"fit": sm.input.fit, "trajectory": sm.input.trajectory,
                     "distance": sm.input.distance, "noise": noise or "none",
                     "posterior": sm.input.get("posterior") or "none"},
             allow_nonfinite=("lnL_fast", "lnL_exact"))
