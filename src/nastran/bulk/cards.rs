//! The cards into typed data (fields in pyNastran's numbering: 1 is field 2 of the first line,
//! 9 field 2 of the first continuation), then the coordinate systems resolved and every GRID
//! put into basic.

use std::collections::BTreeMap;

use super::coords::{self, Cord2r};
use super::lex::{Lexed, RawCard, integer, real};
use super::*;

/// One card being read: its fields and what an error names.
struct Card<'a> {
    raw: &'a RawCard,
    files: &'a [PathBuf],
}

impl Card<'_> {
    fn at(&self) -> Location {
        Location {
            file: self.raw.file,
            line: self.raw.line,
        }
    }

    fn error(&self, message: String) -> BulkError {
        BulkError::Card {
            file: self.files[self.raw.file].display().to_string(),
            line: self.raw.line,
            card: self.raw.name().to_string(),
            id: self.raw.fields.get(1).cloned().unwrap_or_default(),
            message,
        }
    }

    fn get(&self, i: usize) -> &str {
        self.raw.fields.get(i).map(String::as_str).unwrap_or("")
    }

    /// Nastran's field number of index `i` (the name is field 1; a continuation's data start
    /// at field 2 of its line), as "field N of line K of the card".
    fn name_field(&self, i: usize, what: &str) -> String {
        let (line, k) = ((i - 1) / 8, (i - 1) % 8 + 2);
        if line == 0 {
            format!("{what} (field {k})")
        } else {
            format!("{what} (field {k} of continuation {line})")
        }
    }

    fn opt_int(&self, i: usize, what: &str) -> Result<Option<i64>, BulkError> {
        let s = self.get(i);
        if s.is_empty() {
            return Ok(None);
        }
        integer(s).map(Some).ok_or_else(|| {
            self.error(format!(
                "{} `{s}` is not an integer",
                self.name_field(i, what)
            ))
        })
    }

    fn opt_id(&self, i: usize, what: &str, min: i64) -> Result<Option<u32>, BulkError> {
        match self.opt_int(i, what)? {
            None => Ok(None),
            Some(v) if v >= min && v <= u32::MAX as i64 => Ok(Some(v as u32)),
            Some(v) => Err(self.error(format!(
                "{} {v}: allowed is an integer from {min} to {}",
                self.name_field(i, what),
                u32::MAX
            ))),
        }
    }

    fn id(&self, i: usize, what: &str) -> Result<u32, BulkError> {
        self.opt_id(i, what, 1)?
            .ok_or_else(|| self.error(format!("{} is blank", self.name_field(i, what))))
    }

    fn id_or(&self, i: usize, what: &str, min: i64, default: u32) -> Result<u32, BulkError> {
        Ok(self.opt_id(i, what, min)?.unwrap_or(default))
    }

    fn opt_real(&self, i: usize, what: &str) -> Result<Option<f64>, BulkError> {
        let s = self.get(i);
        if s.is_empty() {
            return Ok(None);
        }
        real(s).map(Some).ok_or_else(|| {
            self.error(format!(
                "{} `{s}` is not a real number",
                self.name_field(i, what)
            ))
        })
    }

    fn real(&self, i: usize, what: &str) -> Result<f64, BulkError> {
        self.opt_real(i, what)?
            .ok_or_else(|| self.error(format!("{} is blank", self.name_field(i, what))))
    }

    fn real_or(&self, i: usize, what: &str, default: f64) -> Result<f64, BulkError> {
        Ok(self.opt_real(i, what)?.unwrap_or(default))
    }

    fn reals3(&self, i: usize, what: &str, default: f64) -> Result<[f64; 3], BulkError> {
        Ok([
            self.real_or(i, &format!("{what}1"), default)?,
            self.real_or(i + 1, &format!("{what}2"), default)?,
            self.real_or(i + 2, &format!("{what}3"), default)?,
        ])
    }

    /// Component digits (each 1-6, or `0` alone when `scalar`), ascending; blank: none.
    fn components(&self, i: usize, what: &str, scalar: bool) -> Result<Vec<u8>, BulkError> {
        let s = self.get(i);
        let mut d: Vec<u8> = Vec::new();
        if s == "0" && !scalar {
            // A zero is written for "none" (pyNastran writes a pin flag 0 so).
            return Ok(d);
        }
        for b in s.bytes() {
            let ok = matches!(b, b'1'..=b'6') || (scalar && b == b'0' && s.len() == 1);
            if !ok || d.contains(&(b - b'0')) {
                return Err(self.error(format!(
                    "{} `{s}`: allowed are component digits 1-6, each at most once{}",
                    self.name_field(i, what),
                    if scalar {
                        " (or 0 for a scalar point)"
                    } else {
                        ""
                    }
                )));
            }
            d.push(b - b'0');
        }
        d.sort_unstable();
        Ok(d)
    }

    /// No field from `i` on is given.
    fn none_after(&self, i: usize) -> Result<(), BulkError> {
        for k in i..self.raw.fields.len() {
            if !self.raw.fields[k].is_empty() {
                return Err(self.error(format!(
                    "{} `{}` is not a field of {}",
                    self.name_field(k, "field"),
                    self.raw.fields[k],
                    self.raw.name()
                )));
            }
        }
        Ok(())
    }

    fn last(&self) -> usize {
        self.raw
            .fields
            .iter()
            .rposition(|f| !f.is_empty())
            .unwrap_or(0)
    }
}

