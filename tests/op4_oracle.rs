//! OP4 against an independent reader and writer: pyNastran 1.4.1 (PyPI, pinned in
//! `tests/oracle/requirements.txt`, installed into `target/oracle-venv` by the test set-up).
//!
//! - pyNastran writes text OP4 files of known NumPy matrices in every storage it writes (real /
//!   complex, single / double, dense / sparse, several matrices per file); binary files are
//!   built by the oracle script from the record layout with `struct` (pyNastran 1.4.1's binary
//!   writer fails on every matrix) in both byte orders, dense / sparse / BIGMAT, and pyNastran
//!   reads each back first. pneuflutter reads them all: double precision equal to the bit,
//!   single precision to the bit of the `f32`.
//! - pneuflutter writes every variant (text, binary little- and big-endian; dense, sparse,
//!   BIGMAT; real, complex; single, double) and pyNastran reads them back, equal to the bit
//!   (binary complex sparse with one string per column: the most pyNastran 1.4.1 reads).

mod common;

use std::path::Path;

use faer::{Mat, c64};
use pneuflutter::nastran::op4::{self, Encoding, Op4Matrix, Precision, Storage, Values};

/// An expected.json / dump record: a matrix's shape and its values' IEEE bits.
struct Record {
    file: String,
    name: String,
    nrows: usize,
    ncols: usize,
    complex: bool,
    precision: String,
    re: Vec<u64>,
    im: Vec<u64>,
}

fn records(path: &Path) -> Vec<Record> {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    assert_eq!(v["pyNastran"], "1.4.1", "the pinned oracle");
    let hex = |a: &serde_json::Value| -> Vec<u64> {
        a.as_array()
            .unwrap()
            .iter()
            .map(|h| u64::from_str_radix(h.as_str().unwrap(), 16).unwrap())
            .collect()
    };
    v["matrices"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| Record {
            file: m["file"].as_str().unwrap().into(),
            name: m["name"].as_str().unwrap().into(),
            nrows: m["nrows"].as_u64().unwrap() as usize,
            ncols: m["ncols"].as_u64().unwrap() as usize,
            complex: m["complex"].as_bool().unwrap(),
            precision: m["precision"].as_str().unwrap().into(),
            re: hex(&m["re"]),
            im: hex(&m["im"]),
        })
        .collect()
}

/// The column-major bits of a matrix read by pneuflutter.
fn bits(m: &Op4Matrix) -> (Vec<u64>, Vec<u64>) {
    let mut re = Vec::new();
    let mut im = Vec::new();
    for j in 0..m.ncols {
        for i in 0..m.nrows {
            let z = m.at(i, j);
            re.push(z.re.to_bits());
            im.push(z.im.to_bits());
        }
    }
    (re, im)
}

#[test]
fn op4_files_pynastran_writes_are_read_to_the_bit() {
    let dir = common::scratch("op4_oracle_read");
    common::oracle::run("op4_oracle.py", &["write".as_ref(), dir.as_os_str()]);
    let expected = records(&dir.join("expected.json"));
    assert!(expected.len() >= 40, "{} matrices", expected.len());
    let mut storages = std::collections::BTreeSet::new();
    for e in &expected {
        let m = &op4::read_named(Path::new(&e.file), &[&e.name])
            .unwrap_or_else(|err| panic!("{err}"))[0];
        let what = format!("{} `{}`", e.file, e.name);
        assert_eq!((m.nrows, m.ncols), (e.nrows, e.ncols), "{what}");
        assert_eq!(m.is_complex(), e.complex, "{what}");
        let precision = if e.precision == "single" {
            Precision::Single
        } else {
            Precision::Double
        };
        assert_eq!(m.precision, precision, "{what}");
        let (re, im) = bits(m);
        assert_eq!(re, e.re, "{what}: real parts");
        assert_eq!(im, e.im, "{what}: imaginary parts");
        let encoding = if e.file.contains("pyn_text") {
            "text"
        } else {
            "binary"
        };
        storages.insert(format!(
            "{encoding} {:?} {:?} {}",
            m.storage,
            m.precision,
            m.is_complex()
        ));
    }
    // Every encoding × storage × precision × real/complex came by.
    assert_eq!(storages.len(), 2 * 4 + 3 * 4, "{storages:?}");
}

