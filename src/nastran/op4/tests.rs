//! OP4 round trips through our own writer and reader in every storage, precision and
//! encoding, files as pyNastran 1.4.1 writes them (literal), and the errors of bad files. The
//! independent check against pyNastran itself is `tests/op4_oracle.rs`.

use super::*;

const ENCODINGS: [Encoding; 3] = [
    Encoding::Text,
    Encoding::BinaryLittleEndian,
    Encoding::BinaryBigEndian,
];

/// A 5 × 4 matrix with null columns, gaps and awkward magnitudes.
fn sample(complex: bool, precision: Precision, storage: Storage) -> Op4Matrix {
    let (nrows, ncols) = (5, 4);
    let re = |i: usize, j: usize| -> f64 {
        match (i, j) {
            (_, 1) => 0.0,
            (0, 0) => 1.5,
            (2, 0) => -2.0 / 3.0,
            (4, 0) => 1e-300,
            (1, 2) => std::f64::consts::PI,
            (2, 2) => -1.234_567_890_123_456_7e200,
            (4, 3) => 7.0,
            _ => 0.0,
        }
    };
    let mut m = if complex {
        Op4Matrix::from_complex(
            "QHH",
            &Mat::from_fn(nrows, ncols, |i, j| {
                c64::new(
                    re(i, j),
                    if re(i, j) != 0.0 {
                        0.1 * (i + j) as f64
                    } else {
                        0.0
                    },
                )
            }),
        )
    } else {
        Op4Matrix::from_real("KHH", &Mat::from_fn(nrows, ncols, re))
    };
    m.precision = precision;
    m.storage = storage;
    if precision == Precision::Single {
        // Values of single precision (1e200 does not fit: scale it).
        let f = |v: f64| f64::from((if v.abs() > 1e30 { v * 1e-190 } else { v }) as f32);
        m.values = match m.values {
            Values::Real(v) => Values::Real(v.into_iter().map(f).collect()),
            Values::Complex(v) => {
                Values::Complex(v.into_iter().map(|z| c64::new(f(z.re), f(z.im))).collect())
            }
        };
    }
    m
}

fn all_samples() -> Vec<Op4Matrix> {
    let mut out = Vec::new();
    for complex in [false, true] {
        for precision in [Precision::Single, Precision::Double] {
            for storage in [Storage::Dense, Storage::Sparse, Storage::BigMat] {
                out.push(sample(complex, precision, storage));
            }
        }
    }
    out
}

fn bits(m: &Op4Matrix) -> Vec<(u64, u64)> {
    (0..m.ncols)
        .flat_map(|j| (0..m.nrows).map(move |i| (i, j)))
        .map(|(i, j)| (m.at(i, j).re.to_bits(), m.at(i, j).im.to_bits()))
        .collect()
}

#[test]
fn every_storage_precision_and_encoding_round_trips_to_the_bit() {
    for encoding in ENCODINGS {
        for m in all_samples() {
            let bytes = to_bytes(std::slice::from_ref(&m), encoding).unwrap();
            let back = parse(&bytes, "<memory>", None).unwrap();
            assert_eq!(back.len(), 1);
            let b = &back[0];
            let what = format!(
                "{encoding:?} {:?} {:?} complex {}",
                m.precision,
                m.storage,
                m.is_complex()
            );
            assert_eq!((b.nrows, b.ncols, b.form), (5, 4, 2), "{what}");
            assert_eq!(b.precision, m.precision, "{what}");
            assert_eq!(b.storage, m.storage, "{what}");
            assert_eq!(b.is_complex(), m.is_complex(), "{what}");
            assert_eq!(bits(b), bits(&m), "{what}");
        }
    }
}

#[test]
fn several_matrices_per_file_are_chosen_by_name() {
    for encoding in ENCODINGS {
        let mut ms = all_samples();
        for (k, m) in ms.iter_mut().enumerate() {
            m.name = format!("M{k}");
        }
        let bytes = to_bytes(&ms, encoding).unwrap();
        let got = parse_named(&bytes, "f.op4", &["M7", "M2"]).unwrap();
        assert_eq!(got[0].name, "M7");
        assert_eq!(bits(&got[0]), bits(&ms[7]));
        assert_eq!(bits(&got[1]), bits(&ms[2]));
        let e = parse_named(&bytes, "f.op4", &["MHH"])
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("f.op4") && e.contains("no matrix named `MHH`") && e.contains("`M0`, `M1`"),
            "{e}"
        );
        let twice = to_bytes(&[ms[0].clone(), ms[0].clone()], encoding).unwrap();
        let e = parse_named(&twice, "f.op4", &["M0"])
            .unwrap_err()
            .to_string();
        assert!(e.contains("appears 2 times"), "{e}");
    }
}

