"""Rule script: the fast-versus-exact ln L checks of all cases as one CSV."""

import xarray as xr

sm = snakemake  # noqa: F821
rows = ["case,center,n_points,n_outside_domain,lnL_exact_min,lnL_exact_max,max_abs_difference,kendall_tau,"
        "same_order,fast_ms_per_call,exact_s_per_call"]
for case, path in zip(sm.params.cases, sm.input.checks):
    with xr.open_dataset(path) as ds:
        at = ds.attrs
        finite = ds["lnL_exact"].where(ds["lnL_exact"] > -float("inf"))
        rows.append(f"{case},{at['center_kind']},{ds.sizes['point']},{at['n_outside_domain']},"
                    f"{float(finite.min()):.4f},{float(finite.max()):.4f},"
                    f"{at['max_abs_difference']:.4g},{at['kendall_tau']:.4f},"
                    f"{bool(at['same_order'])},{1e3 * at['fast_s_per_call']:.3f},"
                    f"{at['exact_s_per_call']:.3f}")
with open(sm.output.table, "w") as fh:
    fh.write("\n".join(rows) + "\n")
