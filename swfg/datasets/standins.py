"""The paper's 12 models as parametric CAD stand-ins (gmsh OpenCASCADE kernel, DESIGN.md §8).

The paper's meshes (Gao et al. 2019) cannot be downloaded here, so each name gets a recognisable
object with the trait the paper uses it for (e.g. fighter: mostly sharp; vase: one smooth sweep).
They are stand-ins, not the paper's meshes. Every builder takes ``occ`` (``gmsh.model.occ``) and
keyword parameters, builds one closed solid and returns its volume tag; dimensions are in
arbitrary units (the mesh is normalised afterwards).
"""
from __future__ import annotations

import math

import gmsh

# Table 3 of the paper: triangle count of each model
PAPER_TRIANGLES = {"buckle": 48476, "fighter": 29770, "gear": 29596, "holder": 31910, "latch": 59466,
                   "mixer": 34080, "raised": 35454, "roller": 60772, "sofa": 47480, "tap": 50240,
                   "telescope": 25414, "vase": 26160}

TAU = 2.0 * math.pi


# --------------------------------------------------------------------------------------------
# helpers


def _fuse(occ, dimtags) -> int:
    """Boolean union of 3-D entities into one solid; returns its volume tag."""
    dimtags = list(dimtags)
    if len(dimtags) == 1:
        return dimtags[0][1]
    out, _ = occ.fuse(dimtags[:1], dimtags[1:])
    occ.removeAllDuplicates()
    vols = [t for d, t in out if d == 3]
    if len(vols) != 1:
        raise RuntimeError(f"fusion gave {len(vols)} solids, expected one")
    return vols[0]


def _cut(occ, vol, tools) -> int:
    out, _ = occ.cut([(3, vol)], list(tools))
    vols = [t for d, t in out if d == 3]
    if len(vols) != 1:
        raise RuntimeError(f"cut gave {len(vols)} solids, expected one")
    return vols[0]


def _polyline_loop(occ, pts) -> int:
    """Closed polygon through ``pts`` ((x, y, z) tuples) as a curve loop tag."""
    p = [occ.addPoint(*q) for q in pts]
    lines = [occ.addLine(p[i], p[(i + 1) % len(p)]) for i in range(len(p))]
    return occ.addCurveLoop(lines)


def _prism(occ, pts_xy, z0, h) -> int:
    """Extrude the polygon ``pts_xy`` (in the plane z = z0) by ``h`` along z."""
    s = occ.addPlaneSurface([_polyline_loop(occ, [(x, y, z0) for x, y in pts_xy])])
    return [t for d, t in occ.extrude([(2, s)], 0, 0, h) if d == 3][0]


def _curves_where(occ, vol, pred):
    """Tags of the volume's B-rep curves whose bounding box satisfies ``pred(xmin, ymin, zmin,
    xmax, ymax, zmax)`` (selecting edges by position keeps the builders parametric)."""
    occ.synchronize()
    tags = set()
    for _, s in gmsh.model.getBoundary([(3, vol)], combined=False, oriented=False):
        tags.update(abs(t) for _, t in gmsh.model.getBoundary([(2, s)], combined=False, oriented=False))
    return sorted(t for t in tags if pred(*occ.getBoundingBox(1, t)))


def _fillet(occ, vol, curves, r) -> int:
    out = occ.fillet([vol], curves, [r])
    return [t for d, t in out if d == 3][0]


def _chamfer(occ, vol, curves, d) -> int:
    occ.synchronize()
    # each chamfered curve needs one adjacent surface of the volume as reference
    surfs = []
    vol_surfs = {t for dd, t in gmsh.model.getBoundary([(3, vol)], oriented=False) if dd == 2}
    for c in curves:
        up, _ = gmsh.model.getAdjacencies(1, c)
        surfs.append(next(s for s in up if s in vol_surfs))
    out = occ.chamfer([vol], curves, surfs, [d])
    return [t for dd, t in out if dd == 3][0]


