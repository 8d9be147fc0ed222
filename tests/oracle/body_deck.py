"""pyNastran writes a missile body beam as a bulk-data deck (the independent writer of the
decks `[structure.missile.body] deck` reads):

    python body_deck.py BODY.json OUT.bdf UNITS SIZE

BODY.json holds the beam our TOML body is solved on: `nodes` (stations from the nose tip, m),
`ei` (N*m^2) and `mpl` (kg/m) per element, `masses` ([station, kg, kg*m^2] each, at a node).
Written along basic X (the nose at X = 0), Z up: GRID i+1 at (x, 0, 0); element e+1 between
grids e+1 and e+2 in three forms, cycling: a CBAR with orientation (0, 0, 1) (plane 1 the pitch
plane) on a PBAR of I1 = EI/E (I2 = 3 I1, a section that bends otherwise in yaw); a CBAR with
orientation (0, 1, 0) (plane 2 the pitch plane) on a PBAR of I2 = EI/E (I1 = 0.5 I2); a CBEAM
on a prismatic PBEAM (K1 = K2 = 0, shear-rigid) with G0 a grid above the axis. Where the
element's EI and mass are those of the cylinder (the last element's), a CBAR on one PBARL TUBE
(outer radius 0.125 m, wall 5 mm) whose MAT1 E and RHO give them. A = m / RHO with one MAT1
(E 7.1e10 Pa, NU 0.33, RHO 2800) for the PBAR and PBEAM. CONM2 (I22 the pitch inertia) at each
mass's grid, PARAM WTMASS and EIGRL outside the subset.

UNITS is `si`, or `in_lbf_s` (every value converted by the exact definitions, 1 in = 0.0254 m,
1 lbf = 4.4482216152605 N, masses in pounds-mass with PARAM,WTMASS,0.00259). SIZE is 8, 16 or
'double' (large field, D exponents).
"""

import json
import math
import sys

import pyNastran
from pyNastran.bdf.bdf import BDF
from pyNastran.bdf.case_control_deck import CaseControlDeck

IN = 0.0254
LBF = 4.4482216152605
WTMASS = 0.00259


def main():
    body = json.load(open(sys.argv[1]))
    out, units, size = sys.argv[2], sys.argv[3], sys.argv[4]
    if units == "si":
        length, force, mass, wtmass = 1.0, 1.0, 1.0, None
    else:
        # A mass in pounds-mass is WTMASS times lbf*s^2/in.
        length, force, wtmass = IN, LBF, WTMASS
        mass = LBF / IN * WTMASS
    stress = force / length ** 2
    density = mass / length ** 3
    m = BDF(debug=None)
    m.sol = 103
    m.executive_control_lines = ["SOL 103", "CEND"]
    m.case_control_deck = CaseControlDeck(["TITLE = missile body", "METHOD = 1", "BEGIN BULK"])
    if wtmass is not None:
        m.add_param("WTMASS", [wtmass])
    nodes = body["nodes"]
    n = len(nodes)
    for i, x in enumerate(nodes):
        m.add_grid(i + 1, [x / length, 0.0, 0.0])
    g0 = n + 1
    m.add_grid(g0, [nodes[0] / length, 0.0, 1.0 / length])
    young, nu, rho = 7.1e10, 0.33, 2800.0
    m.add_mat1(1, young / stress, None, nu, rho=rho / density)
    # The cylinder's tube: E and RHO from its EI and mass per length.
    ro, ri = 0.125, 0.120
    tube_i = math.pi * (ro ** 4 - ri ** 4) / 4.0
    tube_a = math.pi * (ro ** 2 - ri ** 2)
    ei_c, mpl_c = body["ei"][-1], body["mpl"][-1]
    m.add_mat1(2, ei_c / tube_i / stress, None, nu, rho=mpl_c / tube_a / density)
    tube = 1000
    m.add_pbarl(tube, 2, "TUBE", [ro / length, ri / length])
    for e, (ei, mpl) in enumerate(zip(body["ei"], body["mpl"])):
        eid, pid = e + 1, e + 1
        ends = [e + 1, e + 2]
        if ei == ei_c and mpl == mpl_c:
            m.add_cbar(eid, tube, ends, [0.0, 0.0, 1.0], None)
            continue
        i_pitch = ei / young / length ** 4
        area = mpl / rho / length ** 2
        form = e % 3
        if form == 0:
            m.add_pbar(pid, 1, A=area, i1=i_pitch, i2=3.0 * i_pitch, j=i_pitch)
            m.add_cbar(eid, pid, ends, [0.0, 0.0, 1.0], None)
        elif form == 1:
            m.add_pbar(pid, 1, A=area, i1=0.5 * i_pitch, i2=i_pitch, j=i_pitch)
            m.add_cbar(eid, pid, ends, [0.0, 1.0, 0.0], None)
        else:
            m.add_pbeam(pid, 1, [0.0], ["YES"], [area], [i_pitch], [2.0 * i_pitch], [0.0],
                        [i_pitch], k1=0.0, k2=0.0)
            m.add_cbeam(eid, pid, ends, None, g0)
    for k, (x, mk, ik) in enumerate(body["masses"]):
        node = min(range(n), key=lambda i: abs(nodes[i] - x))
        m.add_conm2(10000 + k, node + 1, mk / mass,
                    I=[0.0, 0.0, ik / (mass * length ** 2), 0.0, 0.0, 0.0])
    m.add_eigrl(1, nd=13)
    if size == "double":
        m.write_bdf(out, size=16, is_double=True)
    else:
        m.write_bdf(out, size=int(size))
    print(pyNastran.__version__)


if __name__ == "__main__":
    main()
