"""Rule script: paper Fig. 7, the disk-model inversion of a case."""

import xarray as xr

from emrigas.plotting import disk_figure

sm = snakemake  # noqa: F821
fig = disk_figure([xr.load_dataset(p) for p in sm.input.disks])
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=150)
