//! A reader of the structural bulk data of a Nastran deck, into plain typed data (no
//! dependence on the structure's types): `GRID` (in the basic system or a `CORD2R`, `CORD2C` or
//! `CORD2S` one, CP and CD, with `GRDSET` defaults), the three systems (each reference chain to
//! basic resolved, through curvilinear systems too), `CQUAD4`,
//! `CTRIA3`, `CBAR` / `CBEAM` (connectivity, orientation vector or grid, offsets, pin flags,
//! property), `CONM2`, `CELAS2`, `PSHELL`, `PBAR`, `PBARL` (the `ROD`, `TUBE`, `BAR`, `BOX` and
//! `I` sections, with their area and inertias), a prismatic `PBEAM`, `MAT1` (E, G, ν completed
//! as Nastran does), `SPC1` (with `THRU`), `SPC`, `RBE2`, and `INCLUDE`. References between the
//! cards are checked on request ([`BulkDeck::check_references`]).
//!
//! The lines are read by `lex.rs`: small, large and free field with continuations; cards before
//! `BEGIN BULK` skipped, `ENDDATA` ending the deck; numbers in Nastran's forms (`1.5-3`, `1.5+3`,
//! `1.D0`, `.5`, an integer in a real field). Every card not read here is listed in
//! [`BulkDeck::unknown`] (and summed up by [`BulkDeck::warning`]), never silently dropped. Errors
//! ([`BulkError`]) name the file, the line and the card; the file sizes, the card count, the
//! fields of a card and the include depth are bounded.

mod cards;
mod coords;
mod lex;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

pub use coords::{CoordKind, Cord2r};

/// Largest total size of a deck and all the files it includes, bytes.
pub const MAX_TOTAL_BYTES: u64 = super::deck::MAX_DECK_BYTES;
/// Largest number of cards of a deck with its includes: far beyond a fin or a body model, whose
/// modes are solved with dense matrices.
pub const MAX_CARDS: usize = 1_000_000;
/// Largest number of fields of one card (an `SPC1` or `RBE2` with a long list of grids).
pub const MAX_CARD_FIELDS: usize = 100_000;
/// Largest number of grids of one `THRU` range.
pub const MAX_THRU: usize = 1_000_000;
/// Deepest chain of `INCLUDE`s.
pub const MAX_INCLUDE_DEPTH: usize = 16;

/// Errors reading a deck: each names the file (and the line, and the card when there is one).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BulkError {
    #[error("{file}: cannot read the deck: {message}")]
    Read { file: String, message: String },
    /// A line that is no card (a continuation with no card before it, too many fields, a
    /// limit reached).
    #[error("{file}:{line}: {message}")]
    Line {
        file: String,
        line: usize,
        message: String,
    },
    #[error("{file}:{line}: INCLUDE: {message}")]
    Include {
        file: String,
        line: usize,
        message: String,
    },
    /// A card with a bad field, a duplicate id or a reference that cannot be resolved.
    #[error("{file}:{line}: {card} {id}: {message}")]
    Card {
        file: String,
        line: usize,
        card: String,
        /// The card's id (its field 2 as written).
        id: String,
        message: String,
    },
}

/// Where a card starts: the file (an index into [`BulkDeck::files`]) and the 1-based line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Location {
    pub file: usize,
    pub line: usize,
}

/// A `GRID`: `x` as written in system `cp`, `basic` the same point in the basic system.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    pub id: u32,
    pub cp: u32,
    pub x: [f64; 3],
    pub basic: [f64; 3],
    /// The displacement system (0: basic).
    pub cd: u32,
    /// Permanent single-point constraints: component digits, ascending.
    pub ps: Vec<u8>,
    pub seid: u32,
    pub at: Location,
}

/// `CQUAD4` or `CTRIA3`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ShellKind {
    Cquad4,
    Ctria3,
}

/// The material orientation of a shell: an angle (degrees) or a coordinate system.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ShellOrientation {
    ThetaDeg(f64),
    Mcid(u32),
}

/// A `CQUAD4` (4 grids) or `CTRIA3` (3 grids).
#[derive(Debug, Clone, PartialEq)]
pub struct Shell {
    pub id: u32,
    pub kind: ShellKind,
    pub pid: u32,
    pub grids: Vec<u32>,
    pub orientation: ShellOrientation,
    pub zoffs: f64,
    pub tflag: i64,
    /// The corner thicknesses T1… (blank: the property's).
    pub thickness: Vec<Option<f64>>,
    pub at: Location,
}

