//! Mutated models through the real binary: a fixed corpus (`tests/mutants/*.toml`, each naming
//! the runs and the error it must give) and mutants generated from the shipped examples with a
//! fixed seed. Every run ends cleanly within a time and memory bound: exit 0, or exit 1 or 2
//! with an `error:` message; never a panic, a signal, a hang or a NaN on stdout.

mod common;
use common::*;

use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

/// Wall-clock bound of one run: the slowest legitimate mutant, a mesh near the element limit
/// (12 × 80), takes 10 s alone and over 30 s with the machine's two cores busy.
const TIMEOUT: Duration = Duration::from_secs(90);
/// Address-space bound of one run, bytes.
#[cfg(unix)]
const MEMORY_LIMIT: u64 = 4 << 30;

struct Run {
    status: ExitStatus,
    stdout: String,
    stderr: String,
}

/// Run the binary with `args` under [`TIMEOUT`] and [`MEMORY_LIMIT`]; stdout and stderr go
/// to files (no pipe to fill). A run past the timeout is killed and fails the test.
fn bounded(args: &[String], scratch_dir: &Path) -> Run {
    let (out_path, err_path) = (scratch_dir.join("stdout"), scratch_dir.join("stderr"));
    let mut cmd: Command = bin();
    cmd.args(args)
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&out_path).unwrap())
        .stderr(std::fs::File::create(&err_path).unwrap());
    #[cfg(unix)]
    {
        use std::os::unix::process::CommandExt;
        // SAFETY: the closure runs in the forked child before exec and only calls
        // setrlimit, which is async-signal-safe; it allocates nothing.
        unsafe {
            cmd.pre_exec(|| {
                let limit = libc::rlimit {
                    rlim_cur: MEMORY_LIMIT as libc::rlim_t,
                    rlim_max: MEMORY_LIMIT as libc::rlim_t,
                };
                if libc::setrlimit(libc::RLIMIT_AS, &limit) != 0 {
                    return Err(std::io::Error::last_os_error());
                }
                Ok(())
            });
        }
    }
    let mut child = cmd.spawn().expect("binary starts");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if start.elapsed() > TIMEOUT {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?}: still running after {TIMEOUT:?} (a hang)");
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Run {
        status,
        stdout: std::fs::read_to_string(&out_path).unwrap_or_default(),
        stderr: std::fs::read_to_string(&err_path).unwrap_or_default(),
    }
}

/// The clean-exit contract; `expect`: a text the error must contain (`"ok"`: must succeed).
fn assert_clean(args: &[String], r: &Run, expect: Option<&str>) {
    let what = format!("{args:?}\nstderr: {}", r.stderr);
    let code = r.status.code();
    assert!(
        code.is_some(),
        "killed by a signal ({:?}): {what}",
        r.status
    );
    assert!(
        matches!(code, Some(0..=2)),
        "exit {code:?} (allowed 0, 1 or 2): {what}"
    );
    assert!(
        !r.stderr.contains("panicked") && !r.stderr.contains("RUST_BACKTRACE"),
        "a panic: {what}"
    );
    let nan = r.stdout.split_whitespace().any(|w| {
        w.trim_matches(|c: char| ",;:()[]{}\"'=".contains(c))
            .parse::<f64>()
            .is_ok_and(|v| !v.is_finite())
    });
    assert!(
        !nan,
        "a non-finite number on stdout: {what}\nstdout: {}",
        r.stdout
    );
    if code != Some(0) {
        assert!(
            r.stderr.starts_with("error:"),
            "a failure without an `error:` line: {what}"
        );
        assert!(r.stdout.is_empty(), "stdout on failure: {what}");
    }
    match expect {
        Some("ok") => assert_eq!(code, Some(0), "must succeed: {what}"),
        Some(text) => {
            assert_ne!(code, Some(0), "must be refused with `{text}`: {what}");
            assert!(r.stderr.contains(text), "`{text}` not in the error: {what}");
        }
        None => {}
    }
}

