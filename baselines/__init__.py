"""Extractors compared against SWFG. Each is a function ``extract(V, F, params=None, topo=None) ->
swfg.wireframe.Wireframe`` on a validated, normalised mesh.

Adding a method: write ``baselines/mymethod.py`` with such an ``extract`` and add one line to the
``methods`` section of ``config/config.yaml`` (``mymethod: {entry: "baselines.mymethod:extract"}``);
any importable ``"module:function"`` works, so the function may also live outside this package.
"""
from __future__ import annotations

import importlib

METHODS = {
    "swfg": "swfg.pipeline:extract",
    "dihedral": "baselines.dihedral:extract",
    "crest": "baselines.crest:extract",
}


def get_method(name_or_entry: str):
    """Resolve a method name from :data:`METHODS` or a ``"module:function"`` entry to the callable."""
    entry = METHODS.get(name_or_entry, name_or_entry)
    module, sep, func = entry.partition(":")
    if not sep or not module or not func:
        raise ValueError(f"unknown method {name_or_entry!r}: expected one of {sorted(METHODS)} "
                         f"or an entry 'module:function'")
    try:
        return getattr(importlib.import_module(module), func)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"method {name_or_entry!r}: cannot import {entry!r} ({exc})") from None
