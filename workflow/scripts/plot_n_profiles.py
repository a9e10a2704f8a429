"""Rule script: the n-profile check of every case's torque posterior in one figure."""

import xarray as xr

from emrigas.io import rule_logging
from emrigas.plotting import n_profile_figure, save_figure

sm = snakemake  # noqa: F821
log = rule_logging(sm)
fig = n_profile_figure([xr.load_dataset(p) for p in sm.input.profiles], sm.params.cases,
                       sm.params.surrogate)
save_figure(fig, sm.output.pdf, sm.output.png)
