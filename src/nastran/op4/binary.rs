//! Binary OP4: Fortran sequential records of 4-byte words, each framed by its byte length
//! before and after (module docs of [`super`]). The byte order is the first marker's (24, the
//! header record's length). Every record's length is checked against the bytes left before it
//! is read, and the trailing marker against the leading one.

use super::{Header, Op4Error, Op4Matrix, Place, Precision, Sink, Storage};

/// `Some(big_endian)` if `bytes` start like a binary OP4 (a first marker of 24 or 48).
pub(super) fn detect(bytes: &[u8]) -> Option<bool> {
    let first: [u8; 4] = bytes.get(..4)?.try_into().ok()?;
    match (i32::from_le_bytes(first), i32::from_be_bytes(first)) {
        (24 | 48, _) => Some(false),
        (_, 24 | 48) => Some(true),
        _ => None,
    }
}

struct Records<'a> {
    bytes: &'a [u8],
    pos: usize,
    /// Records read so far (the 1-based number of the last one).
    count: usize,
    big_endian: bool,
}

impl<'a> Records<'a> {
    fn word(&self, b: &[u8]) -> i32 {
        let w: [u8; 4] = b[..4].try_into().unwrap_or([0; 4]);
        if self.big_endian {
            i32::from_be_bytes(w)
        } else {
            i32::from_le_bytes(w)
        }
    }

    /// The next record's payload and its byte offset, `None` at the end of the file.
    fn next(&mut self) -> Result<Option<(&'a [u8], usize)>, String> {
        let left = self.bytes.len() - self.pos;
        if left == 0 {
            return Ok(None);
        }
        let at = self.pos;
        self.count += 1;
        if left < 4 {
            return Err(format!(
                "{left} stray bytes at the end of the file (a record starts with a 4-byte length)"
            ));
        }
        let len = self.word(&self.bytes[at..]);
        let fits = usize::try_from(len)
            .ok()
            .filter(|&l| l.checked_add(8).is_some_and(|n| n <= left));
        let Some(len) = fits else {
            return Err(format!(
                "the record declares {len} bytes but only {} are left in the file (truncated or not an OP4 record)",
                left.saturating_sub(8)
            ));
        };
        let payload = &self.bytes[at + 4..at + 4 + len];
        let trailer = self.word(&self.bytes[at + 4 + len..]);
        if trailer as i64 != len as i64 {
            return Err(format!(
                "the record's trailing length marker is {trailer}, its leading one {len}"
            ));
        }
        self.pos = at + 8 + len;
        Ok(Some((payload, at)))
    }

    fn words(&self, payload: &[u8]) -> Vec<i32> {
        payload.chunks_exact(4).map(|w| self.word(w)).collect()
    }

    fn real(&self, b: &[u8], precision: Precision) -> f64 {
        match precision {
            Precision::Single => {
                let w: [u8; 4] = b[..4].try_into().unwrap_or([0; 4]);
                f64::from(if self.big_endian {
                    f32::from_be_bytes(w)
                } else {
                    f32::from_le_bytes(w)
                })
            }
            Precision::Double => {
                let w: [u8; 8] = b[..8].try_into().unwrap_or([0; 8]);
                if self.big_endian {
                    f64::from_be_bytes(w)
                } else {
                    f64::from_le_bytes(w)
                }
            }
        }
    }
}

