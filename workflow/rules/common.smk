# Config validation (before any job), wildcard constraints, what each rule reads of the config
# (emrigas.dag), input functions and targets.
import os
import re

from snakemake.utils import validate

from emrigas.config import validate_config
from emrigas.dag import DISK_KEYS, INSPIRAL_KEYS, SKY_KEYS, case_keys, package_code, select
from emrigas.fisher import MODELS
from emrigas.torques import torque_table_case

# Our validator first: its messages name the key and the allowed range, and it checks what a
# schema cannot (NaN, cross-key limits, torque tables); snakemake's then fills the defaults.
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
# paper Fig. 4: a table case and the power law matched to its A_expected, overlaid
OVERLAY = next(
    (
        [config["cases"][c]["torque"]["matched_to"], c]
        for c in CASES
        if config["cases"][c]["torque"].get("A") == "expected"
    ),
    [],
)
DISK_CASES = config.get("disk", {}).get("cases", [])
DISK_MODELS = ["constant_mach", "constant_opacity", "constant_opacity_printed"]


wildcard_constraints:
    case="|".join(map(re.escape, CASES)),
    seed=r"\d+",
    table="|".join(map(re.escape, TABLES)) or "NO_TABLES",
    model="|".join(MODELS),


# --- what each rule reads of the config --------------------------------------------------
FLUX = select(config["flux"], ["model", "table"])
TOLERANCES = select(config["trajectory"], ["rtol", "atol_r", "atol_phi", "stop_offset"])
TRAJECTORY = select(config["trajectory"], ["rtol", "atol_r", "atol_phi", "stop_offset", "output_dt_s"])
NOISE = select(config["waveform"], ["noise_curve", "confusion", "taper", "dt_s"])
# what a likelihood reads: the inner product's, plus the fast ln L's plunge window
LIKELIHOOD = select(config["waveform"], ["noise_curve", "confusion", "taper", "dt_s",
                                         "plunge_window_s", "plunge_ramp_s"])
SAMPLER = select(config["sampler"], ["nlive", "bound", "sample", "dlogz", "seed", "walks", "maxcall"])
EDGE = config["sampler"]["edge"]
HETERODYNE = select(config["noise"], ["n_bins", "refine_to_s", "order", "direct_s", "templates",
                                      "template_scale", "target_sd", "max_points"])
# the coverage injections keep their starting bins (coverage.n_bins): no refinement keys
COVERAGE_HETERODYNE = select(config["noise"], ["refine_to_s", "order", "direct_s"])
NOISY_CHECK = {"check_points": config["noise"]["check_points"],
               "check_radius": config["likelihood"]["check_radius"],
               "seed": config["likelihood"]["seed"]}
NOISE_MODELS = config["noise"]["models"]
COVERAGE = config.get("coverage", {})
# noisy analyses (case, seed): each case's own noise_seeds (default target) and noise.study
CASE_RUNS = [(c, s) for c in CASES for s in config["cases"][c].get("noise_seeds", [])]
STUDY_RUNS = [(c, s) for c in config["noise"]["study"]["cases"]
              for s in config["noise"]["study"]["seeds"]]


def noisy_products(kind, runs):
    """results/{case}/noise{seed}/{kind}_{model}.nc of each run and noisy model."""
    return [f"results/{c}/noise{s}/{kind}_{m}.nc" for c, s in runs for m in NOISE_MODELS]


def case_params(*groups):
    """params function: the case's values for the given key groups (emrigas.dag)."""
    return lambda wc: case_keys(config["cases"][wc.case], *groups)


def merged_priors(case):
    """The case's prior spec: sampler.priors overridden by cases.<case>.priors."""
    spec = dict(config["sampler"].get("priors", {}))
    spec.update(config["cases"][case].get("priors", {}))
    return dict(sorted(spec.items()))


def explicit_priors(case):
    """Parameters with explicit [lower, upper] bounds (left out of the fit and Fisher)."""
    return sorted(k for k, v in merged_priors(case).items() if isinstance(v, list))


def code(script):
    """The emrigas modules a script runs, as inputs (editing one reruns what uses it)."""
    return package_code(f"workflow/scripts/{script}")


def flux_table_input(wildcards=None):
    """The committed Teukolsky table when the flux model needs it (no rule makes it)."""
    return [config["flux"]["table"]] if config["flux"]["model"] == "teukolsky" else []


def torque_table_input(wildcards):
    """A case's torque table: the real file if configured, else its surrogate."""
    name = config["cases"][wildcards.case]["torque"]["table"]
    entry = config["torque_tables"][name]
    return entry["file"] if "file" in entry else f"results/torques/tables/{name}.nc"


def torque_input(wildcards):
    """The preprocessed torque an injection needs (emrigas.torques.torque_table_case)."""
    other = torque_table_case(config["cases"], wildcards.case)
    return [f"results/torques/{other}.nc"] if other else []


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
    figs += [f"results/paper/figures/disk_{c}.pdf" for c in DISK_CASES]
    return figs


CHECKS = [
    "results/checks/vacuum_plunge.csv",
    "results/checks/distances.csv",
    "results/checks/likelihood_accuracy.csv",
    "results/checks/inference.csv",
    "results/checks/n_profile.csv",
    "results/checks/n_profile.png",
]


def final_targets():
    targets = expand("results/{case}/injection/waveform.nc", case=CASES)
    targets += CHECKS
    targets += paper_figures()
    targets += ["results/paper/claims.md", "results/paper/table1.tex", "results/paper/index.md"]
    targets += noisy_products("posterior", CASE_RUNS)
    targets += noisy_products("likelihood_check", CASE_RUNS)
    return targets
