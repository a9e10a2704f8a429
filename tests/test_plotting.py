"""The figures' warnings: a posterior still touching its prior box, or one whose box the
n-profile check finds cutting the ridge, is named in its corner plot's title."""

import json

import xarray as xr

from emrigas.plotting import box_cut_note, uncontained_note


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


def test_a_box_that_cuts_the_ridge_is_named_and_one_that_holds_it_is_not():
    """The note gives the n and the drop below the maximum of the highest ridge point outside
    the box, from the n-profile file's ``box_cut_n``/``box_cut_drop`` (written only where the
    check found a cut); nothing for a profile without them. Fails for a note on every
    posterior, or one that drops where the box cuts."""
    cut = xr.Dataset(attrs={"box_cut_n": 4.325, "box_cut_drop": 0.0164, "box_cut": "n = ..."})
    assert box_cut_note("case1", cut) == ("case1: its BOX CUTS the likelihood's ridge (at n = "
                                          "4.33, 0.016 below the maximum; n_profile.csv)")
    assert box_cut_note("case1", xr.Dataset(attrs={"box_cut": "none"})) == ""
