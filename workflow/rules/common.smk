# Config validation (before any job), wildcard constraints and target lists.
from snakemake.utils import validate

from emrigas.config import validate_config

# Our validator first: its messages name the key and the allowed range; snakemake's then fills
# the schema defaults into `config`.
validate_config(config, "config/schemas/config.schema.yaml")
validate(config, "../../config/schemas/config.schema.yaml")

CASES = list(config["cases"])


wildcard_constraints:
    case="|".join(CASES),


def flux_table_input(wildcards=None):
    """The committed Teukolsky table when the flux model needs it (no rule makes it)."""
    return [config["flux"]["table"]] if config["flux"]["model"] == "teukolsky" else []


def final_targets():
    return expand("results/{case}/injection/trajectory.nc", case=CASES) + [
        "results/checks/vacuum_plunge.csv"
    ]