# --------------------------------------------------------------------------------------------
# the 12 stand-ins


def buckle(occ, w=60.0, h=44.0, bar=7.0, t=5.0, corner=10.0, prong_r=2.2):
    """Belt buckle: a rounded-rectangle frame with a centre bar and a prong lying across it."""
    outer = occ.addRectangle(-w / 2, -h / 2, 0, w, h, roundedRadius=corner)
    inner1 = occ.addRectangle(-w / 2 + bar, -h / 2 + bar, 0, w / 2 - 1.5 * bar, h - 2 * bar,
                              roundedRadius=corner - bar / 2)
    inner2 = occ.addRectangle(bar / 2, -h / 2 + bar, 0, w / 2 - 1.5 * bar, h - 2 * bar,
                              roundedRadius=corner - bar / 2)
    face, _ = occ.cut([(2, outer)], [(2, inner1), (2, inner2)])
    frame = [t_ for d, t_ in occ.extrude(face, 0, 0, t) if d == 3][0]
    # round the top outer rim: the frame's trait is its rounded shape
    top_outer = _curves_where(occ, frame, lambda x0, y0, z0, x1, y1, z1:
                              z0 > t - 1e-6 and (x0 < -w / 2 + 1e-3 or x1 > w / 2 - 1e-3
                                                 or y0 < -h / 2 + 1e-3 or y1 > h / 2 - 1e-3))
    frame = _fillet(occ, frame, top_outer, 1.5)
    # prong: hinged on the centre bar, crossing the right opening, resting on the right side bar
    L = w / 2 - bar / 2 + 1.0
    prong = occ.addCylinder(0, 0, t, L, 0, 0, prong_r)
    tip = occ.addSphere(L, 0, t, prong_r)
    hinge = occ.addCylinder(0, -h / 2 + bar / 2, t, 0, h - bar, 0, prong_r * 1.2)
    return _fuse(occ, [(3, frame), (3, prong), (3, tip), (3, hinge)])


def fighter(occ, length=100.0, span=70.0, sweep_deg=40.0):
    """Fighter jet: faceted (hexagonal, ruled) fuselage, swept delta wings, twin tail fins and
    horizontal stabilisers: flat panels meeting at sharp edges."""
    def hexagon(x, ry, rz):
        pts = [(x, ry * math.cos(a), rz * math.sin(a)) for a in [k * TAU / 6 + TAU / 12 for k in range(6)]]
        p = [occ.addPoint(*q) for q in pts]
        return occ.addWire([occ.addLine(p[i], p[(i + 1) % 6]) for i in range(6)], checkClosed=True)

    secs = [(0.0, 0.3, 0.3), (0.18 * length, 4.0, 3.2), (0.35 * length, 6.0, 4.5),
            (0.8 * length, 6.0, 4.0), (length, 4.5, 3.0)]
    wires = [hexagon(*s) for s in secs]
    fus = [t for d, t in occ.addThruSections(wires, makeSolid=True, makeRuled=True) if d == 3][0]
    tan = math.tan(math.radians(sweep_deg))
    root0, root1 = 0.38 * length, 0.86 * length
    tip_x = root0 + (span / 2) * tan
    wing = [(root0, 0), (tip_x, span / 2), (tip_x + 6, span / 2), (root1, 0),
            (tip_x + 6, -span / 2), (tip_x, -span / 2)]
    wings = _prism(occ, wing, -1.0, 1.6)
    stab = [(0.82 * length, 0), (0.92 * length, 0.22 * span), (0.98 * length, 0.22 * span),
            (length + 2, 0), (0.98 * length, -0.22 * span), (0.92 * length, -0.22 * span)]
    stabs = _prism(occ, stab, -0.6, 1.0)
    parts = [(3, fus), (3, wings), (3, stabs)]
    for side in (-1, 1):  # twin canted fins: a flat prism rotated about the x axis
        fin = _prism(occ, [(0.74 * length, 0), (length - 1, 0), (length + 3, 16), (0.9 * length, 16)],
                     -0.5, 1.0)
        occ.rotate([(3, fin)], 0, 0, 0, 1, 0, 0, math.pi / 2)
        occ.rotate([(3, fin)], 0, 0, 0, 1, 0, 0, -side * math.radians(15))  # cant outwards
        occ.translate([(3, fin)], 0, side * 3.0, 2.0)
        parts.append((3, fin))
    canopy = occ.addSphere(0.27 * length, 0, 3.2, 1.0)
    occ.dilate([(3, canopy)], 0.27 * length, 0, 3.2, 9.0, 2.6, 2.4)
    parts.append((3, canopy))
    return _fuse(occ, parts)


