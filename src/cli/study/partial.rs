//! The partial stream of a study (`--out DIR/study.partial.csv`): every row is appended as it
//! finishes, so an interrupted study keeps its finished boundaries, and `study --resume` reads
//! them back (exactly: numbers in their shortest round-trip form) and computes only the rest.
//! The first line is the key of the model file and every option that shapes a row (a stream
//! of other options is refused); then a header, then one line per row: the variant's index, the
//! boundary row as `boundary.partial.csv` has it, the bending frequency and the lift.

use std::collections::HashMap;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use anyhow::{Context, Result};

use super::super::boundary::{Row, csv_line, fnv1a, header, key_line, read_partial};
use super::{Plan, StudyRow, Vary, variant_map, variant_values};

/// The stream's file name in the output directory.
pub(crate) const FILE: &str = "study.partial.csv";

/// An open partial stream and the rows resumed from it, by (variant index, DC bits).
pub(crate) struct Partial {
    file: Mutex<std::fs::File>,
    pub path: PathBuf,
    resumed: HashMap<(usize, u64), StudyRow>,
}

/// The key of a study: the base model file and every option that shapes a row.
pub(crate) fn key(plan: &Plan) -> Result<u64> {
    let mut bytes = toml::to_string(plan.table)
        .context("cannot write the model table")?
        .into_bytes();
    let options = format!(
        "{:?}",
        (
            plan.varies,
            plan.dcs,
            plan.criterion,
            plan.friction,
            plan.range,
            env!("CARGO_PKG_VERSION")
        )
    );
    bytes.extend_from_slice(options.as_bytes());
    Ok(fnv1a(&bytes))
}

fn stream_header() -> String {
    format!(
        "variant,{},bending_frequency_hz,lift_n\n",
        header().trim_end()
    )
}

fn line(variant: usize, r: &StudyRow) -> String {
    let opt = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:?}"));
    format!(
        "{variant},{},{},{}\n",
        csv_line(&r.row).trim_end(),
        opt(r.bending_frequency_hz),
        opt(r.lift_n)
    )
}

impl Partial {
    /// Open (or, with `resume`, reopen) the stream in `dir` for the study of key `key`.
    pub(crate) fn open(
        dir: &Path,
        key: u64,
        resume: bool,
        varies: &[Vary],
        n_variants: usize,
    ) -> Result<Self> {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
        let path = dir.join(FILE);
        let resumed = if resume && path.exists() {
            read(&path, key, varies, n_variants)?
        } else {
            HashMap::new()
        };
        let file = if resumed.is_empty() {
            let mut f = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            f.write_all(key_line("study", key).as_bytes())?;
            f.write_all(stream_header().as_bytes())?;
            f
        } else {
            std::fs::OpenOptions::new()
                .append(true)
                .open(&path)
                .with_context(|| format!("cannot open {}", path.display()))?
        };
        Ok(Self {
            file: Mutex::new(file),
            path,
            resumed,
        })
    }

    /// How many rows were resumed.
    pub(crate) fn resumed(&self) -> usize {
        self.resumed.len()
    }

    /// The resumed row of (variant, DC), if any.
    pub(crate) fn get(&self, variant: usize, dc_percent: f64) -> Option<StudyRow> {
        self.resumed.get(&(variant, dc_percent.to_bits())).cloned()
    }

    /// Append a finished row (a failed write loses only the resume of that row).
    pub(crate) fn push(&self, variant: usize, r: &StudyRow) {
        let mut f = self.file.lock().expect("stream lock");
        let _ = f.write_all(line(variant, r).as_bytes());
        let _ = f.flush();
    }

    /// The study finished: the stream is no longer needed.
    pub(crate) fn remove(self) {
        drop(self.file);
        let _ = std::fs::remove_file(&self.path);
    }
}

/// The finished rows of the stream at `path` (rows with an error are computed again).
fn read(
    path: &Path,
    key: u64,
    varies: &[Vary],
    n_variants: usize,
) -> Result<HashMap<(usize, u64), StudyRow>> {
    let text = read_partial(path, "study", key)?;
    let mut reader = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_reader(text.as_bytes());
    let headers = reader
        .headers()
        .with_context(|| format!("--resume: {}: no header", path.display()))?
        .clone();
    let n = headers.len();
    if n < 4 || headers.get(0) != Some("variant") {
        anyhow::bail!("--resume: {}: not a study stream", path.display());
    }
    let row_headers: csv::StringRecord = headers.iter().skip(1).take(n - 3).collect();
    let records: Vec<csv::Result<csv::StringRecord>> = reader.records().collect();
    let last = records.len().saturating_sub(1);
    let mut rows = HashMap::new();
    for (i, rec) in records.into_iter().enumerate() {
        let parsed = rec.map_err(anyhow::Error::from).and_then(|rec| {
            if rec.len() != n {
                anyhow::bail!("{} fields where the header has {n}", rec.len());
            }
            let variant: usize = rec[0].parse().context("variant index")?;
            if variant >= n_variants {
                anyhow::bail!("variant {variant} of {n_variants}");
            }
            let fields: csv::StringRecord = rec.iter().skip(1).take(n - 3).collect();
            let row: Row = fields.deserialize(Some(&row_headers))?;
            let opt = |s: &str| -> Result<Option<f64>> {
                Ok(if s.is_empty() { None } else { Some(s.parse()?) })
            };
            Ok((variant, row, opt(&rec[n - 2])?, opt(&rec[n - 1])?))
        });
        match parsed {
            Ok((variant, row, bending, lift)) => {
                if row.error.is_some() {
                    continue;
                }
                rows.insert(
                    (variant, row.dc_percent.to_bits()),
                    StudyRow {
                        variant: variant_map(varies, &variant_values(varies, variant)),
                        row,
                        bending_frequency_hz: bending,
                        lift_n: lift,
                    },
                );
            }
            // The last line may be cut by the interrupt: that row is computed again.
            Err(_) if i == last => {}
            Err(e) => anyhow::bail!("--resume: {} row {}: {e:#}", path.display(), i + 1),
        }
    }
    Ok(rows)
}