fn insert<T>(
    map: &mut BTreeMap<u32, T>,
    id: u32,
    value: T,
    card: &Card,
    first: impl Fn(&T) -> Location,
) -> Result<(), BulkError> {
    if let Some(old) = map.get(&id) {
        let at = first(old);
        return Err(card.error(format!(
            "id {id} is already defined at {}:{}",
            card.files[at.file].display(),
            at.line
        )));
    }
    map.insert(id, value);
    Ok(())
}

/// GRDSET defaults: CP, CD, PS, SEID.
#[derive(Default)]
struct GridDefaults {
    cp: Option<u32>,
    cd: Option<u32>,
    ps: Option<Vec<u8>>,
    seid: Option<u32>,
    at: Option<Location>,
}

pub(super) fn build(lexed: Lexed) -> Result<BulkDeck, BulkError> {
    let Lexed {
        cards,
        files,
        notes,
        ..
    } = lexed;
    let mut deck = BulkDeck {
        notes,
        ..Default::default()
    };
    // GRDSET first: it applies to every GRID wherever it stands.
    let mut grdset = GridDefaults::default();
    for raw in cards.iter().filter(|c| c.name() == "GRDSET") {
        let c = Card { raw, files: &files };
        if let Some(at) = grdset.at {
            return Err(c.error(format!(
                "a second GRDSET (the first at {}:{})",
                files[at.file].display(),
                at.line
            )));
        }
        grdset = GridDefaults {
            cp: c.opt_id(2, "CP", 0)?,
            cd: c.opt_id(6, "CD", 0)?,
            ps: Some(c.components(7, "PS", false)?),
            seid: c.opt_id(8, "SEID", 0)?,
            at: Some(c.at()),
        };
        c.none_after(9)?;
    }
    // Elements share one id space, properties another (as in Nastran).
    let mut element_at: BTreeMap<u32, Location> = BTreeMap::new();
    let mut property_at: BTreeMap<u32, Location> = BTreeMap::new();
    for raw in &cards {
        let c = Card { raw, files: &files };
        let at = c.at();
        match raw.name() {
            "GRDSET" => {}
            "GRID" => {
                let id = c.id(1, "ID")?;
                let ps = match c.get(7) {
                    "" => grdset.ps.clone().unwrap_or_default(),
                    _ => c.components(7, "PS", false)?,
                };
                let g = Grid {
                    id,
                    cp: match c.opt_id(2, "CP", 0)? {
                        Some(v) => v,
                        None => grdset.cp.unwrap_or(0),
                    },
                    x: c.reals3(3, "X", 0.0)?,
                    basic: [0.0; 3],
                    cd: match c.opt_id(6, "CD", 0)? {
                        Some(v) => v,
                        None => grdset.cd.unwrap_or(0),
                    },
                    ps,
                    seid: match c.opt_id(8, "SEID", 0)? {
                        Some(v) => v,
                        None => grdset.seid.unwrap_or(0),
                    },
                    at,
                };
                c.none_after(9)?;
                insert(&mut deck.grids, id, g, &c, |g| g.at)?;
            }
            name @ ("CORD2R" | "CORD2C" | "CORD2S") => {
                let id = c.id(1, "CID")?;
                let s = Cord2r {
                    id,
                    kind: match name {
                        "CORD2R" => coords::CoordKind::Rectangular,
                        "CORD2C" => coords::CoordKind::Cylindrical,
                        _ => coords::CoordKind::Spherical,
                    },
                    rid: c.id_or(2, "RID", 0, 0)?,
                    a: [c.real(3, "A1")?, c.real(4, "A2")?, c.real(5, "A3")?],
                    b: [c.real(6, "B1")?, c.real(7, "B2")?, c.real(8, "B3")?],
                    c: [c.real(9, "C1")?, c.real(10, "C2")?, c.real(11, "C3")?],
                    origin: [0.0; 3],
                    axes: [[0.0; 3]; 3],
                    at,
                };
                c.none_after(12)?;
                insert(&mut deck.coords, id, s, &c, |s| s.at)?;
            }
            name @ ("CQUAD4" | "CTRIA3") => {
                let id = c.id(1, "EID")?;
                let (kind, n, theta, zoffs, tflag, t1) = if name == "CQUAD4" {
                    (ShellKind::Cquad4, 4, 7, 8, 10, 11)
                } else {
                    (ShellKind::Ctria3, 3, 6, 7, 10, 11)
                };
                let grids = (0..n)
                    .map(|k| c.id(3 + k, &format!("G{}", k + 1)))
                    .collect::<Result<Vec<_>, _>>()?;
                let orientation = match c.get(theta) {
                    s if integer(s).is_some() => {
                        ShellOrientation::Mcid(c.id_or(theta, "MCID", 0, 0)?)
                    }
                    _ => ShellOrientation::ThetaDeg(c.real_or(theta, "THETA", 0.0)?),
                };
                let thickness = (0..n)
                    .map(|k| c.opt_real(t1 + k, &format!("T{}", k + 1)))
                    .collect::<Result<Vec<_>, _>>()?;
                let s = Shell {
                    id,
                    kind,
                    pid: c.id_or(2, "PID", 1, id)?,
                    grids,
                    orientation,
                    zoffs: c.real_or(zoffs, "ZOFFS", 0.0)?,
                    tflag: c.opt_int(tflag, "TFLAG")?.unwrap_or(0),
                    thickness,
                    at,
                };
                c.none_after(t1 + n)?;
                insert(&mut element_at, id, at, &c, |a| *a)?;
                deck.shells.insert(id, s);
            }
            name @ ("CBAR" | "CBEAM") => {
                let id = c.id(1, "EID")?;
                let kind = if name == "CBAR" {
                    BarKind::Cbar
                } else {
                    BarKind::Cbeam
                };
                let orientation = if integer(c.get(5)).is_some() {
                    if !(c.get(6).is_empty() && c.get(7).is_empty()) {
                        return Err(c.error(
                            "G0 (field 6) is given with X2 or X3: allowed is a grid G0 or a vector X1, X2, X3".into(),
                        ));
                    }
                    BarOrientation::Grid(c.id(5, "G0")?)
                } else {
                    if c.get(5).is_empty() && c.get(6).is_empty() && c.get(7).is_empty() {
                        return Err(c.error(
                            "the orientation (fields 6-8, X1 X2 X3 or G0) is blank (BAROR / BEAMOR defaults are not read)".into(),
                        ));
                    }
                    BarOrientation::Vector(c.reals3(5, "X", 0.0)?)
                };
                let (offt, bit) = match c.get(8) {
                    "" => ("GGG".to_string(), None),
                    s if kind == BarKind::Cbeam && real(s).is_some() => {
                        ("GGG".to_string(), Some(c.real(8, "BIT")?))
                    }
                    s => {
                        let ok = s.len() == 3
                            && s.starts_with(['G', 'B'])
                            && s[1..].bytes().all(|b| b == b'G' || b == b'O');
                        if !ok {
                            return Err(c.error(format!(
                                "OFFT (field 9) `{s}`: allowed is G or B, then G or O twice (GGG, BGG, GOO, …){}",
                                if kind == BarKind::Cbeam { ", or a real BIT" } else { "" }
                            )));
                        }
                        (s.to_string(), None)
                    }
                };
                let b = Bar {
                    id,
                    kind,
                    pid: c.id_or(2, "PID", 1, id)?,
                    ga: c.id(3, "GA")?,
                    gb: c.id(4, "GB")?,
                    orientation,
                    offt,
                    bit,
                    pa: c.components(9, "PA", false)?,
                    pb: c.components(10, "PB", false)?,
                    wa: c.reals3(11, "WA", 0.0)?,
                    wb: c.reals3(14, "WB", 0.0)?,
                    sa: if kind == BarKind::Cbeam {
                        c.opt_id(17, "SA", 0)?.filter(|&v| v > 0)
                    } else {
                        None
                    },
                    sb: if kind == BarKind::Cbeam {
                        c.opt_id(18, "SB", 0)?.filter(|&v| v > 0)
                    } else {
                        None
                    },
                    at,
                };
                c.none_after(if kind == BarKind::Cbeam { 19 } else { 17 })?;
                if b.ga == b.gb {
                    return Err(c.error(format!("GA and GB are both grid {}", b.ga)));
                }
                insert(&mut element_at, id, at, &c, |a| *a)?;
                deck.bars.insert(id, b);
            }
            "CELAS2" => {
                let id = c.id(1, "EID")?;
                let end =
                    |g: usize, comp: usize, n: &str| -> Result<Option<(u32, u8)>, BulkError> {
                        let Some(grid) = c.opt_id(g, &format!("G{n}"), 1)? else {
                            if !matches!(c.get(comp), "" | "0") {
                                return Err(c.error(format!("C{n} is given for a blank G{n}")));
                            }
                            return Ok(None);
                        };
                        let d = c.components(comp, &format!("C{n}"), true)?;
                        if d.len() > 1 {
                            return Err(c.error(format!(
                                "C{n} `{}`: allowed is one component",
                                c.get(comp)
                            )));
                        }
                        Ok(Some((grid, d.first().copied().unwrap_or(0))))
                    };
                let s = Celas2 {
                    id,
                    k: c.real(2, "K")?,
                    end1: end(3, 4, "1")?,
                    end2: end(5, 6, "2")?,
                    ge: c.real_or(7, "GE", 0.0)?,
                    s: c.real_or(8, "S", 0.0)?,
                    at,
                };
                c.none_after(9)?;
                insert(&mut element_at, id, at, &c, |a| *a)?;
                deck.springs.insert(id, s);
            }
            "CONM2" => {
                let id = c.id(1, "EID")?;
                let cid = c.opt_int(3, "CID")?.unwrap_or(0);
                if cid < -1 || cid > u32::MAX as i64 {
                    return Err(c.error(format!(
                        "CID (field 4) {cid}: allowed is -1 (basic offsets), 0 or a system id"
                    )));
                }
                let m = Conm2 {
                    id,
                    grid: c.id(2, "G")?,
                    cid,
                    mass: c.real_or(4, "M", 0.0)?,
                    offset: c.reals3(5, "X", 0.0)?,
                    inertia: [
                        c.real_or(9, "I11", 0.0)?,
                        c.real_or(10, "I21", 0.0)?,
                        c.real_or(11, "I22", 0.0)?,
                        c.real_or(12, "I31", 0.0)?,
                        c.real_or(13, "I32", 0.0)?,
                        c.real_or(14, "I33", 0.0)?,
                    ],
                    at,
                };
                c.none_after(15)?;
                insert(&mut deck.masses, id, m, &c, |m| m.at)?;
            }
            "PSHELL" => {
                let id = c.id(1, "PID")?;
                let t = c.opt_real(3, "T")?;
                let p = Pshell {
                    id,
                    mid1: c.opt_id(2, "MID1", 1)?,
                    t,
                    mid2: c.opt_int(4, "MID2")?,
                    twelve_i_t3: c.real_or(5, "12I/T**3", 1.0)?,
                    mid3: c.opt_id(6, "MID3", 1)?,
                    ts_t: c.real_or(7, "TS/T", 0.833333)?,
                    nsm: c.real_or(8, "NSM", 0.0)?,
                    z1: c.opt_real(9, "Z1")?.or(t.map(|t| -t / 2.)),
                    z2: c.opt_real(10, "Z2")?.or(t.map(|t| t / 2.)),
                    mid4: c.opt_id(11, "MID4", 1)?,
                    at,
                };
                c.none_after(12)?;
                insert(&mut property_at, id, at, &c, |a| *a)?;
                deck.pshells.insert(id, p);
            }
            "PBAR" => {
                let id = c.id(1, "PID")?;
                let i12 = c.real_or(19, "I12", 0.0)?;
                // Nastran ignores K1 and K2 when I12 is not zero.
                let (k1, k2) = if i12 == 0.0 {
                    (c.opt_real(17, "K1")?, c.opt_real(18, "K2")?)
                } else {
                    (None, None)
                };
                let p = Pbar {
                    id,
                    card: BarProperty::Pbar,
                    mid: c.id(2, "MID")?,
                    area: c.real_or(3, "A", 0.0)?,
                    i1: c.real_or(4, "I1", 0.0)?,
                    i2: c.real_or(5, "I2", 0.0)?,
                    j: Some(c.real_or(6, "J", 0.0)?),
                    nsm: c.real_or(7, "NSM", 0.0)?,
                    stress_points: [
                        [c.real_or(9, "C1", 0.0)?, c.real_or(10, "C2", 0.0)?],
                        [c.real_or(11, "D1", 0.0)?, c.real_or(12, "D2", 0.0)?],
                        [c.real_or(13, "E1", 0.0)?, c.real_or(14, "E2", 0.0)?],
                        [c.real_or(15, "F1", 0.0)?, c.real_or(16, "F2", 0.0)?],
                    ],
                    k1,
                    k2,
                    i12,
                    section: None,
                    at,
                };
                c.none_after(20)?;
                insert(&mut property_at, id, at, &c, |a| *a)?;
                deck.pbars.insert(id, p);
            }
            "PBARL" => {
                let id = c.id(1, "PID")?;
                let mid = c.id(2, "MID")?;
                let group = match c.get(3) {
                    "" => "MSCBML0".to_string(),
                    s => s.to_string(),
                };
                let kind = c.get(4).to_string();
                let n = match kind.as_str() {
                    "ROD" => 1,
                    "TUBE" | "BAR" => 2,
                    "BOX" => 4,
                    "I" => 6,
                    _ => {
                        return Err(c.error(format!(
                            "section TYPE (field 5) `{kind}` is not read (allowed: ROD, TUBE, BAR, BOX, I)"
                        )));
                    }
                };
                let dims = (0..n)
                    .map(|k| c.real(9 + k, &format!("DIM{}", k + 1)))
                    .collect::<Result<Vec<_>, _>>()?;
                let nsm = c.real_or(9 + n, "NSM", 0.0)?;
                c.none_after(10 + n)?;
                let (area, i1, i2, i12, j) = section(&kind, &dims).map_err(|m| c.error(m))?;
                let p = Pbar {
                    id,
                    card: BarProperty::Pbarl,
                    mid,
                    area,
                    i1,
                    i2,
                    i12,
                    j,
                    nsm,
                    stress_points: [[0.0; 2]; 4],
                    k1: None,
                    k2: None,
                    section: Some(BarSection { group, kind, dims }),
                    at,
                };
                insert(&mut property_at, id, at, &c, |a| *a)?;
                deck.pbars.insert(id, p);
            }
            "PBEAM" => {
                let p = pbeam(&c)?;
                insert(&mut property_at, p.id, at, &c, |a| *a)?;
                deck.pbars.insert(p.id, p);
            }
            "MAT1" => {
                let id = c.id(1, "MID")?;
                let (e, g, nu) = (
                    c.opt_real(2, "E")?,
                    c.opt_real(3, "G")?,
                    c.opt_real(4, "NU")?,
                );
                let (e, g, nu) = match (e, g, nu) {
                    (Some(e), Some(g), Some(nu)) => (e, g, nu),
                    (Some(e), None, Some(nu)) => (e, e / 2. / (1. + nu), nu),
                    (None, Some(g), Some(nu)) => (2. * (1. + nu) * g, g, nu),
                    (Some(e), Some(g), None) => (e, g, e / (2. * g) - 1.),
                    (Some(e), None, None) => (e, 0.0, 0.0),
                    (None, Some(g), None) => (0.0, g, 0.0),
                    _ => {
                        return Err(c.error(
                            "E (field 3) and G (field 4) are both blank: allowed is E or G (or both)".into(),
                        ));
                    }
                };
                let m = Mat1 {
                    id,
                    e,
                    g,
                    nu,
                    rho: c.real_or(5, "RHO", 0.0)?,
                    a: c.real_or(6, "A", 0.0)?,
                    tref: c.real_or(7, "TREF", 0.0)?,
                    ge: c.real_or(8, "GE", 0.0)?,
                    st: c.real_or(9, "ST", 0.0)?,
                    sc: c.real_or(10, "SC", 0.0)?,
                    ss: c.real_or(11, "SS", 0.0)?,
                    mcsid: c.id_or(12, "MCSID", 0, 0)?,
                    at,
                };
                c.none_after(13)?;
                insert(&mut deck.mat1, id, m, &c, |m| m.at)?;
            }
            "SPC1" => {
                let sid = c.id(1, "SID")?;
                let components = c.components(2, "C", true)?;
                let grids = grid_list(&c, 3)?;
                deck.spc1.push(Spc1 {
                    sid,
                    components,
                    grids,
                    at,
                });
            }
            "SPC" => {
                let sid = c.id(1, "SID")?;
                let mut entries = Vec::new();
                for k in 0..2 {
                    let i = 2 + 3 * k;
                    if let Some(g) = c.opt_id(i, &format!("G{}", k + 1), 1)? {
                        entries.push((
                            g,
                            c.components(i + 1, &format!("C{}", k + 1), true)?,
                            c.real_or(i + 2, &format!("D{}", k + 1), 0.0)?,
                        ));
                    } else if !(c.get(i + 1).is_empty() && c.get(i + 2).is_empty()) {
                        return Err(
                            c.error(format!("C{0} or D{0} is given for a blank G{0}", k + 1))
                        );
                    }
                }
                c.none_after(8)?;
                if entries.is_empty() {
                    return Err(c.error("no grid (G1, field 3, is blank)".into()));
                }
                deck.spc.push(Spc { sid, entries, at });
            }
            "RBE2" => {
                let id = c.id(1, "EID")?;
                let gn = c.id(2, "GN")?;
                let cm = c.components(3, "CM", false)?;
                if cm.is_empty() {
                    return Err(c.error("CM (field 4) is blank".into()));
                }
                // GM1 … then an optional real ALPHA and TREF (a real in a grid's place).
                let last = c.last();
                let mut end = last + 1;
                let mut alpha = 0.0;
                let mut tref = 0.0;
                let is_real = |i: usize| integer(c.get(i)).is_none() && real(c.get(i)).is_some();
                if last >= 5 && is_real(last) && is_real(last - 1) {
                    alpha = c.real(last - 1, "ALPHA")?;
                    tref = c.real(last, "TREF")?;
                    end = last - 1;
                } else if last >= 4 && is_real(last) {
                    alpha = c.real(last, "ALPHA")?;
                    end = last;
                }
                let mut gm = Vec::new();
                for i in 4..end {
                    if let Some(g) = c.opt_id(i, "GM", 1)? {
                        gm.push(g);
                    }
                }
                if gm.is_empty() {
                    return Err(c.error("no dependent grid GM (field 5 on)".into()));
                }
                let r = Rbe2 {
                    id,
                    gn,
                    cm,
                    gm,
                    alpha,
                    tref,
                    at,
                };
                insert(&mut element_at, id, at, &c, |a| *a)?;
                insert(&mut deck.rbe2, id, r, &c, |r| r.at)?;
            }
            "PARAM" if c.get(1) == "WTMASS" => {
                // Still listed as not read; its value kept, for it scales every mass.
                deck.wtmass = Some((c.real(2, "WTMASS")?, at));
                deck.unknown.push(UnknownCard {
                    name: "PARAM".into(),
                    at,
                });
            }
            name => deck.unknown.push(UnknownCard {
                name: name.to_string(),
                at,
            }),
        }
    }
    deck.files = files;
    resolve(&mut deck)?;
    Ok(deck)
}

