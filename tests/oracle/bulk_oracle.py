"""pyNastran writes bulk-data decks of the structural subset and dumps what it reads back:

    python bulk_oracle.py OUTDIR

One model (executive and case control, CORD2R systems chained to basic, a CORD2C, a CORD2S
defined in it and a CORD2R defined in that (grids in each), GRIDs in and with
displacements in those systems, CQUAD4, CTRIA3, CBAR, CBEAM, CONM2, CELAS2, RBE2, SPC1 with a
THRU range, SPC, PSHELL, PBAR, PBARL ROD/TUBE/BAR/BOX/I, PBEAM (prismatic), MAT1, and cards outside the subset:
PARAM, EIGRL) written by pyNastran as OUTDIR/FMT/main.bdf with the properties and materials in
OUTDIR/FMT/sub/props.bdf, read by an INCLUDE; FMT is `small` (8-character fields), `plus` (the
same with explicit `+` continuation markers), `large` (16-character `*` fields), `double`
(large field, `D` exponents) and `free` (comma-separated, pyNastran's 16-character reals).
pyNastran reads each main deck back (`read_bdf`, the coordinate systems cross-referenced) and
OUTDIR/FMT/dump.json holds what it understood: every real as IEEE-754 bits in hex, every GRID
also in basic (`get_position`), every CORD2R's origin and axes in basic. The PBARL area and
inertias are pyNastran's (`Area`, `I11`, `I22`, `I12`; pyNastran 1.4.1 has none for a PBARL
`I`) and also computed here by integrating the section's rectangles (`sections`).
"""

import json
import math
import random
import struct
import sys
from pathlib import Path

import pyNastran
from pyNastran.bdf.bdf import BDF, read_bdf
from pyNastran.bdf.field_writer_16 import print_float_16


def bits(x):
    return struct.pack(">d", float(x)).hex()


