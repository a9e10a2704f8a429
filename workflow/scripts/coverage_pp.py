"""Rule script: the coverage test's P-P table and figure from every injection (emrigas.coverage):
results/coverage/pp.nc (the quantile of each true value per injection and parameter, and the
KS p-values), results/coverage/ks.csv and the P-P figure."""

import csv

import numpy as np
import xarray as xr

from emrigas.coverage import ks_pvalues
from emrigas.io import rule_logging, write_netcdf
from emrigas.plotting import pp_figure, save_figure

sm = snakemake  # noqa: F821
log = rule_logging(sm)

quantiles, lnl_quantiles, truths, snr, calls, below, in_box, doubt = ([] for _ in range(8))
missed, touching = [], []  # slices per injection whose ln I is a lower bound, by cause
for path in sm.input.injections:
    with xr.open_dataset(path) as ds:
        names = [str(n) for n in ds["parameter"].values]
        quantiles.append(ds["truth_quantile"].values)
        lnl_quantiles.append(float(ds["truth_lnl_quantile"]))
        truths.append(ds["injection"].values)
        snr.append(ds.attrs["snr_optimal"])
        calls.append(int(ds.attrs["n_likelihood_calls"]))
        below.append(ds["prior_draw_lnl_below_best"].values)
        in_box.append(int(ds.attrs["truth_in_its_node_box"]))
        doubt.append(float(ds.attrs["n_mass_in_doubt"]))
        sampled = ds["node_status"].values == "sampled"
        missed.append(int(np.sum(sampled & (ds["node_missed"].values == 1))))
        touching.append(int(np.sum(sampled & (ds["node_contained"].values == 0)
                                   & (ds["node_missed"].values == 0))))
q, v = np.array(quantiles), np.array(lnl_quantiles)
p, combined = ks_pvalues(q)
p_lnl = float(ks_pvalues(v[:, None])[0][0])
log.info("%d injections; KS p-values %s; combined (Fisher) %.4f; ln L of the truth "
         "(diagnostic) %.4f", q.shape[0], dict(zip(names, np.round(p, 3).tolist())), combined,
         p_lnl)
share = np.array([np.mean(b < 12.0) for b in below])
outside = [k for k, b in enumerate(in_box) if b != 1]
log.info("injections whose slice at the true n was not sampled in a box holding the truth: "
         "%d %s", len(outside), outside)
log.info("slices still touching their boxes per injection: %s; slices whose sampler missed "
         "their fit's peak (left out of the n marginal): %s", touching, missed)
log.info("prior draws with ln L within 12 of the best posterior sample: median share %.2g over "
         "injections (max %.2g); median ln L deficit of a draw %.3g", np.median(share),
         share.max(), np.median([np.median(b) for b in below]))
ds = xr.Dataset(
    {"truth_quantile": (("injection", "parameter"), q, {"units": "1", "long_name":
                        "posterior mass below the true value"}),
     "truth": (("injection", "parameter"), np.array(truths), {"units": "see parameter_units"}),
     "snr_optimal": ("injection", snr, {"units": "1"}),
     "prior_draws_within_12": ("injection", share, {
         "units": "1", "long_name": "share of uniform prior draws with ln L within 12 of the "
         "best posterior sample (how much of the box the posterior fills)"}),
     "prior_draws_median_below": ("injection", [float(np.median(b)) for b in below], {
         "units": "1", "long_name": "median over prior draws of ln L(best sample) - ln L"}),
     "likelihood_calls": ("injection", calls, {"units": "1"}),
     "truth_in_its_node_box": ("injection", np.array(in_box, np.int8), {
         "units": "1", "long_name": "the slice at the true n was sampled in a box holding the "
         "truth: 1, 0 (its quantiles are bounded by the box), -1 not sampled"}),
     "n_mass_in_doubt": ("injection", doubt, {
         "units": "1", "long_name": "share of the n marginal's mass in cells that the trapezoid "
         "and log-linear rules integrate differently (emrigas.slices.cell_spread, summed): "
         "the scale of u(n)'s error from the n grid"}),
     "slices_touching": ("injection", touching, {
         "units": "1", "long_name": "sampled slices still touching their boxes (ln I a lower "
         "bound)"}),
     "slices_missed": ("injection", missed, {
         "units": "1", "long_name": "sampled slices whose best sample lies more than "
         "emrigas.slices.MISS_DROP below their fit inside the box (left out of the n marginal)"}),
     "ks_pvalue": ("parameter", p, {"units": "1", "long_name": "KS test against U[0, 1]"}),
     "truth_lnl_quantile": ("injection", v, {"units": "1", "long_name":
                            "posterior mass with ln L below the truth's (emrigas.coverage)"})},
    coords={"injection": ("injection", np.arange(q.shape[0]), {"units": "1"}),
            "parameter": ("parameter", names, {"units": "1"})},
    attrs={"combined_pvalue": combined, "combination": "Fisher (scipy.stats.combine_pvalues)",
           "lnl_ks_pvalue": p_lnl,
           "case": sm.params.case_name})
write_netcdf(ds, sm.output.pp, config={"coverage": dict(sm.params.coverage)},
             inputs={"injections": f"{len(sm.input.injections)} files "
                                   "results/coverage/injections/*.nc"})
with open(sm.output.ks, "w", newline="") as fh:
    writer = csv.writer(fh)
    writer.writerow(["parameter", "ks_pvalue"])
    writer.writerows([[n, f"{pk:.4f}"] for n, pk in zip(names, p)])
    writer.writerow(["combined (Fisher)", f"{combined:.4f}"])
    writer.writerow(["ln L of the truth (diagnostic, not combined)", f"{p_lnl:.4f}"])
# the ln L rank drawn as a 13th curve, outside the combined p-value
fig = pp_figure(np.column_stack([q, v]), names + ["ln L (diagnostic)"], np.append(p, p_lnl),
                combined,
                title=f"P-P test of {sm.params.case_name}'s binary, {q.shape[0]} injections "
                      f"in noise\nKS p-values per parameter; combined (Fisher) p = {combined:.2g} "
                      "over the 12 parameters")
save_figure(fig, sm.output.pdf, sm.output.png)