def gear(occ, teeth=20, module=3.0, width=12.0, hub_r=7.0, boss_r=14.0, boss_h=5.0, chamfer=0.6):
    """Spur gear: trapezoidal teeth with chamfered tip lands (small repeated features), a hub
    boss on each side with chamfered rims, and a bore with a keyway."""
    rp = module * teeth / 2
    ra, rf = rp + module, rp - 1.25 * module
    pts = []
    for k in range(teeth):
        a = k * TAU / teeth
        da = TAU / teeth
        for frac, r in ((0.0, rf), (0.18, rf), (0.33, ra), (0.52, ra), (0.67, rf)):
            pts.append((r * math.cos(a + frac * da), r * math.sin(a + frac * da)))
    body = _prism(occ, pts, 0.0, width)
    tips = _curves_where(occ, body, lambda x0, y0, z0, x1, y1, z1:
                         (abs(z0) < 1e-6 and abs(z1) < 1e-6 or abs(z0 - width) < 1e-6 and abs(z1 - width) < 1e-6)
                         and min(math.hypot(x0, y0), math.hypot(x1, y1)) > ra - 0.3 * module)
    body = _chamfer(occ, body, tips, chamfer)
    boss = occ.addCylinder(0, 0, -boss_h, 0, 0, width + 2 * boss_h, boss_r)
    body = _fuse(occ, [(3, body), (3, boss)])
    bore = occ.addCylinder(0, 0, -boss_h - 1, 0, 0, width + 2 * boss_h + 2, hub_r)
    key = occ.addBox(hub_r - 1.0, -1.5, -boss_h - 1, 3.0, 3.0, width + 2 * boss_h + 2)
    body = _cut(occ, body, [(3, bore), (3, key)])
    rims = _curves_where(occ, body, lambda x0, y0, z0, x1, y1, z1:
                         (abs(z0 + boss_h) < 1e-6 and abs(z1 + boss_h) < 1e-6
                          or abs(z0 - width - boss_h) < 1e-6 and abs(z1 - width - boss_h) < 1e-6)
                         and max(x1 - x0, y1 - y0) > 1.9 * boss_r)
    return _chamfer(occ, body, rims, 1.0)


