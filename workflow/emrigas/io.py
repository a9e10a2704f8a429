"""netCDF input/output with units and provenance.

Every file the workflow writes goes through ``write_netcdf``: each variable and coordinate must
carry a ``units`` attribute, and the file gets provenance attributes (code version and git
commit, the config values used as JSON, and the source of any input table; no timestamp, so
reruns are bit-identical). The
file is written to a temporary name and renamed, so an interrupted job leaves nothing
half-written behind.
"""

import json
import os
import subprocess
from pathlib import Path

from . import __version__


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


def provenance(config=None, inputs=None, **extra):
    """Provenance attributes: code version, commit, time, config used and input sources."""
    # No creation time: the same inputs and code give the same file, bit for bit.
    attrs = {"code": "emrigas", "code_version": __version__, "git_commit": git_commit()}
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


def write_netcdf(ds, path, encoding=None, **prov):
    """Write ``ds`` atomically after checking units; ``prov`` goes to ``provenance``;
    ``encoding`` is passed to ``to_netcdf`` (e.g. compression of long coordinates)."""
    missing = [n for n in list(ds.variables) if "units" not in ds[n].attrs]
    if missing:
        raise ValueError(f"{path}: variables without a 'units' attribute: {missing}")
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
