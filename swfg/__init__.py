"""swfg — Shape Aware Wireframe Generation for Meshes (CAD&A 2023), reimplemented.

Modules by topic: ``mesh`` (loading, validation, normalisation, cached topology),
``cad`` (gmsh meshing of B-rep files), ``graph`` (edge chaining), ``wireframe`` (the common
output type), ``io`` (atomic writes). The paper's steps live in their own modules
(``vsa``, ``curvature``, ``crest``, ``pipeline``, ``reconstruct``, ``metrics``).
"""

__version__ = "0.1.0"
