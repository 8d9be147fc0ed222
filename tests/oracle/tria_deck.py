"""pyNastran splits a deck's CQUAD4 into CTRIA3 (the independent writer of the triangle decks
`[structure.nastran]` reads):

    python tria_deck.py IN.bdf OUT.bdf EVERY

Every CQUAD4 whose id is a multiple of EVERY (1: all) becomes two CTRIA3 on its grids, ids
10000 + 2 e and 10000 + 2 e + 1, of the same property: (G1, G2, G3) and, for an odd e, the
clockwise (G1, G4, G3) (the same element), else (G1, G3, G4). Written in large field; prints the
number of quads split.
"""

import sys

from pyNastran.bdf.bdf import read_bdf


def main():
    src, out, every = sys.argv[1], sys.argv[2], int(sys.argv[3])
    m = read_bdf(src, debug=None, xref=False)
    split = 0
    for e in sorted(m.elements):
        q = m.elements[e]
        if q.type != "CQUAD4" or e % every != 0:
            continue
        g1, g2, g3, g4 = q.nodes
        second = [g1, g4, g3] if e % 2 == 1 else [g1, g3, g4]
        del m.elements[e]
        for k, tri in enumerate([[g1, g2, g3], second]):
            m.add_ctria3(10000 + 2 * e + k, q.pid, tri)
        split += 1
    m.write_bdf(out, size=16)
    print(split)


if __name__ == "__main__":
    main()