/// Every committed mutant, every `# run:` line of it; the `# expect:` text when given.
#[test]
fn committed_mutants_end_cleanly_with_their_errors() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/mutants");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 20, "the corpus is there");
    let work = scratch("mutants_committed");
    std::fs::create_dir_all(&work).unwrap();
    let mut runs = 0;
    for f in &files {
        let text = std::fs::read_to_string(f).unwrap();
        let header = |key: &str| -> Vec<String> {
            text.lines()
                .filter_map(|l| l.strip_prefix(key).map(|v| v.trim().to_string()))
                .collect()
        };
        let expect = header("# expect:").into_iter().next();
        let lines = header("# run:");
        assert!(!lines.is_empty(), "{}: a `# run:` line", f.display());
        for line in lines {
            let mut words = line.split_whitespace().map(String::from);
            let mut args = vec![words.next().unwrap(), f.to_string_lossy().into_owned()];
            args.extend(words);
            assert_clean(&args, &bounded(&args, &work), expect.as_deref());
            runs += 1;
        }
    }
    assert!(runs >= files.len());
}

/// A q table that is a FIFO is refused at once (it blocked the reader before).
#[cfg(unix)]
#[test]
fn a_fifo_as_q_table_is_refused_without_blocking() {
    let work = scratch("mutants_fifo");
    std::fs::create_dir_all(&work).unwrap();
    let fifo = work.join("fifo.qtab");
    let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
    // SAFETY: a valid NUL-terminated path; mkfifo only creates the node.
    assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
    let model = std::fs::read_to_string(example("modal_section.toml"))
        .unwrap()
        .replace("\"modal_section.qtab\"", "\"fifo.qtab\"");
    let path = work.join("model.toml");
    std::fs::write(&path, model).unwrap();
    let args = vec!["flutter".to_string(), path.to_string_lossy().into_owned()];
    assert_clean(&args, &bounded(&args, &work), Some("not a regular file"));
}

/// Values a fuzzer tries first: zero, signs, extremes, subnormals, non-finite, integer
/// overflow, the wrong type.
const NASTY: &[&str] = &[
    "0",
    "0.0",
    "-1",
    "-1.0",
    "1",
    "3",
    "200",
    "1e-9",
    "1e-320",
    "1e-300",
    "1e308",
    "-1e308",
    "nan",
    "inf",
    "-inf",
    "9223372036854775807",
    "18446744073709551615",
    "1e7",
    "\"x\"",
    "[]",
];

/// Factors for a plausible change of a number (the analyses then run on other data).
const SCALES: &[f64] = &[0.1, 0.5, 0.9, 1.1, 2.0, 3.0, 10.0, 100.0];

/// One mutant of `text`: 1 or 2 edits, each a number scaled (half of them), a number replaced
/// by a nasty value, a line deleted, a line duplicated, or the text cut short.
fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut t = text.to_string();
    for _ in 0..1 + rng.below(2) {
        let lines: Vec<&str> = t.lines().collect();
        let data: Vec<usize> = (0..lines.len())
            .filter(|&i| {
                let l = lines[i].trim();
                !l.is_empty() && !l.starts_with('#') && !l.starts_with('[')
            })
            .collect();
        if data.is_empty() {
            break;
        }
        let i = *rng.pick(&data);
        let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
        let value = out[i]
            .split_once('=')
            .and_then(|(_, v)| v.split('#').next()?.trim().parse::<f64>().ok());
        match rng.below(20) {
            0 => {
                out.remove(i);
            }
            1 => out.insert(i, out[i].clone()),
            2 => {
                let keep = rng.below(out.len());
                out.truncate(keep);
            }
            3..=12 if value.is_some() => {
                let v = value.unwrap_or(1.0) * rng.pick(SCALES);
                let key = out[i].split_once('=').map_or("", |(k, _)| k).to_string();
                // Integers stay integers (mesh sizes, counts), others keep a decimal point.
                let is_int = out[i].split_once('=').is_some_and(|(_, r)| {
                    let r = r.split('#').next().unwrap_or("").trim();
                    r.parse::<i64>().is_ok()
                });
                out[i] = if is_int {
                    format!("{key}= {}", v.round().max(0.0) as i64)
                } else {
                    format!("{key}= {v:?}")
                };
            }
            _ => {
                if let Some((key, _)) = out[i].split_once('=') {
                    out[i] = format!("{key}= {}", rng.pick(NASTY));
                }
            }
        }
        t = out.join("\n") + "\n";
    }
    t
}

