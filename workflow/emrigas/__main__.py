"""Command line for audits and ad-hoc use: ``python -m emrigas {snr,waveform,loglike} ...``.

    python -m emrigas snr --case case1
    python -m emrigas snr --case case2 --set q=2e-3 --set waveform.noise_curve=scird_reddened
    python -m emrigas waveform --case case2 --out /tmp/case2.nc
    python -m emrigas loglike --case case2_analytic --param n=4.1 --param r0=15.4871 --exact

``--set key=value`` overrides a case key (``q=...``) or a dotted global key
(``waveform.dt_s=5``); values are parsed as YAML. The config is validated as in the workflow.
``snr`` prints JSON; ``waveform`` writes the same netCDF as the injection_waveform rule;
``loglike`` prints the fast (and with ``--exact`` the FFT) ln L of the case's injection at the
template parameters ``--param name=value`` (names of ``likelihood.PARAMETERS``; the others
stay at the injection with the expected A and n).
"""

import argparse
import json
import sys
from pathlib import Path

import numpy as np
import yaml


def _apply_overrides(cfg, case_name, items):
    for item in items:
        key, _, value = item.partition("=")
        value = yaml.safe_load(value)
        node = cfg if "." in key else cfg["cases"][case_name]
        *head, last = key.split(".")
        for k in head:
            node = node.setdefault(k, {})
        node[last] = value
    return cfg


def _injection(cfg, case_name, root):
    from .constants import YRSID_SI
    from .fluxes import flux_from_config
    from .likelihood import calibrated_injection
    from .noise import noise_from_config
    from .torque_tables import preprocess, read_table, surrogate_dataset
    from .torques import torque_from_case
    from .trajectory import case_inspiral

    case = cfg["cases"][case_name]
    flux = flux_from_config(cfg["flux"], root)
    tq = case["torque"]
    table_case = case_name if tq["source"] == "table" else tq.get("matched_to")
    table = None
    if table_case is not None and (tq["source"] == "table" or tq.get("A") == "expected"):
        other = cfg["cases"][table_case]
        entry = cfg["torque_tables"][other["torque"]["table"]]
        raw = (read_table(Path(root) / entry["file"]) if "file" in entry else
               surrogate_dataset(other["torque"]["table"], entry["surrogate"], entry["simulation"]))
        table = preprocess(raw, entry.get("file", "surrogate"), other, flux,
                           margin=cfg["trajectory"].get("torque_margin", 1.0))
    torque = torque_from_case(case, table)
    inspiral = case_inspiral(case, flux, torque, cfg["trajectory"])
    wf = cfg["waveform"]
    noise = noise_from_config(wf, case["T_obs"] * YRSID_SI)
    return calibrated_injection(case, inspiral, wf["dt_s"], noise, wf["taper"]), torque, table, flux


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m emrigas", description=__doc__.split("\n")[0])
    parser.add_argument("command", choices=["snr", "waveform", "loglike"])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--case", required=True)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", help="netCDF path (waveform)")
    parser.add_argument("--param", action="append", default=[], metavar="NAME=VALUE",
                        help="template parameter (loglike)")
    parser.add_argument("--exact", action="store_true", help="also the FFT ln L (loglike)")
    args = parser.parse_args(argv)

    from .config import ConfigError, validate_config

    root = Path(args.config).resolve().parent.parent
    cfg = yaml.safe_load(Path(args.config).read_text())
    if args.case not in cfg["cases"]:
        parser.error(f"--case {args.case!r}: allowed {', '.join(cfg['cases'])}")
    cfg = _apply_overrides(cfg, args.case, args.set)
    try:
        validate_config(cfg, root / "config/schemas/config.schema.yaml", root=root)
    except ConfigError as err:
        parser.exit(2, f"{err}\n")
    from .likelihood import PARAMETERS

    params = {}
    for item in args.param:
        name, _, value = item.partition("=")
        if name not in PARAMETERS:
            parser.error(f"--param {name!r}: allowed {', '.join(PARAMETERS)}")
        params[name] = float(value)
    inj, torque, table, flux = _injection(cfg, args.case, root)
    summary = {"case": args.case, "D_L_Gpc": inj["D_L_Gpc"], "snr_exact": inj["snr_exact"],
               "snr_envelope": inj["snr"], "noise_curve": cfg["waveform"]["noise_curve"],
               "torque_model": torque.label}
    if args.command == "loglike":
        from .likelihood import CaseLikelihood
        from .torques import expected_power_law

        case = cfg["cases"][args.case]
        like = CaseLikelihood(case, flux, torque, expected_power_law(case, table),
                              cfg["trajectory"], cfg["waveform"], inj["D_L_Gpc"])
        theta = like.theta_expected.copy()
        for name, value in params.items():
            theta[PARAMETERS.index(name)] = value
        summary["theta"] = dict(zip(PARAMETERS, map(float, theta)))
        summary["lnL_fast"] = float(like.fast(theta))
        if args.exact:
            summary["lnL_exact"] = float(like.exact(theta))
    if args.command == "waveform":
        if not args.out:
            parser.error("waveform needs --out")
        import xarray as xr

        from .io import write_netcdf

        ds = xr.Dataset({"h_I": ("t", inj["h_I"].astype(np.float32), {"units": "1"}),
                         "h_II": ("t", inj["h_II"].astype(np.float32), {"units": "1"})},
                        coords={"t": ("t", inj["t_s"], {"units": "s"})},
                        attrs={k: v for k, v in summary.items() if k != "case"})
        write_netcdf(ds, args.out, encoding={"t": {"zlib": True, "shuffle": True}},
                     config={"case": cfg["cases"][args.case], "waveform": cfg["waveform"]})
        summary["out"] = args.out
    json.dump(summary, sys.stdout, indent=2)
    print()


if __name__ == "__main__":
    main()
