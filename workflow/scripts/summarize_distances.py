"""Rule script: the calibrated distances of all cases next to the paper's, and the distance
each noise option would give (CSV)."""

import csv

import xarray as xr

sm = snakemake  # noqa: F821
rows = []
for case, path in zip(sm.params.cases, sm.input.distances):
    with xr.open_dataset(path) as ds:
        at = ds.attrs
        paper = sm.params.paper[case]
        row = {"case": case, "noise_curve": at["noise_curve"], "taper": at["taper"],
               "snr_exact": f"{at['snr_exact']:.4f}",
               "snr_exact_no_taper": f"{at['snr_exact_no_taper']:.4f}",
               "snr_envelope": f"{at['snr_envelope']:.4f}", "D_L_Gpc": f"{at['D_L_Gpc']:.4f}",
               "D_L_paper_Gpc": "" if paper is None else paper,
               "ratio_to_paper": "" if paper is None else f"{at['D_L_Gpc'] / paper:.4f}"}
        for option, value in zip(ds["noise_option"].values, ds["D_L_by_noise"].values):
            row[f"D_L_Gpc[{option.split('(')[0]}]"] = f"{value:.4f}"
        rows.append(row)
with open(sm.output.table, "w", newline="") as fh:
    writer = csv.DictWriter(fh, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