/// `CBAR` or `CBEAM`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarKind {
    Cbar,
    Cbeam,
}

/// The orientation of a bar's plane 1: a vector (in the displacement system of end A, or as
/// `offt` says) or a grid G0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BarOrientation {
    Vector([f64; 3]),
    Grid(u32),
}

/// A `CBAR` or `CBEAM` (a prismatic beam: the end stations of a `CBEAM` are not read).
#[derive(Debug, Clone, PartialEq)]
pub struct Bar {
    pub id: u32,
    pub kind: BarKind,
    pub pid: u32,
    pub ga: u32,
    pub gb: u32,
    pub orientation: BarOrientation,
    /// How the orientation vector and offsets are given (`GGG` by default).
    pub offt: String,
    /// `CBEAM` only: the built-in twist field BIT given in place of OFFT.
    pub bit: Option<f64>,
    /// Pin flags at ends A and B: component digits released, ascending.
    pub pa: Vec<u8>,
    pub pb: Vec<u8>,
    /// Offset vectors at ends A and B.
    pub wa: [f64; 3],
    pub wb: [f64; 3],
    /// `CBEAM` only: the warping scalar points.
    pub sa: Option<u32>,
    pub sb: Option<u32>,
    pub at: Location,
}

/// A `CONM2`: a lumped mass at a grid, its offset and inertia (I11, I21, I22, I31, I32, I33)
/// in system `cid` (-1: the offset in basic from the grid).
#[derive(Debug, Clone, PartialEq)]
pub struct Conm2 {
    pub id: u32,
    pub grid: u32,
    pub cid: i64,
    pub mass: f64,
    pub offset: [f64; 3],
    pub inertia: [f64; 6],
    pub at: Location,
}

/// A `CELAS2`: a spring of stiffness `k` between (grid, component) ends; an end `None` is
/// grounded; component 0 is a scalar point.
#[derive(Debug, Clone, PartialEq)]
pub struct Celas2 {
    pub id: u32,
    pub k: f64,
    pub end1: Option<(u32, u8)>,
    pub end2: Option<(u32, u8)>,
    pub ge: f64,
    pub s: f64,
    pub at: Location,
}

/// A `PSHELL`, defaults filled as Nastran does (12I/T³ = 1, TS/T = 0.833333, Z1 and Z2 = ∓T/2).
#[derive(Debug, Clone, PartialEq)]
pub struct Pshell {
    pub id: u32,
    pub mid1: Option<u32>,
    pub t: Option<f64>,
    pub mid2: Option<i64>,
    pub twelve_i_t3: f64,
    pub mid3: Option<u32>,
    pub ts_t: f64,
    pub nsm: f64,
    pub z1: Option<f64>,
    pub z2: Option<f64>,
    pub mid4: Option<u32>,
    pub at: Location,
}

/// The card of a bar property.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BarProperty {
    Pbar,
    Pbarl,
    /// A prismatic `PBEAM`: every station's section that of end A.
    Pbeam,
}

/// A `PBAR`, a `PBARL` reduced to its section's area and inertias, or a prismatic `PBEAM`
/// (end A's section, the one of every station).
#[derive(Debug, Clone, PartialEq)]
pub struct Pbar {
    pub id: u32,
    pub card: BarProperty,
    pub mid: u32,
    pub area: f64,
    pub i1: f64,
    pub i2: f64,
    pub i12: f64,
    /// Torsional constant (of a `PBARL`: only for the `ROD` and `TUBE` sections, else `None`).
    pub j: Option<f64>,
    pub nsm: f64,
    /// Stress recovery points C, D, E, F (y, z) of a `PBAR` or of end A of a `PBEAM` (zeros of
    /// a `PBARL`).
    pub stress_points: [[f64; 2]; 4],
    /// Shear factors K1, K2 of a `PBAR` (`None`: blank, shear-rigid; also when I12 ≠ 0, for
    /// Nastran ignores them then) or a `PBEAM` (`None`: blank, which Nastran takes as 1).
    pub k1: Option<f64>,
    pub k2: Option<f64>,
    /// The `PBARL` section: its GROUP, TYPE and dimensions; `None` for a `PBAR`.
    pub section: Option<BarSection>,
    pub at: Location,
}