/// pyNastran 1.4.1's text writer, verbatim: dense real, and sparse complex with its `IS`
/// words counting the whole column (the values are delimited by lines).
#[test]
fn files_as_pynastran_writes_them_are_read() {
    let dense = "       3       3       2       2RD      1P,3E23.16
       1       1       3
 1.5000000000000000E+00 0.0000000000000000E+00 4.0000000000000000E+00
       2       3       1
1.0000000000000000E-300
       3       1       2
-2.2500000000000000E+00 3.0000000000000000E+00
       4       1       1
 1.0000000000000000E+00
";
    let m = &parse(dense.as_bytes(), "rd.op4", None).unwrap()[0];
    assert_eq!(m.name, "RD");
    assert_eq!(m.storage, Storage::Dense);
    let a = m.to_real().unwrap();
    assert_eq!(a[(0, 0)], 1.5);
    assert_eq!(a[(2, 0)], 4.0);
    assert_eq!(a[(2, 1)], 1e-300);
    assert_eq!(a[(0, 2)], -2.25);
    assert_eq!(a[(1, 2)], 3.0);
    assert_eq!(a[(1, 1)], 0.0);
    let sparse = "       3       3       2       4SCD     1P,3E23.16
       1       0       9
  589825
 1.5000000000000000E+00 5.0000000000000000E-01
  589827
 4.0000000000000000E+00 2.0000000000000000E+00
       3       0       9
  589825
-2.2500000000000000E+00 0.0000000000000000E+00 3.0000000000000000E+00
-1.0000000000000000E+00
       2       0       5
  327683
1.0000000000000000E-300 0.0000000000000000E+00
       4       1       1
 1.0000000000000000E+00
";
    let m = &parse(sparse.as_bytes(), "scd.op4", None).unwrap()[0];
    assert_eq!(m.storage, Storage::Sparse);
    assert!(m.is_complex());
    assert_eq!(m.at(0, 0), c64::new(1.5, 0.5));
    assert_eq!(m.at(2, 0), c64::new(4.0, 2.0));
    assert_eq!(m.at(1, 0), c64::new(0.0, 0.0));
    assert_eq!(m.at(0, 2), c64::new(-2.25, 0.0));
    assert_eq!(m.at(1, 2), c64::new(3.0, -1.0));
    assert_eq!(m.at(2, 1), c64::new(1e-300, 0.0));
}

#[test]
fn fortran_exponents_without_e_and_with_d_are_read() {
    let text = "       1       3       2       2X       1P,3E23.16
       1       1       3
 1.0000000000000000-300-2.5000000000000000D+01 1.0000000000000000+300
       2       1       1
 1.0000000000000000E+00
";
    let m = &parse(text.as_bytes(), "x.op4", None).unwrap()[0];
    let a = m.to_real().unwrap();
    assert_eq!((a[(0, 0)], a[(1, 0)], a[(2, 0)]), (1e-300, -25.0, 1e300));
    // Our writer writes three-digit exponents Fortran's way, and reads them back.
    let out =
        String::from_utf8(to_bytes(std::slice::from_ref(m), Encoding::Text).unwrap()).unwrap();
    assert!(out.contains(" 1.0000000000000000-300"), "{out}");
}

fn format_error(bytes: &[u8]) -> String {
    parse(bytes, "bad.op4", None).unwrap_err().to_string()
}

#[test]
fn truncated_or_corrupt_files_are_errors_naming_file_matrix_and_place() {
    let good = to_bytes(
        &[sample(true, Precision::Double, Storage::Sparse)],
        Encoding::BinaryLittleEndian,
    )
    .unwrap();
    // Cut anywhere: an error, never a panic.
    for cut in 1..good.len() {
        let e = format_error(&good[..cut]);
        assert!(e.starts_with("bad.op4: "), "{e}");
    }
    let e = format_error(&good[..good.len() - 20]);
    assert!(
        e.contains("matrix `QHH` (number 1 in the file), record"),
        "{e}"
    );
    // A trailing marker that disagrees.
    let mut bad = good.clone();
    bad[28 + 3] ^= 0x40;
    let e = format_error(&bad);
    assert!(
        e.contains("record 1") && e.contains("trailing length marker"),
        "{e}"
    );
    // Text cut in the middle of a matrix, and a wrong count.
    let text = to_bytes(
        &[sample(false, Precision::Double, Storage::Dense)],
        Encoding::Text,
    )
    .unwrap();
    let t = std::str::from_utf8(&text).unwrap();
    let cut: String = t.lines().take(4).map(|l| format!("{l}\n")).collect();
    let e = format_error(cut.as_bytes());
    assert!(
        e.contains("matrix `KHH`") && e.contains("closing column 5"),
        "{e}"
    );
    let wrong = t.replacen("       1       1       5", "       1       1       6", 1);
    let e = format_error(wrong.as_bytes());
    assert!(
        e.contains("line 2") && e.contains("declares 6 numbers but 5 follow"),
        "{e}"
    );
    let nan = t.replacen("1.5000000000000000E+00", "                    NaN", 1);
    let e = format_error(nan.as_bytes());
    assert!(
        e.contains("line 3") && e.contains("not a finite number"),
        "{e}"
    );
    let e = format_error(b"hello world\n");
    assert!(
        e.contains("line 1") && e.contains("expected a matrix header"),
        "{e}"
    );
    let e = format_error(&[0xff, 0xfe, 0x00, 0x01]);
    assert!(e.contains("neither a binary OP4"), "{e}");
}

