# Config validation (before any job), wildcard constraints, input functions and targets.
import os
import re

from snakemake.utils import validate

from emrigas.config import validate_config

# Our validator first: its messages name the key and the allowed range; snakemake's then fills
# the schema defaults into `config`.
validate_config(config, "config/schemas/config.schema.yaml")
validate(config, "../../config/schemas/config.schema.yaml")

CASES = list(config["cases"])
TABLES = list(config.get("torque_tables", {}))
# cases injected with a tabulated torque (simulation or surrogate)
TABLE_CASES = [c for c in CASES if config["cases"][c]["torque"]["source"] == "table"]
SURROGATE_CASES = [
    c
    for c in TABLE_CASES
    if "surrogate" in config["torque_tables"][config["cases"][c]["torque"]["table"]]
]
# paper Fig. 5: a table case and the power law matched to its A_expected, overlaid
OVERLAY = next(
    (
        [config["cases"][c]["torque"]["matched_to"], c]
        for c in CASES
        if config["cases"][c]["torque"].get("A") == "expected"
    ),
    [],
)


wildcard_constraints:
    case="|".join(map(re.escape, CASES)),
    table="|".join(map(re.escape, TABLES)) or "NO_TABLES",


def flux_table_input(wildcards=None):
    """The committed Teukolsky table when the flux model needs it (no rule makes it)."""
    return [config["flux"]["table"]] if config["flux"]["model"] == "teukolsky" else []


def torque_table_input(wildcards):
    """A case's torque table: the real file if configured, else its surrogate."""
    name = config["cases"][wildcards.case]["torque"]["table"]
    entry = config["torque_tables"][name]
    return entry["file"] if "file" in entry else f"results/torques/tables/{name}.nc"


def torque_input(wildcards):
    """Preprocessed torques an injection needs: its own table, or the case whose A_expected
    a power law with `A: expected` takes."""
    tq = config["cases"][wildcards.case]["torque"]
    if tq["source"] == "table":
        return [f"results/torques/{wildcards.case}.nc"]
    if tq.get("A") == "expected":
        return [f"results/torques/{tq['matched_to']}.nc"]
    return []


def paper_figures():
    """Every figure of the paper bundle (PDF; each has a PNG beside it)."""
    figs = ["results/paper/figures/torques.pdf"] if TABLE_CASES else []
    figs.append("results/paper/figures/residuals.pdf")
    figs += expand(
        "results/paper/figures/corner_{kind}_{case}.pdf",
        kind=["intrinsic", "full"],
        case=CASES,
    )
    if OVERLAY:
        figs.append("results/paper/figures/corner_overlay.pdf")
    figs += [
        f"results/paper/figures/disk_{c}.pdf"
        for c in config.get("disk", {}).get("cases", [])
        if c in CASES
    ]
    return figs


def final_targets():
    targets = expand("results/{case}/injection/trajectory.nc", case=CASES)
    targets += ["results/checks/vacuum_plunge.csv", "results/checks/distances.csv"]
    targets += expand("results/{case}/fisher.nc", case=CASES)
    targets.append("results/checks/likelihood_accuracy.csv")
    targets.append("results/checks/inference.csv")
    targets.append("results/paper/figures/residuals.pdf")
    targets.append("results/paper/claims.md")
    targets += paper_figures()
    targets.append("results/paper/index.md")
    if TABLE_CASES:
        targets.append("results/paper/figures/torques.pdf")
    return targets
