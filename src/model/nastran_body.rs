//! `[structure.missile.body] deck`: the CBAR / CBEAM of a bulk-data deck ([`crate::nastran::bulk`])
//! into the missile body's Euler–Bernoulli beam ([`crate::structure::body::BodyElements`], the
//! elements of the TOML body: Hermite bending in the pitch plane, consistent mass, no shear
//! deformation, no rotary inertia of the sections), with Nastran's meaning of each card or a
//! clear error naming the deck, the card, its id, the field, what is wrong and what is allowed.
//!
//! **Axis and pitch plane.** The body is the whole missile's (the half model halves it, as the
//! TOML body). Its grids (the CBAR / CBEAM ends) lie on one straight line, within 1e-6 of the
//! body's length, from the nose grid (`nose_grid`, by default the grid of least basic X) to the
//! grid farthest from it, the base: their distance is `length_m`. Stations x run from the nose
//! grid aft. The pitch plane holds the axis and `up` (a basic direction, default +Z, within
//! 1e-6 of normal to the axis); w is the displacement along `up` and the pitch rotation is
//! about the lateral axis `e_y = up × e_x` (so `∂w/∂x = −R_y`, Nastran's R2 for a body along
//! basic X with Z up). Displacements in basic (CD 0).
//!
//! What is read:
//!
//! * `CBAR` / `CBEAM` between neighbouring grids of the axis (bars on the same two grids add);
//!   no pin flags, offsets, CBEAM twist BIT or warping points. The orientation vector (or G0)
//!   places plane 1: normal to the axis in the pitch plane, the pitch plane bends with I1; along
//!   the lateral axis, with I2; at another angle only a section with I1 = I2 (any orientation
//!   bends alike). I12 = 0 (a product of inertia couples pitch and yaw).
//! * `PBAR` shear-rigid (K1, K2 blank or 0: Nastran's infinite shear stiffness), `PBARL` of the
//!   parsed sections (ROD, TUBE, BAR, BOX, I: Nastran derives shear factors from the section,
//!   which this Euler–Bernoulli beam leaves out; the warning says so), a prismatic `PBEAM` with
//!   K1 = K2 = 0 (its blank is 1.0, shear-flexible: refused). EI = E I, mass per length
//!   `ρ A + NSM`; `MAT1` E > 0, ρ ≥ 0.
//! * `CONM2` (CID 0 or −1, no offset) at a grid of the axis: its mass on w and its pitch
//!   inertia `e_yᵀ J e_y` (J Nastran's `[[I11, −I21, −I31], [−I21, I22, −I32], [−I31, −I32,
//!   I33]]`) on the slope; products coupling pitch with roll or yaw refused.
//! * `SPC`, `SPC1`, GRID `PS` on components out of the pitch plane (left out, noted); one that
//!   holds w or the pitch rotation is refused (the body is free-free).
//!
//! The mass matrix is the consistent one (Nastran's `PARAM,COUPMASS,1`; its default lumps the
//! bar's mass). Units: SI, or `units = "in_lbf_s"` with `PARAM,WTMASS`, converted once on input
//! as for the fin deck ([`super::nastran`]). Every card outside the subset and every grid on
//! no bar is named in one warning.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use super::nastran::{mass_unit, mat1_elastic};
use crate::nastran::bulk::{BarKind, BarOrientation, BarProperty, BulkDeck};
use crate::nastran::units::Units;
use crate::structure::body::{BodyElements, LumpedMass};

/// Relative tolerance of the axis: grids off it, the length and `up`'s angle to it.
const AXIS_TOL: f64 = 1e-6;

/// The model-file side of a deck body: the keys of `[structure.missile.body]`, checked.
#[derive(Debug, Clone)]
pub struct DeckBodyKeys {
    pub units: Units,
    pub nose_grid: Option<u32>,
    /// The basic direction of w (up), unit or not.
    pub up: [f64; 3],
    /// The body's length (`length_m`), m.
    pub length_m: f64,
}

