"""pyNastran writes a fin's plate mesh as a SOL 103 bulk-data deck (the independent writer of
the decks `[structure.nastran]` reads):

    python deck_fin.py MESH.json OUT.bdf SIZE

MESH.json holds the mesh our TOML fin's modes are computed on: `grids` ([x, y] per node, m),
`quads` (0-based node indices, counter-clockwise), `sections` ([t, E, nu, rho] per quad),
`root` (0-based root nodes), `hinge` ([x, y] of the hinge line's grid), `spring` (N*m/rad) and
`inertia` (kg*m^2) on the pitch, `modes`. Written: GRID i+1 at (x, y, 0) (PS 126 off the root:
bending only), CQUAD4 e+1, one PSHELL (MID1 = MID2 = MID3, TS/T = 5/6) and one MAT1 (E, nu,
rho; G blank) per distinct section, the hinge grid n+1 with RBE2 123456 to the root grids and
SPC1 12346 on it (its R2 is the pitch), CELAS2 / CONM2 on R2 when not zero, EIGRL. SIZE is 8
(small field), 16 (large field) or 'double' (large field, D exponents).

Optional keys: `point_masses` ([node, kg, dx, dy] each: a CONM2 at the node with an offset in
the plane) and `units` ({"length": l, "force": f, "mass":
m, "wtmass": w or null}: every value written in that system, lengths divided by l metres,
forces by f newtons, masses by m kilograms, or with WTMASS by m * w (a deck whose masses are
pounds-mass), with PARAM,WTMASS,w).
"""

import json
import sys

import pyNastran
from pyNastran.bdf.bdf import BDF
from pyNastran.bdf.case_control_deck import CaseControlDeck


def main():
    mesh = json.load(open(sys.argv[1]))
    out, size = sys.argv[2], sys.argv[3]
    m = BDF(debug=None)
    m.sol = 103
    m.executive_control_lines = ["SOL 103", "CEND"]
    m.case_control_deck = CaseControlDeck(["TITLE = deck fin", "SPC = 1", "METHOD = 1", "BEGIN BULK"])
    units = mesh.get("units") or {"length": 1.0, "force": 1.0, "mass": 1.0, "wtmass": None}
    ell, force = units["length"], units["force"]
    mass = units["mass"] * (units["wtmass"] or 1.0)
    if units["wtmass"] is not None:
        m.add_param("WTMASS", [units["wtmass"]])
    root = set(mesh["root"])
    n = len(mesh["grids"])
    for i, (x, y) in enumerate(mesh["grids"]):
        m.add_grid(i + 1, [x / ell, y / ell, 0.0], ps="" if i in root else "126")
    pids = {}
    mids = {}
    for e, (quad, sec) in enumerate(zip(mesh["quads"], mesh["sections"])):
        t, young, nu, rho = sec
        t, young, rho = t / ell, young / (force / ell ** 2), rho / (mass / ell ** 3)
        mat = (young, nu, rho)
        if mat not in mids:
            mids[mat] = len(mids) + 1
            m.add_mat1(mids[mat], young, None, nu, rho=rho)
        key = (t, mids[mat])
        if key not in pids:
            pids[key] = len(pids) + 1
            mid = mids[mat]
            m.add_pshell(pids[key], mid1=mid, t=t, mid2=mid, twelveIt3=1.0, mid3=mid,
                         tst=5.0 / 6.0)
        m.add_cquad4(e + 1, pids[key], [k + 1 for k in quad])
    hx, hy = mesh["hinge"]
    h = n + 1
    m.add_grid(h, [hx / ell, hy / ell, 0.0])
    m.add_rbe2(len(mesh["quads"]) + 1, h, "123456", [k + 1 for k in mesh["root"]])
    m.add_spc1(1, "12346", [h])
    if mesh["spring"] != 0.0:
        # pyNastran 1.4.1 writes a CELAS2 in small field whatever SIZE (K to 7 digits).
        m.add_celas2(len(mesh["quads"]) + 2, mesh["spring"] / (force * ell), [h, 0], c1=5, c2=0)
    if mesh["inertia"] != 0.0:
        m.add_conm2(len(mesh["quads"]) + 3, h, 0.0,
                    I=[0.0, 0.0, mesh["inertia"] / (mass * ell ** 2), 0.0, 0.0, 0.0])
    eid = len(mesh["quads"]) + 4
    for node, kg, dx, dy in mesh.get("point_masses", []):
        m.add_conm2(eid, node + 1, kg / mass, X=[dx / ell, dy / ell, 0.0])
        eid += 1
    m.add_eigrl(1, nd=mesh["modes"])
    if size == "double":
        m.write_bdf(out, size=16, is_double=True)
    else:
        m.write_bdf(out, size=int(size))
    print(pyNastran.__version__)


if __name__ == "__main__":
    main()
