"""The verdict logic of claims.md: each criterion with a fixture that passes and one that
fails (a criterion with an inverted comparison, the wrong interval level, or a verdict drawn
from a posterior that touches its box fails one of the pair)."""

import pytest

from emrigas.claims import Facts, claims_html, claims_markdown, judge, judged


def _summary(median, lo90, hi90, truth, lo68=None, hi68=None, lo95=None, hi95=None):
    w = hi90 - lo90
    return {"median": median, "q05": lo90, "q95": hi90, "truth": truth,
            "q16": lo68 if lo68 is not None else median - 0.3 * w,
            "q84": hi68 if hi68 is not None else median + 0.3 * w,
            "q025": lo95 if lo95 is not None else lo90 - 0.1 * w,
            "q975": hi95 if hi95 is not None else hi90 + 0.1 * w,
            "truth_in_90": lo90 <= truth <= hi90}


VACUUM = ("lnM1", "lnM2", "a", "r0", "Phi0", "D_L", "cos_theta_S", "phi_S", "cos_theta_K", "phi_K")


def _posterior(contained=True, outside=(), a=(1e-5, 0.5e-5, 1.5e-5, 1e-5), n=(4.0, 3.5, 4.5, 4.0)):
    summ = {p: _summary(0.0, -1.0, 1.0, 2.0 if p in outside else 0.1) for p in VACUUM}
    summ["A"] = _summary(*a)
    summ["n"] = _summary(*n)
    return {"summary": summ, "contained": contained, "touching": "z3 upper 0.05",
            "sd": {p: 1.0 for p in summ} | {"A": 0.3e-5, "n": 0.3}}


def verdict(claim, facts):
    return judge(claim, facts)[1]


def test_distance():
    facts = Facts(distances={"c": {"D_L_Gpc": 2.30, "by_noise": {"scird": 2.30}}})
    claim = {"kind": "distance", "case": "c", "paper": 2.26, "tolerance": 0.05}
    assert verdict(claim, facts) == "agree"
    assert verdict(dict(claim, paper=1.375), facts) == "disagree"
    assert "none is within" in judge(dict(claim, paper=1.375), facts)[2]


@pytest.mark.parametrize("lo, expect", [(0.9995, "agree"), (1.0002, "disagree")])
def test_plunge_within_rounding_of_r0(lo, expect):
    facts = Facts(plunge={"c": {"plunged": True, "t_over_T": 1.0001, "t_over_T_lo": lo,
                                "t_over_T_hi": 1.001, "r0_half_digit": 5e-4,
                                "injection_plunged": False, "injection_r_end": 2.87}})
    assert verdict({"kind": "plunge", "case": "c"}, facts) == expect


def test_amplitude():
    facts = Facts(tables={"c": {"A_expected": 1.87e-5, "n_fit": 4.63}})
    claim = {"kind": "amplitude", "case": "c", "paper": 2e-5, "tolerance": 0.1}
    assert verdict(claim, facts) == "agree"
    assert verdict(dict(claim, tolerance=0.05), facts) == "disagree"


def test_vacuum_unbiased_and_not_judged_when_touching():
    claim = {"kind": "vacuum_unbiased", "case": "c"}
    assert verdict(claim, Facts(posteriors={("c", "torque"): _posterior()})) == "agree"
    assert verdict(claim, Facts(posteriors={("c", "torque"): _posterior(outside=("D_L",))})) \
        == "disagree"
    assert verdict(claim, Facts(posteriors={("c", "torque"): _posterior(contained=False)})) \
        == "not judged"


def test_torque_expected_at_the_stated_level():
    """n = 4.6 with the 68% interval [4.3, 4.9] but the 90% one [3.9, 5.3]: 'one sigma'
    disagrees, 90% agrees; the reason names the table's own slope when it is inside."""
    post = _posterior(n=(4.6, 3.9, 5.3, 4.0, 4.3, 4.9))
    facts = Facts(posteriors={("c", "torque"): post}, tables={"c": {"A_expected": 1e-5,
                                                                    "n_fit": 4.63}})
    claim = {"kind": "torque_expected", "case": "c"}
    assert verdict(dict(claim, level=90), facts) == "agree"
    value, v, reason = judge(dict(claim, level=68), facts)
    assert v == "disagree" and "n_fit = 4.63" in reason and "recovers what was injected" in reason


def test_n_within_two_sigma():
    claim = {"kind": "n_within_2sigma", "case": "c"}
    inside = _posterior(n=(4.5, 4.1, 4.9, 4.0, 4.3, 4.7, 3.95, 5.05))
    outside = _posterior(n=(4.6, 4.2, 5.0, 4.0, 4.4, 4.8, 4.1, 5.1))
    assert verdict(claim, Facts(posteriors={("c", "torque"): inside})) == "agree"
    assert verdict(claim, Facts(posteriors={("c", "torque"): outside})) == "disagree"


