"""Rule script: the calibrated distances of all cases next to the paper's (CSV)."""

import xarray as xr

sm = snakemake  # noqa: F821
rows = ["case,noise_curve,snr_target,snr_1gpc_exact,snr_1gpc_envelope,D_L_Gpc,D_L_paper_Gpc,ratio_to_paper"]
for case, path in zip(sm.params.cases, sm.input.snrs):
    with xr.open_dataset(path) as ds:
        d, paper = float(ds["D_L"]), float(ds.attrs["D_L_paper_Gpc"])
        rows.append(f"{case},{ds.attrs['noise_curve']},{ds.attrs['target_snr']},"
                    f"{float(ds['snr_1gpc_exact']):.4f},{float(ds['snr_1gpc_envelope']):.4f},"
                    f"{d:.4f},{paper},{d / paper:.4f}")
with open(sm.output.table, "w") as fh:
    fh.write("\n".join(rows) + "\n")
