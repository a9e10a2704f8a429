"""What each rule depends on (emrigas.dag): the package modules a script runs, and the
config values a rule reads."""

from emrigas.dag import case_keys, module_closure, select


def test_module_closure_follows_imports_anywhere(tmp_path):
    """A script importing a.py, which imports b inside a function, runs a, b and __init__, not
    c (a closure that misses function-level imports leaves a rule stale after an edit of b;
    one that takes every module reruns everything)."""
    pkg = tmp_path / "emrigas"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from .b import g\n    return g()\n")
    (pkg / "b.py").write_text("from . import c_not_a_module\n")
    (pkg / "c.py").write_text("")
    script = tmp_path / "script.py"
    script.write_text("from emrigas.a import f\n")
    assert module_closure(str(script), str(pkg)) == ("__init__", "a", "b")


def test_case_keys_add_what_the_torque_needs():
    """A Type II torque reads Sigma0, Mach, alpha and sigma_slope; a power law does not, so
    editing a power-law case's alpha reruns nothing that integrates it."""
    case = {"M1": 1e6, "q": 1e-3, "a": 0.9, "r0": 10.0, "Phi0": 0.0, "T_obs": 1.0,
            "Sigma0": 1e7, "Mach": 20.0, "alpha": 0.01, "sigma_slope": -0.5, "snr": 50.0}
    keys = ("M1", "q", "a", "r0", "Phi0", "T_obs", "torque")
    pl = case_keys(dict(case, torque={"source": "power_law", "A": 1e-5, "n": 4}), keys)
    t2 = case_keys(dict(case, torque={"source": "type_II"}), keys)
    assert "alpha" not in pl and "snr" not in pl
    assert {"Sigma0", "Mach", "alpha", "sigma_slope"} <= set(t2)
    assert list(select({"b": 1, "a": 2}, ["a", "b", "c"])) == ["a", "b"]
