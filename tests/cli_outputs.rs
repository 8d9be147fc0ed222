//! What `--out` leaves behind (issue 14): a manifest of the run's files, no stale results of
//! another command, no hidden temporaries after an interrupt, and `boundary --resume`.

mod common;

#[cfg(unix)]
use common::interrupt_once_streamed;
use common::{bin, example, json, scratch, succeed};

fn names(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_second_command_into_the_same_directory_leaves_only_its_own_files() {
    let fin = example("clamped_fin.toml");
    let dir = scratch("outputs_manifest");
    let d = dir.to_str().unwrap();
    succeed(&[
        "simulate",
        &fin,
        "--velocity",
        "500",
        "--dc",
        "40",
        "--out",
        d,
    ]);
    assert!(dir.join("time_history.csv").exists());
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("manifest.json")).unwrap()).unwrap();
    assert_eq!(m["command"], "simulate");
    assert!(
        m["files"]
            .as_array()
            .unwrap()
            .iter()
            .any(|f| f == "time_history.csv")
    );
    std::fs::write(dir.join("notes.txt"), "mine").unwrap();
    succeed(&["equivalent", &fin, "--dc", "40", "--out", d]);
    let now = names(&dir);
    assert!(
        !now.contains(&"time_history.csv".to_string()),
        "stale: {now:?}"
    );
    assert!(now.contains(&"equivalent.csv".to_string()), "{now:?}");
    assert!(
        now.contains(&"notes.txt".to_string()),
        "a user's file is never touched"
    );
    assert!(
        now.iter().all(|n| !n.starts_with('.')),
        "no hidden files: {now:?}"
    );
}

#[cfg(unix)]
#[test]
fn an_interrupted_boundary_sweep_resumes_to_the_same_table() {
    // The whole Fig 5 sweep by the paper's criterion, interrupted (SIGINT) once a few rows
    // have streamed, then resumed: the table equals an uninterrupted run's bit for bit, and the
    // interrupt leaves no hidden temporary.
    let fin = example("clamped_fin.toml");
    let dir = scratch("outputs_resume");
    let d = dir.to_str().unwrap();
    let partial = dir.join("boundary.partial.csv");
    let (interrupted, status) =
        interrupt_once_streamed(&["boundary", &fin, "--json", "--out", d], &partial, 5);
    if interrupted {
        assert!(!status.success(), "interrupted");
        assert!(
            names(&dir).iter().all(|n| !n.starts_with('.')),
            "{:?}",
            names(&dir)
        );
        assert!(partial.exists(), "the partial stream stays for --resume");
    }
    let strip = |v: serde_json::Value| {
        let mut v = v;
        v.as_object_mut().unwrap().remove("wall_time_s");
        v
    };
    let resumed = strip(json(&["boundary", &fin, "--json", "--out", d, "--resume"]));
    let fresh = strip(json(&["boundary", &fin, "--json"]));
    assert_eq!(resumed, fresh);
    assert!(!partial.exists(), "finished: the partial stream is gone");
    // A partial stream of other options is refused, naming the file.
    std::fs::write(
        &partial,
        "# pneuflutter boundary.partial key=0000000000000000\n",
    )
    .unwrap();
    let out = bin()
        .args(["boundary", &fin, "--dc", "40", "--out", d, "--resume"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("boundary.partial.csv") && err.contains("other options"),
        "{err}"
    );
}
