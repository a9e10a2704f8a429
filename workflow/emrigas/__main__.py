"""Command line for audits and ad-hoc use: ``python -m emrigas <command> --help``.

Every command reads a config (default ``config/config.yaml``), applies ``--set`` overrides,
validates it exactly as the workflow does, and computes the case's injection in memory the
way the rules do (``injection.injection_from_config``), so no results/ are needed.
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml

EXAMPLES = {
    "snr": ("distance that gives the case its target SNR, the SNRs there and the distance "
            "for each noise option (JSON)",
            ["python -m emrigas snr --case case1",
             "python -m emrigas snr --case case2 --set q=2e-3 --set waveform.noise_curve=scird_reddened"]),
    "waveform": ("write the injection's LISA channels as netCDF (as the injection_waveform rule)",
                 ["python -m emrigas waveform --case case2 --out /tmp/case2.nc"]),
    "loglike": ("fast (and with --exact the FFT) ln L of the case's injection at template "
                "parameters (JSON)",
                ["python -m emrigas loglike --case case2_analytic --param n=4.1 --exact"]),
    "residual": ("full-rate residual of each model's best fit from a finished run's "
                 "results/{case}/fit_*.nc, as netCDF",
                 ["python -m emrigas residual --case case1 --out /tmp/case1_residual.nc"]),
}


def parse_value(text):
    """A --set value: int, float (``2e-3`` included, which YAML reads as a string), bool or
    null as YAML reads them, else the string."""
    for kind in (int, float):
        try:
            return kind(text)
        except ValueError:
            pass
    return yaml.safe_load(text)


def apply_overrides(cfg, case_name, items):
    """``key=value`` sets a case key; ``a.b=value`` a dotted global key."""
    for item in items:
        key, sep, value = item.partition("=")
        if not sep:
            raise SystemExit(f"--set {item!r}: expected KEY=VALUE")
        node = cfg if "." in key else cfg["cases"][case_name]
        *head, last = key.split(".")
        for k in head:
            node = node.setdefault(k, {})
        node[last] = parse_value(value)
    return cfg


def _parser():
    parser = argparse.ArgumentParser(prog="python -m emrigas", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    for name, (text, examples) in EXAMPLES.items():
        p = sub.add_parser(name, help=text, description=text,
                           epilog="examples:\n  " + "\n  ".join(examples),
                           formatter_class=argparse.RawDescriptionHelpFormatter)
        p.add_argument("--config", default="config/config.yaml", help="workflow config file")
        p.add_argument("--case", required=True, help="a key of cases: in the config")
        p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                       help="override a case key (q=2e-3) or a dotted global key "
                            "(waveform.dt_s=5); repeatable")
        if name in ("waveform", "residual"):
            p.add_argument("--out", required=True, help="netCDF file to write")
        if name == "residual":
            p.add_argument("--results", default="results", help="a finished run's results/")
        if name == "loglike":
            p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                           help="template parameter (lnM1 ... n); the others stay at the "
                                "injection with the expected A and n")
            p.add_argument("--exact", action="store_true", help="also the FFT ln L")
    return parser


def main(argv=None):
    parser = _parser()
    args = parser.parse_args(argv)
    from .config import ConfigError, load_schema, validate_config, with_defaults
    from .parameters import PARAMETERS

    root = Path(args.config).resolve().parent.parent
    cfg = yaml.safe_load(Path(args.config).read_text())
    if args.case not in cfg["cases"]:
        parser.error(f"--case {args.case!r}: allowed {', '.join(cfg['cases'])}")
    cfg = apply_overrides(cfg, args.case, args.set)
    schema = root / "config/schemas/config.schema.yaml"
    try:
        validate_config(cfg, schema, root=root)
    except ConfigError as err:
        parser.exit(2, f"{err}\n")
    cfg = with_defaults(cfg, load_schema(schema))  # what Snakemake's validation fills in
    params = {}
    for item in getattr(args, "param", []):
        name, _, value = item.partition("=")
        if name not in PARAMETERS:
            parser.error(f"--param {name!r}: allowed {', '.join(PARAMETERS)}")
        params[name] = float(value)

    from .injection import injection_from_config
    from .likelihood import case_likelihood
    from .torques import expected_power_law

    inj = injection_from_config(cfg, args.case, root)
    case, dist = inj["case"], inj["distance"]
    out = {"case": args.case, "D_L_Gpc": dist["D_L_Gpc"], "snr_exact": dist["snr_exact"],
           "snr_envelope": dist["snr_envelope"], "noise_curve": inj["noise"].label,
           "torque_model": inj["torque"].label}
    if args.command == "snr":
        out["D_L_Gpc_by_noise"] = dist["D_L_by_noise"]
    elif args.command in ("loglike", "residual"):
        like = case_likelihood(case, inj["inspiral"], dist["D_L_Gpc"], inj["flux"],
                               cfg["trajectory"], cfg["waveform"],
                               expected_power_law(case, inj["table"]))
        if args.command == "loglike":
            theta = like.theta_injection.copy()
            for name, value in params.items():
                theta[PARAMETERS.index(name)] = value
            out["theta"] = dict(zip(PARAMETERS, map(float, theta)))
            out["lnL_fast"] = float(like.fast(theta))
            if args.exact:
                out["lnL_exact"] = float(like.exact(theta))
        else:
            _write_residual(like, args, cfg, out)
    if args.command == "waveform":
        _write_waveform(case, inj, cfg, args.out, out)
    json.dump(out, sys.stdout, indent=2)
    print()


def _write_waveform(case, inj, cfg, path, summary):
    import xarray as xr

    from .injection import channels
    from .io import write_netcdf

    t, h1, h2 = channels(case, inj["inspiral"], inj["distance"]["D_L_Gpc"], cfg["waveform"]["dt_s"])
    ds = xr.Dataset({"h_I": ("t", h1.astype(np.float32), {"units": "1"}),
                     "h_II": ("t", h2.astype(np.float32), {"units": "1"})},
                    coords={"t": ("t", t, {"units": "s"})},
                    attrs={k: v for k, v in summary.items() if k != "case"})
    write_netcdf(ds, path, encoding={"t": {"zlib": True, "shuffle": True}},
                 config={"case": case, "waveform": cfg["waveform"]})
    summary["out"] = str(path)


def _write_residual(like, args, cfg, summary):
    import xarray as xr

    from .io import write_netcdf

    exact, variables = like.exact, {}
    for model in ("torque", "vacuum"):
        with xr.open_dataset(Path(args.results) / args.case / f"fit_{model}.nc") as fit:
            theta = fit["theta_best"].values
        res = exact.data - exact.template(theta)
        for k, ch in enumerate(("I", "II")):
            variables[f"residual_{ch}_{model}"] = ("t", res[k], {"units": "1", "channel": ch})
    ds = xr.Dataset(variables, coords={"t": ("t", exact.grid, {"units": "s"})})
    write_netcdf(ds, args.out, encoding={"t": {"zlib": True, "shuffle": True}},
                 config={"case": like.case, "waveform": cfg["waveform"]},
                 inputs={"results": args.results})
    summary["out"] = str(args.out)


if __name__ == "__main__":
    main()