/// The grids of fields `from…`: ids, or `G1 THRU G2`; blanks skipped.
fn grid_list(c: &Card, from: usize) -> Result<Vec<u32>, BulkError> {
    let fields: Vec<(usize, &str)> = (from..c.raw.fields.len())
        .map(|i| (i, c.get(i)))
        .filter(|(_, s)| !s.is_empty())
        .collect();
    let mut grids = Vec::new();
    let mut k = 0;
    while k < fields.len() {
        let (i, s) = fields[k];
        if s == "THRU" {
            return Err(c.error(format!(
                "{} THRU without a first grid",
                c.name_field(i, "field")
            )));
        }
        let g = c.id(i, "G")?;
        if fields.get(k + 1).map(|f| f.1) == Some("THRU") {
            let Some(&(j, _)) = fields.get(k + 2) else {
                return Err(c.error("THRU without a last grid".into()));
            };
            let last = c.id(j, "G")?;
            if last < g || (last - g) as usize >= MAX_THRU {
                return Err(c.error(format!(
                    "{g} THRU {last}: allowed is a last grid ≥ the first, at most {MAX_THRU} grids"
                )));
            }
            grids.extend(g..=last);
            k += 3;
        } else {
            grids.push(g);
            k += 1;
        }
    }
    if grids.is_empty() {
        return Err(c.error(format!(
            "no grid ({} on is blank)",
            c.name_field(from, "G1")
        )));
    }
    Ok(grids)
}

