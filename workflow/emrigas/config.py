"""Validation of the workflow configuration, before any job runs.

``validate_config`` runs four passes and reports every problem of the first pass that finds
any, each naming the dotted config key, the offending value and the allowed range:

1. every number is finite (jsonschema's range checks are false for NaN, so they let it pass);
2. the JSON schema ``config/schemas/config.schema.yaml`` (integers must be written as integers);
3. cross-key checks the schema cannot express: the spin inside the flux table, r0 outside the
   stopping radius, the cadence's Nyquist frequency above each case's highest GW frequency,
   every referenced case and table existing, prior bounds ordered, inside the template's
   domain (``parameters``) and containing the injected value;
4. every real torque table (``file:``) read and checked (``torque_tables.read_table``).

The Snakefile calls it when the DAG is built, so a bad config stops the workflow before any
job starts and writes nothing.
"""

import copy
import math
from pathlib import Path

import jsonschema
import yaml

from .constants import MTSUN_SI, YRSID_SI
from .orbits import omega_phi, r_isco
from .parameters import (M1_RANGE_MSUN, PARAMETERS, PERIODIC, Q_RANGE, TWO_PI, case_parameters,
                         physical_limits)


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message names the key."""


def _key(path):
    return ".".join(str(p) for p in path) or "<top level>"


def _fail(problems):
    raise ConfigError("invalid configuration:\n  " + "\n  ".join(problems))


def load_schema(path):
    with open(path) as fh:
        return yaml.safe_load(fh)


# --- pass 1: finite numbers ----------------------------------------------------------------

def nonfinite_keys(node, path=()):
    """Dotted keys of every NaN or infinite number in a nested config."""
    if isinstance(node, bool):
        return []
    if isinstance(node, float):
        return [] if math.isfinite(node) else [(_key(path), node)]
    if isinstance(node, dict):
        return [k for key, v in node.items() for k in nonfinite_keys(v, path + (key,))]
    if isinstance(node, (list, tuple)):
        return [k for i, v in enumerate(node) for k in nonfinite_keys(v, path + (i,))]
    return []


# --- pass 2: schema ------------------------------------------------------------------------

def _strict_validator(schema):
    """Draft 2020-12 validator whose "integer" excludes floats such as 300.0 (the spec admits
    them; numpy and dynesty do not)."""
    base = jsonschema.Draft202012Validator
    checker = base.TYPE_CHECKER.redefine(
        "integer", lambda _, x: isinstance(x, int) and not isinstance(x, bool))
    return jsonschema.validators.extend(base, type_checker=checker)(schema)


def _schema_message(err):
    key = _key(err.absolute_path)
    desc = err.schema.get("description", "") if isinstance(err.schema, dict) else ""
    if err.validator == "additionalProperties":
        extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        allowed = ", ".join(sorted(err.schema.get("properties", {}))) or "none"
        return f"config key {key}: unknown key(s) {extra}; allowed keys: {allowed}"
    if err.validator == "required":
        return f"config key {key}: {err.message}"
    rng = []
    for word, sym in (("minimum", ">="), ("exclusiveMinimum", ">"), ("maximum", "<="),
                      ("exclusiveMaximum", "<")):
        if word in err.schema:
            rng.append(f"{sym} {err.schema[word]}")
    allowed = f" (allowed: {' and '.join(rng)})" if rng else ""
    if "enum" in err.schema:
        allowed = f" (allowed: {', '.join(map(str, err.schema['enum']))})"
    return f"config key {key}: {err.message}{allowed}" + (f"; {desc}" if desc else "")


def _resolve(schema, node):
    """The schema node a local ``$ref`` ("#/$defs/name") points to, or ``node`` itself."""
    ref = node.get("$ref") if isinstance(node, dict) else None
    if ref:
        node = schema
        for part in ref.lstrip("#/").split("/"):
            node = node[part]
    return node


def with_defaults(config, schema):
    """A deep copy of ``config`` with the schema's defaults filled in (what Snakemake's
    ``validate`` does in place), so the cross-key checks see the values the rules will."""
    out = copy.deepcopy(config)

    def fill(node, sub):
        sub = _resolve(schema, sub)
        if not isinstance(node, dict) or not isinstance(sub, dict):
            return
        for name, prop in sub.get("properties", {}).items():
            prop = _resolve(schema, prop)
            if name not in node and isinstance(prop, dict) and "default" in prop:
                node[name] = copy.deepcopy(prop["default"])
            if name in node:
                fill(node[name], prop)
        extra = sub.get("additionalProperties")
        if isinstance(extra, dict):
            for name, value in node.items():
                if name not in sub.get("properties", {}):
                    fill(value, extra)

    fill(out, schema)
    return out


# --- pass 3: cross-key checks --------------------------------------------------------------

def flux_table_spin_range(path):
    """(a_min, a_max) covered by a Teukolsky flux table."""
    import xarray as xr

    with xr.open_dataset(path) as ds:
        return float(ds["a"].min()), float(ds["a"].max())


def f_gw_isco_hz(case, stop_offset):
    """The highest GW frequency [Hz] an inspiral of this case (or a template near it) reaches:
    twice the orbital frequency at the stopping radius r_isco(a) + stop_offset."""
    om = omega_phi(case["a"], r_isco(case["a"]) + stop_offset)
    return om / (math.pi * case["M1"] * MTSUN_SI)


def _injected_value(case, name):
    """The injected value of a parameter known from the config alone (D_L and a tabulated or
    `expected` A are results), else None."""
    tq = case["torque"]
    theta = case_parameters(case, 1.0)
    if name in ("D_L",):
        return None
    if name == "A":
        return tq["A"] if tq["source"] == "power_law" and tq["A"] != "expected" else None
    if name == "n":
        return tq["n"] if tq["source"] == "power_law" else 4.0 if tq["source"] == "table" else None
    return float(theta[PARAMETERS.index(name)])


def _prior_problems(priors, key, cases, spin_range, stop, reference):
    """Explicit prior bounds [lo, hi]: ordered, inside the template's domain (A and n: inside
    the reference prior) for every case that uses them, and containing the injected value."""
    problems = []
    limits = physical_limits(spin_range, reference)
    for name, spec in priors.items():
        if not isinstance(spec, list):
            continue
        k = f"config key {key}.{name}"
        lo, hi = spec
        if not lo < hi:
            problems.append(f"{k}: [{lo}, {hi}] is not an interval (allowed: lower < upper)")
            continue
        if name in PERIODIC:
            if hi - lo > TWO_PI * (1 + 1e-12):
                problems.append(f"{k}: [{lo}, {hi}] spans more than the full circle (allowed: "
                                f"upper - lower <= 2 pi = {TWO_PI:.6f})")
        elif name in ("A", "n"):
            p_lo, p_hi = limits[name]
            if lo < p_lo or hi > p_hi:
                problems.append(f"{k}: [{lo}, {hi}] reaches beyond sampler.reference_prior.{name} "
                                f"(allowed: {p_lo} <= {name} <= {p_hi})")
        elif name in limits:
            p_lo, p_hi = limits[name]
            if lo < p_lo or hi > p_hi:
                problems.append(f"{k}: [{lo}, {hi}] leaves the template's domain (allowed: "
                                f"{p_lo} <= {name} <= {p_hi}"
                                + (", the flux table's spins" if name == "a" else "") + ")")
        elif name == "lnM1":
            m_lo, m_hi = (math.log(m) for m in M1_RANGE_MSUN)
            if lo < m_lo or hi > m_hi:
                problems.append(f"{k}: [{lo}, {hi}] (allowed: ln M1 in [{m_lo:.4f}, {m_hi:.4f}],"
                                f" M1 in {list(M1_RANGE_MSUN)} Msun)")
        for cname, case in cases.items():
            if name == "lnM2":
                q_lo, q_hi = math.exp(lo) / case["M1"], math.exp(hi) / case["M1"]
                if q_lo < Q_RANGE[0] or q_hi > Q_RANGE[1]:
                    problems.append(f"{k}: [{lo}, {hi}] gives q in [{q_lo:.3g}, {q_hi:.3g}] for "
                                    f"{cname} (allowed: q in {list(Q_RANGE)})")
            if name == "r0" and lo <= r_isco(case["a"]) + stop:
                problems.append(f"{k}: lower bound {lo} is inside r_isco(a={case['a']}) + "
                                f"trajectory.stop_offset = {r_isco(case['a']) + stop:.6f} for "
                                f"{cname} (allowed: lower > that)")
            value = _injected_value(case, name)
            if value is not None and not lo <= value <= hi:
                problems.append(f"{k}: [{lo}, {hi}] excludes {cname}'s injected {name} = "
                                f"{value:.10g} (allowed: lower <= injection <= upper)")
    return problems


def _case_problems(config, spin_range):
    problems = []
    traj, wf = config["trajectory"], config["waveform"]
    stop = traj["stop_offset"]
    reference = config["sampler"]["reference_prior"]
    for name, case in config["cases"].items():
        key = f"config key cases.{name}"
        a = case["a"]
        if not spin_range[0] <= a <= spin_range[1]:
            problems.append(f"{key}.a: {a} is outside the flux table's coverage "
                            f"(allowed: {spin_range[0]} <= a <= {spin_range[1]})")
            continue
        r_min = r_isco(a) + stop
        if not case["r0"] > r_min:
            problems.append(f"{key}.r0: {case['r0']} must exceed "
                            f"r_isco(a={a}) + trajectory.stop_offset = {r_min:.6f} M1")
            continue
        t_obs = case["T_obs"] * YRSID_SI
        f_max = f_gw_isco_hz(case, stop)
        if not f_max < 0.5 / wf["dt_s"]:
            problems.append(f"config key waveform.dt_s: {wf['dt_s']} s puts the Nyquist "
                            f"frequency at {0.5e3 / wf['dt_s']:.4g} mHz, below {name}'s highest "
                            f"GW frequency {1e3 * f_max:.4g} mHz (at r_isco + stop_offset) "
                            f"(allowed: dt_s < {0.5 / f_max:.4g} s)")
        for sub, value in (("waveform.dt_s", wf["dt_s"]),
                           ("trajectory.output_dt_s", traj["output_dt_s"])):
            if not value < t_obs:
                problems.append(f"config key {sub}: {value} s is not shorter than {name}'s "
                                f"T_obs = {t_obs:.6g} s (allowed: < T_obs)")
        problems += _prior_problems(case.get("priors", {}), f"cases.{name}.priors",
                                    {name: case}, spin_range, stop, reference)
    problems += _prior_problems(config["sampler"].get("priors", {}), "sampler.priors",
                                config["cases"], spin_range, stop, reference)
    for name, (lo, hi) in reference.items():
        if not lo < hi:
            problems.append(f"config key sampler.reference_prior.{name}: [{lo}, {hi}] is not an "
                            "interval (allowed: lower < upper)")
        elif name == "A" and not lo < 0 < hi:
            problems.append(f"config key sampler.reference_prior.A: [{lo}, {hi}] must contain "
                            "A = 0, the vacuum model it is compared with (allowed: lower < 0 < upper)")
    return problems


def _grid_problems(config):
    problems = []
    for k in ("n_spin", "n_x"):
        v = config["flux"].get("grid", {}).get(k)
        if v is not None and v % 2 == 0:
            problems.append(f"config key flux.grid.{k}: {v} (allowed: an odd number, so that "
                            "the Chebyshev-Lobatto grid nests under refinement)")
    return problems


def _sampler_problems(config):
    edge = config["sampler"].get("edge", {})
    if edge.get("pilot_rescale") and not edge.get("pilot_nlive"):
        return ["config key sampler.edge.pilot_rescale: true rescales to the pilot's "
                "posterior, but sampler.edge.pilot_nlive is 0: no pilot runs (allowed: "
                "pilot_rescale true only with pilot_nlive >= 25)"]
    return []


def _disk_problems(config):
    disk = config.get("disk", {})
    problems = []
    for i, c in enumerate(disk.get("cases", [])):
        if c not in config["cases"]:
            problems.append(f"config key disk.cases.{i}: {c!r} is not a case (allowed: "
                            f"{', '.join(config['cases'])})")
    for k, upper in (("log10_alpha", 0.0), ("log10_f_Edd", None)):
        if k in disk:
            lo, hi = disk[k]
            if not lo < hi:
                problems.append(f"config key disk.{k}: [{lo}, {hi}] is not an interval "
                                "(allowed: lower < upper)")
            elif upper is not None and hi > upper:
                problems.append(f"config key disk.{k}: upper bound {hi} > {upper} "
                                "(alpha <= 1; allowed: upper <= 0)")
    return problems


def _noise_problems(config):
    """noise.study.cases and coverage.case name cases; the coverage case has a power-law
    torque (its injections are drawn from the template family they are analysed with)."""
    problems = []
    for i, c in enumerate(config.get("noise", {}).get("study", {}).get("cases", [])):
        if c not in config["cases"]:
            problems.append(f"config key noise.study.cases.{i}: {c!r} is not a case (allowed: "
                            f"{', '.join(config['cases'])})")
    cov = config.get("coverage")
    if cov is not None:
        c = cov.get("case")
        if c not in config["cases"]:
            problems.append(f"config key coverage.case: {c!r} is not a case (allowed: "
                            f"{', '.join(config['cases'])})")
        else:
            source = config["cases"][c]["torque"]["source"]
            if source != "power_law":
                problems.append(f"config key coverage.case: {c!r} has torque source "
                                f"{source!r} (allowed: power_law, the family the injections "
                                "are analysed with)")
        lo, hi = cov["n_range"]
        ref_lo, ref_hi = config["sampler"]["reference_prior"]["n"]
        if not ref_lo <= lo < hi <= ref_hi:
            problems.append(f"config key coverage.n_range: [{lo}, {hi}] (allowed: increasing, "
                            f"inside sampler.reference_prior.n = [{ref_lo}, {ref_hi}])")
        elif cov["n_step"] > hi - lo:
            problems.append(f"config key coverage.n_step: {cov['n_step']} leaves fewer than 2 "
                            f"nodes in coverage.n_range = [{lo}, {hi}] (allowed: <= {hi - lo:g})")
    return problems


def _window_problems(wf, min_samples=5):
    """The plunge window's ramps span several samples: a ramp shorter than the cadence would
    cut the envelope integral abruptly, the very thing the window is there to avoid."""
    if wf["plunge_ramp_s"] < min_samples * wf["dt_s"]:
        return [f"config key waveform.plunge_ramp_s: {wf['plunge_ramp_s']} s is shorter than "
                f"{min_samples} samples of waveform.dt_s = {wf['dt_s']} s (allowed: >= "
                f"{min_samples * wf['dt_s']:g} s)"]
    return []


def _torque_table_problems(config, root, spin_range):
    """Cross-references of torque tables and cases, and the format and coverage of real tables."""
    from .torque_tables import TorqueTableError, mapped_radius, read_table

    problems = []
    tables = config.get("torque_tables", {})
    margin = config["trajectory"]["torque_margin"]
    loaded = {}
    for name, tab in tables.items():
        if "file" in tab:
            path = Path(root) / tab["file"]
            key = f"config key torque_tables.{name}.file"
            try:
                loaded[name] = read_table(path)
            except FileNotFoundError:
                problems.append(f"{key}: file {path} does not exist")
                continue
            except TorqueTableError as err:
                problems.append(f"{key}: {err}")
                continue
            for attr, value in tab["simulation"].items():
                got = float(loaded[name].attrs[attr])
                if not math.isclose(got, value, rel_tol=1e-9, abs_tol=1e-12):
                    problems.append(f"{key}: {path} has {attr} = {got:g} but "
                                    f"torque_tables.{name}.simulation.{attr} = {value:g} "
                                    "(allowed: the same simulation)")
    for name, tab in tables.items():
        sur = tab.get("surrogate")
        if sur:
            nyquist = 0.5 * (sur["n_samples"] - 1) / (sur["rho_max"] - 1.0)
            for k in ("k_peak", "k_max"):
                if not sur[k] < nyquist:
                    problems.append(f"config key torque_tables.{name}.surrogate.{k}: {sur[k]} is "
                                    f"not below the series' Nyquist wavenumber {nyquist:.6g} "
                                    "(n_samples - 1) / (2 (rho_max - 1)) (allowed: < that)")
    cases = config["cases"]
    for cname, case in cases.items():
        tq = case["torque"]
        key = f"config key cases.{cname}.torque"
        if tq["source"] == "table":
            name = tq["table"]
            if name not in tables:
                problems.append(f"{key}.table: {name!r} is not a torque_tables entry "
                                f"(allowed: {', '.join(tables) or 'none defined'})")
                continue
            if not spin_range[0] <= case["a"] <= spin_range[1]:
                continue
            need = case["r0"] + margin
            if name in loaded:
                mapped = mapped_radius(loaded[name], case["a"])
                reach = mapped[-1]
                if mapped[0] > r_isco(case["a"]) * (1 + 1e-12):
                    problems.append(f"{key}.table: table {name!r} starts at r = {mapped[0]:.4f} M1 "
                                    f"once mapped to a = {case['a']}, outside r_isco = "
                                    f"{r_isco(case['a']):.4f} (allowed: it covers the ISCO)")
            elif "surrogate" in tables[name]:
                reach = tables[name]["surrogate"]["rho_max"] * r_isco(case["a"])
            else:  # a file that could not be read: reported above
                continue
            if reach < need:
                problems.append(f"{key}.table: table {name!r} reaches r = {reach:.4f} M1 once mapped "
                                f"to a = {case['a']}, short of r0 + trajectory.torque_margin = {need:.4f}")
        elif "table" in tq:
            problems.append(f"{key}.table: given, but source is {tq['source']!r} "
                            "(allowed: only with source: table)")
        if tq.get("A") == "expected":
            other = tq["matched_to"]
            allowed = [c for c in cases if cases[c]["torque"]["source"] == "table"]
            if other not in allowed:
                problems.append(f"{key}.matched_to: {other!r} must name a case whose torque "
                                f"source is table (allowed: {', '.join(allowed) or 'none'})")
        elif "matched_to" in tq:
            problems.append(f"{key}.matched_to: given, but A is not 'expected' "
                            "(allowed: only with A: expected)")
    return problems


def validate_config(config, schema_path, root="."):
    """Raise ConfigError listing every invalid key of ``config``; return None when valid."""
    bad = nonfinite_keys(config)
    if bad:
        _fail([f"config key {k}: {v} is not a finite number (allowed: finite values)"
               for k, v in bad])
    schema = load_schema(schema_path)
    errors = sorted(_strict_validator(schema).iter_errors(config),
                    key=lambda e: list(map(str, e.absolute_path)))
    if errors:
        _fail([_schema_message(e) for e in errors])
    cfg = with_defaults(config, schema)
    problems = []
    spin_range = (0.0, 1.0)
    if cfg["flux"]["model"] == "teukolsky":
        table = Path(root) / cfg["flux"]["table"]
        try:
            spin_range = flux_table_spin_range(table)
        except FileNotFoundError:
            problems.append(f"config key flux.table: file {table} does not exist")
        except (OSError, ValueError, KeyError) as err:
            problems.append(f"config key flux.table: {table} cannot be read as a flux table "
                            f"({type(err).__name__}: {str(err).splitlines()[0][:200]})")
    problems += _grid_problems(cfg)
    problems += _case_problems(cfg, spin_range)
    problems += _disk_problems(cfg)
    problems += _sampler_problems(cfg)
    problems += _noise_problems(cfg)
    problems += _window_problems(cfg["waveform"])
    problems += _torque_table_problems(cfg, root, spin_range)
    if problems:
        _fail(problems)