#[test]
fn declared_sizes_are_bounded_before_allocating() {
    // A header of 2^20 × 2^20 complex entries in a file of a few bytes.
    let text = "   1048576 1048576       2       4HUGE    1P,3E23.16\n";
    let text = text.replacen("   1048576 1048576", " 1048576 1048576", 1);
    let e = format_error(text.as_bytes());
    assert!(
        e.contains("matrix `HUGE`") && e.contains("more than the limit"),
        "{e}"
    );
    // A binary record claiming 2 GB.
    let mut b = to_bytes(
        &[sample(false, Precision::Double, Storage::Dense)],
        Encoding::BinaryLittleEndian,
    )
    .unwrap();
    b[32..36].copy_from_slice(&0x7fff_fff0_i32.to_le_bytes());
    let e = format_error(&b);
    assert!(
        e.contains("record 2") && e.contains("only") && e.contains("left in the file"),
        "{e}"
    );
    // A string running past the matrix's rows.
    let text = "       1       3       2       2X       1P,3E23.16
       1       2       3
 1.0000000000000000E+00 2.0000000000000000E+00 3.0000000000000000E+00
       2       1       1
 1.0000000000000000E+00
";
    let e = format_error(text.as_bytes());
    assert!(
        e.contains("from row 2") && e.contains("does not fit the matrix's 3 rows"),
        "{e}"
    );
}

#[test]
fn unwritable_matrices_are_refused_before_anything_is_written() {
    let mut m = sample(false, Precision::Double, Storage::Dense);
    m.name = "TOOLONGNAME".into();
    assert!(
        to_bytes(&[m.clone()], Encoding::Text)
            .unwrap_err()
            .contains("1 to 8")
    );
    m.name = "K".into();
    if let Values::Real(v) = &mut m.values {
        v[3] = f64::NAN;
    }
    assert!(
        to_bytes(&[m.clone()], Encoding::Text)
            .unwrap_err()
            .contains("(4, 1) is not finite")
    );
    let mut s = sample(false, Precision::Single, Storage::Dense);
    if let Values::Real(v) = &mut s.values {
        v[0] = 1e300;
    }
    assert!(
        to_bytes(&[s], Encoding::BinaryBigEndian)
            .unwrap_err()
            .contains("single precision")
    );
    let dir = std::env::temp_dir().join(format!("pneuflutter-op4-{}", std::process::id()));
    let p = dir.join("m.op4");
    assert!(write(&p, &[m], Encoding::Text).is_err());
    assert!(!p.exists(), "nothing written");
}

#[test]
fn long_sparse_strings_are_split_to_fit_the_is_word() {
    let n = 20_000;
    let mut m = Op4Matrix::from_complex(
        "BIG",
        &Mat::from_fn(n, 1, |i, _| c64::new(1.0 + i as f64, -1.0)),
    );
    m.storage = Storage::Sparse;
    for encoding in ENCODINGS {
        let bytes = to_bytes(&[m.clone()], encoding).unwrap();
        let back = &parse(&bytes, "<memory>", None).unwrap()[0];
        assert_eq!(bits(back), bits(&m), "{encoding:?}");
    }
}

#[test]
fn files_are_read_from_disk_and_written_atomically() {
    let dir = std::env::temp_dir().join(format!("pneuflutter-op4-disk-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("kh.op4");
    let m = sample(false, Precision::Double, Storage::Dense);
    write(&p, std::slice::from_ref(&m), Encoding::BinaryLittleEndian).unwrap();
    assert_eq!(bits(&read_named(&p, &["KHH"]).unwrap()[0]), bits(&m));
    assert_eq!(matrix_names(&p).unwrap(), vec!["KHH".to_string()]);
    let e = read(&dir.join("none.op4")).unwrap_err().to_string();
    assert!(e.contains("none.op4") && e.contains("cannot read"), "{e}");
    let e = read(&dir).unwrap_err().to_string();
    assert!(e.contains("not a regular file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}