pub(super) fn parse(
    bytes: &[u8],
    source: &str,
    big_endian: bool,
    keep: &dyn Fn(&str) -> bool,
) -> Result<Vec<Op4Matrix>, Op4Error> {
    let mut r = Records {
        bytes,
        pos: 0,
        count: 0,
        big_endian,
    };
    let mut out = Vec::new();
    let mut place = Place::default();
    let err = |place: &Place, record: usize, at: usize, message: String| Op4Error::Format {
        file: source.into(),
        at: place.describe(&format!("record {record} (byte {at})")),
        message,
    };
    loop {
        let next = r.next().map_err(|m| err(&place, r.count, r.pos, m))?;
        let Some((payload, at)) = next else {
            break;
        };
        if payload.len() == 48 {
            return Err(err(
                &place,
                r.count,
                at,
                "a 64-bit-word OP4 (48-byte header record) is not supported: write it with 32-bit words".into(),
            ));
        }
        if payload.len() != 24 {
            return Err(err(
                &place,
                r.count,
                at,
                format!(
                    "expected a matrix header record of 24 bytes (columns, rows, form, type, 8-character name), found {} bytes",
                    payload.len()
                ),
            ));
        }
        let w = r.words(&payload[..16]);
        let name_bytes = &payload[16..24];
        if !name_bytes
            .iter()
            .all(|b| b.is_ascii_graphic() || *b == b' ' || *b == 0)
        {
            return Err(err(
                &place,
                r.count,
                at,
                "the matrix name is not ASCII text".into(),
            ));
        }
        let name: String = String::from_utf8_lossy(name_bytes)
            .trim_matches(|c: char| c == ' ' || c == '\0')
            .to_string();
        let h = Header {
            ncols: i64::from(w[0]),
            nrows: i64::from(w[1]),
            form: i64::from(w[2]),
            type_code: i64::from(w[3]),
            name,
        };
        place.matrix = Some((h.name.clone(), out.len() + 1));
        let shape = h.shape().map_err(|m| err(&place, r.count, at, m))?;
        let (nrows, ncols, bigmat, complex, precision) = shape;
        let mut sink = Sink::new(nrows, ncols, complex, keep(&h.name))
            .map_err(|m| err(&place, r.count, at, m))?;
        let mut storage = if bigmat {
            Storage::BigMat
        } else {
            Storage::Dense
        };
        let word_bytes = if precision == Precision::Single { 4 } else { 8 };
        loop {
            let next = r.next().map_err(|m| err(&place, r.count, r.pos, m))?;
            let Some((payload, at)) = next else {
                return Err(err(
                    &place,
                    r.count + 1,
                    bytes.len(),
                    format!(
                        "the file ends before the matrix's closing column {} (truncated?)",
                        ncols + 1
                    ),
                ));
            };
            let e = |m: String| err(&place, r.count, at, m);
            if payload.len() < 12 || payload.len() % 4 != 0 {
                return Err(e(format!(
                    "a column record of {} bytes (allowed: the words icol, irow, nw and the data)",
                    payload.len()
                )));
            }
            let h3 = r.words(&payload[..12]);
            let (icol, irow, nw) = (i64::from(h3[0]), i64::from(h3[1]), i64::from(h3[2]));
            if icol == ncols as i64 + 1 {
                break;
            }
            let data = &payload[12..];
            if nw < 0 || nw as u64 * 4 != data.len() as u64 {
                return Err(e(format!(
                    "column {icol} declares {nw} words but its record holds {} data words",
                    data.len() / 4
                )));
            }
            let mut put_string = |row: i64, d: &[u8]| -> Result<(), String> {
                let per_entry = if complex { 2 * word_bytes } else { word_bytes };
                if !d.len().is_multiple_of(per_entry) {
                    return Err(format!(
                        "a string of column {icol} has {} bytes, not a whole number of {per_entry}-byte entries",
                        d.len()
                    ));
                }
                let n = d.len() / per_entry;
                sink.check_string(icol, row, n)?;
                for k in 0..n {
                    let b = &d[k * per_entry..];
                    let re = r.real(b, precision);
                    let im = if complex {
                        r.real(&b[word_bytes..], precision)
                    } else {
                        0.0
                    };
                    if !(re.is_finite() && im.is_finite()) {
                        return Err(format!(
                            "entry ({}, {icol}) is not finite",
                            row as usize + k
                        ));
                    }
                    sink.put(row as usize + k, icol as usize, re, im);
                }
                Ok(())
            };
            if irow > 0 {
                storage = Storage::Dense;
                put_string(irow, data).map_err(e)?;
            } else if irow == 0 {
                if !bigmat {
                    storage = Storage::Sparse;
                }
                let mut p = 0;
                while p < data.len() {
                    let head = if bigmat { 8 } else { 4 };
                    if data.len() - p < head {
                        return Err(e(format!("column {icol}: a string header is cut off")));
                    }
                    let (row, words) = if bigmat {
                        let l = i64::from(r.word(&data[p..]));
                        (i64::from(r.word(&data[p + 4..])), l - 1)
                    } else {
                        let is = i64::from(r.word(&data[p..]));
                        (is & 0xFFFF, (is >> 16) - 1)
                    };
                    p += head;
                    let fits = usize::try_from(words)
                        .ok()
                        .and_then(|w| w.checked_mul(4))
                        .filter(|&b| b <= data.len() - p);
                    let Some(len) = fits else {
                        return Err(e(format!(
                            "column {icol}: a string from row {row} declares {words} words, more than the {} left in the record",
                            (data.len() - p) / 4
                        )));
                    };
                    put_string(row, &data[p..p + len]).map_err(e)?;
                    p += len;
                }
            } else {
                return Err(e(format!(
                    "column {icol} has the row {irow} (allowed: ≥ 0)"
                )));
            }
        }
        out.push(super::assemble(&h, shape, storage, sink.finish()));
        place.matrix = None;
    }
    if out.is_empty() {
        return Err(Op4Error::Format {
            file: source.into(),
            at: "record 1".into(),
            message: "the file holds no matrix".into(),
        });
    }
    Ok(out)
}

