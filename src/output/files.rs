//! Atomic output files: CSV tables, `.npy` arrays and JSON documents.
//!
//! Every file is written to a temporary sibling and renamed into place, so an interrupted run
//! never leaves a half-written result. Non-finite numbers are refused: a NaN or an infinity in
//! an output is a bug upstream, never something to hand a user.

use std::io::Write;
use std::path::{Path, PathBuf};

use faer::Mat;

#[derive(Debug, thiserror::Error)]
pub enum OutputError {
    #[error("cannot write {path}: {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("refusing to write {path}: column `{column}` holds a non-finite value at row {row}")]
    NonFinite {
        path: PathBuf,
        column: String,
        row: usize,
    },
    #[error("cannot render plot {path}: {message}")]
    Plot { path: PathBuf, message: String },
    #[error("cannot encode JSON for {path}: {message}")]
    Json { path: PathBuf, message: String },
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_owned(),
        source,
    }
}

/// Write `bytes` to `path` atomically (temporary sibling, then rename), creating parents; the
/// file is recorded for the directory's manifest ([`super::manifest`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_unrecorded(path, bytes)?;
    super::manifest::written(path);
    Ok(())
}

/// [`write_atomic`] without recording the file (the manifest itself).
pub(crate) fn write_unrecorded(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io_err(path))?;
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = path.with_file_name(format!(".{name}.tmp{}", std::process::id()));
    super::manifest::temporary_started(&tmp);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(io_err(&tmp))?;
        f.write_all(bytes)
            .and_then(|_| f.sync_all())
            .map_err(io_err(&tmp))?;
        drop(f);
        std::fs::rename(&tmp, path).map_err(io_err(path))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    super::manifest::temporary_done(&tmp);
    result
}

/// A table of named numeric columns (units in the names).
#[derive(Debug, Clone, Default)]
pub struct Table {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<f64>>,
}

