"""What each rule of the workflow depends on: the config values it reads and the package code
it runs (used by ``workflow/rules/*.smk``).

Snakemake reruns a job when its params or its input files change (default rerun triggers).
So that a result is never stale and never recomputed for nothing:

* ``case_keys`` / ``select`` give each rule exactly the config values its script reads; the
  script gets nothing else, so a value it does not read cannot rerun it, and a value it needs
  but was not given fails with a KeyError instead of being read around the DAG;
* ``package_code`` lists the modules of ``emrigas`` a rule script imports, directly or through
  other modules (any import statement, including those inside functions), as input files: an
  edit to one of them reruns the rules that run it (and what follows), an edit elsewhere does
  not.

Values that change how a job runs but not what it computes (``sampler.checkpoint_every``,
``flux.grid.workers``) are read by the rule script from the config or become threads, never
params.
"""

import ast
from functools import lru_cache
from pathlib import Path

# case keys by what a stage computes (the torque specification travels whole)
INSPIRAL_KEYS = ("M1", "q", "a", "r0", "Phi0", "T_obs", "torque")
SKY_KEYS = ("theta_S", "phi_S", "theta_K", "phi_K")
DISK_KEYS = ("Sigma0", "Mach", "alpha", "sigma_slope")
# keys that only the analytic Type I / II torques read
_TORQUE_EXTRA = {"type_I": ("Sigma0", "Mach", "sigma_slope"),
                 "type_II": ("Sigma0", "Mach", "alpha", "sigma_slope")}


def select(mapping, keys):
    """The entries of ``mapping`` named in ``keys`` (those present), in sorted key order so
    that the params Snakemake compares do not depend on the config's key order."""
    return {k: mapping[k] for k in sorted(keys) if k in mapping}


def case_keys(case, *groups):
    """A case's values for the given key groups, plus what its torque source needs."""
    keys = set().union(*groups)
    if "torque" in keys:
        keys |= set(_TORQUE_EXTRA.get(case["torque"]["source"], ()))
    return select(case, keys)


def _imports(path, package_dir):
    """emrigas modules named by the import statements of a file (anywhere in it)."""
    tree = ast.parse(Path(path).read_text(), filename=str(path))
    inside = Path(path).resolve().parent == package_dir
    found = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == "emrigas":
                    found.add(parts[1] if len(parts) > 1 else "__init__")
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0 and node.module and node.module.split(".")[0] == "emrigas":
                parts = node.module.split(".")
                base = parts[1] if len(parts) > 1 else None
            elif node.level == 1 and inside:
                base = node.module.split(".")[0] if node.module else None
            else:
                continue
            if base is None:  # "from emrigas import x" / "from . import x": submodules or names
                for alias in node.names:
                    found.add(alias.name if (package_dir / f"{alias.name}.py").exists()
                              else "__init__")
            else:
                found.add(base)
    return {m for m in found if (package_dir / f"{m}.py").exists()}


@lru_cache(maxsize=None)
def module_closure(path, package_dir):
    """Sorted names of the emrigas modules a file runs: its imports, theirs, and so on, plus
    the package's ``__init__`` (which every import of a submodule executes)."""
    package_dir = Path(package_dir).resolve()
    todo, seen = list(_imports(path, package_dir)), {"__init__"}
    while todo:
        mod = todo.pop()
        if mod in seen:
            continue
        seen.add(mod)
        todo += _imports(package_dir / f"{mod}.py", package_dir)
    return tuple(sorted(seen))


def package_code(script, package_dir="workflow/emrigas"):
    """Paths (under ``package_dir``, as given) of the emrigas modules a rule script runs: the
    rule's code inputs."""
    return [str(Path(package_dir) / f"{m}.py") for m in module_closure(str(script), package_dir)]
