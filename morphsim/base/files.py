"""Files every layer writes or reads: JSON written atomically (NumPy values and non-finite floats cleaned), and
the one YAML reader (its errors in the ``path = value: allowed`` format)."""
from __future__ import annotations
import json
import math
import os
import numpy as np


def json_clean(obj):
    """``obj`` with NumPy scalars as Python values and non-finite floats as None (JSON null)."""
    if isinstance(obj, dict):
        return {k: json_clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_clean(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


def write_json(path: str, obj, indent: int = 1, default=None):
    """Write ``obj`` as JSON to ``path`` atomically (a temporary file of this process, then a rename), so
    that a reader never sees half a file; ``default`` as for ``json.dump``."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w", encoding="utf-8") as fh:
        json.dump(obj, fh, indent=indent, default=default)
        fh.write("\n")
    os.replace(tmp, path)


def read_yaml(path: str, what: str, error=ValueError):
    """The content of the YAML file ``path``; ``what`` names it in messages (``"scene file"``, ``"sweep"``,
    ``"design file"``) and ``error`` is the :class:`~morphsim.base.errors.MorphsimError` kind raised when the
    file is missing or not YAML (``what = 'path': file not found`` / ``not valid YAML (...)``)."""
    import yaml

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise error(f"{what} = {path!r}: file not found")
    with open(path, "r", encoding="utf-8") as fh:
        try:
            return yaml.safe_load(fh)
        except yaml.YAMLError as exc:
            raise error(f"{what} = {path!r}: not valid YAML ({exc})") from None
