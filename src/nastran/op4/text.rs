//! Formatted (text) OP4: integer header lines and Fortran `E` fields (module docs of
//! [`super`]). Values are read by the field width the matrix header names; a `D` exponent and
//! Fortran's three-digit exponent without its `E` (`1.0000000000000000-300`) are accepted.

use std::fmt::Write as _;

use super::{Header, Op4Error, Op4Matrix, Place, Precision, Sink, Storage};

/// A line of the file: 1-based number and text (without the line end).
struct Lines<'a> {
    lines: Vec<(usize, &'a str)>,
    next: usize,
}

/// What a line holds.
enum Kind {
    /// Integers only (a column or string header); how many.
    Integers(usize),
    /// Values (it holds a decimal point).
    Values,
    /// A matrix header (four integers in the first 32 characters, then a name).
    Header,
    Blank,
    Other,
}

fn kind(line: &str) -> Kind {
    let t = line.trim();
    let header = line.len() > 32
        && line.is_char_boundary(32)
        && line[..32].split_whitespace().count() == 4
        && line[..32]
            .split_whitespace()
            .all(|w| w.parse::<i64>().is_ok())
        && !line[32..].trim().is_empty();
    if t.is_empty() {
        Kind::Blank
    } else if header {
        Kind::Header
    } else if t.contains('.') {
        Kind::Values
    } else if t.split_whitespace().all(|w| w.parse::<i64>().is_ok()) {
        Kind::Integers(t.split_whitespace().count())
    } else {
        Kind::Other
    }
}

fn integers(line: &str) -> Vec<i64> {
    line.split_whitespace()
        .filter_map(|w| w.parse().ok())
        .collect()
}

/// One Fortran `E`/`D` field as a number.
fn field(s: &str) -> Option<f64> {
    let t = s.trim().replace(['D', 'd'], "E");
    if let Ok(v) = t.parse::<f64>() {
        return Some(v);
    }
    // Fortran drops the E of a three-digit exponent: 1.0000000000000000-300.
    let cut = t.rfind(['+', '-']).filter(|&i| i > 0)?;
    format!("{}E{}", &t[..cut], &t[cut..]).parse().ok()
}