def holder(occ, w=50.0, d=40.0, h=45.0, t=6.0, hole_r=4.0, bend_r=6.0):
    """L-bracket: base and upright plates, a filleted inner bend, two triangular gussets, two
    holes in each plate and rounded plate corners."""
    base = occ.addBox(0, 0, 0, w, d, t)
    up = occ.addBox(0, 0, 0, w, t, h)
    body = _fuse(occ, [(3, base), (3, up)])
    corner = _curves_where(occ, body, lambda x0, y0, z0, x1, y1, z1:
                           abs(y0 - d) < 1e-6 and abs(y1 - d) < 1e-6 and abs(z1 - z0) > t - 1e-6
                           or abs(z0 - h) < 1e-6 and abs(z1 - h) < 1e-6 and abs(x1 - x0) < 1e-6)
    body = _fillet(occ, body, corner, 8.0)
    bend = _curves_where(occ, body, lambda x0, y0, z0, x1, y1, z1:
                         abs(y0 - t) < 1e-6 and abs(y1 - t) < 1e-6 and abs(z0 - t) < 1e-6 and abs(z1 - t) < 1e-6)
    body = _fillet(occ, body, bend, bend_r)
    gus = []
    for x in (4.0, w - 8.0):
        s = occ.addPlaneSurface([_polyline_loop(occ, [(x, t - 1, t - 1), (x, d - 10, t - 1), (x, t - 1, h - 12)])])
        gus.append([tt for dd, tt in occ.extrude([(2, s)], 4.0, 0, 0) if dd == 3][0])
    body = _fuse(occ, [(3, body)] + [(3, g) for g in gus])
    holes = [occ.addCylinder(x, d * 0.62, -1, 0, 0, t + 2, hole_r) for x in (w * 0.3, w * 0.7)]
    holes += [occ.addCylinder(x, -1, h * 0.68, 0, t + 2, 0, hole_r) for x in (w * 0.3, w * 0.7)]
    body = _cut(occ, body, [(3, hh) for hh in holes])
    occ.rotate([(3, body)], w / 2, d / 2, 0, 0, 0, 1, math.pi)  # base towards the default view
    return body


def latch(occ, L=80.0, W=30.0, t=4.0, slot_w=6.0, slot_l=18.0, hook_h=20.0):
    """Latch plate: rounded plate with three slots, a J-hook at one end, filleted bends."""
    plate = occ.addRectangle(0, -W / 2, 0, L, W, roundedRadius=6.0)
    slots = []
    for y in (-W / 4, W / 4):
        slots.append(occ.addRectangle(12.0, y - slot_w / 2, 0, slot_l, slot_w, roundedRadius=slot_w / 2 - 1e-3))
    slots.append(occ.addRectangle(40.0, -slot_w / 2, 0, slot_l, slot_w, roundedRadius=slot_w / 2 - 1e-3))
    face, _ = occ.cut([(2, plate)], [(2, s) for s in slots])
    body = [tt for d, tt in occ.extrude(face, 0, 0, t) if d == 3][0]
    # hook: side profile (x, z) extruded across the middle third of the width
    prof = [(L - 8, 0), (L + 4, 0), (L + 4, hook_h), (L - 14, hook_h), (L - 14, hook_h - 9),
            (L - 10, hook_h - 9), (L - 10, hook_h - 4), (L, hook_h - 4), (L, t), (L - 8, t)]
    s = occ.addPlaneSurface([_polyline_loop(occ, [(x, -W / 6, z) for x, z in prof])])
    hook = [tt for d, tt in occ.extrude([(2, s)], 0, W / 3, 0) if d == 3][0]
    body = _fuse(occ, [(3, body), (3, hook)])
    bends = _curves_where(occ, body, lambda x0, y0, z0, x1, y1, z1:
                          abs(y1 - y0 - W / 3) < 1e-6 and abs(x1 - x0) < 1e-6 and abs(z1 - z0) < 1e-6
                          and any(abs(x0 - x) < 1e-6 and abs(z0 - z) < 1e-6 for x, z in
                                  ((L + 4, hook_h), (L, t), (L + 4, 0), (L, hook_h - 4), (L - 14, hook_h))))
    return _fillet(occ, body, bends, 2.0)