/// A `PBARL` section as written.
#[derive(Debug, Clone, PartialEq)]
pub struct BarSection {
    pub group: String,
    pub kind: String,
    pub dims: Vec<f64>,
}

/// A `MAT1`, with E, G and ν completed by Nastran's rule (two given: the third from
/// G = E / (2 (1 + ν)); E or G alone: the other and ν zero).
#[derive(Debug, Clone, PartialEq)]
pub struct Mat1 {
    pub id: u32,
    pub e: f64,
    pub g: f64,
    pub nu: f64,
    pub rho: f64,
    pub a: f64,
    pub tref: f64,
    pub ge: f64,
    pub st: f64,
    pub sc: f64,
    pub ss: f64,
    pub mcsid: u32,
    pub at: Location,
}

/// An `SPC1`: the components on the grids (a `THRU` range expanded).
#[derive(Debug, Clone, PartialEq)]
pub struct Spc1 {
    pub sid: u32,
    pub components: Vec<u8>,
    pub grids: Vec<u32>,
    pub at: Location,
}

/// An `SPC`: up to two (grid, components, enforced value) entries.
#[derive(Debug, Clone, PartialEq)]
pub struct Spc {
    pub sid: u32,
    pub entries: Vec<(u32, Vec<u8>, f64)>,
    pub at: Location,
}

/// An `RBE2`: the dependent components `cm` of the grids `gm` follow the independent grid `gn`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rbe2 {
    pub id: u32,
    pub gn: u32,
    pub cm: Vec<u8>,
    pub gm: Vec<u32>,
    pub alpha: f64,
    pub tref: f64,
    pub at: Location,
}

/// A card the reader does not read, listed so nothing is dropped silently.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownCard {
    pub name: String,
    pub at: Location,
}

/// The structural bulk data of a deck and its includes, keyed by id.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BulkDeck {
    /// The main file first, then each included file in the order read.
    pub files: Vec<PathBuf>,
    pub grids: BTreeMap<u32, Grid>,
    pub coords: BTreeMap<u32, Cord2r>,
    pub shells: BTreeMap<u32, Shell>,
    pub bars: BTreeMap<u32, Bar>,
    pub springs: BTreeMap<u32, Celas2>,
    pub masses: BTreeMap<u32, Conm2>,
    pub rbe2: BTreeMap<u32, Rbe2>,
    pub pshells: BTreeMap<u32, Pshell>,
    pub pbars: BTreeMap<u32, Pbar>,
    pub mat1: BTreeMap<u32, Mat1>,
    pub spc1: Vec<Spc1>,
    pub spc: Vec<Spc>,
    /// Cards not read, in deck order.
    pub unknown: Vec<UnknownCard>,
    /// `PARAM,WTMASS`'s value, where given (a PARAM is otherwise not read; Nastran multiplies
    /// every mass and density by it).
    pub wtmass: Option<(f64, Location)>,
    /// Lines skipped for a reason (an INCLUDE in the case control), each naming the file and line.
    pub notes: Vec<String>,
}

impl BulkDeck {
    /// `file:line` of a location.
    pub fn place(&self, at: Location) -> String {
        format!("{}:{}", self.files[at.file].display(), at.line)
    }

    /// One warning naming every card not read (each name, its count and its first place) and
    /// every skipped line; `None` if everything was read.
    pub fn warning(&self) -> Option<String> {
        if self.unknown.is_empty() && self.notes.is_empty() {
            return None;
        }
        let mut by_name: BTreeMap<&str, (usize, Location)> = BTreeMap::new();
        for u in &self.unknown {
            by_name.entry(&u.name).or_insert((0, u.at)).0 += 1;
        }
        let mut parts: Vec<String> = by_name
            .iter()
            .map(|(name, (n, at))| format!("{name} ×{n} (first at {})", self.place(*at)))
            .collect();
        let mut msg = String::new();
        if !parts.is_empty() {
            msg = format!(
                "{} card(s) not read (not part of the structural subset): {}",
                self.unknown.len(),
                parts.join(", ")
            );
        }
        parts = self.notes.clone();
        if !parts.is_empty() {
            if !msg.is_empty() {
                msg.push_str("; ");
            }
            msg.push_str(&parts.join("; "));
        }
        Some(msg)
    }
}

/// Read a deck file and the files it includes.
pub fn read_bulk(path: &Path) -> Result<BulkDeck, BulkError> {
    cards::build(lex::lex_file(path)?)
}

