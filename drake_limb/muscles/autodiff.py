"""Helpers for code that runs on floats and on numpy object arrays of ``AutoDiffXd`` (the scalar-convertible
systems' ``ToAutoDiffXd()`` copies): tell them apart and take the float values."""

from __future__ import annotations

import numpy as np


def is_autodiff(x) -> bool:
    """Whether ``x`` is a numpy object array (of AutoDiffXd entries)."""
    return isinstance(x, np.ndarray) and x.dtype == object


def values(x):
    """Float values of an AutoDiffXd scalar or object array; floats and float arrays pass through."""
    if is_autodiff(x):
        return np.vectorize(lambda e: e.value() if hasattr(e, "value") else float(e), otypes=[float])(x)
    return x.value() if hasattr(x, "value") else x
