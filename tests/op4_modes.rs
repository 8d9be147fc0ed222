//! `[structure.modal] op4_modes`: a modal model of some of the modes of a larger OP4 output
//! (MHH / KHH / BHH and the QHH of every (Mach, k) pair), checked against models exported with
//! only those modes, through the real binary.
//!
//! Reference: the clamped fin's modes come from one dense eigenproblem of its FE model, so its
//! first three modes are the same whether five or three are kept; their generalized matrices
//! and piston-theory QHH are the same numbers. The five-mode export with `op4_modes = [1, 2,
//! 3]` must therefore give the three-mode export's p-k flutter point; a non-contiguous choice
//! must pick exactly the entries (i, j) of the kept modes from every matrix.

mod common;
use common::*;

use std::path::{Path, PathBuf};

use pneuflutter::model::StructureSpec;

/// `export --format op4` of the clamped fin with `modes` modes into scratch `tag`: its
/// `modal_model.toml`.
fn exported(tag: &str, modes: usize) -> PathBuf {
    let model = if modes == 5 {
        example("clamped_fin.toml")
    } else {
        edited_example(
            &format!("{tag}_src"),
            "modes = 5",
            &format!("modes = {modes}"),
        )
    };
    let dir = scratch(tag);
    succeed(&[
        "export",
        &model,
        "--velocity",
        "500",
        "--format",
        "op4",
        "--out",
        dir.to_str().unwrap(),
    ]);
    dir.join("modal_model.toml")
}

/// The TOML array on the line `key = [...]` of `text`, as strings.
fn array<'a>(text: &'a str, key: &str) -> Vec<&'a str> {
    let line = text
        .lines()
        .find(|l| l.starts_with(&format!("{key} = [")))
        .unwrap_or_else(|| panic!("the export writes {key}"));
    let inner = line.split_once('[').unwrap().1.rsplit_once(']').unwrap().0;
    inner.split(", ").collect()
}

