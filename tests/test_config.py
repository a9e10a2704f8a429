"""Config validation: schema plus physical checks, each error naming the key and range."""

import copy

import pytest

from emrigas.config import ConfigError, validate_config

SCHEMA = "config/schemas/config.schema.yaml"


def check(cfg, root):
    validate_config(cfg, root / SCHEMA, root=root)


def test_paper_and_test_configs_are_valid(paper_config, root):
    import yaml

    check(paper_config, root)
    with open(root / "config" / "test.yaml") as fh:
        check(yaml.safe_load(fh), root)


def _set(cfg, dotted, value):
    *head, last = dotted.split(".")
    node = cfg
    for k in head:
        node = node[k]
    if value is KeyError:
        del node[last]
    else:
        node[last] = value


INVALID = [
    ("cases.case1.q", 1.5, ["cases.case1.q", "< 1"]),
    ("cases.case1.q", 0.0, ["cases.case1.q", "> 0"]),
    ("cases.case1.q", "big", ["cases.case1.q", "not of type"]),
    ("cases.case1.a", 1.0, ["cases.case1.a", "< 1"]),
    ("cases.case1.a", -0.1, ["cases.case1.a", ">= 0"]),
    ("cases.case1.a", 0.99, ["cases.case1.a", "flux table's coverage", "0.95"]),
    ("cases.case2.r0", 2.0, ["cases.case2.r0", "r_isco"]),
    ("cases.case3.T_obs", 0.0, ["cases.case3.T_obs", "> 0"]),
    ("cases.case3.T_obs", -4.0, ["cases.case3.T_obs", "> 0"]),
    ("cases.case1.torque.source", "magic", ["cases.case1.torque.source", "power_law", "type_I"]),
    ("cases.case1.M_1", 2.2e6, ["cases.case1", "unknown key", "M_1"]),
    ("cases.case1.Mach", KeyError, ["cases.case1", "'Mach' is a required property"]),
    ("cases.case2_analytic.torque.A", KeyError, ["cases.case2_analytic.torque", "'A' is a required"]),
    ("flux.model", "eob", ["flux.model", "teukolsky", "pn"]),
    ("flux.table", "resources/fluxes/missing.nc", ["flux.table", "does not exist"]),
    ("trajectory.rtol", -1.0, ["trajectory.rtol", "> 0"]),
]


@pytest.mark.parametrize("key, value, expected", INVALID, ids=[f"{k}={v}" for k, v, _ in INVALID])
def test_invalid_config_is_rejected_naming_the_key(paper_config, root, key, value, expected):
    cfg = copy.deepcopy(paper_config)
    _set(cfg, key, value)
    with pytest.raises(ConfigError) as err:
        check(cfg, root)
    for text in expected:
        assert text in str(err.value)


def test_pn_flux_allows_any_subextremal_spin(paper_config, root):
    """Without the table, the spin's limit is the schema's a < 1, and r0 > r_isco still holds."""
    cfg = copy.deepcopy(paper_config)
    cfg["flux"]["model"] = "pn"
    cfg["cases"]["case1"]["a"] = 0.99
    cfg["cases"]["case1"]["torque"] = {"source": "none"}  # its surrogate table is sized for a = 0.9
    check(cfg, root)
