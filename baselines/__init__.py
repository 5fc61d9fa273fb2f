"""Extractors compared against SWFG. Each is a function ``extract(V, F, params, topo)`` on a
validated, normalised mesh, whose ``params`` annotation is its parameter dataclass, returning a
``swfg.wireframe.Wireframe`` (or a ``swfg.methods.Extraction`` when it also has patches); see
:mod:`swfg.methods`.

Adding a method: write ``baselines/mymethod.py`` with such a function and add one entry to the
``methods`` section of ``config/config.yaml`` (``mymethod: {entry: "baselines.mymethod:extract"}``);
any importable ``"module:function"`` works, so the function may also live outside this package.
"""
