"""Rule script: corner plots of the torque model's posteriors (paper Figs. 3-5 and the
appendix's Figs. 7-9), each titled with the warnings its posterior's checks give."""

import xarray as xr

from emrigas.io import rule_logging
from emrigas.parameters import PARAMETERS
from emrigas.plotting import (INTRINSIC, box_cut_note, corner_figure, save_figure,
                              uncontained_note)

sm = snakemake  # noqa: F821
log = rule_logging(sm)

out, surrogate = sm.params.outdir, sm.params.surrogate
cuts = {}
for case, path in zip(sm.params.cases, sm.input.profiles):
    with xr.open_dataset(path) as profile:
        cuts[case] = box_cut_note(case, profile)
for case, path in zip(sm.params.cases, sm.input.posteriors):
    ds = xr.load_dataset(path)
    note = f"{case}: SURROGATE torque series" if case in surrogate else case
    note = "\n".join(filter(None, [note, uncontained_note(case, ds), cuts[case]]))
    for kind, params in (("intrinsic", INTRINSIC), ("full", PARAMETERS)):
        stem = f"{out}/corner_{kind}_{case}"
        save_figure(corner_figure([ds], [case], params, title=note), f"{stem}.pdf", f"{stem}.png")
pair = sm.params.overlay
if pair:
    ds = [xr.load_dataset(sm.input.posteriors[sm.params.cases.index(c)]) for c in pair]
    note = f"{pair[0]} injects a SURROGATE torque series" if pair[0] in surrogate else ""
    note = "\n".join(filter(None, [note] + [uncontained_note(c, d) for c, d in zip(pair, ds)]
                             + [cuts[c] for c in pair]))
    save_figure(corner_figure(ds, pair, INTRINSIC, title=note), f"{out}/corner_overlay.pdf",
                f"{out}/corner_overlay.png")
