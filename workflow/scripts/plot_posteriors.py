"""Rule script: corner plots (paper Figs. 4-6, appendix) and the residual figure (Fig. 3)."""

import logging

import xarray as xr

from emrigas.likelihood import PARAMETERS
from emrigas.plotting import corner_figure, residual_figure

sm = snakemake  # noqa: F821
logging.basicConfig(filename=sm.log[0], level=logging.INFO, format="%(asctime)s %(message)s")


def save(fig, stem):
    fig.savefig(f"{stem}.pdf")
    fig.savefig(f"{stem}.png", dpi=120)
    logging.info("wrote %s.pdf/.png", stem)


out = sm.params.outdir
surrogate = sm.params.surrogate
for case, path in zip(sm.params.cases, sm.input.posteriors):
    ds = xr.load_dataset(path)
    note = "SURROGATE torque series" if case in surrogate else ""
    save(corner_figure([ds], [case], title=note), f"{out}/corner_intrinsic_{case}")
    save(corner_figure([ds], [case], PARAMETERS, title=note), f"{out}/corner_full_{case}")
pair = sm.params.overlay
if pair:
    ds = [xr.load_dataset(sm.input.posteriors[sm.params.cases.index(c)]) for c in pair]
    save(corner_figure(ds, pair, title="case2 injects a SURROGATE torque series"
                       if pair[0] in surrogate else ""), f"{out}/corner_overlay")
save(residual_figure([xr.load_dataset(p) for p in sm.input.residuals], sm.params.cases),
     f"{out}/residuals")
