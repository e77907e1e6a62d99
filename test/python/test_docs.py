"""Every public function, class, method and attribute has a docstring (issue 16)."""
import inspect

import trailpatch as tp


def undocumented():
    missing = []
    for name in tp.__all__:
        obj = getattr(tp, name)
        if not (obj.__doc__ or "").strip():
            missing.append(name)
        if not inspect.isclass(obj):
            continue
        for key, value in vars(obj).items():
            if key.startswith("_"):
                continue
            doc = (value.__doc__ or "").strip()
            # pybind11 writes the signature first: a method without a docstring has only that.
            if not doc or (doc.startswith(key + "(") and "\n" not in doc):
                missing.append(f"{name}.{key}")
    return missing


def test_everything_public_has_a_docstring():
    assert undocumented() == []
