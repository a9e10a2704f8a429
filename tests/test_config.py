"""Config validation: every rejected value names its dotted key and the allowed range.

Each entry of INVALID is a plausible user mistake; the bug that would let it through is a
missing or wrong check in ``emrigas.config`` or the schema (NaN passing jsonschema's range
checks, a cross-key limit not tested, a reference to a case or table that does not exist).
"""

import copy

import pytest

from emrigas.config import ConfigError, validate_config
from emrigas.orbits import r_isco

SCHEMA = "config/schemas/config.schema.yaml"


def check(cfg, root):
    validate_config(cfg, root / SCHEMA, root=root)


def test_paper_and_test_configs_are_valid(paper_config, root):
    import yaml

    check(paper_config, root)
    with open(root / "config" / "test.yaml") as fh:
        check(yaml.safe_load(fh), root)


def _set(cfg, dotted, value):
    *head, last = dotted.split(".") if isinstance(dotted, str) else dotted
    node = cfg
    for k in head:
        node = node.setdefault(k, {}) if k == "priors" else node[k]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value


NAN, INF = float("nan"), float("inf")
INVALID = [
    # non-finite numbers (jsonschema's minimum/maximum are false for NaN)
    ("cases.case1.M1", NAN, ["cases.case1.M1", "not a finite number"]),
    ("cases.case1.q", NAN, ["cases.case1.q", "not a finite number"]),
    ("cases.case1.Sigma0", NAN, ["cases.case1.Sigma0", "not a finite number"]),
    ("cases.case1.Sigma0", INF, ["cases.case1.Sigma0", "inf is not a finite number"]),
    ("cases.case3.T_obs", NAN, ["cases.case3.T_obs", "not a finite number"]),
    ("cases.case2.alpha", NAN, ["cases.case2.alpha", "not a finite number"]),
    ("waveform.dt_s", NAN, ["waveform.dt_s", "not a finite number"]),
    ("sampler.dlogz", NAN, ["sampler.dlogz", "not a finite number"]),
    ("likelihood.check_radius", NAN, ["likelihood.check_radius", "not a finite number"]),
    ("sampler.priors.A", [NAN, 1e-3], ["sampler.priors.A.0", "not a finite number"]),
    # schema ranges and types
    ("cases.case1.q", 1.5, ["cases.case1.q", "<= 0.1"]),
    ("cases.case1.q", 0.5, ["cases.case1.q", "<= 0.1"]),
    ("cases.case1.q", 0.0, ["cases.case1.q", ">= 1e-07"]),
    ("cases.case1.q", "big", ["cases.case1.q", "not of type"]),
    ("cases.case1.a", 1.0, ["cases.case1.a", "< 1"]),
    ("cases.case1.a", -0.1, ["cases.case1.a", ">= 0"]),
    ("cases.case1.theta_S", 4.0, ["cases.case1.theta_S", "<= 3.14159"]),
    ("cases.case1.snr", -1.0, ["cases.case1.snr", "> 0"]),
    ("cases.case3.T_obs", 0.0, ["cases.case3.T_obs", "> 0"]),
    ("cases.case1.torque.source", "magic", ["cases.case1.torque.source", "power_law", "type_I"]),
    ("cases.case1.M_1", 2.2e6, ["cases.case1", "unknown key", "M_1"]),
    ("cases.case1.paper.D_L", 2.3, ["cases.case1.paper", "unknown key", "D_L"]),
    ("cases.case1.Mach", KeyError, ["cases.case1", "'Mach' is a required property"]),
    ("cases.case2_analytic.torque.A", KeyError, ["cases.case2_analytic.torque", "'A' is a required"]),
    ("flux.model", "eob", ["flux.model", "teukolsky", "pn"]),
    ("trajectory.rtol", -1.0, ["trajectory.rtol", "> 0"]),
    ("waveform.confusion", "yes", ["waveform.confusion", "not of type 'boolean'"]),
    ("waveform.noise_curve", "lisa", ["waveform.noise_curve", "scird"]),
    ("waveform.plunge_window_s", -1.0, ["waveform.plunge_window_s", ">= 0"]),
    ("waveform.plunge_ramp_s", NAN, ["waveform.plunge_ramp_s", "not a finite number"]),
    ("sampler.nlive", 300.0, ["sampler.nlive", "not of type 'integer'"]),
    ("sampler.nlive", 10, ["sampler.nlive", ">= 25"]),
    ("sampler.edge.share", 1.5, ["sampler.edge.share", "< 1"]),
    ("sampler.edge.max_rounds", 0, ["sampler.edge.max_rounds", ">= 1"]),
    ("sampler.edge.pilot_nlive", 5, ["sampler.edge.pilot_nlive", "twice the 12 dimensions"]),
    ("sampler.edge.pilot_rescale", "yes", ["sampler.edge.pilot_rescale", "not of type 'boolean'"]),
    ("likelihood.seed", -1, ["likelihood.seed", ">= 0"]),
    ("flux.grid.n_spin", 16, ["flux.grid.n_spin", "odd"]),
    # cross-key checks
    ("flux.table", "resources/fluxes/missing.nc", ["flux.table", "does not exist"]),
    ("cases.case1.a", 0.99, ["cases.case1.a", "flux table's coverage", "0.95"]),
    ("cases.case2.r0", 2.0, ["cases.case2.r0", "r_isco"]),
    ("waveform.dt_s", 100.0, ["waveform.dt_s", "Nyquist", "case1", "6.6"]),
    ("waveform.plunge_ramp_s", 30.0, ["waveform.plunge_ramp_s", "5 samples", ">= 50 s"]),
    ("trajectory.output_dt_s", 1.0e9, ["trajectory.output_dt_s", "shorter than", "T_obs"]),
    ("sampler.edge.pilot_nlive", 0, ["sampler.edge.pilot_rescale", "pilot_nlive is 0"]),
    ("disk.cases", ["case9"], ["disk.cases.0", "'case9' is not a case"]),
    ("disk.log10_alpha", [0.0, -3.0], ["disk.log10_alpha", "not an interval"]),
    ("sampler.priors.A", [2e-4, -2e-4], ["sampler.priors.A", "not an interval"]),
    ("cases.case1.priors.n", [5.0, 5.0], ["cases.case1.priors.n", "not an interval"]),
    ("sampler.priors.a", [0.8, 0.99], ["sampler.priors.a", "flux table"]),
    ("sampler.priors.cos_theta_K", [0.5, 1.2], ["sampler.priors.cos_theta_K", "domain"]),
    ("sampler.priors.D_L", [-1.0, 5.0], ["sampler.priors.D_L", "domain"]),
    ("sampler.priors.phi_K", [0.0, 7.0], ["sampler.priors.phi_K", "full circle"]),
    ("sampler.priors.lnM1", [0.0, 30.0], ["sampler.priors.lnM1", "M1 in"]),
    ("sampler.priors.lnM2", [0.0, 16.0], ["sampler.priors.lnM2", "q in"]),
    ("sampler.priors.n", [0.0, 30.0], ["sampler.priors.n", "reference_prior"]),
    ("cases.case1.priors.r0", [2.0, 16.0], ["cases.case1.priors.r0", "r_isco"]),
    ("cases.case1.priors.a", [0.5, 0.6], ["cases.case1.priors.a", "excludes case1's injected a"]),
    ("sampler.reference_prior.A", [1e-3, 1e-2], ["sampler.reference_prior.A", "A = 0"]),
    ("sampler.reference_prior.n", [5.0, 1.0], ["sampler.reference_prior.n", "not an interval"]),
    ("cases.case1.torque.table", "nope", ["cases.case1.torque.table", "not a torque_tables entry"]),
    ("cases.case2_analytic.torque.matched_to", "case2_analytic",
     ["cases.case2_analytic.torque.matched_to", "source is table"]),
    ("cases.case1.torque.matched_to", "case2", ["cases.case1.torque.matched_to", "A: expected"]),
    (("torque_tables", "q1e-4_alpha0.01", "surrogate", "k_peak"), 1.0e6,
     ["torque_tables.q1e-4_alpha0.01.surrogate.k_peak", "Nyquist wavenumber"]),
    # noisy data and the coverage test
    ("noise.study.cases", ["case9"], ["noise.study.cases.0", "'case9' is not a case"]),
    ("noise.study.seeds", [-1], ["noise.study.seeds.0", ">= 0"]),
    ("noise.n_bins", 1, ["noise.n_bins", ">= 2"]),
    ("noise.target_sd", NAN, ["noise.target_sd", "not a finite number"]),
    ("noise.order", 1, ["noise.order", ">= 2"]),
    ("noise.refine_to_s", NAN, ["noise.refine_to_s", "not a finite number"]),
    ("noise.models", ["torque", "magic"], ["noise.models.1", "vacuum"]),
    ("cases.case1.noise_seeds", [1.5], ["cases.case1.noise_seeds.0", "not of type 'integer'"]),
    ("coverage.case", "case9", ["coverage.case", "'case9' is not a case"]),
    ("coverage.case", "case2", ["coverage.case", "power_law"]),
    ("coverage.n_injections", 1, ["coverage.n_injections", ">= 2"]),
    ("coverage.half_width_sigma", INF, ["coverage.half_width_sigma", "not a finite number"]),
    ("coverage.n_range", [6.0, 4.0], ["coverage.n_range", "increasing", "reference_prior.n"]),
    ("coverage.n_range", [2.0, 12.0], ["coverage.n_range", "[0.0, 10.0]"]),
    ("coverage.n_step", 7.0, ["coverage.n_step", "fewer than 2 nodes", "<= 6"]),
]