/// Read a deck from text; `name` names it in errors and is the directory INCLUDEs are relative to.
pub fn parse_bulk(text: &str, name: &Path) -> Result<BulkDeck, BulkError> {
    cards::build(lex::lex_str(text, name)?)
}

#[cfg(test)]
mod tests;

impl BulkDeck {
    /// Every reference between the cards resolved: each element's, mass's, rigid element's
    /// and constraint's grids are GRIDs of the deck, each shell's property a PSHELL and each
    /// bar's a PBAR / PBARL, each property's materials MAT1s; the first broken reference as an
    /// error naming the card (the reader itself only resolves coordinate systems, so a deck
    /// with cards outside the subset may still be read).
    pub fn check_references(&self) -> Result<(), BulkError> {
        let fail = |at: Location, card: &str, id: u32, message: String| BulkError::Card {
            file: self.files[at.file].display().to_string(),
            line: at.line,
            card: card.into(),
            id: id.to_string(),
            message,
        };
        let grid = |at, card: &str, id, g: u32| {
            if self.grids.contains_key(&g) {
                Ok(())
            } else {
                Err(fail(
                    at,
                    card,
                    id,
                    format!("grid {g} is not a GRID of the deck"),
                ))
            }
        };
        let mat = |at, card: &str, id, m: u32| {
            if self.mat1.contains_key(&m) {
                Ok(())
            } else {
                Err(fail(
                    at,
                    card,
                    id,
                    format!("material {m} is not a MAT1 of the deck"),
                ))
            }
        };
        for s in self.shells.values() {
            let card = if s.kind == ShellKind::Cquad4 {
                "CQUAD4"
            } else {
                "CTRIA3"
            };
            for &g in &s.grids {
                grid(s.at, card, s.id, g)?;
            }
            if !self.pshells.contains_key(&s.pid) {
                return Err(fail(
                    s.at,
                    card,
                    s.id,
                    format!("property {} is not a PSHELL of the deck", s.pid),
                ));
            }
        }
        for b in self.bars.values() {
            let card = if b.kind == BarKind::Cbar {
                "CBAR"
            } else {
                "CBEAM"
            };
            grid(b.at, card, b.id, b.ga)?;
            grid(b.at, card, b.id, b.gb)?;
            if let BarOrientation::Grid(g0) = b.orientation {
                grid(b.at, card, b.id, g0)?;
            }
            if !self.pbars.contains_key(&b.pid) {
                return Err(fail(
                    b.at,
                    card,
                    b.id,
                    format!(
                        "property {} is not a PBAR, PBARL or PBEAM of the deck",
                        b.pid
                    ),
                ));
            }
        }
        for s in self.springs.values() {
            for (g, _) in [s.end1, s.end2].into_iter().flatten() {
                grid(s.at, "CELAS2", s.id, g)?;
            }
        }
        for m in self.masses.values() {
            grid(m.at, "CONM2", m.id, m.grid)?;
            if m.cid > 0 && !self.coords.contains_key(&(m.cid as u32)) {
                return Err(fail(
                    m.at,
                    "CONM2",
                    m.id,
                    format!(
                        "CID {} is not a CORD2R, CORD2C or CORD2S of the deck",
                        m.cid
                    ),
                ));
            }
        }
        for r in self.rbe2.values() {
            for &g in std::iter::once(&r.gn).chain(&r.gm) {
                grid(r.at, "RBE2", r.id, g)?;
            }
        }
        for s in &self.spc1 {
            for &g in &s.grids {
                grid(s.at, "SPC1", s.sid, g)?;
            }
        }
        for s in &self.spc {
            for (g, _, _) in &s.entries {
                grid(s.at, "SPC", s.sid, *g)?;
            }
        }
        for p in self.pshells.values() {
            for m in [p.mid1, p.mid3, p.mid4].into_iter().flatten() {
                mat(p.at, "PSHELL", p.id, m)?;
            }
            if let Some(m) = p.mid2.filter(|&m| m > 0) {
                mat(p.at, "PSHELL", p.id, m as u32)?;
            }
        }
        for p in self.pbars.values() {
            let card = match p.card {
                BarProperty::Pbar => "PBAR",
                BarProperty::Pbarl => "PBARL",
                BarProperty::Pbeam => "PBEAM",
            };
            mat(p.at, card, p.id, p.mid)?;
        }
        Ok(())
    }
}