impl Table {
    pub fn new(columns: &[&str]) -> Self {
        Self {
            columns: columns.iter().map(|c| c.to_string()).collect(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<f64>) {
        debug_assert_eq!(
            row.len(),
            self.columns.len(),
            "row width must match the header"
        );
        self.rows.push(row);
    }

    /// Write as CSV (atomically), refusing non-finite values.
    pub fn write_csv(&self, path: &Path) -> Result<(), OutputError> {
        let mut w = csv::Writer::from_writer(Vec::new());
        let csv_err = |e: csv::Error| OutputError::Io {
            path: path.to_owned(),
            source: e.into(),
        };
        w.write_record(&self.columns).map_err(csv_err)?;
        for (r, row) in self.rows.iter().enumerate() {
            if let Some(c) = row.iter().position(|v| !v.is_finite()) {
                return Err(OutputError::NonFinite {
                    path: path.to_owned(),
                    column: self.columns[c].clone(),
                    row: r,
                });
            }
            w.write_record(row.iter().map(|v| format!("{v:.10e}")))
                .map_err(csv_err)?;
        }
        let bytes = w.into_inner().map_err(|e| OutputError::Io {
            path: path.to_owned(),
            source: e.into_error(),
        })?;
        write_atomic(path, &bytes)
    }
}

/// The CSV text of `records` (a header from the field names, then one line per record; numbers
/// in their shortest exact form, text quoted as needed, `None` as an empty field), refusing a
/// non-finite number with its column and row. With no records, the header of `T::default()`.
pub fn records_csv<T: serde::Serialize + Default>(
    path: &Path,
    records: &[T],
) -> Result<Vec<u8>, OutputError> {
    let csv_err = |e: csv::Error| OutputError::Io {
        path: path.to_owned(),
        source: e.into(),
    };
    let mut w = csv::Writer::from_writer(Vec::new());
    let empty = [T::default()];
    let (rows, skip) = if records.is_empty() {
        (&empty[..], true)
    } else {
        (records, false)
    };
    for r in rows {
        w.serialize(r).map_err(csv_err)?;
    }
    let mut bytes = w.into_inner().map_err(|e| OutputError::Io {
        path: path.to_owned(),
        source: e.into_error(),
    })?;
    let mut reader = csv::Reader::from_reader(bytes.as_slice());
    let columns: Vec<String> = reader
        .headers()
        .map_err(csv_err)?
        .iter()
        .map(str::to_string)
        .collect();
    for (row, record) in reader.records().enumerate() {
        let record = record.map_err(csv_err)?;
        if let Some(c) = record
            .iter()
            .position(|f| matches!(f, "NaN" | "inf" | "-inf"))
        {
            return Err(OutputError::NonFinite {
                path: path.to_owned(),
                column: columns[c].clone(),
                row,
            });
        }
    }
    if skip {
        let header_end = bytes.iter().position(|&b| b == b'\n').map_or(0, |i| i + 1);
        bytes.truncate(header_end);
    }
    Ok(bytes)
}

/// Write `records` as CSV ([`records_csv`]), atomically.
pub fn write_records<T: serde::Serialize + Default>(
    path: &Path,
    records: &[T],
) -> Result<(), OutputError> {
    write_atomic(path, &records_csv(path, records)?)
}

/// One field of a [`TextTable`].
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number in its shortest exact form (`None`: an empty field).
    Number(Option<f64>),
    /// Text, quoted as needed (`None`: an empty field).
    Text(Option<String>),
    Flag(bool),
}

/// A table whose columns are known only at run time (a study's varied keys), numbers and text
/// mixed, written as CSV with proper quoting.
#[derive(Debug, Clone, Default)]
pub struct TextTable {
    pub columns: Vec<String>,
    pub rows: Vec<Vec<Cell>>,
}

impl TextTable {
    pub fn new(columns: Vec<String>) -> Self {
        Self {
            columns,
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(
            row.len(),
            self.columns.len(),
            "row width must match the header"
        );
        self.rows.push(row);
    }

    /// Write as CSV (atomically), refusing non-finite numbers.
    pub fn write_csv(&self, path: &Path) -> Result<(), OutputError> {
        let csv_err = |e: csv::Error| OutputError::Io {
            path: path.to_owned(),
            source: e.into(),
        };
        let mut w = csv::Writer::from_writer(Vec::new());
        w.write_record(&self.columns).map_err(csv_err)?;
        for (r, row) in self.rows.iter().enumerate() {
            let mut fields = Vec::with_capacity(row.len());
            for (c, cell) in row.iter().enumerate() {
                fields.push(match cell {
                    Cell::Number(Some(v)) if !v.is_finite() => {
                        return Err(OutputError::NonFinite {
                            path: path.to_owned(),
                            column: self.columns[c].clone(),
                            row: r,
                        });
                    }
                    Cell::Number(v) => v.map_or(String::new(), |v| format!("{v:?}")),
                    Cell::Text(t) => t.clone().unwrap_or_default(),
                    Cell::Flag(b) => b.to_string(),
                });
            }
            w.write_record(&fields).map_err(csv_err)?;
        }
        let bytes = w.into_inner().map_err(|e| OutputError::Io {
            path: path.to_owned(),
            source: e.into_error(),
        })?;
        write_atomic(path, &bytes)
    }
}

/// Write a matrix as CSV (no header; row-major, as a user would read it into MATLAB).
pub fn write_matrix_csv(path: &Path, m: &Mat<f64>) -> Result<(), OutputError> {
    let mut s = String::new();
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(OutputError::NonFinite {
                    path: path.to_owned(),
                    column: format!("{j}"),
                    row: i,
                });
            }
            if j > 0 {
                s.push(',');
            }
            s.push_str(&format!("{v:.17e}"));
        }
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// Encode a matrix in NumPy's `.npy` format version 1.0 (little-endian f64, C order).
pub fn npy_bytes(m: &Mat<f64>) -> Vec<u8> {
    let header = format!(
        "{{'descr': '<f8', 'fortran_order': False, 'shape': ({}, {}), }}",
        m.nrows(),
        m.ncols()
    );
    // Magic (6) + version (2) + header length (2) + header + '\n', padded to a multiple of 64.
    let unpadded = 10 + header.len() + 1;
    let pad = (64 - unpadded % 64) % 64;
    let header_len = header.len() + pad + 1;
    let mut out = Vec::with_capacity(10 + header_len + 8 * m.nrows() * m.ncols());
    out.extend_from_slice(b"\x93NUMPY\x01\x00");
    out.extend_from_slice(&(header_len as u16).to_le_bytes());
    out.extend_from_slice(header.as_bytes());
    out.extend(std::iter::repeat_n(b' ', pad));
    out.push(b'\n');
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            out.extend_from_slice(&m[(i, j)].to_le_bytes());
        }
    }
    out
}

/// Write a matrix as `.npy`, refusing non-finite values.
pub fn write_npy(path: &Path, m: &Mat<f64>) -> Result<(), OutputError> {
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            if !m[(i, j)].is_finite() {
                return Err(OutputError::NonFinite {
                    path: path.to_owned(),
                    column: format!("{j}"),
                    row: i,
                });
            }
        }
    }
    write_atomic(path, &npy_bytes(m))
}

