"""Rule script: paper Fig. 6, the disk-model inversion of a case."""

import xarray as xr

from emrigas.io import rule_logging
from emrigas.plotting import disk_figure, save_figure

sm = snakemake  # noqa: F821
log = rule_logging(sm)
fig = disk_figure([xr.load_dataset(p) for p in sm.input.disks], sm.wildcards.case,
                  sm.params.surrogate)
save_figure(fig, sm.output.pdf, sm.output.png)
