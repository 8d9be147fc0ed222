//! The fuzz target's function (`pneuflutter::model::fuzz::fuzz_input`, the body of
//! `fuzz/fuzz_targets/model.rs`) on stable Rust: the seed corpus (the examples, the committed
//! mutants and their tables) and byte-level mutants of it from a fixed seed, as `cargo fuzz`
//! would feed them. Any panic is a finding; the function asserts the reader's contract.

mod common;

use common::Rng;

use std::path::Path;

use pneuflutter::model::fuzz::{Outcome, fuzz_input};

/// The seeds: every example model and table and every committed mutant, each once as a model
/// (selector byte 0) and once as a q table (selector 1).
fn seeds() -> Vec<Vec<u8>> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = Vec::new();
    for dir in ["examples", "tests/mutants", "fuzz/corpus/model"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir)) else {
            continue;
        };
        for e in entries {
            let p = e.unwrap().path();
            if p.is_file() {
                files.push(p);
            }
        }
    }
    files.sort();
    let mut out = Vec::new();
    for f in files {
        let bytes = std::fs::read(&f).unwrap();
        if f.starts_with(root.join("fuzz/corpus")) {
            // Already a fuzz input (selector byte first).
            out.push(bytes);
            continue;
        }
        for selector in [0u8, 1] {
            let mut d = vec![selector];
            d.extend_from_slice(&bytes);
            out.push(d);
        }
    }
    out
}

/// Tokens a structure-aware fuzzer would splice in.
const TOKENS: &[&[u8]] = &[
    b"nan",
    b"inf",
    b"-inf",
    b"1e308",
    b"1e-320",
    b"0",
    b"-1",
    b"9223372036854775807",
    b"[",
    b"]",
    b"\"",
    b"=",
    b"\n",
    b"#",
    b"end\n",
    b"k 0\n",
    b"mach 1e9\n",
    b"modes 100000\n",
    b"[structure.plate]\n",
    b"edges = [\"free\", \"free\", \"free\", \"free\", \"free\"]\n",
    b"q_table = \"/dev/zero\"\n",
    b"mesh_span = 512\n",
    b"deck = \"examples/full_missile_body.bdf\"\n",
    b"nose_grid = 0\n",
    b"up = [0.0, 0.0, 0.0]\n",
    b"units = \"in_lbf_s\"\n",
    b"\xff",
];

fn mutate(seed: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut d = seed.to_vec();
    for _ in 0..1 + rng.below(4) {
        // Keep the selector byte.
        let at = 1 + rng.below(d.len().saturating_sub(1));
        match rng.below(5) {
            0 if at < d.len() => d[at] ^= 1 << rng.below(8),
            1 if at < d.len() => {
                let end = (at + 1 + rng.below(64)).min(d.len());
                d.drain(at..end);
            }
            2 => {
                let t = TOKENS[rng.below(TOKENS.len())];
                d.splice(at.min(d.len())..at.min(d.len()), t.iter().copied());
            }
            3 => d.truncate(at.min(d.len())),
            _ => {
                // Replace a run of digits by a token.
                if let Some(start) = (at..d.len()).find(|&i| d[i].is_ascii_digit()) {
                    let end = (start..d.len())
                        .find(|&i| !(d[i].is_ascii_digit() || b".e-+".contains(&d[i])))
                        .unwrap_or(d.len());
                    let t = TOKENS[rng.below(8)];
                    d.splice(start..end, t.iter().copied());
                }
            }
        }
    }
    d
}

#[test]
fn the_seed_corpus_keeps_the_reader_contract() {
    let seeds = seeds();
    assert!(seeds.len() >= 40, "{} seeds", seeds.len());
    let accepted = seeds
        .iter()
        .filter(|s| {
            matches!(
                fuzz_input(s),
                Outcome::ModelAccepted | Outcome::TableAccepted
            )
        })
        .count();
    // The shipped examples and the table are valid.
    assert!(accepted >= 5, "{accepted} seeds accepted");
}

#[test]
fn byte_mutants_of_the_seeds_keep_the_reader_contract() {
    let seeds = seeds();
    let mut rng = Rng(0x0f22_1414);
    let mut counts = std::collections::BTreeMap::new();
    for i in 0..4000 {
        let seed = &seeds[i % seeds.len()];
        let input = mutate(seed, &mut rng);
        let outcome = std::panic::catch_unwind(|| fuzz_input(&input)).unwrap_or_else(|_| {
            panic!(
                "finding: {:?}",
                String::from_utf8_lossy(&input)
                    .chars()
                    .take(4000)
                    .collect::<String>()
            )
        });
        *counts.entry(format!("{outcome:?}")).or_insert(0) += 1;
    }
    // Mutants reach past the parser: some are still accepted models.
    assert!(
        counts.get("ModelAccepted").copied().unwrap_or(0) > 50,
        "{counts:?}"
    );
    assert!(
        counts.get("TableAccepted").copied().unwrap_or(0) >= 5,
        "{counts:?}"
    );
}