def test_overlay_and_similar_size():
    a = _posterior(a=(1e-5, 0.6e-5, 1.4e-5, 1e-5))
    b = _posterior(a=(2e-5, 1.5e-5, 2.5e-5, 1e-5))
    c = _posterior(a=(1.2e-5, 0.9e-5, 1.6e-5, 1e-5))
    assert verdict({"kind": "torque_overlay", "case": "x", "other": "y"},
                   Facts(posteriors={("x", "torque"): a, ("y", "torque"): b})) == "disagree"
    assert verdict({"kind": "torque_overlay", "case": "x", "other": "y"},
                   Facts(posteriors={("x", "torque"): a, ("y", "torque"): c})) == "agree"
    wide = _posterior()
    wide["sd"] = {p: 3.0 for p in wide["sd"]}
    assert verdict({"kind": "similar_size", "case": "x", "other": "y"},
                   Facts(posteriors={("x", "torque"): a, ("y", "torque"): wide})) == "disagree"
    assert verdict({"kind": "similar_size", "case": "x", "other": "y"},
                   Facts(posteriors={("x", "torque"): a, ("y", "torque"): c})) == "agree"


def test_torque_zero_and_its_occam_reason():
    """A excludes zero at 90% while ln B < 0: disagree, and the reason gives the Occam
    factor from the ln L gain and the Bayes factor."""
    post = _posterior(a=(-5e-5, -8e-5, -2e-5, -3e-5))
    facts = Facts(posteriors={("c", "torque"): post},
                  inference={"c": {"lnB_reference_prior": -2.8, "log_volume_A_n_reference": 3.0}},
                  fits={("c", "torque"): {"lnL": -0.02}, ("c", "vacuum"): {"lnL": -6.0}})
    value, v, reason = judge({"kind": "torque_zero", "case": "c"}, facts)
    assert v == "disagree" and "Occam factor" in reason and "8.78" in reason
    post = _posterior(a=(-1e-5, -4e-5, 2e-5, -3e-5))
    facts.posteriors[("c", "torque")] = post
    assert verdict({"kind": "torque_zero", "case": "c"}, facts) == "agree"


def test_residual():
    claim = {"kind": "residual", "case": "c", "paper": 1.0}
    assert verdict(claim, Facts(residuals={"c": 0.4})) == "agree"
    assert verdict(claim, Facts(residuals={"c": 2.0})) == "disagree"


def _disk(level, n=19 / 5, k=-1 / 3, f=2.91):
    return {"truth_credible_level": level, "effective_sample_size": 5000.0, "n_model": n,
            "measured_combination_exponent": k, "f_Edd_true": f,
            "sigma_exponents_M_alpha_f_r": "[0.2, -0.8, 0.6, -0.6]",
            "H_exponents_M_alpha_f_r": "[0.9, -0.1, 0.2, 1.05]"}


def test_disk_claims():
    mach, kappa = _disk(0.97, 4.0, -2 / 7), _disk(0.999)
    facts = Facts(disks={("c", "constant_mach"): mach, ("c", "constant_opacity"): kappa})
    assert verdict({"kind": "disk_bias", "case": "c"}, facts) == "agree"
    facts.disks[("c", "constant_opacity")] = _disk(0.96)  # less biased than constant Mach
    assert verdict({"kind": "disk_bias", "case": "c"}, facts) == "disagree"
    # both outside all the mass: levels 1 - 1e-16 and 1 - 2e-16 are a tie, not a disagreement
    facts.disks[("c", "constant_mach")] = _disk(1 - 1.1e-16, 4.0, -2 / 7)
    facts.disks[("c", "constant_opacity")] = _disk(1 - 2.2e-16)
    _, v, reason = judge({"kind": "disk_bias", "case": "c"}, facts)
    assert v == "agree" and "tie" in reason
    facts.disks[("c", "constant_opacity")] = kappa
    facts.disks[("c", "constant_mach")] = _disk(0.5, 4.0, -2 / 7)
    assert verdict({"kind": "disk_bias", "case": "c"}, facts) == "disagree"
    assert verdict({"kind": "disk_slope", "case": "c", "paper": 4.4}, facts) == "disagree"
    assert verdict({"kind": "disk_slope", "case": "c", "paper": 3.8}, facts) == "agree"
    reason = judge({"kind": "disk_slope", "case": "c", "paper": 4.4}, facts)[2]
    assert "Sigma ~ r^-3/5, H ~ r^21/20): 19/5" in reason  # from the model's exponents
    # other exponents give another reason: a reason written as a fixed string fails here
    facts.disks[("c", "constant_opacity")].update(
        {"n_model": 4.0, "sigma_exponents_M_alpha_f_r": "[0.2, -0.8, 0.6, -0.5]",
         "H_exponents_M_alpha_f_r": "[0.9, -0.1, 0.2, 1.0]"})
    reason = judge({"kind": "disk_slope", "case": "c", "paper": 4.4}, facts)[2]
    assert "Sigma ~ r^-1/2, H ~ r^1): 4" in reason
    claim = {"kind": "disk_combination", "case": "c", "model": "constant_opacity"}
    assert verdict(dict(claim, paper=-1 / 3), facts) == "agree"
    assert verdict(dict(claim, paper=-2 / 5), facts) == "disagree"
    value, v, reason = judge({"kind": "f_edd", "case": "c", "paper": 287.0, "tolerance": 0.05},
                             facts)
    assert v == "disagree" and "98.6 x this value" in reason