@pytest.mark.parametrize("key, value, expected", INVALID, ids=[f"{k}={v}" for k, v, _ in INVALID])
def test_invalid_config_is_rejected_naming_the_key(paper_config, root, key, value, expected):
    cfg = copy.deepcopy(paper_config)
    _set(cfg, key, value)
    with pytest.raises(ConfigError) as err:
        check(cfg, root)
    for text in expected:
        assert text in str(err.value)


def test_at_least_forty_distinct_rejections():
    assert len({(k, repr(v)) for k, v, _ in INVALID}) >= 40


@pytest.mark.parametrize("side, ok", [(-1e-6, False), (1e-6, True)])
def test_r0_boundary_probed_on_both_sides(paper_config, root, side, ok):
    """r0 must exceed r_isco(a) + stop_offset: just inside is rejected, just outside passes
    (a check off by the stop offset, or by > 1e-6 M1, fails one of the two)."""
    cfg = copy.deepcopy(paper_config)
    case = cfg["cases"]["case2"]
    case["r0"] = r_isco(case["a"]) + cfg["trajectory"]["stop_offset"] + side
    case["torque"] = {"source": "none"}
    cfg["cases"]["case2_analytic"]["torque"] = {"source": "none"}
    del cfg["coverage"]  # its case must keep a power-law torque
    if ok:
        check(cfg, root)
    else:
        with pytest.raises(ConfigError, match="cases.case2.r0"):
            check(cfg, root)