/// Write a serializable value as pretty JSON, atomically.
pub fn write_json<T: serde::Serialize>(path: &Path, value: &T) -> Result<(), OutputError> {
    let s = serde_json::to_string_pretty(value).map_err(|e| OutputError::Json {
        path: path.to_owned(),
        message: e.to_string(),
    })?;
    write_atomic(path, s.as_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn npy_header_is_64_byte_aligned_and_data_little_endian() {
        let m = Mat::from_fn(2, 3, |i, j| (i * 3 + j) as f64);
        let b = npy_bytes(&m);
        assert_eq!(&b[..8], b"\x93NUMPY\x01\x00");
        let hl = u16::from_le_bytes([b[8], b[9]]) as usize;
        assert_eq!((10 + hl) % 64, 0);
        assert_eq!(b[10 + hl - 1], b'\n');
        assert_eq!(b.len(), 10 + hl + 48);
        let v5 = f64::from_le_bytes(b[10 + hl + 40..10 + hl + 48].try_into().unwrap());
        assert_eq!(v5, 5.0);
        assert!(String::from_utf8_lossy(&b[10..10 + hl]).contains("'shape': (2, 3)"));
    }

    #[derive(serde::Serialize, Default)]
    struct Rec {
        dc_percent: f64,
        reason: Option<String>,
    }

    #[test]
    fn records_round_trip_quote_text_and_refuse_non_finite_numbers() {
        let path = Path::new("x.csv");
        let rows = [
            Rec {
                dc_percent: 0.1 + 0.2,
                reason: Some("a, \"b\"".into()),
            },
            Rec {
                dc_percent: 5.0,
                reason: None,
            },
        ];
        let text = String::from_utf8(records_csv(path, &rows).unwrap()).unwrap();
        let mut r = csv::Reader::from_reader(text.as_bytes());
        assert_eq!(r.headers().unwrap(), vec!["dc_percent", "reason"]);
        let back: Vec<csv::StringRecord> = r.records().map(|x| x.unwrap()).collect();
        assert_eq!(back[0][0].parse::<f64>().unwrap(), 0.1 + 0.2);
        assert_eq!(&back[0][1], "a, \"b\"");
        assert_eq!(&back[1][1], "");
        // No records: the header alone.
        let empty = records_csv::<Rec>(path, &[]).unwrap();
        assert_eq!(String::from_utf8(empty).unwrap(), "dc_percent,reason\n");
        let bad = [Rec {
            dc_percent: f64::NAN,
            reason: None,
        }];
        match records_csv(path, &bad) {
            Err(OutputError::NonFinite { column, row, .. }) => {
                assert_eq!((column.as_str(), row), ("dc_percent", 0))
            }
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn a_text_table_refuses_non_finite_numbers_with_their_column() {
        let dir = std::env::temp_dir().join(format!("pf-text-{}", std::process::id()));
        let path = dir.join("t.csv");
        let mut t = TextTable::new(vec!["k".into(), "why".into()]);
        t.push(vec![
            Cell::Number(Some(1.5)),
            Cell::Text(Some("x,y".into())),
        ]);
        t.write_csv(&path).unwrap();
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            "k,why\n1.5,\"x,y\"\n"
        );
        t.push(vec![Cell::Number(Some(f64::INFINITY)), Cell::Flag(true)]);
        let e = t.write_csv(&dir.join("u.csv")).unwrap_err();
        assert!(e.to_string().contains("column `k`"), "{e}");
        assert!(!dir.join("u.csv").exists());
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn csv_refuses_non_finite_values_and_leaves_no_file() {
        let dir = std::env::temp_dir().join(format!("pneuflutter-csv-{}", std::process::id()));
        let path = dir.join("t.csv");
        let mut t = Table::new(&["a_m", "b_s"]);
        t.push(vec![1.0, f64::NAN]);
        let e = t.write_csv(&path).unwrap_err();
        assert!(matches!(e, OutputError::NonFinite { row: 0, .. }));
        assert!(!path.exists());
        let mut ok = Table::new(&["a_m"]);
        ok.push(vec![2.5]);
        ok.write_csv(&path).unwrap();
        assert!(
            std::fs::read_to_string(&path)
                .unwrap()
                .starts_with("a_m\n2.5")
        );
        std::fs::remove_dir_all(dir).ok();
    }
}
