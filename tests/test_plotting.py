"""The figures' warnings: a posterior still touching its prior box is named in its corner
plot's title."""

import json

import xarray as xr

from emrigas.plotting import uncontained_note


def test_an_uncontained_posterior_is_named_and_a_contained_one_is_not():
    """The note names the case and each touched bound from the posterior file's attributes
    (``contained``, ``touching`` as the sampler writes them); it is empty for a contained
    posterior. Fails for the flag read the wrong way round, a note that drops the bounds, or
    one printed for every posterior."""
    touching = xr.Dataset(attrs={"contained": 0,
                                 "touching": json.dumps(["z9 lower 0.002", "z3 upper 0.085"])})
    note = uncontained_note("case2_analytic", touching)
    assert note.startswith("case2_analytic: UNCONTAINED")
    assert note.endswith("z9 lower (0.2% of the mass in its band), z3 upper (8.5% of the mass "
                         "in its band)")
    assert uncontained_note("case1", xr.Dataset(attrs={"contained": 1, "touching": "none"})) == ""