def mixer(occ):
    """Stand mixer: filleted base, column and head, a revolved bowl with a handle, and a beater
    shaft from the head into the bowl."""
    base = occ.addBox(-20, -14, 0, 60, 28, 6)
    column = occ.addBox(24, -8, 0, 14, 16, 44)
    head = occ.addBox(-14, -9, 38, 52, 18, 14)
    # round each block on its own: OCC cannot fillet the fused blocks' concave junctions
    parts = [(3, _fillet(occ, b, _curves_where(occ, b, lambda *bb: True), r))
             for b, r in ((base, 2.5), (column, 2.5), (head, 5.0))]
    body = _fuse(occ, parts)
    # bowl: revolved thick profile (outer and inner spline walls meeting at a rounded rim)
    pts = [(0, 0), (8, 0), (13, 4), (17, 12), (18.5, 22), (19.5, 23.5), (17.2, 22), (15.5, 12.5),
           (11.5, 6), (7, 3), (0, 3)]
    p = [occ.addPoint(x + 0.0, 0, z + 6.0) for x, z in pts]
    outer = occ.addSpline([p[1], p[2], p[3], p[4], p[5]])
    inner = occ.addSpline([p[5], p[6], p[7], p[8], p[9]])
    loop = occ.addCurveLoop([occ.addLine(p[0], p[1]), outer, inner, occ.addLine(p[9], p[10]),
                             occ.addLine(p[10], p[0])])
    s = occ.addPlaneSurface([loop])
    bowl = [tt for d, tt in occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, TAU) if d == 3][0]
    # handle: a disc swept along a loop whose ends sit mid-wall, so it joins the bowl without
    # piercing its inside
    hp = [(-15.9, 0, 17), (-21, 0, 17.5), (-24.5, 0, 21.5), (-22.5, 0, 25.8), (-17.6, 0, 25)]
    wire = occ.addWire([occ.addSpline([occ.addPoint(*q) for q in hp])])
    disk = occ.addDisk(*hp[0], 1.5, 1.5, zAxis=[hp[1][0] - hp[0][0], 0, hp[1][2] - hp[0][2]], xAxis=[0, 1, 0])
    handle = [tt for d, tt in occ.addPipe([(2, disk)], wire) if d == 3][0]
    shaft = occ.addCylinder(0, 0, 38.5, 0, 0, -26, 1.8)
    beater = occ.addSphere(0, 0, 14, 5)
    return _fuse(occ, [(3, body), (3, bowl), (3, handle), (3, shaft), (3, beater)])


def raised(occ, w=80.0, d=60.0, t=6.0):
    """Base plate with three raised parts (the paper's "three major parts"): a cylindrical boss,
    a filleted block and a wedge-shaped ridge."""
    base = occ.addBox(0, 0, 0, w, d, t)
    boss = occ.addCylinder(18, 18, t - 1, 0, 0, 15, 11)
    block = occ.addBox(44, 8, t - 1, 28, 20, 18)
    block = _fillet(occ, block, _curves_where(occ, block, lambda x0, y0, z0, x1, y1, z1: abs(z1 - z0) > 1), 4.0)
    ridge = occ.addWedge(10, 38, t - 1, 60, 14, 12, ltx=40)
    return _fuse(occ, [(3, base), (3, boss), (3, block), (3, ridge)])


def roller(occ, R=14.0, L=70.0, shaft_r=4.0, shaft_l=16.0, grooves=5):
    """Roller: a revolved drum with rectangular grooves, rounded ends and a shaft at each end."""
    prof = [(0, -shaft_l), (shaft_r - 0.6, -shaft_l), (shaft_r, -shaft_l + 0.6), (shaft_r, 0), (R - 2, 0), (R, 2)]
    pitch = (L - 8) / grooves
    for k in range(grooves):
        z = 4 + k * pitch + pitch / 2
        prof += [(R, z - 1.5), (R - 2.5, z - 1.5), (R - 2.5, z + 1.5), (R, z + 1.5)]
    prof += [(R, L - 2), (R - 2, L), (shaft_r, L), (shaft_r, L + shaft_l - 0.6), (shaft_r - 0.6, L + shaft_l),
             (0, L + shaft_l)]
    s = occ.addPlaneSurface([_polyline_loop(occ, [(x, 0, z) for x, z in prof])])
    vol = [tt for d, tt in occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, TAU) if d == 3][0]
    return vol