/// Area, I1, I2, I12 and (ROD, TUBE) J of a PBARL section; `Err` for dimensions that make no
/// section.
fn section(kind: &str, d: &[f64]) -> Result<(f64, f64, f64, f64, Option<f64>), String> {
    use std::f64::consts::PI;
    if let Some(k) = d.iter().position(|&x| x <= 0.0) {
        let bad = kind != "TUBE" || k == 0 || d[k] < 0.0;
        if bad {
            return Err(format!(
                "DIM{} {} of a {kind} section: allowed is > 0",
                k + 1,
                d[k]
            ));
        }
    }
    Ok(match kind {
        "ROD" => {
            let r = d[0];
            let a = PI * r * r;
            let i = a * r * r / 4.;
            (a, i, i, 0.0, Some(2.0 * i))
        }
        "TUBE" => {
            let (ro, ri) = (d[0], d[1]);
            if ri >= ro {
                return Err(format!(
                    "DIM2 {ri} ≥ DIM1 {ro}: the inner radius must be smaller"
                ));
            }
            let a = PI * (ro * ro - ri * ri);
            let i = PI * (ro.powf(4.0) - ri.powf(4.0)) / 4.;
            (a, i, i, 0.0, Some(2.0 * i))
        }
        "BAR" => {
            let (b, h) = (d[0], d[1]);
            (
                b * h,
                b * h.powf(3.0) / 12.,
                h * b.powf(3.0) / 12.,
                0.0,
                None,
            )
        }
        "BOX" => {
            // DIM1 width, DIM2 height, DIM3 top and bottom wall, DIM4 side walls.
            let (b, h, t1, t2) = (d[0], d[1], d[2], d[3]);
            let (bi, hi) = (b - 2. * t2, h - 2. * t1);
            if bi <= 0.0 || hi <= 0.0 {
                return Err("the walls (DIM3, DIM4) fill the box: allowed is DIM1 > 2 DIM4 and DIM2 > 2 DIM3".into());
            }
            (
                b * h - bi * hi,
                (b * h.powf(3.0) - bi * hi.powf(3.0)) / 12.,
                (h * b.powf(3.0) - hi * bi.powf(3.0)) / 12.,
                0.0,
                None,
            )
        }
        "I" => {
            // DIM1 height, DIM2 bottom flange width, DIM3 top flange width, DIM4 web thickness,
            // DIM5 bottom and DIM6 top flange thickness.
            let (h, a, b, tw, ta, tb) = (d[0], d[1], d[2], d[3], d[4], d[5]);
            let hw = h - ta - tb;
            if hw <= 0.0 || tw > a.min(b) {
                return Err("the flanges fill the height or the web is wider than a flange: allowed is DIM1 > DIM5 + DIM6 and DIM4 ≤ DIM2, DIM3".into());
            }
            let area = a * ta + hw * tw + b * tb;
            // Centroid height from the bottom face.
            let (ya, yw, yb) = (ta / 2., ta + hw / 2., h - tb / 2.);
            let yc = (a * ta * ya + hw * tw * yw + b * tb * yb) / area;
            let i1 = (a * ta.powf(3.0) + tw * hw.powf(3.0) + b * tb.powf(3.0)) / 12.
                + a * ta * (ya - yc).powf(2.0)
                + hw * tw * (yw - yc).powf(2.0)
                + b * tb * (yb - yc).powf(2.0);
            let i2 = (ta * a.powf(3.0) + hw * tw.powf(3.0) + tb * b.powf(3.0)) / 12.;
            (area, i1, i2, 0.0, None)
        }
        _ => unreachable!("section types are checked before"),
    })
}