pub(super) fn parse(
    bytes: &[u8],
    source: &str,
    keep: &dyn Fn(&str) -> bool,
) -> Result<Vec<Op4Matrix>, Op4Error> {
    let text = std::str::from_utf8(bytes).map_err(|e| Op4Error::Format {
        file: source.into(),
        at: format!("byte {}", e.valid_up_to()),
        message: "neither a binary OP4 (its first record marker is not 24) nor ASCII text".into(),
    })?;
    let mut lines = Lines {
        lines: text
            .split('\n')
            .enumerate()
            .map(|(i, l)| (i + 1, l.strip_suffix('\r').unwrap_or(l)))
            .collect(),
        next: 0,
    };
    let mut out = Vec::new();
    let mut place = Place::default();
    loop {
        // Skip blank lines between matrices and at the end.
        while lines
            .lines
            .get(lines.next)
            .is_some_and(|(_, l)| l.trim().is_empty())
        {
            lines.next += 1;
        }
        let Some(&(ln, line)) = lines.lines.get(lines.next) else {
            break;
        };
        lines.next += 1;
        let err = |place: &Place, ln: usize, message: String| Op4Error::Format {
            file: source.into(),
            at: place.describe(&format!("line {ln}")),
            message,
        };
        let index = out.len() + 1;
        let (h, width) = header(line).map_err(|m| err(&place, ln, m))?;
        place.matrix = Some((h.name.clone(), index));
        let shape = h.shape().map_err(|m| err(&place, ln, m))?;
        let (nrows, ncols, bigmat, complex, precision) = shape;
        let kept = keep(&h.name);
        let mut sink = Sink::new(nrows, ncols, complex, kept).map_err(|m| err(&place, ln, m))?;
        let mut storage = if bigmat {
            Storage::BigMat
        } else {
            Storage::Dense
        };
        let mut values = Vec::new();
        loop {
            while lines
                .lines
                .get(lines.next)
                .is_some_and(|(_, l)| l.trim().is_empty())
            {
                lines.next += 1;
            }
            let Some(&(ln, line)) = lines.lines.get(lines.next) else {
                return Err(err(
                    &place,
                    ln,
                    format!(
                        "the file ends before the matrix's closing column {} (truncated?)",
                        ncols + 1
                    ),
                ));
            };
            lines.next += 1;
            let ints = match kind(line) {
                Kind::Integers(3) => integers(line),
                _ => {
                    return Err(err(
                        &place,
                        ln,
                        "expected a column header `icol irow nw` (three integers)".into(),
                    ));
                }
            };
            let (icol, irow, nw) = (ints[0], ints[1], ints[2]);
            if icol == ncols as i64 + 1 {
                // The closing column: its value line(s) follow.
                read_values(&mut lines, width, &mut values, &place, source)?;
                break;
            }
            if irow > 0 {
                storage = Storage::Dense;
                read_values(&mut lines, width, &mut values, &place, source)?;
                if values.len() as i64 != nw {
                    return Err(err(
                        &place,
                        ln,
                        format!(
                            "column {icol} declares {nw} numbers but {} follow",
                            values.len()
                        ),
                    ));
                }
                store(&mut sink, icol, irow, &values, complex, precision)
                    .map_err(|m| err(&place, ln, m))?;
            } else if irow == 0 {
                if !bigmat {
                    storage = Storage::Sparse;
                }
                // Strings until the next column header.
                while let Some(&(sln, sline)) = lines.lines.get(lines.next) {
                    let row = match (kind(sline), bigmat) {
                        (Kind::Integers(1), false) => integers(sline)[0] & 0xFFFF,
                        (Kind::Integers(2), true) => integers(sline)[1],
                        (Kind::Integers(3), _) => break,
                        _ => {
                            return Err(err(
                                &place,
                                sln,
                                format!(
                                    "expected a string header of column {icol} ({}) or the next column header",
                                    if bigmat {
                                        "BIGMAT: two integers `L irow`"
                                    } else {
                                        "one integer IS = irow + 65536 (L + 1)"
                                    }
                                ),
                            ));
                        }
                    };
                    lines.next += 1;
                    read_values(&mut lines, width, &mut values, &place, source)?;
                    if values.is_empty() {
                        return Err(err(
                            &place,
                            sln,
                            format!("a string of column {icol} has no values"),
                        ));
                    }
                    store(&mut sink, icol, row, &values, complex, precision)
                        .map_err(|m| err(&place, sln, m))?;
                }
            } else {
                return Err(err(
                    &place,
                    ln,
                    format!("column {icol} has the row {irow} (allowed: ≥ 0)"),
                ));
            }
        }
        out.push(super::assemble(&h, shape, storage, sink.finish()));
        place.matrix = None;
    }
    if out.is_empty() {
        return Err(Op4Error::Format {
            file: source.into(),
            at: "line 1".into(),
            message: "the file holds no matrix".into(),
        });
    }
    Ok(out)
}

