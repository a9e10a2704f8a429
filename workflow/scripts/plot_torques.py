"""Rule script: the paper's torque figure (Fig. 2) from results/torques/{case}.nc."""

import logging

import xarray as xr

from emrigas.plotting import torque_figure

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")

datasets = [xr.load_dataset(p) for p in sm.input.torques]
fig = torque_figure(datasets, sm.params.cases)
fig.savefig(sm.output.pdf)
fig.savefig(sm.output.png, dpi=150)
logging.info("wrote %s and %s", sm.output.pdf, sm.output.png)
