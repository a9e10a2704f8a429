"""Command line for audits and ad-hoc use: ``python -m emrigas {snr,waveform} ...``.

    python -m emrigas snr --case case1
    python -m emrigas snr --case case2 --set q=2e-3 --set waveform.noise_curve=scird_reddened
    python -m emrigas waveform --case case2 --out /tmp/case2.nc

``--set key=value`` overrides a case key (``q=...``) or a dotted global key
(``waveform.dt_s=5``); values are parsed as YAML. The config is validated as in the workflow.
``snr`` prints JSON; ``waveform`` writes the same netCDF as the injection_waveform rule.
(``loglike`` arrives with the fast likelihood.)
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
    from .fluxes import flux_from_config
    from .likelihood import calibrated_injection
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
    return calibrated_injection(case, inspiral, wf["dt_s"], wf["noise_curve"], wf["taper"]), torque


def main(argv=None):
    parser = argparse.ArgumentParser(prog="python -m emrigas", description=__doc__.split("\n")[0])
    parser.add_argument("command", choices=["snr", "waveform"])
    parser.add_argument("--config", default="config/config.yaml")
    parser.add_argument("--case", required=True)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--out", help="netCDF path (waveform)")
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
    inj, torque = _injection(cfg, args.case, root)
    summary = {"case": args.case, "D_L_Gpc": inj["D_L_Gpc"], "snr_exact": inj["snr_exact"],
               "snr_envelope": inj["snr"], "noise_curve": cfg["waveform"]["noise_curve"],
               "torque_model": torque.label}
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