def sofa(occ, w=80.0, d=36.0, r=4.5):
    """Sofa: seat, backrest and two armrests as blocks, fused and rounded with large fillets."""
    seat = occ.addBox(0, 0, 0, w, d, 14)
    back = occ.addBox(0, d - 10, 0, w, 10, 36)
    armL = occ.addBox(0, 0, 0, 10, d, 24)
    armR = occ.addBox(w - 10, 0, 0, 10, d, 24)
    body = _fuse(occ, [(3, seat), (3, back), (3, armL), (3, armR)])
    return _fillet(occ, body, _curves_where(occ, body, lambda *bb: True), r)


def tap(occ):
    """Faucet: a revolved body, a spout swept along a curved path and a lever handle."""
    # one smooth spline from the foot's rim over the column to a dome on the axis
    prof = [(11, 0), (11.6, 1.5), (10, 3.6), (7, 4.8), (5.5, 10), (5.1, 22), (5, 30), (6, 36), (5.2, 40),
            (3, 41.6), (0, 42)]
    p = [occ.addPoint(x, 0, z) for x, z in prof]
    o = occ.addPoint(0, 0, 0)
    c = [occ.addLine(o, p[0]), occ.addSpline(p), occ.addLine(p[-1], o)]
    s = occ.addPlaneSurface([occ.addCurveLoop(c)])
    body = [tt for d, tt in occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, TAU) if d == 3][0]
    # spout: disc swept along a spline rising out of the body and bending down
    path_pts = [(0, 0, 26), (10, 0, 30), (22, 0, 31), (30, 0, 25), (32, 0, 18)]
    q = [occ.addPoint(*xyz) for xyz in path_pts]
    wire = occ.addWire([occ.addSpline(q)])
    disk = occ.addDisk(0, 0, 26, 2.6, 2.6, zAxis=[1, 0.4, 0], xAxis=[0, 0, 1])
    spout = [tt for d, tt in occ.addPipe([(2, disk)], wire) if d == 3][0]
    # lever handle on top: a boss and a tapered arm
    boss = occ.addCylinder(0, 0, 39, 0, 0, 5, 4)
    boss = _fillet(occ, boss, _curves_where(occ, boss, lambda x0, y0, z0, x1, y1, z1: z0 > 43), 1.5)
    arm = occ.addCone(1, 0, 41.5, -23, 0, 4.5, 2.0, 1.3)  # its base disc stays inside the boss
    knob = occ.addSphere(-22, 0, 46, 1.9)
    body = _fuse(occ, [(3, body), (3, spout), (3, boss), (3, arm), (3, knob)])
    # a faucet is smooth: round the junctions of the parts and the outlet (not the seams, which
    # bound one surface, nor the foot's bottom rim)
    occ.synchronize()
    creases = [c for c in _curves_where(occ, body, lambda x0, y0, z0, *_: z0 > 1.0)
               if len(set(gmsh.model.getAdjacencies(1, c)[0])) == 2]
    return _fillet(occ, body, creases, 0.8)


def telescope(occ):
    """Refractor telescope: stacked tubes and cones along x, a dew shield, a lofted eyepiece and
    a mounting block."""
    parts = [occ.addCylinder(0, 0, 0, 60, 0, 0, 7),          # main tube
             occ.addCylinder(60, 0, 0, 18, 0, 0, 8.5),       # dew shield
             occ.addCone(-10, 0, 0, 10, 0, 0, 4.5, 7),       # rear cone
             occ.addCylinder(-22, 0, 0, 12, 0, 0, 4.5),      # focuser tube
             occ.addCylinder(-30, 0, 0, 8, 0, 0, 3.2)]       # drawtube
    # eyepiece lofted through circles of varying radius (a smooth sweep surface)
    wires = []
    for x, r in ((-29, 2.6), (-33, 3.6), (-38, 3.0), (-41, 3.8)):
        wires.append(occ.addCurveLoop([occ.addCircle(x, 0, 0, r, zAxis=[1, 0, 0])]))
    eye = [tt for d, tt in occ.addThruSections(wires, makeSolid=True, makeRuled=False) if d == 3][0]
    mount = occ.addBox(15, -4, -12, 22, 8, 6)
    ring = occ.addCylinder(22, 0, 0, 8, 0, 0, 8)
    dims = [(3, t) for t in parts] + [(3, eye), (3, mount), (3, ring)]
    body = _fuse(occ, dims)
    hollow = occ.addCylinder(64, 0, 0, 15, 0, 0, 7.2)
    return _cut(occ, body, [(3, hollow)])


