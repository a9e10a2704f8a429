"""Rule script: the paper's torque figure (Fig. 1) from results/torques/{case}.nc."""

import xarray as xr

from emrigas.io import rule_logging
from emrigas.plotting import save_figure, torque_figure

sm = snakemake  # noqa: F821
log = rule_logging(sm)
fig = torque_figure([xr.load_dataset(p) for p in sm.input.torques], sm.params.cases)
save_figure(fig, sm.output.pdf, sm.output.png)