/// The body beam of a deck.
#[derive(Debug, Clone, PartialEq)]
pub struct DeckBody {
    pub elements: BodyElements,
    /// The CONM2s, each named by its card ("CONM2 7").
    pub masses: Vec<LumpedMass>,
    /// The grid at each node, nose first.
    pub grid_ids: Vec<u32>,
    /// What was left out or is worth saying, for the deck's warning.
    pub notes: Vec<String>,
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    a.map(|v| v * s)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

/// The body of `deck` (read from `path`); `key` prefixes the model keys named in messages
/// (`structure.missile.body`).
pub fn deck_body(
    path: &Path,
    deck: &BulkDeck,
    keys: &DeckBodyKeys,
    key: &str,
) -> Result<DeckBody, String> {
    let place = |at| deck.place(at);
    let allowed = "allowed in a body deck: CBAR, CBEAM, PBAR, PBARL, PBEAM, MAT1, CONM2, GRID and SPC / SPC1 out of the pitch plane; the fins are structure.missile.movable_fin and fixed_fin";
    if let Some(s) = deck.shells.values().next() {
        let card = match s.kind {
            crate::nastran::bulk::ShellKind::Cquad4 => "CQUAD4",
            crate::nastran::bulk::ShellKind::Ctria3 => "CTRIA3",
        };
        return Err(format!(
            "{}: {card} {}: plates are not part of the body beam ({allowed})",
            place(s.at),
            s.id
        ));
    }
    if let Some(s) = deck.springs.values().next() {
        return Err(format!(
            "{}: CELAS2 {}: springs are not read in a body deck ({allowed})",
            place(s.at),
            s.id
        ));
    }
    if let Some(r) = deck.rbe2.values().next() {
        return Err(format!(
            "{}: RBE2 {}: rigid elements are not read in a body deck ({allowed})",
            place(r.at),
            r.id
        ));
    }
    deck.check_references().map_err(|e| e.to_string())?;
    if deck.bars.is_empty() {
        return Err(format!(
            "{}: the deck has no CBAR or CBEAM: a body deck is a beam (allowed: CBAR / CBEAM along the body axis)",
            path.display()
        ));
    }
    if deck.bars.len() > crate::limits::MAX_BODY_ELEMENTS {
        return Err(format!(
            "{}: {} CBAR and CBEAM exceed the limit of {} body elements because {}",
            path.display(),
            deck.bars.len(),
            crate::limits::MAX_BODY_ELEMENTS,
            crate::limits::BODY_ELEMENTS_REASON
        ));
    }
    let length = keys.units.length();
    let mass = mass_unit(deck, keys.units, &format!("{key}.units"))?;
    let stress = keys.units.force() / (length * length);
    let card_of = |k: BarKind| match k {
        BarKind::Cbar => "CBAR",
        BarKind::Cbeam => "CBEAM",
    };

    // The axis: the bars' grids, from the nose grid to the farthest one.
    let body: BTreeSet<u32> = deck.bars.values().flat_map(|b| [b.ga, b.gb]).collect();
    let grid = |g: u32| &deck.grids[&g];
    for &g in &body {
        if grid(g).cd != 0 {
            return Err(format!(
                "{}: GRID {g}: CD = {}: displacements in another system are not read (allowed: CD 0, basic)",
                place(grid(g).at),
                grid(g).cd
            ));
        }
    }
    let nose = match keys.nose_grid {
        Some(n) if body.contains(&n) => n,
        Some(n) => {
            return Err(format!(
                "{key}.nose_grid = {n} is not a grid of a CBAR or CBEAM of {} (allowed: the body grid at the nose tip)",
                path.display()
            ));
        }
        None => {
            let x = |g: &u32| grid(*g).basic[0];
            let first = *body
                .iter()
                .min_by(|a, b| x(a).total_cmp(&x(b)))
                .expect("a bar has grids");
            let extent = body.iter().map(x).fold(f64::NEG_INFINITY, f64::max) - x(&first);
            if let Some(&other) = body
                .iter()
                .find(|&&g| g != first && (x(&g) - x(&first)).abs() <= AXIS_TOL * extent)
            {
                return Err(format!(
                    "{}: GRID {first} and GRID {other} both have the least basic X of the body's grids: the nose is not derived (allowed: give {key}.nose_grid, the grid at the nose tip)",
                    path.display()
                ));
            }
            first
        }
    };
    let p0 = grid(nose).basic;
    let base = *body
        .iter()
        .max_by(|a, b| norm(sub(grid(**a).basic, p0)).total_cmp(&norm(sub(grid(**b).basic, p0))))
        .expect("a bar has grids");
    let span = norm(sub(grid(base).basic, p0));
    if !(span.is_finite() && span > 0.0) {
        return Err(format!(
            "{}: the body's grids are all at one point: a body deck is a beam along the axis",
            path.display()
        ));
    }
    let span_m = span * length;
    if (span_m - keys.length_m).abs() > AXIS_TOL * keys.length_m {
        return Err(format!(
            "{}: the body's grids span {span_m} m from the nose GRID {nose} to GRID {base}, but {key}.length_m = {}: the beam runs from the nose tip to the base (allowed: a deck body as long as length_m, within 1e-6)",
            path.display(),
            keys.length_m
        ));
    }
    let ex = scale(sub(grid(base).basic, p0), 1.0 / span);
    // `up` scaled by its largest component first (its norm may overflow).
    let up_max = keys.up.iter().fold(0.0f64, |a, b| a.max(b.abs()));
    let up_given = scale(keys.up, 1.0 / up_max);
    let up_len = norm(up_given);
    if !(up_len.is_finite() && up_len > 0.0) || (dot(up_given, ex) / up_len).abs() > AXIS_TOL {
        return Err(format!(
            "{key}.up = {:?} is not normal to the body axis {ex:?} (nose GRID {nose} to GRID {base}) of {} (allowed: a basic direction normal to the axis, within 1e-6: the up of the pitch plane)",
            keys.up,
            path.display()
        ));
    }
    let up = {
        let u = sub(up_given, scale(ex, dot(up_given, ex)));
        scale(u, 1.0 / norm(u))
    };
    let ey = cross(up, ex);
    // Stations, every grid on the axis.
    let mut stations: Vec<(f64, u32)> = Vec::with_capacity(body.len());
    for &g in &body {
        let d = sub(grid(g).basic, p0);
        let s = dot(d, ex);
        let off = norm(sub(d, scale(ex, s)));
        if off > AXIS_TOL * span || s < -AXIS_TOL * span {
            return Err(format!(
                "{}: GRID {g} is {} off the body axis (nose GRID {nose} to GRID {base}) at station {} (allowed: every grid of a CBAR / CBEAM on the axis between them, within 1e-6 of the length)",
                place(grid(g).at),
                off * length,
                s * length
            ));
        }
        stations.push((s.max(0.0), g));
    }
    stations.sort_by(|a, b| a.0.total_cmp(&b.0));
    for w in stations.windows(2) {
        if w[1].0 - w[0].0 <= 1e-9 * span {
            return Err(format!(
                "{}: GRID {} and GRID {} are at the same station {} m of the body axis (allowed: one grid per station)",
                path.display(),
                w[0].1,
                w[1].1,
                w[0].0 * length
            ));
        }
    }
    let index: BTreeMap<u32, usize> = stations
        .iter()
        .enumerate()
        .map(|(i, &(_, g))| (g, i))
        .collect();
    let n_el = stations.len() - 1;
    let mut ei = vec![0.0; n_el];
    let mut mpl = vec![0.0; n_el];
    let mut held = vec![false; n_el];
    let mut notes = Vec::new();
    let mut pbarl_noted = BTreeSet::new();
    for b in deck.bars.values() {
        let card = card_of(b.kind);
        let fail = |m: String| format!("{}: {card} {}: {m}", place(b.at), b.id);
        let (ia, ib) = (index[&b.ga], index[&b.gb]);
        if ia.abs_diff(ib) != 1 {
            return Err(fail(format!(
                "GA {} and GB {} are not neighbouring grids of the axis (it spans {} grid(s) between them) (allowed: a bar between neighbouring grids: one body element)",
                b.ga,
                b.gb,
                ia.abs_diff(ib).saturating_sub(1)
            )));
        }
        if !b.pa.is_empty() || !b.pb.is_empty() {
            return Err(fail(
                "PA / PB (fields 10, 11) release components: pin flags are not read (allowed: blank)".into(),
            ));
        }
        if b.wa != [0.0; 3] || b.wb != [0.0; 3] {
            return Err(fail(
                "W1A … W3B (fields 12-17) offset the bar from its grids: offsets are not read (allowed: blank or 0)".into(),
            ));
        }
        if b.bit.is_some_and(|v| v != 0.0) || b.sa.is_some() || b.sb.is_some() {
            return Err(fail(
                "BIT, SA or SB: a pre-twisted or warping beam is not read (allowed: blank)".into(),
            ));
        }
        let e = ia.min(ib);
        let axis = scale(ex, if ib > ia { 1.0 } else { -1.0 });
        let v = match b.orientation {
            BarOrientation::Vector(v) => v,
            BarOrientation::Grid(g0) => sub(grid(g0).basic, grid(b.ga).basic),
        };
        let v_perp = sub(v, scale(axis, dot(v, axis)));
        let off_axis = norm(v_perp);
        if off_axis.is_nan() || off_axis <= 1e-9 * norm(v) {
            return Err(fail(format!(
                "the orientation (X1-X3 or G0, fields 6-8) {v:?} is along the bar: it places no plane 1 (allowed: a vector or G0 off the axis)"
            )));
        }
        let n1 = scale(v_perp, 1.0 / norm(v_perp));
        let p = &deck.pbars[&b.pid];
        let pcard = match p.card {
            BarProperty::Pbar => "PBAR",
            BarProperty::Pbarl => "PBARL",
            BarProperty::Pbeam => "PBEAM",
        };
        let pfail = |m: String| format!("{}: {pcard} {}: {m}", place(p.at), p.id);
        if p.i12 != 0.0 {
            return Err(pfail(format!(
                "I12 = {}: a product of inertia couples bending in pitch and yaw (allowed: 0 or blank)",
                p.i12
            )));
        }
        let inertia = if dot(n1, ey).abs() <= AXIS_TOL {
            p.i1
        } else if dot(n1, up).abs() <= AXIS_TOL {
            p.i2
        } else if (p.i1 - p.i2).abs() <= 1e-12 * p.i1.abs().max(p.i2.abs()) {
            p.i1
        } else {
            let angle = dot(n1, ey).atan2(dot(n1, up)).to_degrees();
            return Err(fail(format!(
                "its plane 1 (the orientation vector {v:?}) is {angle:.3}° from the pitch plane and PBAR/PBARL/PBEAM {} has I1 = {} ≠ I2 = {}: its bending would couple pitch and yaw (allowed: the orientation in the pitch plane (I1 bends in it) or along the lateral axis (I2), or a section with I1 = I2)",
                p.id, p.i1, p.i2
            )));
        };
        match p.card {
            BarProperty::Pbar => {
                for (name, k) in [("K1", p.k1), ("K2", p.k2)] {
                    if let Some(k) = k.filter(|&k| k != 0.0) {
                        return Err(pfail(format!(
                            "{name} = {k} makes the bar shear-flexible: the body beam is Euler–Bernoulli (allowed: K1, K2 blank or 0, Nastran's infinite shear stiffness)"
                        )));
                    }
                }
            }
            BarProperty::Pbeam => {
                for (name, k) in [("K1", p.k1), ("K2", p.k2)] {
                    if k != Some(0.0) {
                        return Err(pfail(format!(
                            "{name} = {}: a PBEAM's shear factor (blank: 1.0) makes the beam shear-flexible: the body beam is Euler–Bernoulli (allowed: K1 = K2 = 0.0, no shear flexibility)",
                            k.map_or("blank".to_string(), |k| k.to_string())
                        )));
                    }
                }
            }
            BarProperty::Pbarl => {
                if pbarl_noted.insert(p.id) {
                    notes.push(format!(
                        "PBARL {} ({}): Nastran adds the shear flexibility of the section, which the Euler–Bernoulli body beam leaves out",
                        p.id,
                        p.section.as_ref().map_or("", |s| s.kind.as_str())
                    ));
                }
            }
        }
        if !(inertia.is_finite() && inertia > 0.0) {
            return Err(pfail(format!(
                "the inertia bending in the pitch plane ({}) is {inertia}: allowed is > 0",
                if inertia == p.i1 { "I1" } else { "I2" }
            )));
        }
        if !(p.area.is_finite() && p.area >= 0.0 && p.nsm.is_finite()) {
            return Err(pfail(format!(
                "A = {}, NSM = {}: allowed is a finite area ≥ 0 and a finite NSM",
                p.area, p.nsm
            )));
        }
        let (young, _, _) = mat1_elastic(deck, p.mid)?;
        let rho = deck.mat1[&p.mid].rho;
        if !(rho.is_finite() && rho >= 0.0) {
            return Err(format!(
                "{}: MAT1 {}: RHO = {rho}: allowed is a density ≥ 0",
                place(deck.mat1[&p.mid].at),
                p.mid
            ));
        }
        let m_per_l = (rho * p.area + p.nsm) * mass / length;
        if m_per_l < 0.0 {
            return Err(pfail(format!(
                "RHO A + NSM = {}: a negative mass per length (allowed: ≥ 0)",
                rho * p.area + p.nsm
            )));
        }
        ei[e] += young * inertia * stress * length.powi(4);
        mpl[e] += m_per_l;
        held[e] = true;
    }
    if let Some(e) = held.iter().position(|h| !h) {
        return Err(format!(
            "{}: no CBAR or CBEAM joins GRID {} and GRID {} (stations {} and {} m): the body beam would be cut there (allowed: a bar between every two neighbouring grids of the axis)",
            path.display(),
            stations[e].1,
            stations[e + 1].1,
            stations[e].0 * length,
            stations[e + 1].0 * length
        ));
    }

    // Lumped masses.
    let mut masses = Vec::with_capacity(deck.masses.len());
    for m in deck.masses.values() {
        let fail = |msg: String| format!("{}: CONM2 {}: {msg}", place(m.at), m.id);
        let Some(&i) = index.get(&m.grid) else {
            return Err(fail(format!(
                "grid {} is on no CBAR or CBEAM of the body (allowed: a mass at a grid of the body axis)",
                m.grid
            )));
        };
        let offset = match m.cid {
            0 => m.offset,
            -1 => sub(m.offset, grid(m.grid).basic),
            c => {
                return Err(fail(format!(
                    "CID = {c}: a mass in another system is not read (allowed: CID 0 or -1, basic)"
                )));
            }
        };
        if norm(offset) > 1e-9 * span {
            return Err(fail(format!(
                "X1-X3 {offset:?}: a mass offset from its grid is not read (allowed: no offset; a GRID of the axis at the mass's station)"
            )));
        }
        let [i11, i21, i22, i31, i32, i33] = m.inertia;
        if ![m.mass, i11, i21, i22, i31, i32, i33]
            .iter()
            .all(|v| v.is_finite())
            || m.mass < 0.0
        {
            return Err(fail(
                "the mass is negative, or a mass or inertia is not finite (allowed: M ≥ 0, finite I11-I33)".into(),
            ));
        }
        let j = [[i11, -i21, -i31], [-i21, i22, -i32], [-i31, -i32, i33]];
        let jv = |a: [f64; 3]| [dot(j[0], a), dot(j[1], a), dot(j[2], a)];
        let pitch = dot(ey, jv(ey));
        let products = [dot(ey, jv(ex)), dot(ey, jv(up))];
        let size = [i11, i22, i33].iter().fold(0.0f64, |a, b| a.max(b.abs()));
        if products.iter().any(|p| p.abs() > 1e-12 * size) {
            return Err(fail(format!(
                "its inertia couples the pitch rotation with roll or yaw (products {products:?} about the lateral axis {ey:?}) (allowed: I21, I32 or the products of the lateral axis zero: a section symmetric about the pitch plane)"
            )));
        }
        if pitch < 0.0 {
            return Err(fail(format!(
                "its pitch inertia {pitch} is negative (allowed: ≥ 0)"
            )));
        }
        masses.push(LumpedMass {
            name: format!("CONM2 {}", m.id),
            station_m: stations[i].0 * length,
            mass_kg: m.mass * mass,
            pitch_inertia_kg_m2: pitch * mass * length * length,
        });
    }

    // Constraints: none may hold the pitch plane's w or rotation.
    let in_plane = |c: u8| match c {
        1..=3 => up[c as usize - 1].abs() > 1e-12,
        4..=6 => ey[c as usize - 4].abs() > 1e-12,
        _ => true,
    };
    let check = |g: u32, comps: &[u8], what: String| -> Result<bool, String> {
        if !body.contains(&g) {
            return Ok(false);
        }
        if let Some(&c) = comps.iter().find(|&&c| in_plane(c)) {
            return Err(format!(
                "{what} holds component {c} of GRID {g}, which moves the body in its pitch plane: the missile is free-free (allowed: components out of the pitch plane only)"
            ));
        }
        Ok(!comps.is_empty())
    };
    let mut held_out = false;
    for &g in &body {
        held_out |= check(
            g,
            &grid(g).ps,
            format!("{}: GRID {g}: PS", place(grid(g).at)),
        )?;
    }
    for s in &deck.spc1 {
        for &g in &s.grids {
            held_out |= check(g, &s.components, format!("{}: SPC1 {}", place(s.at), s.sid))?;
        }
    }
    for s in &deck.spc {
        for (g, comps, _) in &s.entries {
            held_out |= check(*g, comps, format!("{}: SPC {}", place(s.at), s.sid))?;
        }
    }
    if held_out {
        notes.push(
            "the GRID PS, SPC and SPC1 components out of the pitch plane are left out (the body beam has none)".into(),
        );
    }
    let orientation: BTreeSet<u32> = deck
        .bars
        .values()
        .filter_map(|b| match b.orientation {
            BarOrientation::Grid(g) => Some(g),
            BarOrientation::Vector(_) => None,
        })
        .filter(|g| !body.contains(g))
        .collect();
    let unused = deck.grids.len() - body.len() - orientation.len();
    if unused > 0 {
        notes.push(format!(
            "{unused} GRID(s) on no CBAR or CBEAM (nor a G0) left out"
        ));
    }
    Ok(DeckBody {
        elements: BodyElements {
            nodes_m: stations.iter().map(|s| s.0 * length).collect(),
            bending_stiffness_n_m2: ei,
            mass_per_length_kg_m: mpl,
        },
        masses,
        grid_ids: stations.iter().map(|s| s.1).collect(),
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nastran::bulk::parse_bulk;

    const E: f64 = 7.0e10;
    const RHO: f64 = 2800.0;

    /// Five grids on basic X from 0 to 4 m, four CBAR on PBAR 1 (A 2e-3, I1 1e-6, I2 3e-6),
    /// MAT1 1, a CONM2 at grid 3; `extra` cards appended, `replace` swaps a line.
    fn deck(extra: &str, replace: Option<(&str, &str)>) -> String {
        let mut d = String::from("BEGIN BULK\n");
        for i in 0..5 {
            d += &format!("GRID,{},,{}.,0.,0.\n", i + 1, i);
        }
        for e in 1..=4 {
            d += &format!("CBAR,{e},1,{e},{},0.,0.,1.\n", e + 1);
        }
        d += "PBAR,1,1,2.E-3,1.E-6,3.E-6,1.E-6\nMAT1,1,7.E10,,0.3,2800.\n";
        d += "CONM2,10,3,,5.,,,,\n,0.1,,0.3,,,0.2\n";
        d += extra;
        if let Some((from, to)) = replace {
            assert!(d.contains(from), "{from}");
            d = d.replacen(from, to, 1);
        }
        d + "ENDDATA\n"
    }

    fn keys() -> DeckBodyKeys {
        DeckBodyKeys {
            units: Units::Si,
            nose_grid: None,
            up: [0.0, 0.0, 1.0],
            length_m: 4.0,
        }
    }

    fn read(text: &str, keys: &DeckBodyKeys) -> Result<DeckBody, String> {
        let path = Path::new("body.bdf");
        let bulk = parse_bulk(text, path).map_err(|e| e.to_string())?;
        deck_body(path, &bulk, keys, "structure.missile.body")
    }

    /// The cards by their definitions (MSC QRG): EI = E I1 with the orientation vector in the
    /// pitch plane (plane 1 bends in it), E I2 along the lateral axis; mass per length ρA + NSM;
    /// the CONM2's mass and its inertia about the lateral axis (I22 for a body along X, Z up);
    /// the nose at the least X, stations from it.
    #[test]
    fn bars_and_masses_by_their_definitions() {
        let b = read(&deck("", None), &keys()).unwrap();
        assert_eq!(b.elements.nodes_m, [0.0, 1.0, 2.0, 3.0, 4.0]);
        assert_eq!(b.grid_ids, [1, 2, 3, 4, 5]);
        assert!(
            b.elements
                .bending_stiffness_n_m2
                .iter()
                .all(|&v| v == E * 1e-6)
        );
        assert!(
            b.elements
                .mass_per_length_kg_m
                .iter()
                .all(|&v| v == RHO * 2e-3)
        );
        assert_eq!(b.masses.len(), 1);
        let m = &b.masses[0];
        assert_eq!(
            (m.station_m, m.mass_kg, m.pitch_inertia_kg_m2),
            (2.0, 5.0, 0.3)
        );
        assert!(b.notes.is_empty(), "{:?}", b.notes);
        // Plane 2 in the pitch plane: I2 bends; NSM adds to the mass per length.
        let t = deck("", Some(("CBAR,2,1,2,3,0.,0.,1.", "CBAR,2,2,2,3,0.,1.,0.")))
            + "PBAR,2,1,2.E-3,1.E-6,3.E-6,1.E-6,0.5\n";
        let t = t.replace("ENDDATA\nPBAR", "PBAR") + "ENDDATA\n";
        let b = read(&t, &keys()).unwrap();
        assert_eq!(b.elements.bending_stiffness_n_m2[1], E * 3e-6);
        assert_eq!(b.elements.mass_per_length_kg_m[1], RHO * 2e-3 + 0.5);
        // The body reversed (nose at X = 4, nose_grid 5) and pitched about Y up = −Z is the
        // same beam, read from the other end.
        let k = DeckBodyKeys {
            nose_grid: Some(5),
            up: [0.0, 0.0, -1.0],
            ..keys()
        };
        let b = read(&deck("", None), &k).unwrap();
        assert_eq!(b.grid_ids, [5, 4, 3, 2, 1]);
        assert_eq!(b.masses[0].station_m, 2.0);
        assert_eq!(b.masses[0].pitch_inertia_kg_m2, 0.3);
    }

    /// In-lbf-s with WTMASS by the exact definitions (1 in = 0.0254 m, 1 lbf = 4.448 221 615 260 5
    /// N): EI in lbf·in² → N·m², ρA in lbf·s²/in² (× WTMASS) → kg/m, the CONM2 likewise.
    #[test]
    fn in_lbf_s_decks_are_converted_once() {
        let k = DeckBodyKeys {
            units: Units::InLbfS,
            length_m: 4.0 * 0.0254,
            ..keys()
        };
        let b = read(&deck("PARAM,WTMASS,0.5\n", None), &k).unwrap();
        let (l, f) = (0.0254, crate::nastran::units::N_PER_LBF);
        let m = f / l * 0.5;
        let rel = |a: f64, b: f64| ((a - b) / b).abs() < 1e-15;
        assert!(rel(b.elements.nodes_m[4], 4.0 * l));
        assert!(rel(
            b.elements.bending_stiffness_n_m2[0],
            E * 1e-6 * f * l * l
        ));
        assert!(rel(b.elements.mass_per_length_kg_m[0], RHO * 2e-3 * m / l));
        assert!(rel(b.masses[0].mass_kg, 5.0 * m));
        assert!(rel(b.masses[0].pitch_inertia_kg_m2, 0.3 * m * l * l));
    }

    /// Every refusal names the deck, the card and its id (or the key), what is wrong and what
    /// is allowed.
    #[test]
    fn what_the_body_beam_cannot_hold_is_refused_clearly() {
        let cases: Vec<(String, DeckBodyKeys, &[&str])> = vec![
            (
                deck("", Some(("GRID,3,,2.,0.,0.", "GRID,3,,2.,0.,0.1"))),
                keys(),
                &["GRID 3", "off the body axis", "allowed"],
            ),
            (
                deck("CBAR,9,1,1,3,0.,0.,1.\n", None),
                keys(),
                &["CBAR 9", "not neighbouring grids", "allowed"],
            ),
            (
                deck("", Some(("CBAR,2,1,2,3,0.,0.,1.\n", ""))),
                keys(),
                &["no CBAR or CBEAM joins GRID 2 and GRID 3", "allowed"],
            ),
            (
                deck("", Some(("CBAR,2,1,2,3,0.,0.,1.", "CBAR,2,1,2,3,0.,1.,1."))),
                keys(),
                &[
                    "CBAR 2",
                    "45.000° from the pitch plane",
                    "I1 = 0.000001 ≠ I2",
                    "allowed",
                ],
            ),
            (
                deck("", Some(("CBAR,2,1,2,3,0.,0.,1.", "CBAR,2,1,2,3,1.,0.,0."))),
                keys(),
                &["CBAR 2", "along the bar", "allowed"],
            ),
            (
                deck(
                    "",
                    Some(("CBAR,2,1,2,3,0.,0.,1.", "CBAR,2,1,2,3,0.,0.,1.\n,2")),
                ),
                keys(),
                &["CBAR 2", "pin flags", "allowed: blank"],
            ),
            (
                deck("", Some(("1.E-6\nMAT1", "1.E-6\n,,,,,,,,\n,1.0\nMAT1"))),
                keys(),
                &["PBAR 1", "K1 = 1", "shear-flexible", "allowed"],
            ),
            (
                deck("", Some(("CBAR,2,1,", "CBAR,2,2,"))) + "",
                keys(),
                &["property 2 is not a PBAR, PBARL or PBEAM"],
            ),
            (
                deck("CONM2,11,3,,1.,0.,0.,0.1\n", None),
                keys(),
                &["CONM2 11", "offset", "allowed"],
            ),
            (
                deck("GRID,9,,1.,5.,0.\nCONM2,11,9,,1.\n", None),
                keys(),
                &["CONM2 11", "grid 9 is on no CBAR", "allowed"],
            ),
            (
                deck("CONM2,11,3,,1.,,,,\n,0.,0.1,0.2\n", None),
                keys(),
                &["CONM2 11", "couples the pitch rotation", "allowed"],
            ),
            (
                deck("SPC1,1,35,1\n", None),
                keys(),
                &["SPC1 1", "component 3 of GRID 1", "free-free", "allowed"],
            ),
            (
                deck("GRID,9,,0.,1.,0.\nCQUAD4,5,1,1,2,9,9\n", None),
                keys(),
                &[
                    "CQUAD4 5",
                    "plates are not part of the body beam",
                    "allowed",
                ],
            ),
            (
                deck("", None),
                DeckBodyKeys {
                    length_m: 4.5,
                    ..keys()
                },
                &[
                    "span 4 m from the nose GRID 1 to GRID 5",
                    "length_m = 4.5",
                    "allowed",
                ],
            ),
            (
                deck("", None),
                DeckBodyKeys {
                    nose_grid: Some(7),
                    ..keys()
                },
                &["structure.missile.body.nose_grid = 7", "allowed"],
            ),
            (
                deck("", None),
                DeckBodyKeys {
                    up: [1.0, 0.0, 1.0],
                    ..keys()
                },
                &[
                    "structure.missile.body.up",
                    "not normal to the body axis",
                    "allowed",
                ],
            ),
            (
                deck(
                    "PBEAM,2,1,2.E-3,1.E-6,1.E-6\n",
                    Some(("CBAR,4,1,", "CBEAM,4,2,")),
                ),
                keys(),
                &[
                    "PBEAM 2",
                    "K1 = blank",
                    "shear-flexible",
                    "allowed: K1 = K2 = 0.0",
                ],
            ),
            (
                deck("PBARL,2,1,,CHAN\n,0.1,0.1,0.01,0.01\n", None),
                keys(),
                &["PBARL 2", "CHAN", "allowed: ROD, TUBE, BAR, BOX, I"],
            ),
        ];
        for (text, k, want) in cases {
            let Err(err) = read(&text, &k) else {
                panic!("accepted, expected {want:?}: {text}")
            };
            assert!(err.contains("body.bdf"), "{err}");
            for w in want {
                assert!(err.contains(w), "`{w}` in: {err}");
            }
        }
        // Components out of the pitch plane (a planar model's 1246) are left out, noted; a
        // grid on no bar and a PBARL's shear flexibility are noted too.
        let b = read(
            &deck(
                "SPC1,1,1246,1,THRU,5\nGRID,9,,0.,3.,0.\n",
                Some(("CBAR,1,1,", "CBAR,1,3,")),
            )
            .replace("ENDDATA", "PBARL,3,1,,TUBE\n,0.05,0.04\nENDDATA"),
            &keys(),
        )
        .unwrap();
        let notes = b.notes.join("; ");
        for w in [
            "PBARL 3 (TUBE)",
            "out of the pitch plane are left out",
            "1 GRID(s) on no CBAR",
        ] {
            assert!(notes.contains(w), "`{w}` in {notes}");
        }
    }
}
