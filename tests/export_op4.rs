//! `export --format op4` against pyNastran 1.4.1 (the independent reader): the clamped fin's
//! `matrices.op4` read by pyNastran equals, to the bit, the same export's `.npy` matrices read
//! by NumPy (MHH/BHH/KHH = Mn/Bn/Kn, QR, QI, R, A, B, C, PHI, GAMMA) and pneuflutter's own
//! reading of the QHH; the exported `modal_model.toml`, which reads `matrices.op4`, gives the
//! same p-k flutter JSON as the CSV export's model with its `.qtab`.

mod common;
use common::*;

use std::path::Path;

use pneuflutter::nastran::op4;

fn bits_of(v: &serde_json::Value) -> Vec<String> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|h| h.as_str().unwrap().to_string())
        .collect()
}

#[test]
fn export_op4_is_read_by_pynastran_equal_to_the_npy_export_and_flutters_the_same() {
    let csv = scratch("export_op4_csv");
    let op4_dir = scratch("export_op4_op4");
    let fin = example("clamped_fin.toml");
    for (dir, format) in [(&csv, "csv"), (&op4_dir, "op4")] {
        succeed(&[
            "export",
            &fin,
            "--velocity",
            "500",
            "--format",
            format,
            "--out",
            dir.to_str().unwrap(),
        ]);
    }
    let file = op4_dir.join("matrices.op4");
    let names = op4::matrix_names(&file).unwrap();
    assert_eq!(
        names,
        [
            "MHH", "BHH", "KHH", "QHH", "QR", "QI", "R", "A", "B", "C", "PHI", "GAMMA"
        ]
    );
    // pyNastran reads every OP4 matrix; NumPy the .npy of the same matrix.
    let npy = [
        "Mn", "Bn", "Kn", "", "QR", "QI", "r", "A", "B", "C", "Phi", "Gamma",
    ];
    let mut listing = Vec::new();
    for (name, npy) in names.iter().zip(npy) {
        listing.push(serde_json::json!({"file": file, "name": name}));
        if !npy.is_empty() {
            listing.push(serde_json::json!({"file": csv.join(format!("{npy}.npy")), "name": name}));
        }
    }
    let list = op4_dir.join("oracle_listing.json");
    std::fs::write(&list, serde_json::to_string(&listing).unwrap()).unwrap();
    let dumped = op4_dir.join("oracle_dump.json");
    oracle::run(
        "op4_oracle.py",
        &["dump".as_ref(), list.as_os_str(), dumped.as_os_str()],
    );
    let d: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&dumped).unwrap()).unwrap();
    let ms = d["matrices"].as_array().unwrap();
    assert_eq!(ms.len(), listing.len());
    let mut compared = 0;
    for pair in ms.windows(2) {
        let (a, b) = (&pair[0], &pair[1]);
        if a["name"] != b["name"] || !b["file"].as_str().unwrap().ends_with(".npy") {
            continue;
        }
        let what = a["name"].as_str().unwrap();
        assert_eq!(
            (&a["nrows"], &a["ncols"]),
            (&b["nrows"], &b["ncols"]),
            "{what}"
        );
        assert_eq!(
            bits_of(&a["re"]),
            bits_of(&b["re"]),
            "{what}: pyNastran vs NumPy"
        );
        assert_eq!(a["complex"], false, "{what}");
        compared += 1;
    }
    assert_eq!(compared, 11);
    // QHH: pyNastran's reading equals ours, n × 9n (9 reduced frequencies at the export Mach).
    let qhh = ms.iter().find(|m| m["name"] == "QHH").unwrap();
    let ours = &op4::read_named(&file, &["QHH"]).unwrap()[0];
    assert_eq!((ours.nrows, ours.ncols), (5, 45));
    let re: Vec<String> = (0..ours.ncols)
        .flat_map(|j| (0..ours.nrows).map(move |i| (i, j)))
        .map(|(i, j)| format!("{:016x}", ours.at(i, j).re.to_bits()))
        .collect();
    let im: Vec<String> = (0..ours.ncols)
        .flat_map(|j| (0..ours.nrows).map(move |i| (i, j)))
        .map(|(i, j)| format!("{:016x}", ours.at(i, j).im.to_bits()))
        .collect();
    assert_eq!(bits_of(&qhh["re"]), re);
    assert_eq!(bits_of(&qhh["im"]), im);
    // The exported modal models flutter alike (the .qtab and the OP4 carry the same bits).
    let flutter = |dir: &Path| {
        let mut v = json(&[
            "flutter",
            dir.join("modal_model.toml").to_str().unwrap(),
            "--method",
            "pk",
            "--json",
        ]);
        v.as_object_mut().unwrap().remove("q_table");
        v
    };
    let (a, b) = (flutter(&csv), flutter(&op4_dir));
    assert_eq!(a, b);
    assert!(!a["flutter"].as_array().unwrap().is_empty());
}
