"""Rule script: fast versus exact ln L at points inside the Fisher ellipse of a case.

The ellipse is centred on the injection when the injected torque is a power law (or none or
Type I/II), with the Fisher matrix of ``fisher.nc``; for a tabulated torque, which no
template reproduces, on the best fit of the fast ln L found from the table's power-law fit
(A_fit, n_fit), with the Fisher matrix of the template there.
"""

import logging
import time

import numpy as np
import xarray as xr
from scipy.stats import kendalltau

from emrigas.fluxes import flux_from_config
from emrigas.io import write_netcdf
from emrigas.likelihood import (PARAMETERS, UNITS, CaseLikelihood, best_fit, case_at,
                                ellipse_points)
from emrigas.torques import expected_power_law, torque_from_case, torque_table_of

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

case, opts = dict(sm.params.case), dict(sm.params.likelihood)
flux = flux_from_config(sm.params.flux)
with xr.open_dataset(sm.input.waveform) as wf:
    d_l = float(wf.attrs["D_L_Gpc"])
with xr.open_dataset(sm.input.fisher) as fi:
    fisher = fi["fisher"].values
table = torque_table_of(sm.input.torques)
like = CaseLikelihood(case, flux, torque_from_case(case, table),
                      expected_power_law(case, table), sm.params.trajectory,
                      sm.params.waveform, d_l)
center = like.theta_expected
kind = "injection"
if case["torque"]["source"] == "table":
    start = center.copy()
    start[10], start[11] = table.attrs["A_fit"], table.attrs["n_fit"]
    center, lnl_best = best_fit(like.fast, start, fisher)
    kind = "best_fit"
    logging.info("best fit of the fast ln L: %.4f at %s", lnl_best, center)
    # the ellipse of the best fit: Fisher matrix of the power-law template there
    fisher = CaseLikelihood(case_at(case, center), flux, None, center[10:], sm.params.trajectory,
                            sm.params.waveform, center[5]).fisher()
points = ellipse_points(center, fisher, opts.get("check_points", 20),
                        opts.get("check_radius", 3.0), opts.get("seed", 1))
like.fast(center)  # load the compiled kernels before timing
fast, exact, t_fast, t_exact = [], [], 0.0, 0.0
for theta in points:
    t0 = time.perf_counter()
    fast.append(like.fast(theta))
    t1 = time.perf_counter()
    exact.append(like.exact(theta))
    t_exact += time.perf_counter() - t1
    t_fast += t1 - t0
    logging.info("ln L fast %.5f exact %.5f", fast[-1], exact[-1])
fast, exact = np.array(fast), np.array(exact)
# points outside the physical domain (e.g. a beyond the flux table) are -inf in both
outside = np.isneginf(fast) & np.isneginf(exact)
diff = np.where(outside, 0.0, fast - exact)
ok = ~outside
tau = float(kendalltau(fast[ok], exact[ok]).statistic)
same_order = bool(np.array_equal(np.argsort(fast[ok]), np.argsort(exact[ok])))
logging.info("max |fast - exact| = %.4g; Kendall tau %.4f", np.max(np.abs(diff)), tau)
ds = xr.Dataset(
    {"theta": (("point", "parameter"), points, {"units": "see parameter_units"}),
     "center": ("parameter", center, {"units": "see parameter_units"}),
     "parameter_units": ("parameter", list(UNITS), {"units": "1"}),
     "lnL_fast": ("point", fast, {"units": "1"}),
     "lnL_exact": ("point", exact, {"units": "1"}),
     "difference": ("point", diff, {"units": "1", "long_name": "lnL_fast - lnL_exact"})},
    coords={"point": ("point", np.arange(points.shape[0]), {"units": "1"}),
            "parameter": ("parameter", list(PARAMETERS), {"units": "1"})})
ds.attrs.update({"center_kind": kind, "n_outside_domain": int(outside.sum()), "max_abs_difference": float(np.max(np.abs(diff))),
                 "kendall_tau": tau, "same_order": same_order,
                 "radius_sigma": opts.get("check_radius", 3.0),
                 "fast_s_per_call": t_fast / len(points), "exact_s_per_call": t_exact / len(points),
                 "noise_curve": like.noise.label, "taper": sm.params.waveform["taper"],
                 "D_L_Gpc": d_l})
write_netcdf(ds, sm.output.check, config={"case": case, "likelihood": opts,
                                          "waveform": sm.params.waveform,
                                          "trajectory": sm.params.trajectory},
             inputs={"fisher": sm.input.fisher, "torques": list(sm.input.torques) or "none"})
