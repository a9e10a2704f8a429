"""netCDF input/output with units and provenance.

Every file the workflow writes goes through ``write_netcdf``: each variable and coordinate must
carry a ``units`` attribute, and the file gets provenance attributes (code version and the git
commit of the code the job imported, the config values used as JSON, and the source of any
input table; no timestamp, so reruns are bit-identical). The file is written to a temporary
name and renamed, so an interrupted job leaves nothing half-written behind.
"""

import json
import os
import subprocess
from pathlib import Path

from . import __version__
from .numerics import description as numerics_description


def git_commit(root=None):
    """The repository's commit (with '-dirty' if modified), or 'unknown' outside git."""
    root = root or Path(__file__).resolve().parent
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root, capture_output=True,
                                text=True, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"],
                               cwd=root, capture_output=True, text=True).stdout.strip()
        return commit + ("-dirty" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


# The commit of the code this process imported: a job that runs while the work tree moves on
# records the code it ran, not the commit at the moment it writes its file.
COMMIT_AT_IMPORT = git_commit()


def library_versions():
    """Versions of the libraries whose numerics the products depend on."""
    from importlib.metadata import PackageNotFoundError, version

    out = {}
    for name in ("numpy", "scipy", "numba", "dynesty", "xarray", "netCDF4"):
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            pass
    return out


def provenance(config=None, inputs=None, **extra):
    """Provenance attributes: code version, commit, libraries, the CPU and kernel pins the
    job ran with (``numerics``), config used and input sources."""
    # No creation time: the same inputs and code give the same file, bit for bit.
    attrs = {"code": "emrigas", "code_version": __version__, "git_commit": COMMIT_AT_IMPORT,
             "library_versions": json.dumps(library_versions(), sort_keys=True),
             "numerics": numerics_description()}
    if config is not None:
        attrs["config_json"] = json.dumps(config, sort_keys=True, default=float)
    if inputs:
        attrs["inputs_json"] = json.dumps({k: str(v) for k, v in inputs.items()}, sort_keys=True)
    attrs.update(extra)
    return attrs


def _netcdf_attr(value):
    if isinstance(value, bool):
        return int(value)
    if value is None:
        return "none"
    if isinstance(value, (dict, list, tuple)):
        return json.dumps(value, default=float)
    return value


class NonFiniteOutputError(ValueError):
    """A product would contain NaN or infinity where a number is expected."""


def nonfinite_entries(ds, allow=()):
    """Names of float variables (coordinates included) and numeric attributes of ``ds`` that
    hold NaN or infinity, except the variables in ``allow``."""
    import numpy as np

    bad = [n for n in ds.variables if n not in allow and ds[n].dtype.kind in "fc"
           and not np.all(np.isfinite(ds[n].values))]
    for k, v in ds.attrs.items():
        if isinstance(v, float) and not np.isfinite(v):
            bad.append(f"attribute {k}")
    return bad


def write_netcdf(ds, path, encoding=None, allow_nonfinite=(), **prov):
    """Write ``ds`` atomically after checking units and finiteness; ``prov`` goes to
    ``provenance``; ``encoding`` is passed to ``to_netcdf`` (e.g. compression).

    Every variable and coordinate needs a ``units`` attribute. NaN or infinity in a float
    variable or numeric attribute raises ``NonFiniteOutputError`` and writes nothing, except
    in the variables named in ``allow_nonfinite`` (where -inf has a meaning, e.g. ln L
    outside the template's domain)."""
    missing = [n for n in list(ds.variables) if "units" not in ds[n].attrs]
    if missing:
        raise ValueError(f"{path}: variables without a 'units' attribute: {missing}")
    bad = nonfinite_entries(ds, allow_nonfinite)
    if bad:
        raise NonFiniteOutputError(f"{path}: NaN or infinite values in {bad}; nothing written")
    ds = ds.copy()
    ds.attrs.update(provenance(**prov))
    ds.attrs = {k: _netcdf_attr(v) for k, v in ds.attrs.items()}
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def rule_logging(smk, name="rule"):
    """A logger writing to the rule's log file, with Python warnings and stderr sent there
    too, so that a job's whole story is in ``logs/<rule>/``."""
    import logging
    import sys

    logging.basicConfig(filename=smk.log[0], level=logging.INFO,
                        format="%(asctime)s %(message)s", force=True)
    logging.captureWarnings(True)
    sys.stderr = open(smk.log[0], "a")
    return logging.getLogger(name)
