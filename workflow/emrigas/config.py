"""Validation of the workflow configuration, before any job runs.

``validate_config`` checks the JSON schema (``config/schemas/config.schema.yaml``) and then
the physics a schema cannot express; every error names the offending key and the allowed
range. The Snakefile calls it when the DAG is built, so a bad config stops the workflow before
any job starts and writes nothing.
"""

from pathlib import Path

import jsonschema
import yaml

from .orbits import r_isco


class ConfigError(ValueError):
    """A configuration value outside its allowed range; the message names the key."""


def _key(path):
    return ".".join(str(p) for p in path) or "<top level>"


def _schema_message(err):
    key = _key(err.absolute_path)
    desc = err.schema.get("description", "") if isinstance(err.schema, dict) else ""
    if err.validator == "additionalProperties":
        extra = sorted(set(err.instance) - set(err.schema.get("properties", {})))
        allowed = ", ".join(sorted(err.schema.get("properties", {})))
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


def load_schema(path):
    with open(path) as fh:
        return yaml.safe_load(fh)


def flux_table_spin_range(path):
    """(a_min, a_max) covered by a Teukolsky flux table."""
    import xarray as xr

    with xr.open_dataset(path) as ds:
        return float(ds["a"].min()), float(ds["a"].max())


def validate_config(config, schema_path, root="."):
    """Raise ConfigError listing every invalid key of ``config``; return None when valid."""
    schema = load_schema(schema_path)
    validator = jsonschema.Draft202012Validator(schema)
    errors = sorted(validator.iter_errors(config), key=lambda e: list(e.absolute_path))
    if errors:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(_schema_message(e) for e in errors))

    problems = []
    flux = config["flux"]
    a_range = (0.0, 1.0)
    if flux["model"] == "teukolsky":
        table = Path(root) / flux["table"]
        if not table.exists():
            problems.append(f"config key flux.table: file {table} does not exist")
        else:
            a_range = flux_table_spin_range(table)
    problems += _torque_table_problems(config, root)
    stop = config.get("trajectory", {}).get("stop_offset", 1e-3)
    for name, case in config["cases"].items():
        a = case["a"]
        if not a_range[0] <= a <= a_range[1]:
            problems.append(f"config key cases.{name}.a: {a} is outside the flux table's coverage "
                            f"(allowed: {a_range[0]} <= a <= {a_range[1]})")
            continue
        r_min = r_isco(a) + stop
        if not case["r0"] > r_min:
            problems.append(f"config key cases.{name}.r0: {case['r0']} must exceed "
                            f"r_isco(a={a}) + trajectory.stop_offset = {r_min:.6f} M1")
    if problems:
        raise ConfigError("invalid configuration:\n  " + "\n  ".join(problems))


def _torque_table_problems(config, root):
    """Cross-references of torque tables and cases, and the format and coverage of real tables."""
    from .torque_tables import TorqueTableError, mapped_radius, read_table

    problems = []
    tables = config.get("torque_tables", {})
    margin = config.get("trajectory", {}).get("torque_margin", 1.0)
    loaded = {}
    for name, tab in tables.items():
        if "file" in tab:
            path = Path(root) / tab["file"]
            try:
                loaded[name] = read_table(path)
            except FileNotFoundError:
                problems.append(f"config key torque_tables.{name}.file: file {path} does not exist")
            except TorqueTableError as err:
                problems.append(f"config key torque_tables.{name}.file: {err}")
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
            if not 0.0 <= case["a"] < 1.0:
                continue
            need = case["r0"] + margin
            if name in loaded:
                r_tab = mapped_radius(loaded[name], case["a"])
                reach = r_tab[-1]
            elif "surrogate" in tables[name]:
                reach = tables[name]["surrogate"]["rho_max"] * r_isco(case["a"])
            else:
                continue
            if reach < need:
                problems.append(f"{key}.table: table {name!r} reaches r = {reach:.4f} M1 once mapped "
                                f"to a = {case['a']}, short of r0 + trajectory.torque_margin = {need:.4f}")
        if tq.get("A") == "expected":
            other = tq["matched_to"]
            if other not in cases or cases[other]["torque"]["source"] != "table":
                problems.append(f"{key}.matched_to: {other!r} must name a case whose torque "
                                f"source is table (allowed: "
                                f"{', '.join(c for c in cases if cases[c]['torque']['source'] == 'table')})")
    return problems