/// The matrix header line (`4I8`, the name in columns 33-40, the value format after) and the
/// field width of its values.
fn header(line: &str) -> Result<(Header, usize), String> {
    let bad = || {
        "expected a matrix header: columns, rows, form and type in four 8-character fields, the name in the next 8 and the value format (e.g. 1P,3E23.16)".to_string()
    };
    if !line.is_ascii() || line.len() < 33 {
        return Err(bad());
    }
    let int = |r: std::ops::Range<usize>| line[r].trim().parse::<i64>().map_err(|_| bad());
    let (ncols, nrows, form, type_code) = (int(0..8)?, int(8..16)?, int(16..24)?, int(24..32)?);
    let name = line[32..line.len().min(40)].trim().to_string();
    if name.is_empty() {
        return Err("the matrix header has a blank name".into());
    }
    // The format, e.g. "1P,3E23.16" or "1P,5E16.9": the field width follows the E.
    let width = if line.len() > 40 {
        let f = line[40..].trim().to_ascii_uppercase().replace('D', "E");
        let after_e = f.rsplit_once('E').map(|(_, w)| w);
        let w = after_e
            .and_then(|w| w.split('.').next())
            .and_then(|w| w.parse::<usize>().ok());
        match w {
            Some(w) if (8..=40).contains(&w) => w,
            _ => {
                return Err(format!(
                    "the matrix header's value format `{}` is not a Fortran E format such as 1P,3E23.16",
                    line[40..].trim()
                ));
            }
        }
    } else {
        16
    };
    Ok((
        Header {
            ncols,
            nrows,
            form,
            type_code,
            name,
        },
        width,
    ))
}

/// Read the value lines that follow into `values` (cleared first), up to the next line that is
/// not one.
fn read_values(
    lines: &mut Lines,
    width: usize,
    values: &mut Vec<f64>,
    place: &Place,
    source: &str,
) -> Result<(), Op4Error> {
    values.clear();
    while let Some(&(ln, line)) = lines.lines.get(lines.next) {
        if !matches!(kind(line), Kind::Values) {
            break;
        }
        lines.next += 1;
        let line = line.trim_end();
        let mut start = 0;
        while start < line.len() {
            let end = (start + width).min(line.len());
            let f = line.get(start..end).and_then(field);
            match f {
                Some(v) if v.is_finite() => values.push(v),
                _ => {
                    return Err(Op4Error::Format {
                        file: source.into(),
                        at: place.describe(&format!("line {ln}")),
                        message: format!(
                            "value {} (columns {}-{}) is not a finite number in the header's {width}-character fields",
                            start / width + 1,
                            start + 1,
                            end
                        ),
                    });
                }
            }
            start = end;
        }
    }
    Ok(())
}

/// Store one string of values (pairs for complex) from 1-based row `irow` of column `icol`.
fn store(
    sink: &mut Sink,
    icol: i64,
    irow: i64,
    values: &[f64],
    complex: bool,
    precision: Precision,
) -> Result<(), String> {
    let round = |v: f64| match precision {
        Precision::Double => Ok(v),
        Precision::Single => {
            let s = v as f32;
            if s.is_finite() {
                Ok(f64::from(s))
            } else {
                Err(format!("the value {v} overflows single precision"))
            }
        }
    };
    if complex {
        if !values.len().is_multiple_of(2) {
            return Err(format!(
                "column {icol} has {} numbers from row {irow}: a complex matrix needs (real, imaginary) pairs",
                values.len()
            ));
        }
        sink.check_string(icol, irow, values.len() / 2)?;
        for (k, p) in values.chunks_exact(2).enumerate() {
            sink.put(irow as usize + k, icol as usize, round(p[0])?, round(p[1])?);
        }
    } else {
        sink.check_string(icol, irow, values.len())?;
        for (k, &v) in values.iter().enumerate() {
            sink.put(irow as usize + k, icol as usize, round(v)?, 0.0);
        }
    }
    Ok(())
}

/// A number in Fortran's `1P,E<width>.<digits>` form: `d.ddd…E±xx`, or `d.ddd…±xxx` for a
/// three-digit exponent (Fortran's own), right-aligned in `width` characters.
fn fortran(v: f64, digits: usize, width: usize, single: bool) -> String {
    let s = if single {
        format!("{:.*e}", digits, v as f32)
    } else {
        format!("{v:.digits$e}")
    };
    let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
    let e: i32 = exponent.parse().unwrap_or(0);
    let sign = if e < 0 { '-' } else { '+' };
    let body = if e.abs() < 100 {
        format!("{mantissa}E{sign}{:02}", e.abs())
    } else {
        format!("{mantissa}{sign}{:03}", e.abs())
    };
    format!("{body:>width$}")
}

