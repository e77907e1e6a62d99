"""A pure-Python reading of patch tables (json.load plus a loop): what read_auto() replaces.
The tests check read_auto() against it, and bench/python/bench_python.py times both."""
import json
import math

import numpy as np


def _flatten(prefix, value, out):
    if isinstance(value, dict):
        for k, v in value.items():
            _flatten(f"{prefix}_{k}" if prefix else k, v, out)
    elif isinstance(value, list):
        names = "xyz" if len(value) <= 3 else None
        for i, v in enumerate(value):
            _flatten(f"{prefix}_{names[i] if names else i}", v, out)
    elif value is not None:
        out[prefix] = value


def patches_of(doc):
    if doc["tool"] == "trailpatch auto":
        return [p for f in doc["frames"] for p in f.get("patches", [])]
    return doc["patches"]


def columns(patches):
    """The columns read_auto() documents, from parsed patch dicts."""
    rows = []
    for p in patches:
        flat = {}
        _flatten("", p, flat)
        rows.append(flat)
    names = []
    for r in rows:
        for k in r:
            if k not in names:
                names.append(k)
    out = {}
    for k in names:
        values = [r.get(k) for r in rows]
        present = [v for v in values if v is not None]
        if all(isinstance(v, bool) for v in present):
            out[k] = (np.array(values, dtype=bool) if len(present) == len(values)
                      else np.array(values, dtype=object))
        elif all(isinstance(v, str) for v in present):
            out[k] = np.array(values, dtype=object)
        elif all(isinstance(v, int) for v in present) and len(present) == len(values):
            out[k] = np.array(values, dtype=np.int64)
        else:
            out[k] = np.array([math.nan if v is None else float(v) for v in values])
    return out


def read_json(path):
    with open(path) as f:
        return columns(patches_of(json.load(f)))