/// The bytes of a binary OP4 file of `matrices` (checked by the caller).
pub(super) fn write(matrices: &[Op4Matrix], big_endian: bool) -> Vec<u8> {
    let mut out = Vec::new();
    let word = |out: &mut Vec<u8>, w: i32| {
        out.extend_from_slice(&if big_endian {
            w.to_be_bytes()
        } else {
            w.to_le_bytes()
        });
    };
    let real = |out: &mut Vec<u8>, v: f64, single: bool| {
        if single {
            let s = v as f32;
            out.extend_from_slice(&if big_endian {
                s.to_be_bytes()
            } else {
                s.to_le_bytes()
            });
        } else {
            out.extend_from_slice(&if big_endian {
                v.to_be_bytes()
            } else {
                v.to_le_bytes()
            });
        }
    };
    // A record: its length marker, the payload, the marker again.
    let record = |out: &mut Vec<u8>, payload: &[u8]| {
        word(out, payload.len() as i32);
        out.extend_from_slice(payload);
        word(out, payload.len() as i32);
    };
    for m in matrices {
        let single = m.precision == Precision::Single;
        let words_per_real = if single { 1 } else { 2 };
        let per_entry = if m.is_complex() { 2 } else { 1 };
        let mut p = Vec::with_capacity(24);
        let nrows = if m.storage == Storage::BigMat {
            -(m.nrows as i32)
        } else {
            m.nrows as i32
        };
        for w in [m.ncols as i32, nrows, m.form, m.type_code()] {
            word(&mut p, w);
        }
        p.extend_from_slice(format!("{:<8}", m.name).as_bytes());
        record(&mut out, &p);
        for j in 0..m.ncols {
            let strings = super::strings(m, j);
            if strings.is_empty() {
                continue;
            }
            let values = |p: &mut Vec<u8>, first: usize, count: usize| {
                for i in first..first + count {
                    let z = m.at(i, j);
                    real(p, z.re, single);
                    if m.is_complex() {
                        real(p, z.im, single);
                    }
                }
            };
            let mut p = Vec::new();
            match m.storage {
                Storage::Dense => {
                    let (first, count) = strings[0];
                    for w in [j + 1, first + 1, count * per_entry * words_per_real] {
                        word(&mut p, w as i32);
                    }
                    values(&mut p, first, count);
                }
                Storage::Sparse | Storage::BigMat => {
                    let big = m.storage == Storage::BigMat;
                    let strings =
                        super::text::split_for_is(&strings, big, per_entry * words_per_real);
                    let mut data = Vec::new();
                    for &(first, count) in &strings {
                        let l = count * per_entry * words_per_real;
                        if big {
                            word(&mut data, (l + 1) as i32);
                            word(&mut data, (first + 1) as i32);
                        } else {
                            word(&mut data, (first + 1 + 65536 * (l + 1)) as i32);
                        }
                        values(&mut data, first, count);
                    }
                    for w in [j + 1, 0, data.len() / 4] {
                        word(&mut p, w as i32);
                    }
                    p.extend_from_slice(&data);
                }
            }
            record(&mut out, &p);
        }
        // The closing column: ncols + 1, row 1, one value 1.0 in the matrix's precision.
        let mut p = Vec::new();
        for w in [m.ncols + 1, 1, words_per_real] {
            word(&mut p, w as i32);
        }
        real(&mut p, 1.0, single);
        record(&mut out, &p);
    }
    out
}