def model():
    rnd = random.Random(17)
    r = lambda lo=-2.0, hi=2.0: rnd.uniform(lo, hi)
    m = BDF(debug=None)
    m.sol = 103
    m.executive_control_lines = ["SOL 103", "CEND"]
    m.case_control_deck = None
    m.add_cord2r(1, [0.5, -0.25, 1.0], [0.5, -0.25, 2.0], [1.5, 0.75, 1.0])
    m.add_cord2r(2, [r(), r(), r()], [r(), r(), r() + 3.0], [r() + 3.0, r(), r()], rid=1)
    m.add_cord2r(3, [r(), r(), r()], [r() + 3.0, r(), r()], [r(), r() + 3.0, r()], rid=2)
    # Curvilinear systems: a CORD2C in basic, a CORD2S defined in it (its points cylindrical),
    # a CORD2R defined in the spherical one; grids 21-26 in the three.
    m.add_cord2c(4, [0.3, -0.2, 0.1], [0.3, -0.2, 1.1], [1.3, 0.6, 0.1])
    m.add_cord2s(5, [1.5, 30.0, 0.5], [1.5, 30.0, 2.5], [2.5, 75.0, 0.5], rid=4)
    m.add_cord2r(6, [2.0, 40.0, 70.0], [2.0, 60.0, 70.0], [3.0, 40.0, 20.0], rid=5)
    for nid, cp in zip(range(21, 27), [4, 5, 6, 4, 5, 6]):
        m.add_grid(nid, [rnd.uniform(0.5, 2.0), rnd.uniform(-170.0, 170.0), rnd.uniform(5.0, 175.0)],
                   cp=cp)
    for nid in range(1, 21):
        m.add_grid(nid, [r(-1.0, 1.0) * 10 ** rnd.randint(-3, 2) for _ in range(3)],
                   cp=nid % 4, cd=(nid // 4) % 4, ps="" if nid % 5 else "345", seid=0)
    m.add_cquad4(1, 10, [1, 2, 3, 4])
    m.add_cquad4(2, 10, [2, 5, 6, 3], theta_mcid=30.5, zoffset=0.01, tflag=1,
                 T1=1.1, T2=0.9, T3=1.0, T4=1.2)
    m.add_cquad4(3, 11, [5, 7, 8, 6], theta_mcid=2)
    m.add_ctria3(4, 10, [7, 9, 8])
    m.add_ctria3(5, 11, [9, 10, 8], theta_mcid=-12.25, zoffset=-0.002, T1=0.2, T2=0.3, T3=0.4)
    m.add_cbar(6, 20, [11, 12], [0.0, 1.0, 0.25], None)
    m.add_cbar(7, 21, [12, 13], None, 1, offt="GOO", pa=4, pb=56,
               wa=[0.01, -0.02, 0.003], wb=[-0.1, 0.2, 0.3])
    m.add_cbar(8, 22, [13, 14], [1.0, 0.0, 1.0], None)
    m.add_cbar(9, 23, [14, 15], [0.0, 0.0, 1.0], None)
    m.add_cbar(10, 24, [15, 16], [0.5, 0.5, 0.0], None)
    m.add_cbeam(11, 25, [16, 17], [0.3, -1.0, 0.2], None, offt="BGG", pa=123, pb=0,
                wa=[0.0, 0.1, 0.0], wb=[0.0, 0.0, -0.1])
    m.add_cbeam(12, 31, [17, 18], None, 20, bit=None)
    m.add_conm2(13, 19, 2.5, cid=0, X=[0.1, 0.2, -0.3], I=[1.0, 0.01, 2.0, 0.02, 0.03, 3.0])
    m.add_conm2(14, 20, 0.125, cid=-1, X=[0.0, 0.05, 0.0])
    m.add_conm2(15, 18, 1.75, cid=3)
    m.add_celas2(16, 1.5e6, [19, 20], c1=3, c2=3, ge=0.02, s=1.0)
    m.add_celas2(17, 2.25e4, [19, None], c1=5)
    m.add_rbe2(18, 1, "123456", [2, 3, 4])
    m.add_rbe2(19, 5, "12", [6, 7, 8, 9], alpha=1.2e-5)
    m.add_spc1(100, "123", [1, 2, 3, 4, 5, 6, 7, 9])
    m.add_spc1(100, "456", [10])
    m.add_spc(101, [11, 12], ["1", "26"], [0.0, 0.001])
    m.add_param("POST", -1)
    m.add_param("WTMASS", 0.00259)
    m.add_eigrl(1, nd=10)
    props = BDF(debug=None)
    props.add_pshell(10, mid1=1, t=0.003, mid2=1, mid3=1)
    props.add_pshell(11, mid1=2, t=0.0015, mid2=2, twelveIt3=0.9, mid3=3, tst=0.8, nsm=0.25,
                     z1=-0.001, z2=0.002, mid4=1)
    props.add_pbar(20, 1, A=1.5e-4, i1=2.5e-9, i2=3.5e-9, i12=1.0e-10, j=4.0e-9, nsm=0.1,
                   c1=0.01, c2=0.02, d1=-0.01, d2=0.02, e1=-0.01, e2=-0.02, f1=0.01, f2=-0.02,
                   k1=0.85, k2=0.75)
    props.add_pbarl(21, 1, "ROD", [0.0125])
    props.add_pbarl(22, 2, "TUBE", [0.02, 0.015], nsm=0.3)
    props.add_pbarl(23, 3, "BAR", [0.03, 0.012])
    props.add_pbarl(24, 1, "BOX", [0.05, 0.04, 0.003, 0.004])
    props.add_pbarl(25, 2, "I", [0.1, 0.06, 0.05, 0.004, 0.006, 0.005])
    props.add_pbeam(30, 1, [0.0], ["YES"], [1.5e-4], [2.5e-9], [3.5e-9], [1e-10], [4e-9], [0.1])
    props.add_pbeam(31, 2, [0.0, 1.0], ["YES", "YES"], [2.5e-4] * 2, [3.5e-9] * 2, [4.5e-9] * 2,
                    [0.0] * 2, [5e-9] * 2, [0.0] * 2, c1=[0.01] * 2, c2=[0.02] * 2,
                    d1=[-0.01] * 2, f2=[0.03] * 2, k1=0.8, k2=0.7)
    props.add_mat1(1, 7.1e10, None, 0.33, rho=2810.0, a=2.3e-5, tref=20.0, ge=0.01)
    props.add_mat1(2, 2.1e11, 8.0e10, None, rho=7850.0)
    props.add_mat1(3, None, 2.6e10, 0.3, St=4e8, Sc=3e8, Ss=2e8, mcsid=1)
    props.add_mat1(4, 1.0e9, 3.5e8, 0.31)
    return m, props


def cards_of(m):
    out = [c for cid, c in m.coords.items() if cid != 0]
    out += list(m.nodes.values()) + list(m.elements.values())
    out += list(m.rigid_elements.values()) + list(m.masses.values())
    out += [c for cs in m.spcs.values() for c in cs]
    out += list(m.params.values()) + list(m.methods.values())
    out += list(m.properties.values()) + list(m.materials.values())
    return out


def free(card):
    """A card in free field: pyNastran's fields, reals as its 16-character form, 8 per line,
    each continuation a line with a blank first field."""
    fields = card.repr_fields()
    while fields and fields[-1] is None:
        fields.pop()

    def text(v):
        if v is None:
            return ""
        if isinstance(v, float):
            return print_float_16(v).strip()
        return str(v)

    name, data = fields[0], [text(v) for v in fields[1:]]
    lines = []
    for i in range(0, max(len(data), 1), 8):
        lines.append(",".join([name if i == 0 else ""] + data[i:i + 8]))
    return "\n".join(lines) + "\n"


def plus_markers(text):
    """Small-field text with explicit `+` continuation markers (columns 73-80 of a line and
    1-8 of its continuation)."""
    lines = text.splitlines()
    out = []
    n = 0
    for i, line in enumerate(lines):
        if out and line.startswith("        ") and line.strip() and not out[-1].startswith("$"):
            n += 1
            out[-1] = out[-1].ljust(72) + f"+C{n}"
            line = f"+C{n}".ljust(8) + line[8:]
        out.append(line)
    return "\n".join(out) + "\n"


HEAD = "SOL 103\nCEND\nTITLE = pyNastran deck\nSUBCASE 1\n  METHOD = 1\n  SPC = 100\nBEGIN BULK\n"


def write(m, props, fmt, d):
    (d / "sub").mkdir(parents=True, exist_ok=True)
    if fmt == "free":
        body = "".join(free(c) for c in cards_of(m) if c not in cards_of(props))
        inc = "".join(free(c) for c in cards_of(props))
    else:
        size, dbl = {"small": (8, False), "plus": (8, False), "large": (16, False),
                     "double": (16, True)}[fmt]
        body = "".join(c.write_card(size, dbl) for c in cards_of(m))
        inc = "".join(c.write_card(size, dbl) for c in cards_of(props))
        if fmt == "plus":
            body, inc = plus_markers(body), plus_markers(inc)
    (d / "sub" / "props.bdf").write_text(inc)
    (d / "main.bdf").write_text(HEAD + body + "INCLUDE 'sub/props.bdf'\nENDDATA\n")


def sections(kind, d):
    """Area, I1, I2 of a PBARL section by its rectangles (y up, z across; I1 about z)."""
    if kind in ("ROD", "TUBE"):
        ro, ri = d[0], (d[1] if kind == "TUBE" else 0.0)
        a = math.pi * (ro ** 2 - ri ** 2)
        i = math.pi * (ro ** 4 - ri ** 4) / 4
        return a, i, i
    if kind == "BAR":
        rects = [(0, 0, d[0], d[1])]
    elif kind == "BOX":
        b, h, t1, t2 = d
        rects = [(0, 0, b, t1), (0, h - t1, b, t1), (0, t1, t2, h - 2 * t1),
                 (b - t2, t1, t2, h - 2 * t1)]
    elif kind == "I":
        h, a, b, tw, ta, tb = d
        rects = [(-a / 2, 0, a, ta), (-tw / 2, ta, tw, h - ta - tb), (-b / 2, h - tb, b, tb)]
    area = sum(w * t for (_, _, w, t) in rects)
    yc = sum(w * t * (y + t / 2) for (_, y, w, t) in rects) / area
    zc = sum(w * t * (z + w / 2) for (z, _, w, t) in rects) / area
    i1 = sum(w * t ** 3 / 12 + w * t * (y + t / 2 - yc) ** 2 for (_, y, w, t) in rects)
    i2 = sum(t * w ** 3 / 12 + w * t * (z + w / 2 - zc) ** 2 for (z, _, w, t) in rects)
    return area, i1, i2


def opt(v):
    return None if v is None else bits(v)


def dump(path):
    back = read_bdf(str(path), xref=False, debug=None)
    back.cross_reference(xref_elements=False, xref_properties=False, xref_masses=False,
                         xref_materials=False, xref_loads=False, xref_constraints=False,
                         xref_aero=False, xref_sets=False, xref_optimization=False)
    out = {"pyNastran": pyNastran.__version__, "card_count": back.card_count,
           "reject_count": back.reject_count}
    out["coords"] = {str(cid): {"rid": c.rid, "origin": [bits(v) for v in c.origin],
                                "axes": [[bits(v) for v in e] for e in (c.i, c.j, c.k)]}
                     for cid, c in back.coords.items() if cid != 0}
    out["grids"] = {str(n.nid): {"cp": n.cp, "cd": n.cd, "ps": n.ps, "seid": n.seid,
                                 "xyz": [bits(v) for v in n.xyz],
                                 "basic": [bits(v) for v in n.get_position()]}
                    for n in back.nodes.values()}
    el = {}
    for e in back.elements.values():
        x = {"type": e.type}
        if e.type in ("CQUAD4", "CTRIA3"):
            tm = e.theta_mcid
            x.update(pid=e.pid, nids=e.node_ids, zoffs=bits(e.zoffset), tflag=e.tflag,
                     theta=bits(tm) if isinstance(tm, float) else None,
                     mcid=tm if isinstance(tm, int) else None,
                     t=[opt(t) for t in (e.T1, e.T2, e.T3) + ((e.T4,) if e.type == "CQUAD4" else ())])
        elif e.type in ("CBAR", "CBEAM"):
            x.update(pid=e.pid, nids=e.node_ids, g0=e.g0,
                     x=None if e.x is None else [bits(v) for v in e.x],
                     offt=e.offt, bit=opt(getattr(e, "bit", None)), pa=e.pa, pb=e.pb,
                     wa=[bits(v) for v in e.wa], wb=[bits(v) for v in e.wb])
        elif e.type == "CELAS2":
            x.update(k=bits(e.k), nids=e.nodes, c1=e.c1, c2=e.c2, ge=bits(e.ge), s=bits(e.s))
        el[str(e.eid)] = x
    out["elements"] = el
    out["masses"] = {str(e.eid): {"nid": e.nid, "cid": e.cid, "mass": bits(e.mass),
                                  "X": [bits(v) for v in e.X],
                                  "I": [bits(v) for v in e.I]} for e in back.masses.values()}
    out["rbe2"] = {str(e.eid): {"gn": e.gn, "cm": e.cm, "gm": e.Gmi, "alpha": bits(e.alpha),
                                "tref": bits(e.tref)} for e in back.rigid_elements.values()}
    out["spc1"] = [{"sid": c.conid, "components": c.components, "nodes": c.node_ids}
                   for cs in back.spcs.values() for c in cs if c.type == "SPC1"]
    out["spc"] = [{"sid": c.conid, "nodes": c.node_ids, "components": c.components,
                   "enforced": [bits(v) for v in c.enforced]}
                  for cs in back.spcs.values() for c in cs if c.type == "SPC"]
    props = {}
    for p in back.properties.values():
        if p.type == "PSHELL":
            props[str(p.pid)] = {"type": p.type, "mid1": p.mid1, "t": opt(p.t), "mid2": p.mid2,
                                 "twelveIt3": bits(p.twelveIt3), "mid3": p.mid3,
                                 "tst": bits(p.tst), "nsm": bits(p.nsm), "z1": opt(p.z1),
                                 "z2": opt(p.z2), "mid4": p.mid4}
        elif p.type == "PBAR":
            props[str(p.pid)] = {"type": p.type, "mid": p.mid, "A": bits(p.A), "i1": bits(p.i1),
                                 "i2": bits(p.i2), "i12": bits(p.i12), "j": bits(p.j),
                                 "nsm": bits(p.nsm),
                                 "cdef": [bits(v) for v in (p.c1, p.c2, p.d1, p.d2, p.e1, p.e2,
                                                            p.f1, p.f2)],
                                 "k1": opt(p.k1), "k2": opt(p.k2)}
        elif p.type == "PBEAM":
            props[str(p.pid)] = {"type": p.type, "mid": p.mid, "A": bits(p.A[0]),
                                 "i1": bits(p.i1[0]), "i2": bits(p.i2[0]),
                                 "i12": bits(p.i12[0]), "j": bits(p.j[0]),
                                 "nsm": bits(p.nsm[0]),
                                 "cdef": [bits(v[0]) for v in (p.c1, p.c2, p.d1, p.d2, p.e1,
                                                               p.e2, p.f1, p.f2)],
                                 "k1": bits(p.k1), "k2": bits(p.k2)}
        elif p.type == "PBARL":
            a, i1, i2 = sections(p.Type, p.dim)
            try:
                own = [bits(p.Area()), bits(p.I11()), bits(p.I22()), bits(p.I12())]
            except NotImplementedError:  # pyNastran 1.4.1 has no PBARL I inertias
                own = None
            props[str(p.pid)] = {"type": p.type, "mid": p.mid, "group": p.group,
                                 "Type": p.Type, "dim": [bits(v) for v in p.dim],
                                 "nsm": bits(p.nsm), "pynastran": own,
                                 "rect": [bits(a), bits(i1), bits(i2)]}
    out["properties"] = props
    out["mat1"] = {str(m.mid): {k: bits(getattr(m, k)) for k in
                                ("e", "g", "nu", "rho", "a", "tref", "ge", "St", "Sc", "Ss")}
                   | {"mcsid": m.mcsid} for m in back.materials.values()}
    return out


def main(outdir):
    m, props = model()
    for fmt in ("small", "plus", "large", "double", "free"):
        d = Path(outdir) / fmt
        write(m, props, fmt, d)
        (d / "dump.json").write_text(json.dumps(dump(d / "main.bdf"), indent=1))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