/// A q-table mutant: a number replaced, or the table cut at a random line.
fn mutate_table(text: &str, rng: &mut Rng) -> String {
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    if rng.below(2) == 0 {
        let keep = rng.below(lines.len());
        lines.truncate(keep);
    } else {
        let i = rng.below(lines.len());
        let mut words: Vec<String> = lines[i].split_whitespace().map(String::from).collect();
        if !words.is_empty() {
            let w = rng.below(words.len());
            words[w] = rng.pick(NASTY).to_string();
            lines[i] = words.join(" ");
        }
    }
    lines.join("\n") + "\n"
}

/// Mutants of every shipped example from a fixed seed, each through `modes`, `flutter` and
/// (with an actuator) a short `simulate`. A longer campaign: `PNEUFLUTTER_MUTANTS=N` mutants per
/// example and `PNEUFLUTTER_MUTANT_SEED=S` (defaults 30 and the fixed seed below).
#[test]
fn generated_mutants_of_the_examples_end_cleanly() {
    let env = |k: &str| std::env::var(k).ok().and_then(|v| v.parse::<u64>().ok());
    let per_example = env("PNEUFLUTTER_MUTANTS").map_or(30, |n| n as usize);
    let mut rng = Rng(env("PNEUFLUTTER_MUTANT_SEED").unwrap_or(0x5eed_1414));
    let work = scratch("mutants_generated");
    std::fs::create_dir_all(&work).unwrap();
    let qtab = std::fs::read_to_string(example("modal_section.qtab")).unwrap();
    let (mut runs, mut succeeded) = (0, 0);
    for name in [
        "clamped_fin.toml",
        "panel_ssss.toml",
        "typical_section.toml",
        "strip_fin.toml",
        "modal_section.toml",
        "full_missile.toml",
    ] {
        let text = std::fs::read_to_string(example(name)).unwrap();
        for k in 0..per_example {
            let model = work.join(format!("{}_{k}.toml", name.trim_end_matches(".toml")));
            std::fs::write(&model, mutate(&text, &mut rng)).unwrap();
            // The modal example's table beside it: intact, or itself mutated every third time.
            let table = if k % 3 == 2 {
                mutate_table(&qtab, &mut rng)
            } else {
                qtab.clone()
            };
            std::fs::write(work.join("modal_section.qtab"), &table).unwrap();
            let m = model.to_string_lossy().into_owned();
            let mut commands: Vec<Vec<String>> = vec![
                vec!["modes".into(), m.clone()],
                vec!["flutter".into(), m.clone(), "--json".into()],
            ];
            if text.contains("[actuator]") {
                commands.push(
                    [
                        "simulate",
                        &m,
                        "--velocity",
                        "500",
                        "--duration",
                        "0.3",
                        "--json",
                    ]
                    .map(String::from)
                    .to_vec(),
                );
            }
            for args in commands {
                let r = bounded(&args, &work);
                let context = std::fs::read_to_string(&model).unwrap();
                if std::panic::catch_unwind(|| assert_clean(&args, &r, None)).is_err() {
                    panic!("mutant {}:\n{context}", model.display());
                }
                runs += 1;
                succeeded += usize::from(r.status.success());
            }
        }
    }
    // Six examples through modes and flutter; the two with an actuator through simulate.
    assert_eq!(runs, 6 * per_example * 2 + 2 * per_example);
    // The mutants exercise the analyses, not only the reader: many still run to the end.
    eprintln!("{succeeded} of {runs} runs succeeded, the rest refused cleanly");
    assert!(
        succeeded * 5 > runs,
        "only {succeeded} of {runs} runs succeeded"
    );
}