/// The exported five-mode model keeping the OP4 modes `kept` (1-based) as `name`, beside its
/// OP4 file (a mode beyond the five, or mode 0, gets the name "extra" and a unit pitch).
fn keeping(five: &Path, kept: &[usize], name: &str) -> PathBuf {
    let text = std::fs::read_to_string(five).unwrap();
    let names = array(&text, "mode_names");
    let pitch = array(&text, "hinge_pitch");
    let pick = |v: &[&str]| {
        kept.iter()
            .map(|&m| {
                m.checked_sub(1)
                    .and_then(|i| v.get(i))
                    .copied()
                    .unwrap_or("\"extra\"")
            })
            .collect::<Vec<_>>()
            .join(", ")
    };
    let mut out = String::new();
    for line in text.lines() {
        if line.starts_with("mode_names = [") {
            out += &format!("mode_names = [{}]\n", pick(&names));
            out += &format!(
                "op4_modes = [{}]\n",
                kept.iter()
                    .map(|m| m.to_string())
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        } else if line.starts_with("hinge_pitch = [") {
            out += &format!(
                "hinge_pitch = [{}]\n",
                kept.iter()
                    .map(|&m| {
                        m.checked_sub(1)
                            .and_then(|i| pitch.get(i))
                            .copied()
                            .unwrap_or("1.0")
                    })
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        } else {
            out += line;
            out += "\n";
        }
    }
    let p = five.with_file_name(name);
    std::fs::write(&p, out).unwrap();
    p
}

fn pk(model: &Path) -> serde_json::Value {
    let v = json(&[
        "flutter",
        model.to_str().unwrap(),
        "--method",
        "pk",
        "--json",
    ]);
    v["flutter"].clone()
}

#[test]
fn the_first_modes_of_a_larger_op4_output_flutter_as_a_model_of_only_those() {
    let five = exported("op4_modes_five", 5);
    let three = exported("op4_modes_three", 3);
    let kept = keeping(&five, &[1, 2, 3], "first_three.toml");
    let (a, b) = (pk(&kept), pk(&three));
    let u = |v: &serde_json::Value| v[0]["velocity_m_s"].as_f64().unwrap();
    let f = |v: &serde_json::Value| v[0]["frequency_hz"].as_f64().unwrap();
    assert!(a.as_array().is_some_and(|x| !x.is_empty()), "{a}");
    assert!((u(&a) - u(&b)).abs() <= 1e-9 * u(&b), "{a} against {b}");
    assert!((f(&a) - f(&b)).abs() <= 1e-9 * f(&b), "{a} against {b}");
    // And it is not the five-mode model's point (the truncation matters).
    let all = pk(&five);
    assert!((u(&all) - u(&a)).abs() > 1e-6 * u(&a), "{all} against {a}");
}

#[test]
fn kept_modes_pick_their_rows_and_columns_from_every_matrix() {
    let five = exported("op4_modes_pick", 5);
    let kept = [4usize, 1, 2];
    let picked = keeping(&five, &kept, "picked.toml");
    let full = pneuflutter::model::load(&five).unwrap();
    let part = pneuflutter::model::load(&picked).unwrap();
    let (StructureSpec::Modal(f), StructureSpec::Modal(p)) = (&full.structure, &part.structure)
    else {
        panic!("modal models")
    };
    assert_eq!(p.op4_modes.as_deref(), Some(&[3usize, 0, 1][..]));
    for (i, &mi) in kept.iter().enumerate() {
        assert_eq!(p.mode_names[i], f.mode_names[mi - 1]);
        for (j, &mj) in kept.iter().enumerate() {
            for (a, b) in [
                (&p.mass, &f.mass),
                (&p.stiffness, &f.stiffness),
                (&p.damping, &f.damping),
            ] {
                assert_eq!(a[(i, j)], b[(mi - 1, mj - 1)]);
            }
        }
    }
    let (qf, qp) = (
        &full.q_table.as_ref().unwrap().tables,
        &part.q_table.as_ref().unwrap().tables,
    );
    let (tf, tp) = (&qf.tables()[0], &qp.tables()[0]);
    assert_eq!(tf.k_values(), tp.k_values());
    let (nf, np) = (f.mode_names.len(), p.mode_names.len());
    for m in 0..tf.k_values().len() {
        let (qa, qb) = (tp.tabulated(m), tf.tabulated(m));
        for (i, &mi) in kept.iter().enumerate() {
            for (j, &mj) in kept.iter().enumerate() {
                assert_eq!(qa[i * np + j], qb[(mi - 1) * nf + mj - 1], "k index {m}");
            }
        }
    }
}

#[test]
fn op4_modes_outside_the_file_twice_or_without_an_op4_file_are_refused() {
    let five = exported("op4_modes_bad", 5);
    let e = failure(&[
        "modes",
        keeping(&five, &[1, 6], "beyond.toml").to_str().unwrap(),
    ]);
    assert!(
        e.contains("structure.modal.mass") && e.contains("5 × 5") && e.contains("mode 6"),
        "{e}"
    );
    let two = keeping(&five, &[2, 3], "twice.toml");
    let text = std::fs::read_to_string(&two).unwrap();
    std::fs::write(
        &two,
        text.replace("op4_modes = [2, 3]", "op4_modes = [2, 2]"),
    )
    .unwrap();
    let e = failure(&["modes", two.to_str().unwrap()]);
    assert!(
        e.contains("structure.modal.op4_modes[1]") && e.contains("not kept twice"),
        "{e}"
    );
    let e = failure(&[
        "modes",
        keeping(&five, &[0, 1], "zero.toml").to_str().unwrap(),
    ]);
    assert!(e.contains("structure.modal.op4_modes[0]"), "{e}");
    let e = failure(&[
        "modes",
        &edited_example_of(
            "modal_section.toml",
            "op4_modes_arrays",
            "mode_names = [\"heave\", \"pitch\"]",
            "mode_names = [\"heave\", \"pitch\"]\nop4_modes = [1, 2]",
        ),
    ]);
    assert!(
        e.contains("structure.modal.op4_modes") && e.contains("only with structure.modal.op4"),
        "{e}"
    );
}
