"""The paper's own numbers (Tables 1–3 of "Shape Aware Wireframe Generation for Meshes",
CAD&A 2023, §4), typed in by hand.

``None`` is the paper's "N.A." (the method's wireframe could not be reconstructed, or the
method did not run). These are for the paper's meshes (Gao et al. 2019); the project's
default meshes are stand-ins with the same names, so any comparison is of trends only.
"""
from __future__ import annotations

MODELS = ("buckle", "fighter", "gear", "holder", "latch", "mixer",
          "raised", "roller", "sofa", "tap", "telescope", "vase")

#: The paper's four methods, in its column order.
METHODS = ("DFN", "FASCC", "FCNE", "SWFG")

#: Table 1: SWFG patch count per mesh.
TABLE1_PATCHES = {
    "buckle": 20, "fighter": 29, "gear": 43, "holder": 20, "latch": 86, "mixer": 34,
    "raised": 51, "roller": 74, "sofa": 54, "tap": 22, "telescope": 90, "vase": 35,
}

_NA = (None, None)

#: Table 2: (Hausdorff, RMS) per mesh and method, fractions of the bounding-box diagonal.
TABLE2 = {
    "buckle":    {"DFN": _NA, "FASCC": (0.0171, 0.0289), "FCNE": (0.0168, 0.0230), "SWFG": (0.0160, 0.0193)},
    "fighter":   {"DFN": (0.0659, 0.0947), "FASCC": (0.0530, 0.0882), "FCNE": (0.0418, 0.0568), "SWFG": (0.0436, 0.0635)},
    "gear":      {"DFN": (0.0260, 0.0240), "FASCC": (0.0147, 0.0138), "FCNE": (0.0254, 0.0218), "SWFG": (0.0161, 0.0191)},
    "holder":    {"DFN": _NA, "FASCC": (0.0475, 0.0584), "FCNE": (0.0432, 0.0510), "SWFG": (0.0454, 0.0536)},
    "latch":     {"DFN": _NA, "FASCC": (0.0267, 0.0538), "FCNE": (0.0232, 0.0425), "SWFG": (0.0197, 0.0209)},
    "mixer":     {"DFN": _NA, "FASCC": _NA, "FCNE": _NA, "SWFG": (0.0772, 0.1572)},
    "raised":    {"DFN": (0.0235, 0.0289), "FASCC": (0.0194, 0.0215), "FCNE": (0.0218, 0.0234), "SWFG": (0.0154, 0.0165)},
    "roller":    {"DFN": _NA, "FASCC": _NA, "FCNE": _NA, "SWFG": (0.0601, 0.0732)},
    "sofa":      {"DFN": _NA, "FASCC": (0.0788, 0.1031), "FCNE": _NA, "SWFG": (0.0485, 0.0253)},
    "tap":       {"DFN": (0.1221, 0.1894), "FASCC": (0.0918, 0.1062), "FCNE": (0.0769, 0.0971), "SWFG": (0.0553, 0.0885)},
    "telescope": {"DFN": _NA, "FASCC": (0.0238, 0.0439), "FCNE": _NA, "SWFG": (0.0207, 0.0392)},
    "vase":      {"DFN": _NA, "FASCC": _NA, "FCNE": _NA, "SWFG": (0.0311, 0.0883)},
}

#: Table 3: running time (s) per method, triangle count, SWFG CPU % and memory (MB).
TABLE3_TIME = {
    "buckle":    {"DFN": None, "FASCC": 7.2591, "FCNE": 2.4821, "SWFG": 3.8341},
    "fighter":   {"DFN": 0.1753, "FASCC": 3.4228, "FCNE": 2.5325, "SWFG": 2.2359},
    "gear":      {"DFN": 0.3384, "FASCC": 4.1502, "FCNE": 0.9739, "SWFG": 1.3547},
    "holder":    {"DFN": None, "FASCC": 6.9731, "FCNE": 1.8738, "SWFG": 1.4945},
    "latch":     {"DFN": None, "FASCC": 8.4378, "FCNE": 2.9202, "SWFG": 4.4384},
    "mixer":     {"DFN": None, "FASCC": None, "FCNE": None, "SWFG": 2.5811},
    "raised":    {"DFN": 0.0944, "FASCC": 1.3586, "FCNE": 0.3251, "SWFG": 0.5023},
    "roller":    {"DFN": None, "FASCC": None, "FCNE": None, "SWFG": 5.6732},
    "sofa":      {"DFN": None, "FASCC": 9.3459, "FCNE": None, "SWFG": 3.2394},
    "tap":       {"DFN": 0.3630, "FASCC": 6.3921, "FCNE": 4.7220, "SWFG": 4.2529},
    "telescope": {"DFN": None, "FASCC": 1.3529, "FCNE": None, "SWFG": 0.5435},
    "vase":      {"DFN": None, "FASCC": None, "FCNE": None, "SWFG": 0.6523},
}
TABLE3_TRIANGLES = {
    "buckle": 48476, "fighter": 29770, "gear": 29596, "holder": 31910, "latch": 59466,
    "mixer": 34080, "raised": 35454, "roller": 60772, "sofa": 47480, "tap": 50240,
    "telescope": 25414, "vase": 26160,
}
TABLE3_CPU_PERCENT = {
    "buckle": 13.7, "fighter": 11.3, "gear": 11.2, "holder": 11.6, "latch": 14.9, "mixer": 12.4,
    "raised": 12.6, "roller": 15.2, "sofa": 13.4, "tap": 13.9, "telescope": 10.5, "vase": 10.8,
}
TABLE3_MEMORY_MB = {
    "buckle": 179.8, "fighter": 130.7, "gear": 129.3, "holder": 134.6, "latch": 257.9,
    "mixer": 152.1, "raised": 159.3, "roller": 265.7, "sofa": 173.7, "tap": 205.3,
    "telescope": 120.4, "vase": 122.4,
}