/// Every variant pneuflutter writes, with a name saying which.
fn written_variants(dir: &Path) -> Vec<(String, String)> {
    let a = Mat::from_fn(6, 5, |i, j| {
        if (i + 2 * j) % 3 == 0 || j == 4 {
            0.0
        } else {
            (1.0 + i as f64) * 10f64.powi(j as i32 * 3 - 6) / 7.0 - 0.3
        }
    });
    let c = Mat::from_fn(6, 5, |i, j| {
        c64::new(
            a[(i, j)],
            if a[(i, j)] != 0.0 {
                -1.0 / (1.0 + i as f64 + j as f64)
            } else {
                0.0
            },
        )
    });
    // pyNastran 1.4.1 reads a binary complex sparse column as one string (it takes the next
    // string's header for values): those files get columns of one string each.
    let c_runs = Mat::from_fn(6, 5, |i, j| {
        if (j..j + 2 + j % 3).contains(&i) {
            c64::new(0.5 + i as f64 / 3.0, -(j as f64) / 7.0 - 1e-9)
        } else {
            c64::new(0.0, 0.0)
        }
    });
    let mut out = Vec::new();
    for (etag, encoding) in [
        ("t", Encoding::Text),
        ("l", Encoding::BinaryLittleEndian),
        ("b", Encoding::BinaryBigEndian),
    ] {
        // Several matrices in one file per encoding.
        let mut ms = Vec::new();
        for (ptag, precision) in [("s", Precision::Single), ("d", Precision::Double)] {
            for (stag, storage) in [
                ("d", Storage::Dense),
                ("s", Storage::Sparse),
                ("b", Storage::BigMat),
            ] {
                for complex in [false, true] {
                    let one_string = encoding != Encoding::Text && storage != Storage::Dense;
                    let mut m = if complex {
                        Op4Matrix::from_complex("X", if one_string { &c_runs } else { &c })
                    } else {
                        Op4Matrix::from_real("X", &a)
                    };
                    m.name =
                        format!("{}{ptag}{stag}", if complex { "C" } else { "R" }).to_uppercase();
                    m.precision = precision;
                    m.storage = storage;
                    if precision == Precision::Single {
                        let f = |v: f64| f64::from(v as f32);
                        m.values = match m.values {
                            Values::Real(v) => Values::Real(v.into_iter().map(f).collect()),
                            Values::Complex(v) => Values::Complex(
                                v.into_iter().map(|z| c64::new(f(z.re), f(z.im))).collect(),
                            ),
                        };
                    }
                    ms.push(m);
                }
            }
        }
        let file = dir.join(format!("pneuflutter_{etag}.op4"));
        op4::write(&file, &ms, encoding).unwrap();
        // Our own reader first.
        for m in &ms {
            let back = &op4::read_named(&file, &[&m.name]).unwrap()[0];
            assert_eq!(bits(back), bits(m), "{} {}", file.display(), m.name);
            out.push((file.to_string_lossy().into_owned(), m.name.clone()));
        }
    }
    out
}

#[test]
fn op4_files_pneuflutter_writes_are_read_by_pynastran_to_the_bit() {
    let dir = common::scratch("op4_oracle_write");
    std::fs::create_dir_all(&dir).unwrap();
    let variants = written_variants(&dir);
    let listing = dir.join("listing.json");
    let list: Vec<serde_json::Value> = variants
        .iter()
        .map(|(f, n)| serde_json::json!({"file": f, "name": n}))
        .collect();
    std::fs::write(&listing, serde_json::to_string(&list).unwrap()).unwrap();
    let dumped = dir.join("dumped.json");
    common::oracle::run(
        "op4_oracle.py",
        &["dump".as_ref(), listing.as_os_str(), dumped.as_os_str()],
    );
    let got = records(&dumped);
    assert_eq!(got.len(), variants.len());
    for g in &got {
        let ours = &op4::read_named(Path::new(&g.file), &[&g.name]).unwrap()[0];
        let what = format!("{} `{}` as pyNastran reads it", g.file, g.name);
        assert_eq!((g.nrows, g.ncols), (ours.nrows, ours.ncols), "{what}");
        assert_eq!(g.complex, ours.is_complex(), "{what}");
        let (re, im) = bits(ours);
        assert_eq!(g.re, re, "{what}: real parts");
        assert_eq!(g.im, im, "{what}: imaginary parts");
    }
}
