"""pyNastran writes the aerodynamic cards of a bulk-data deck for a pneuflutter model's table:

    python mkaero_deck.py MODEL.toml OUT.bdf

MKAERO1 cards (one Mach, up to 8 reduced frequencies each, in the table's order) and an AERO
card with REFC = 2 x the table's semichord; prints the (Mach, k) pairs in the order of
pyNastran's own `mklist()` (JSON), the order pneuflutter must read them in.
"""

import json
import sys
import tomllib
from pathlib import Path

from pyNastran.bdf.bdf import BDF, read_bdf

from modal_op4 import qtab


def main(model, out):
    m = tomllib.loads(Path(model).read_text())
    semichord, _, blocks = qtab(Path(model).parent / m["aerodynamics"]["q_table"])
    deck = BDF(debug=None)
    deck.add_aero(velocity=1.0, cref=2.0 * semichord, rho_ref=1.225)
    machs = sorted({mach for (mach, _, _) in blocks})
    for mach in machs:
        ks = [k for (mm, k, _) in blocks if mm == mach]
        for i in range(0, len(ks), 8):
            deck.add_mkaero1([mach], ks[i:i + 8])
    deck.write_bdf(out)
    back = read_bdf(out, xref=False, debug=None)
    pairs = [p for card in back.mkaeros for p in card.mklist()]
    print(json.dumps({"mach_k": pairs, "refc": back.aero.cref}))


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
