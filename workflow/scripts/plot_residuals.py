"""Rule script: paper Fig. 2, the best-fit residuals of every case."""

import xarray as xr

from emrigas.io import rule_logging
from emrigas.plotting import residual_figure, save_figure

sm = snakemake  # noqa: F821
log = rule_logging(sm)
fig = residual_figure([xr.load_dataset(p) for p in sm.input.residuals], sm.params.cases,
                      sm.params.surrogate)
save_figure(fig, sm.output.pdf, sm.output.png)
