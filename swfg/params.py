"""Parameters of every method: dataclasses with their defaults, and one parser for all of them.

A method's parameters are a dataclass (:class:`swfg.pipeline.SWFGParams`,
``baselines.dihedral.DihedralParams``, ...); its fields and defaults are the only place a parameter
is declared. A field may itself be a dataclass (SWFG composes one per step: ``patches``,
``search``, ``features``, ``extension``, ``merge``); such parameters are addressed as nested dicts
(``{"search": {"tol": 0.05}}``) or with dotted keys (``"search.tol"``, as on the command line).
Ranges are checked by each class's ``__post_init__``; :func:`from_dict` checks names and types.
"""
from __future__ import annotations

import dataclasses
import numbers
import typing

import numpy as np


def is_number(v) -> bool:
    """A real, finite number (bools refused: ``True`` is not an angle)."""
    return isinstance(v, numbers.Real) and not isinstance(v, bool) and bool(np.isfinite(v))


def check(cond: bool, owner: str, name: str, value, expect: str) -> None:
    """Raise ``ValueError("owner: name must be expect, got value")`` unless ``cond``."""
    if not cond:
        raise ValueError(f"{owner}: {name} must be {expect}, got {value!r}")


def keys(cls) -> list[str]:
    """Every parameter of ``cls`` as a (dotted) key, in field order."""
    out = []
    hints = typing.get_type_hints(cls)
    for f in dataclasses.fields(cls):
        if dataclasses.is_dataclass(hints[f.name]):
            out += [f"{f.name}.{k}" for k in keys(hints[f.name])]
        else:
            out.append(f.name)
    return out


def nest(d: dict) -> dict:
    """``{"a.b": 1, "a": {"c": 2}}`` → ``{"a": {"b": 1, "c": 2}}``."""
    out: dict = {}
    for k, v in d.items():
        head, _, rest = str(k).partition(".")
        if rest:
            v = {rest: v}
        if isinstance(v, dict) and isinstance(out.get(head), dict):
            out[head] = {**out[head], **nest(v)}
        else:
            out[head] = nest(v) if isinstance(v, dict) else v
    return out


def from_dict(cls, d=None, owner: str | None = None):
    """An instance of the parameter dataclass ``cls`` from a partial dict (missing keys take the
    defaults). An instance of ``cls`` is returned as it is.

    Raises
    ------
    ValueError
        naming unknown keys (with the list of valid ones), values of the wrong type, and (from
        ``__post_init__``) values out of range.
    """
    if isinstance(d, cls):
        return d
    owner = owner or cls.__name__
    if d is None:
        d = {}
    if not isinstance(d, dict):
        raise ValueError(f"{owner}: parameters must be a mapping, got {type(d).__name__}")
    d = nest(d)
    hints = typing.get_type_hints(cls)
    names = [f.name for f in dataclasses.fields(cls)]
    unknown = sorted(set(d) - set(names))
    if unknown:
        raise ValueError(f"{owner}: unknown parameter(s) {unknown}; valid: {keys(cls)}")
    kwargs = {}
    for k, v in d.items():
        if dataclasses.is_dataclass(hints[k]):
            kwargs[k] = from_dict(hints[k], v, f"{owner}.{k}")
        else:
            kwargs[k] = _coerce(owner, k, v, hints[k])
    return cls(**kwargs)


def to_dict(p) -> dict:
    """The parameters as a nested JSON-able dict (tuples as lists); ``from_dict`` inverts it."""
    def plain(v):
        if dataclasses.is_dataclass(v):
            return {f.name: plain(getattr(v, f.name)) for f in dataclasses.fields(v)}
        return list(v) if isinstance(v, tuple) else v

    return plain(p)


def _coerce(owner, name, value, hint):
    """Check/convert one value against its annotation (int, float, bool, str, tuple of str,
    ``X | None``)."""
    args = typing.get_args(hint)
    if type(None) in args:
        if value is None:
            return None
        hint = next(a for a in args if a is not type(None))
    bad = ValueError(f"{owner}: parameter {name!r} must be {getattr(hint, '__name__', hint)}, "
                     f"got {value!r}")
    if hint is bool:
        if isinstance(value, (bool, np.bool_)):
            return bool(value)
        raise bad
    if hint is int:
        if isinstance(value, (bool, np.bool_)):
            raise bad
        if isinstance(value, (int, np.integer)) or (isinstance(value, float) and value.is_integer()):
            return int(value)
        raise bad
    if hint is float:
        if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
            raise bad
        return float(value)
    if hint is str:
        if isinstance(value, str):
            return value
        raise bad
    if hint is tuple or typing.get_origin(hint) is tuple:
        if isinstance(value, str):
            value = [value]
        if isinstance(value, (list, tuple)) and all(isinstance(x, str) for x in value):
            return tuple(value)
        raise bad
    return value
