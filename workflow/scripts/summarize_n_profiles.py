"""Rule script: the n-profile checks of all cases' torque posteriors as one CSV."""

import csv

import xarray as xr

sm = snakemake  # noqa: F821
fields = ["case", "sampler_n_q05", "sampler_n_q50", "sampler_n_q95", "within", "margin",
          "near_lo", "near_hi", "profile_max_minus_best_sample", "walk_stops",
          "exact_minus_fast_max", "checked", "beyond_interval", "box_cut", "flagged"]
with open(sm.output.table, "w", newline="") as fh:
    out = csv.DictWriter(fh, fields)
    out.writeheader()
    for case, path in zip(sm.params.cases, sm.input.profiles):
        with xr.open_dataset(path) as ds:
            at = ds.attrs
            out.writerow({"case": case, **{f"sampler_n_{q}": f"{at[f'sampler_n_{q}']:.4f}"
                                           for q in ("q05", "q50", "q95")},
                          "within": at["within"], "margin": f"{at['margin']:.3g}",
                          "near_lo": f"{at['near_lo']:.3f}",
                          "near_hi": f"{at['near_hi']:.3f}",
                          "profile_max_minus_best_sample":
                              f"{float(ds['profile_lnl'].max()) - at['best_sample_lnl']:.3f}",
                          "walk_stops": at["walk_stops"],
                          "exact_minus_fast_max": f"{at['exact_minus_fast_max']:.2g}",
                          "checked": bool(at["checked"]),
                          "beyond_interval": bool(at["beyond_interval"]),
                          "box_cut": at["box_cut"], "flagged": bool(at["flagged"])})