/// The text of an OP4 file (double: `1P,3E23.16`, single: `1P,5E16.9`; both round-trip).
pub(super) fn write(matrices: &[Op4Matrix]) -> String {
    let mut s = String::new();
    for m in matrices {
        let single = m.precision == Precision::Single;
        let (per_line, width, digits, format) = if single {
            (5, 16, 9, "1P,5E16.9")
        } else {
            (3, 23, 16, "1P,3E23.16")
        };
        let nrows = if m.storage == Storage::BigMat {
            -(m.nrows as i64)
        } else {
            m.nrows as i64
        };
        let _ = writeln!(
            s,
            "{:8}{:8}{:8}{:8}{:<8}{format}",
            m.ncols,
            nrows,
            m.form,
            m.type_code(),
            m.name
        );
        let words_per_real = if single { 1 } else { 2 };
        let per_entry = if m.is_complex() { 2 } else { 1 };
        let numbers = |s: &mut String, j: usize, first: usize, count: usize| {
            let mut on_line = 0;
            for i in first..first + count {
                let z = m.at(i, j);
                let parts: &[f64] = if m.is_complex() {
                    &[z.re, z.im]
                } else {
                    &[z.re]
                };
                for &v in parts {
                    s.push_str(&fortran(v, digits, width, single));
                    on_line += 1;
                    if on_line == per_line {
                        s.push('\n');
                        on_line = 0;
                    }
                }
            }
            if on_line > 0 {
                s.push('\n');
            }
        };
        for j in 0..m.ncols {
            let strings = super::strings(m, j);
            if strings.is_empty() {
                continue;
            }
            match m.storage {
                Storage::Dense => {
                    let (first, count) = strings[0];
                    let _ = writeln!(s, "{:8}{:8}{:8}", j + 1, first + 1, count * per_entry);
                    numbers(&mut s, j, first, count);
                }
                Storage::Sparse | Storage::BigMat => {
                    let big = m.storage == Storage::BigMat;
                    let header_words = if big { 2 } else { 1 };
                    let strings = split_for_is(&strings, big, per_entry * words_per_real);
                    let nw: usize = strings
                        .iter()
                        .map(|&(_, n)| header_words + n * per_entry * words_per_real)
                        .sum();
                    let _ = writeln!(s, "{:8}{:8}{:8}", j + 1, 0, nw);
                    for &(first, count) in &strings {
                        let l = count * per_entry * words_per_real;
                        if big {
                            let _ = writeln!(s, "{:8}{:8}", l + 1, first + 1);
                        } else {
                            let _ = writeln!(s, "{:8}", first + 1 + 65536 * (l + 1));
                        }
                        numbers(&mut s, j, first, count);
                    }
                }
            }
        }
        let _ = writeln!(s, "{:8}{:8}{:8}", m.ncols + 1, 1, 1);
        let _ = writeln!(s, "{}", fortran(1.0, digits, width, single));
    }
    s
}

/// Strings cut so that a one-word header `IS = irow + 65536 (L + 1)` fits a signed 32-bit
/// word (L + 1 ≤ 32767 words); BIGMAT strings are left whole.
pub(super) fn split_for_is(
    strings: &[(usize, usize)],
    bigmat: bool,
    words_per_entry: usize,
) -> Vec<(usize, usize)> {
    if bigmat {
        return strings.to_vec();
    }
    let max_entries = 32766 / words_per_entry;
    let mut out = Vec::with_capacity(strings.len());
    for &(first, count) in strings {
        let mut done = 0;
        while done < count {
            let n = (count - done).min(max_entries);
            out.push((first + done, n));
            done += n;
        }
    }
    out
}
