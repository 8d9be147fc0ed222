"""pyNastran as the independent party of pneuflutter's OP4 reader and writer.

    python op4_oracle.py write DIR   pyNastran writes OP4 files of known NumPy matrices in every
                                     storage it writes (text: real/complex, single/double,
                                     dense/sparse; its binary writer is broken in 1.4.1, so the
                                     binary files are built here from the format's record layout
                                     with `struct` and pyNastran reads each back to check them);
                                     DIR/expected.json lists every file, matrix and value bits.
    python op4_oracle.py dump LIST OUT
                                     pyNastran reads the files of LIST (JSON: [{file, name}];
                                     a .npy file is read by NumPy) and writes their matrices'
                                     value bits to OUT (JSON).

Values travel as the hexadecimal bits of IEEE doubles (single-precision values as the double
of the float32), so nothing is rounded on the way.
"""

import json
import struct
import sys
from pathlib import Path

import numpy as np
import scipy.sparse as sp
import pyNastran
from pyNastran.op4.op4 import read_op4, write_op4


def bits(values):
    """Hex strings of the IEEE double bits of `values` (a 1-D float array)."""
    return ["%016x" % b for b in np.asarray(values, dtype="<f8").view("<u8")]


def entry(path, name, a, precision):
    """expected.json's record of matrix `a` (dense ndarray) stored in `path`."""
    col_major = np.asarray(a).flatten(order="F")
    complex_ = np.iscomplexobj(a)
    re = col_major.real.astype(np.float64)
    im = col_major.imag.astype(np.float64) if complex_ else np.zeros_like(re)
    return {
        "file": str(path),
        "name": name,
        "nrows": int(a.shape[0]),
        "ncols": int(a.shape[1]),
        "complex": bool(complex_),
        "precision": precision,
        "re": bits(re),
        "im": bits(im),
    }


def matrices():
    """Known matrices: random values with zeros (null columns, gaps, a zero first row)."""
    rng = np.random.default_rng(17)
    nrows, ncols = 7, 6
    mask = rng.random((nrows, ncols)) < 0.55
    mask[:, 2] = False  # a null column
    mask[0, :] = False  # strings never start at row 1
    re = np.where(mask, rng.standard_normal((nrows, ncols)) * 10.0 ** rng.integers(-8, 9, (nrows, ncols)), 0.0)
    im = np.where(mask, rng.standard_normal((nrows, ncols)), 0.0)
    # Complex columns of one string each: pyNastran 1.4.1's binary reader of complex sparse
    # columns reads one string per column (it takes later string headers for values).
    runs = np.zeros((nrows, ncols), dtype=bool)
    for j, (first, count) in enumerate([(1, 3), (0, 0), (2, 5), (6, 1), (3, 2), (1, 6)]):
        runs[first:first + count, j] = True
    cx_runs = np.where(runs, re + 1j * im + 0.5 + 0.25j, 0.0)
    return re, re + 1j * im, cx_runs