/// Resolve every coordinate system to basic (through its RID chain) and put every GRID into basic.
fn resolve(deck: &mut BulkDeck) -> Result<(), BulkError> {
    let err = |at: Location, card: &str, id: u32, message: String| -> BulkError {
        BulkError::Card {
            file: deck.files[at.file].display().to_string(),
            line: at.line,
            card: card.into(),
            id: id.to_string(),
            message,
        }
    };
    let ids: Vec<u32> = deck.coords.keys().copied().collect();
    let mut done: BTreeMap<u32, Cord2r> = BTreeMap::new();
    for id in ids {
        // The chain from this system down to one already resolved or to basic.
        let mut chain = vec![id];
        loop {
            let top = deck.coords[chain.last().unwrap()].clone();
            if top.rid == 0 || done.contains_key(&top.rid) {
                break;
            }
            if chain.contains(&top.rid) {
                let s = &deck.coords[&id];
                return Err(err(
                    s.at,
                    s.kind.card(),
                    id,
                    format!(
                        "its reference systems (RID) form a cycle: {chain:?} → {}",
                        top.rid
                    ),
                ));
            }
            if !deck.coords.contains_key(&top.rid) {
                return Err(err(
                    top.at,
                    top.kind.card(),
                    top.id,
                    format!(
                        "RID {} is not a CORD2R, CORD2C or CORD2S of the deck",
                        top.rid
                    ),
                ));
            }
            chain.push(top.rid);
        }
        for &cid in chain.iter().rev() {
            if done.contains_key(&cid) {
                continue;
            }
            let mut s = deck.coords[&cid].clone();
            let (a, b, c) = match s.rid {
                0 => (s.a, s.b, s.c),
                r => {
                    let rs = &done[&r];
                    (
                        rs.point_to_basic(s.a),
                        rs.point_to_basic(s.b),
                        rs.point_to_basic(s.c),
                    )
                }
            };
            s.axes = coords::axes(a, b, c).map_err(|m| err(s.at, s.kind.card(), cid, m))?;
            s.origin = a;
            done.insert(cid, s);
        }
    }
    deck.coords = done;
    for g in deck.grids.values_mut() {
        for (what, cid) in [("CP", g.cp), ("CD", g.cd)] {
            if cid != 0 && !deck.coords.contains_key(&cid) {
                return Err(BulkError::Card {
                    file: deck.files[g.at.file].display().to_string(),
                    line: g.at.line,
                    card: "GRID".into(),
                    id: g.id.to_string(),
                    message: format!("{what} {cid} is not a CORD2R, CORD2C or CORD2S of the deck"),
                });
            }
        }
        g.basic = match g.cp {
            0 => g.x,
            cp => deck.coords[&cp].point_to_basic(g.x),
        };
    }
    Ok(())
}

