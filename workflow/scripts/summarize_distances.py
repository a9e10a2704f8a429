"""Rule script: the calibrated distances of all cases next to the paper's (CSV)."""

import xarray as xr

sm = snakemake  # noqa: F821
rows = ["case,noise_curve,taper,snr_exact,snr_exact_no_taper,snr_envelope,D_L_Gpc,D_L_paper_Gpc,"
        "ratio_to_paper"]
for case, path in zip(sm.params.cases, sm.input.waveforms):
    with xr.open_dataset(path) as ds:
        at = ds.attrs
        d, paper = float(at["D_L_Gpc"]), float(at["D_L_paper_Gpc"])
        rows.append(f"{case},{at['noise_curve']},{at['taper']},{float(at['snr_exact']):.4f},"
                    f"{float(at['snr_exact_no_taper']):.4f},{float(at['snr']):.4f},{d:.4f},"
                    f"{paper},{d / paper:.4f}")
with open(sm.output.table, "w") as fh:
    fh.write("\n".join(rows) + "\n")