def test_markdown_and_html_carry_every_verdict():
    facts = Facts(residuals={"c": 0.4, "d": 3.0})
    claims = [{"kind": "residual", "case": c, "paper": 1.0, "where": f"claim {c}"}
              for c in ("c", "d")]
    rows = judged(claims, facts)
    md, html = claims_markdown(rows, ("c",)), claims_html(rows, ("c",))
    assert "| claim c | c | residual SNR 0.40 | agree |" in md
    assert "**disagree**" in md and "SURROGATE" in md and "Verdicts: agree 1, disagree 1" in md
    assert html.count("<tr>") == 3 and "class='disagree'" in html


def test_a_flagged_n_profile_withholds_the_a_and_n_verdicts():
    """A case whose n-profile check is flagged gets 'not judged' for every claim on its A or
    n interval, with the profile's range in the reason; unflagged (or absent) it is judged as
    before. A judge that skipped the check would give 'agree' here."""
    post = _posterior(n=(4.1, 3.9, 4.3, 4.0))
    flagged = {"flagged": True, "q05": 3.9, "q95": 4.3, "within": 2.0, "margin": 2.0,
               "near_lo": 0.9, "near_hi": 9.4, "beyond_interval": True, "box_cut": None}
    claims = [{"kind": "torque_expected", "case": "c"}, {"kind": "n_within_2sigma", "case": "c"},
              {"kind": "torque_zero", "case": "c"},
              {"kind": "torque_overlay", "case": "c", "other": "d"},
              {"kind": "similar_size", "case": "d", "other": "c"}]
    posteriors = {("c", "torque"): post, ("d", "torque"): post}
    for claim in claims:
        value, verdict_, reason = judge(claim, Facts(posteriors=posteriors,
                                                     n_profiles={"c": flagged}))
        assert verdict_ == "not judged", claim
        assert "[0.90, 9.40]" in reason and "[3.90, 4.30]" in reason
        assert judge(claim, Facts(posteriors=posteriors, n_profiles={
            "c": dict(flagged, flagged=False)}))[1] != "not judged", claim
    vacuum = {"kind": "vacuum_unbiased", "case": "c"}
    assert verdict(vacuum, Facts(posteriors=posteriors, n_profiles={"c": flagged})) == "agree"
    disks = {("c", "constant_mach"): _disk(0.99), ("c", "constant_opacity"): _disk(0.999)}
    claim = {"kind": "disk_bias", "case": "c"}
    assert verdict(claim, Facts(disks=disks, n_profiles={"c": flagged})) == "not judged"
    assert verdict(claim, Facts(disks=disks)) == "agree"


def test_a_box_cutting_the_ridge_withholds_every_verdict_of_that_posterior():
    """An n-profile check that finds the profile's maximiser outside the posterior's box near
    the maximum withholds the vacuum-parameter claim too (the whole posterior is the box's),
    and says where the box cuts, with the narrowed threshold; the interval reason is left
    out when the interval test passed. A judge that only read ``flagged`` for A and n would
    give 'agree' for the vacuum claim."""
    post = _posterior(n=(4.1, 3.9, 4.3, 4.0))
    cut = {"flagged": True, "q05": 3.9, "q95": 4.3, "within": 2.0, "margin": 1.78,
           "near_lo": 3.0, "near_hi": 5.0, "beyond_interval": False,
           "box_cut": "n = 4.325 (0.016 below the profile's maximum): z11 = 34.65 (box [-24, 24])"}
    facts = Facts(posteriors={("c", "torque"): post}, n_profiles={"c": cut})
    for kind in ("vacuum_unbiased", "torque_expected", "n_within_2sigma"):
        value, verdict_, reason = judge({"kind": kind, "case": "c"}, facts)
        assert verdict_ == "not judged", kind
        assert "box cuts the likelihood's ridge" in reason and "z11 = 34.65" in reason
        assert "is not the likelihood's" not in reason
    both = dict(cut, beyond_interval=True)
    reason = judge({"kind": "torque_expected", "case": "c"},
                   Facts(posteriors={("c", "torque"): post}, n_profiles={"c": both}))[2]
    assert "z11 = 34.65" in reason and "within 1.78 of its maximum (2 less twice" in reason