def vase(occ, H=60.0, wall=1.6):
    """Vase: a revolved spline profile (belly, neck, flared lip) hollowed to a thin wall with a
    rounded rim."""
    outer = [(0, 0), (9, 0), (16, 12), (17, 24), (11, 40), (8, 50), (11, H)]
    p = [occ.addPoint(x, 0, z) for x, z in outer]
    rim_c = occ.addPoint(11 - wall / 2, 0, H)
    rim_top = occ.addPoint(11 - wall / 2, 0, H + wall / 2)
    top_in = occ.addPoint(11 - wall, 0, H)
    inner = [(8 - wall, 50), (11 - wall, 40), (17 - wall, 24), (16 - wall, 12), (9 - wall, wall)]
    pi_ = [top_in] + [occ.addPoint(x, 0, z) for x, z in inner]
    ax = occ.addPoint(0, 0, wall)
    curves = [occ.addLine(p[0], p[1]), occ.addSpline(p[1:]),
              occ.addCircleArc(p[-1], rim_c, rim_top), occ.addCircleArc(rim_top, rim_c, top_in),
              occ.addSpline(pi_), occ.addLine(pi_[-1], ax),
              occ.addLine(ax, p[0])]
    s = occ.addPlaneSurface([occ.addCurveLoop(curves)])
    return [tt for d, tt in occ.revolve([(2, s)], 0, 0, 0, 0, 0, 1, TAU) if d == 3][0]


STANDINS = {"buckle": buckle, "fighter": fighter, "gear": gear, "holder": holder, "latch": latch,
            "mixer": mixer, "raised": raised, "roller": roller, "sofa": sofa, "tap": tap,
            "telescope": telescope, "vase": vase}


def build_standin(name: str, n_triangles: int | None = None, tol: float = 0.05, **params):
    """Build the stand-in ``name`` and mesh it (default: its paper triangle count).

    Returns
    -------
    :class:`swfg.cad.CadMesh`
    """
    from ..cad import gmsh_session, mesh_current_model

    if name not in STANDINS:
        raise ValueError(f"unknown stand-in {name!r} (known: {', '.join(STANDINS)})")
    n = PAPER_TRIANGLES[name] if n_triangles is None else int(n_triangles)
    with gmsh_session(name) as gmsh:
        occ = gmsh.model.occ
        STANDINS[name](occ, **params)
        occ.synchronize()
        vols = gmsh.model.getEntities(3)
        if len(vols) != 1:
            raise RuntimeError(f"stand-in {name}: built {len(vols)} solids, expected one")
        # drop construction leftovers (points, wires) that are not part of the solid
        surfs = {t for d, t in gmsh.model.getBoundary(vols, combined=False, oriented=False) if d == 2}
        stray = [(d, t) for d in (0, 1, 2) for _, t in gmsh.model.getEntities(d)
                 if (d == 2 and t not in surfs) or (d < 2 and not _on_solid(gmsh, d, t, surfs))]
        if stray:
            occ.remove(stray)
            occ.synchronize()
        return mesh_current_model(gmsh, n, name=f"standin:{name}", tol=tol)


def _on_solid(gmsh, dim, tag, surfs) -> bool:
    up, _ = gmsh.model.getAdjacencies(dim, tag)
    if dim == 1:
        return any(u in surfs for u in up)
    return any(_on_solid(gmsh, 1, c, surfs) for c in up)