@pytest.mark.parametrize("dt, ok", [(75.0, True), (76.0, False)])
def test_nyquist_boundary(paper_config, root, dt, ok):
    """case 1's GW frequency at r_isco + stop_offset is 6.62 mHz, so dt_s < 75.5 s passes and
    a cadence just above fails (a check of the orbital instead of the GW frequency, or of
    r_isco without the offset, moves the boundary by 2x or 1%)."""
    cfg = copy.deepcopy(paper_config)
    cfg["cases"] = {"case1": cfg["cases"]["case1"]}  # the others reach 14.6 mHz
    cfg["disk"]["cases"] = cfg["noise"]["study"]["cases"] = ["case1"]
    del cfg["coverage"]
    cfg["waveform"]["dt_s"] = dt
    cfg["waveform"]["plunge_ramp_s"] = 5 * dt  # the ramp spans 5 samples (its own check)
    if ok:
        check(cfg, root)
    else:
        with pytest.raises(ConfigError, match="waveform.dt_s.*case1"):
            check(cfg, root)


def test_schema_q_range_is_the_likelihood_domain(root):
    """The schema's q bounds are the template's q domain: otherwise a case validates whose
    every ln L is -inf."""
    import yaml

    from emrigas.parameters import Q_RANGE

    schema = yaml.safe_load((root / SCHEMA).read_text())
    q = schema["$defs"]["case"]["properties"]["q"]
    assert (q["minimum"], q["maximum"]) == Q_RANGE


def test_all_problems_are_reported_together(paper_config, root):
    """Two independent mistakes: both keys in one message (not one fix-and-retry per key)."""
    cfg = copy.deepcopy(paper_config)
    cfg["cases"]["case1"]["a"] = 0.99
    cfg["disk"]["cases"] = ["case9"]
    with pytest.raises(ConfigError) as err:
        check(cfg, root)
    assert "cases.case1.a" in str(err.value) and "disk.cases.0" in str(err.value)


def test_pn_flux_allows_any_subextremal_spin(paper_config, root):
    """Without the table, the spin's limit is the schema's a < 1, and r0 > r_isco still holds."""
    cfg = copy.deepcopy(paper_config)
    cfg["flux"]["model"] = "pn"
    cfg["cases"]["case1"]["a"] = 0.99
    cfg["cases"]["case1"]["torque"] = {"source": "none"}  # its surrogate table is sized for a = 0.9
    check(cfg, root)