def write_binary(path, name, a, precision, storage, endian):
    """A binary OP4 of `a` from the record layout: Fortran records framed by their length;
    a header (ncols, nrows, form, type, 8-character name), one record per non-null column
    (icol, irow, nw, data) and the closing column ncols + 1."""
    complex_ = np.iscomplexobj(a)
    single = precision == "single"
    real_fmt = "f" if single else "d"
    wpr = 1 if single else 2  # words per real
    per_entry = 2 if complex_ else 1
    mtype = (3 if complex_ else 1) + (0 if single else 1)
    nrows, ncols = a.shape
    out = bytearray()

    def record(payload):
        out.extend(struct.pack(endian + "i", len(payload)))
        out.extend(payload)
        out.extend(struct.pack(endian + "i", len(payload)))

    def vals(col, first, count):
        flat = []
        for i in range(first, first + count):
            z = col[i]
            flat.extend([z.real, z.imag] if complex_ else [z.real])
        return struct.pack(endian + "%d%s" % (len(flat), real_fmt), *flat)

    header_rows = -nrows if storage == "bigmat" else nrows
    record(struct.pack(endian + "4i8s", ncols, header_rows, 2, mtype, ("%-8s" % name).encode()))
    for j in range(ncols):
        col = a[:, j]
        nz = [i for i in range(nrows) if col[i] != 0]
        if not nz:
            continue
        if storage == "dense":
            first, last = nz[0], nz[-1]
            count = last - first + 1
            payload = struct.pack(endian + "3i", j + 1, first + 1, count * per_entry * wpr) + vals(col, first, count)
        else:
            runs = []
            for i in nz:
                if runs and runs[-1][0] + runs[-1][1] == i:
                    runs[-1][1] += 1
                else:
                    runs.append([i, 1])
            data = bytearray()
            for first, count in runs:
                words = count * per_entry * wpr
                if storage == "bigmat":
                    data.extend(struct.pack(endian + "2i", words + 1, first + 1))
                else:
                    data.extend(struct.pack(endian + "i", first + 1 + 65536 * (words + 1)))
                data.extend(vals(col, first, count))
            payload = struct.pack(endian + "3i", j + 1, 0, len(data) // 4) + bytes(data)
        record(payload)
    record(struct.pack(endian + "3i", ncols + 1, 1, wpr) + struct.pack(endian + real_fmt, 1.0))
    Path(path).write_bytes(bytes(out))


def dense(m):
    data = m.data
    return data.toarray() if sp.issparse(data) else np.asarray(data)


def write(outdir):
    outdir = Path(outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    re, cx, cx_runs = matrices()
    expected = []
    for kind, base in (("r", re), ("c", cx)):
        for precision in ("single", "double"):
            if kind == "r":
                a = base.astype(np.float32 if precision == "single" else np.float64)
            else:
                a = base.astype(np.complex64 if precision == "single" else np.complex128)
            p = precision[0]
            # pyNastran's own text writer, dense (ndarray) and sparse (coo_matrix).
            for storage, data in (("dense", a), ("sparse", sp.coo_matrix(a))):
                name = "%s%s%s" % (kind.upper(), p.upper(), storage[0].upper())
                path = outdir / ("pyn_text_%s%s_%s.op4" % (kind, p, storage))
                write_op4(str(path), {name: (2, data)}, is_binary=False)
                expected.append(entry(path, name, a, precision))
            # Binary, from the record layout, both byte orders; pyNastran must read it back
            # (complex sparse: the one-string-per-column matrix it reads, and the general one
            # unchecked by it, its string headers being those of the checked real files).
            variants = [("dense", a, True), ("sparse", a, kind == "r"), ("bigmat", a, kind == "r")]
            if kind == "c":
                runs = cx_runs.astype(a.dtype)
                variants += [("sparse1", runs, True), ("bigmat1", runs, True)]
            for storage, m, check in variants:
                for endian, tag in (("<", "le"), (">", "be")):
                    name = "B%s%s%s%s" % (kind.upper(), p.upper(), storage[0].upper(), storage[-1] if storage[-1] == "1" else "")
                    path = outdir / ("struct_%s_%s%s_%s.op4" % (tag, kind, p, storage))
                    write_binary(path, name, m, precision, storage.rstrip("1"), endian)
                    if check:
                        back = dense(read_op4(str(path))[name])
                        if not np.array_equal(back, m):
                            raise SystemExit("pyNastran reads %s differently from what was written" % path)
                    expected.append(entry(path, name, m, precision))
    # Several matrices in one file, chosen by name.
    path = outdir / "pyn_text_many.op4"
    many = {"MHH": re[:5, :5].T @ re[:5, :5] + np.eye(5), "KHH": re[:4, :4], "QHH": cx[:, :5]}
    write_op4(str(path), {k: (2, v) for k, v in many.items()}, name_order=["MHH", "KHH", "QHH"], is_binary=False)
    for k, v in many.items():
        expected.append(entry(path, k, v, "double"))
    (outdir / "expected.json").write_text(json.dumps({"pyNastran": pyNastran.__version__, "matrices": expected}))


def dump(listing, out):
    result = []
    for item in json.loads(Path(listing).read_text()):
        if item["file"].endswith(".npy"):
            # A NumPy array (pneuflutter's CSV/.npy export), for comparison with an OP4 matrix.
            a = np.load(item["file"])
            e = entry(item["file"], item["name"], a, "double")
        else:
            m = read_op4(item["file"])[item["name"]]
            a = dense(m)
            e = entry(item["file"], item["name"], a, "double")
            e["form"] = int(m.form)
        e["dtype"] = str(a.dtype)
        result.append(e)
    Path(out).write_text(json.dumps({"pyNastran": pyNastran.__version__, "matrices": result}))


if __name__ == "__main__":
    if len(sys.argv) == 3 and sys.argv[1] == "write":
        write(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "dump":
        dump(sys.argv[2], sys.argv[3])
    else:
        raise SystemExit(__doc__)
