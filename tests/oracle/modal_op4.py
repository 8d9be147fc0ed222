"""pyNastran writes a modal model's matrices as Nastran would hand them over: MHH, BHH, KHH and
QHH in one OP4 file, from a pneuflutter model given as TOML arrays and a .qtab table.

    python modal_op4.py MODEL.toml OUT.op4 [in_lbf_s]

QHH is n rows by n columns per (Mach, k) pair, in the table's order (Mach blocks, k
increasing), the order the model file's `q_mach_k` lists. With `in_lbf_s` the matrices are
written in inches, pounds-force and seconds (generalized mass, damping and stiffness in lbf·in,
QHH in in³), the way a model built in that system comes out of Nastran.
"""

import sys
import tomllib
from pathlib import Path

import numpy as np
from pyNastran.op4.op4 import write_op4

NM_PER_LBF_IN = 4.4482216152605 * 0.0254
M3_PER_IN3 = 0.0254 ** 3


def qtab(path):
    """(machs, ks, matrices) of a .qtab (format versions 1 and 2)."""
    words = []
    for line in Path(path).read_text().splitlines():
        line = line.split("#")[0].strip()
        if line:
            words.append(line.split())
    version = words[0][1]
    i = 1
    machs = []
    if version == "1":
        machs.append(float(words[i][1]))
        i += 1
    semichord = float(words[i][1])
    n = int(words[i + 1][1])
    i += 2
    blocks = []  # (mach, k, Q)
    mach = machs[0] if machs else None
    while words[i][0] != "end":
        if words[i][0] == "mach":
            mach = float(words[i][1])
            i += 1
            continue
        k = float(words[i][1])
        rows = []
        for r in range(n):
            v = [float(x) for x in words[i + 1 + r]]
            rows.append([complex(v[2 * j], v[2 * j + 1]) for j in range(n)])
        blocks.append((mach, k, np.array(rows)))
        i += 1 + n
    return semichord, n, blocks


def main(model, out, units="si"):
    m = tomllib.loads(Path(model).read_text())
    s = m["structure"]["modal"]
    n = len(s["mode_names"])
    mass = np.array(s["mass"], dtype=float)
    stiffness = np.array(s["stiffness"], dtype=float)
    damping = np.array(s.get("damping", np.zeros((n, n))), dtype=float)
    _, nq, blocks = qtab(Path(model).parent / m["aerodynamics"]["q_table"])
    assert nq == n
    qhh = np.hstack([q for (_, _, q) in blocks])
    if units == "in_lbf_s":
        mass, stiffness, damping = (x / NM_PER_LBF_IN for x in (mass, stiffness, damping))
        qhh = qhh / M3_PER_IN3
    matrices = {"MHH": (1, mass), "BHH": (1, damping), "KHH": (1, stiffness), "QHH": (2, qhh)}
    write_op4(out, matrices, name_order=["MHH", "BHH", "KHH", "QHH"], is_binary=False)
    pairs = ", ".join("[%r, %r]" % (mach, k) for (mach, k, _) in blocks)
    print("q_mach_k = [%s]" % pairs)


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4):
        raise SystemExit(__doc__)
    main(*sys.argv[1:])