/// A prismatic `PBEAM`: end A's section (fields 4-9), its stress points (the first
/// continuation, unless it is a station), the stations (`SO`, X/XB, A, I1, I2, I12, J, NSM;
/// after an `SO` of YES their stress points), each with the section of end A (a blank its
/// value), then K1, K2 (the line after the stations). A tapered beam is refused.
fn pbeam(c: &Card) -> Result<Pbar, BulkError> {
    let id = c.id(1, "PID")?;
    let mid = c.id(2, "MID")?;
    let end_a = [
        c.real_or(3, "A", 0.0)?,
        c.real_or(4, "I1", 0.0)?,
        c.real_or(5, "I2", 0.0)?,
        c.real_or(6, "I12", 0.0)?,
        c.real_or(7, "J", 0.0)?,
        c.real_or(8, "NSM", 0.0)?,
    ];
    let so = |i: usize| matches!(c.get(i), "YES" | "YESA" | "NO");
    let mut line = 9;
    let mut stress_points = [[0.0; 2]; 4];
    if !so(line) {
        for (k, p) in stress_points.iter_mut().enumerate() {
            *p = [
                c.real_or(line + 2 * k, "C/D/E/F", 0.0)?,
                c.real_or(line + 2 * k + 1, "C/D/E/F", 0.0)?,
            ];
        }
        line += 8;
    }
    while so(line) {
        let with_stress = c.get(line) == "YES";
        c.real(line + 1, "X/XB")?;
        for (k, (name, a)) in ["A", "I1", "I2", "I12", "J", "NSM"]
            .iter()
            .zip(end_a)
            .enumerate()
        {
            if let Some(v) = c.opt_real(line + 2 + k, name)?
                && v != a
            {
                return Err(c.error(format!(
                    "{} {v} differs from end A's {a}: a tapered PBEAM is not read (allowed: a prismatic one)",
                    c.name_field(line + 2 + k, name)
                )));
            }
        }
        line += if with_stress { 16 } else { 8 };
    }
    let (k1, k2) = (c.opt_real(line, "K1")?, c.opt_real(line + 1, "K2")?);
    // S1 … N2(B) (shear relief, warping, the neutral and non-structural mass axes) must be blank or zero.
    for i in line + 2..c.raw.fields.len() {
        if let Some(v) = c.opt_real(i, "field")?
            && v != 0.0
        {
            return Err(c.error(format!(
                "{} {v}: the shear relief, warping and axis offsets of a PBEAM are not read (allowed: blank or 0)",
                c.name_field(i, "field")
            )));
        }
    }
    Ok(Pbar {
        id,
        card: BarProperty::Pbeam,
        mid,
        area: end_a[0],
        i1: end_a[1],
        i2: end_a[2],
        i12: end_a[3],
        j: Some(end_a[4]),
        nsm: end_a[5],
        stress_points,
        k1,
        k2,
        section: None,
        at: c.at(),
    })
}
