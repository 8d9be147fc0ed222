//! `[structure.nastran]`: the cards of a bulk-data deck ([`crate::nastran::bulk`]) into the
//! deck fin of [`crate::structure::deck`], with Nastran's meaning of each card, or a clear
//! error naming the deck, the card, its id, what is wrong and what is allowed.
//!
//! What is read, for a flat plate fin in a plane of constant basic Z (our plate bends only:
//! T3, R1, R2; a flat plate's membrane freedoms T1, T2, R3 do not couple with its bending):
//!
//! * `GRID` in any `CORD2R` (CP), displacements in basic (CD 0); `PS` in T3, R1, R2.
//! * `CQUAD4` → one MITC4 plate (the TOML fin's element), counter-clockwise from +Z (a
//!   clockwise quad is renumbered, which is the same element); no offset (ZOFFS), the
//!   property's thickness (corner thicknesses blank or equal to it).
//! * `CTRIA3` → one MITC3 plate ([`crate::structure::deck::mitc3`], the triangle of the MITC4's
//!   family), counter-clockwise from +Z as the quads, with the same conditions.
//! * `PSHELL` with T, bending MID2 and transverse-shear MID3 of the same E and ν (our MITC4's
//!   G = E / (2 (1 + ν)), shear factor 5/6: TS/T blank or within 1e-6 of 5/6), 12I/T³ = 1, no
//!   MID4 or NSM; mass density from MID1.
//! * `MAT1` with G blank or E / (2 (1 + ν)).
//! * `CONM2` (CID 0 or −1) with an offset in the plate's plane and I11, I21, I22 (I31 = I32 =
//!   0); `CELAS2` between grid components (the membrane components 1, 2, 6 on both ends: left
//!   out, noted); `RBE2` (its bending components); `SPC1` and `SPC` of one set (zero enforced
//!   value; `structure.nastran.spc_set` chooses when the deck has several).
//!
//! The deck is SI (`PARAM,WTMASS` 1 or absent), or, with `structure.nastran.units =
//! "in_lbf_s"`, in inches, pounds-force and seconds, its masses in lbf·s²/in times `PARAM,WTMASS`
//! (Nastran's meaning: 0.00259 for a deck in pounds-mass): lengths, E, densities, masses,
//! inertias and CELAS2 K (lbf/in between translations, lbf·in/rad between rotations) are
//! converted to SI once, on input ([`crate::nastran::units`]); the model file's own keys are SI. Refused with an error: `CBAR` / `CBEAM`, a grid out of the plane, a displacement system other than basic, a scalar point. Every card outside the
//! structural subset (EIGRL, PARAM, …) and every grid no element, mass, spring or rigid element
//! uses is named in one warning.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use crate::geometry::Planform;
use crate::nastran::bulk::{BulkDeck, ShellKind};
use crate::nastran::units::Units;
use crate::structure::deck::{PointMass, RigidLink, ShellFin, Spring, component_dof};
use crate::structure::fem::mitc4::{PlateSection, SHEAR_CORRECTION};

/// Largest number of grids of a deck fin: about the nodes of the largest mesh the dense FE
/// solves (`limits::MAX_MESH_ELEMENTS` quads), with room for hinge and mass grids.
pub const MAX_DECK_GRIDS: usize = 1200;

/// The model-file side of a deck fin: the keys of `[structure.nastran]`, checked.
#[derive(Debug, Clone)]
pub struct DeckFinKeys {
    pub hinge_grid: Option<u32>,
    /// The second grid of a hinge line (`hinge_grids = [hinge_grid, this]`).
    pub hinge_line_grid: Option<u32>,
    pub spc_set: Option<u32>,
    pub modes: usize,
    pub damping_ratio: f64,
    pub pitch_stiffness_nm_per_rad: f64,
    pub pitch_inertia_kg_m2: f64,
    pub planform: Planform,
    pub root_leading_edge_m: [f64; 2],
    /// The deck's unit system (`structure.nastran.units`).
    pub units: Units,
}

/// The deck fin of `deck` (read from `path`) and the warning listing what was not read.
pub fn shell_fin(
    path: &Path,
    deck: &BulkDeck,
    keys: &DeckFinKeys,
) -> Result<(ShellFin, Option<String>), String> {
    deck.check_references().map_err(|e| e.to_string())?;
    let mass = mass_unit(deck, keys.units, "structure.nastran.units")?;
    let length = keys.units.length();
    let stress = keys.units.force() / (length * length);
    let si = |p: PlateSection| PlateSection {
        young_pa: p.young_pa * stress,
        poisson_ratio: p.poisson_ratio,
        density_kg_m3: p.density_kg_m3 * mass / length.powi(3),
        thickness_m: p.thickness_m * length,
    };
    let place = |at| deck.place(at);
    // Cards of the subset that a plate fin cannot hold.
    if let Some(b) = deck.bars.values().next() {
        let card = match b.kind {
            crate::nastran::bulk::BarKind::Cbar => "CBAR",
            crate::nastran::bulk::BarKind::Cbeam => "CBEAM",
        };
        return Err(format!(
            "{}: {card} {}: beams are not part of a [structure.nastran] fin (allowed: CQUAD4 plates with CONM2, CELAS2, RBE2, SPC1, SPC)",
            place(b.at),
            b.id
        ));
    }
    if deck.shells.is_empty() {
        return Err(format!(
            "{}: the deck has no CQUAD4 or CTRIA3: a [structure.nastran] fin is a plate (allowed: a deck of CQUAD4 and CTRIA3 plates)",
            path.display()
        ));
    }
    if deck.shells.len() > crate::limits::MAX_MESH_ELEMENTS {
        return Err(format!(
            "{}: {} CQUAD4 and CTRIA3 exceed the limit of {} plate elements because {}",
            path.display(),
            deck.shells.len(),
            crate::limits::MAX_MESH_ELEMENTS,
            crate::limits::MESH_REASON
        ));
    }
    // The grids of the model: of the plates, the rigid elements, masses, springs and the hinge.
    let mut used: BTreeSet<u32> = BTreeSet::new();
    for s in deck.shells.values() {
        used.extend(&s.grids);
    }
    let spline_ids: BTreeSet<u32> = used.clone();
    for r in deck.rbe2.values() {
        used.insert(r.gn);
        used.extend(&r.gm);
    }
    for m in deck.masses.values() {
        used.insert(m.grid);
    }
    for s in deck.springs.values() {
        used.extend([s.end1, s.end2].into_iter().flatten().map(|(g, _)| g));
    }
    if let Some(h) = keys.hinge_grid {
        if !deck.grids.contains_key(&h) {
            return Err(format!(
                "structure.nastran.hinge_grid = {h} is not a GRID of {} (allowed: the id of the grid whose R2 is the fin's pitch, e.g. the independent grid of the root's RBE2)",
                path.display()
            ));
        }
        used.insert(h);
    }
    if let Some(b) = keys.hinge_line_grid
        && !deck.grids.contains_key(&b)
    {
        return Err(format!(
            "structure.nastran.hinge_grids: grid {b} is not a GRID of {} (allowed: [A, B], two grids of the deck on the hinge line, A the grid whose rotation about the line is the pitch)",
            path.display()
        ));
    }
    if used.len() > MAX_DECK_GRIDS {
        return Err(format!(
            "{}: {} grids exceed the limit of {MAX_DECK_GRIDS} because {}",
            path.display(),
            used.len(),
            crate::limits::MESH_REASON
        ));
    }
    let index: BTreeMap<u32, usize> = used.iter().enumerate().map(|(i, &g)| (g, i)).collect();
    // The plane: one basic Z for every grid; displacements in basic.
    let grid = |g: u32| &deck.grids[&g];
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for &g in &used {
        let gr = grid(g);
        if gr.cd != 0 {
            return Err(format!(
                "{}: GRID {g}: CD = {}: displacements in another system are not read (allowed: CD 0, basic)",
                place(gr.at),
                gr.cd
            ));
        }
        for k in 0..3 {
            lo[k] = lo[k].min(gr.basic[k]);
            hi[k] = hi[k].max(gr.basic[k]);
        }
    }
    let extent = (hi[0] - lo[0]).max(hi[1] - lo[1]);
    let z0 = grid(*used.first().expect("a plate has grids")).basic[2];
    let tol = 1e-9 * extent;
    if let Some(&g) = used.iter().find(|&&g| (grid(g).basic[2] - z0).abs() > tol) {
        return Err(format!(
            "{}: GRID {g} is at basic Z = {} but grid {} at Z = {z0}: an out-of-plane fin is not read (allowed: every grid of the fin in one plane of constant basic Z, within 1e-9 of its size)",
            place(grid(g).at),
            grid(g).basic[2],
            used.first().expect("a plate has grids")
        ));
    }
    let xy = |g: u32| [grid(g).basic[0] * length, grid(g).basic[1] * length];
    // The hinge line, outboard.
    let hinge_axis = match (keys.hinge_grid, keys.hinge_line_grid) {
        (Some(a), Some(b)) => Some(hinge_line(path, deck, a, b, z0, tol)?),
        _ => None,
    };
    // Materials and sections.
    let mut quads = Vec::with_capacity(deck.shells.len());
    let mut quad_ids = Vec::with_capacity(deck.shells.len());
    let mut sections = Vec::with_capacity(deck.shells.len());
    let mut trias = Vec::new();
    let mut tria_ids = Vec::new();
    let mut tria_sections = Vec::new();
    for s in deck.shells.values() {
        let card = match s.kind {
            ShellKind::Cquad4 => "CQUAD4",
            ShellKind::Ctria3 => "CTRIA3",
        };
        let fail = |m: String| format!("{}: {card} {}: {m}", place(s.at), s.id);
        if s.zoffs != 0.0 {
            return Err(fail(format!(
                "ZOFFS = {} offsets the plate from its grids, which couples membrane and bending (allowed: ZOFFS blank or 0)",
                s.zoffs
            )));
        }
        let p = &deck.pshells[&s.pid];
        let section = pshell_section(deck, p.id)?;
        for (k, t) in s.thickness.iter().enumerate() {
            let want = if s.tflag == 1 {
                1.0
            } else {
                section.thickness_m
            };
            if let Some(t) = t
                && (t - want).abs() > 1e-12 * want
            {
                return Err(fail(format!(
                    "corner thickness T{} = {t} differs from the PSHELL {} thickness: our plate has a constant thickness per element (allowed: T1-T{} blank or equal to it)",
                    k + 1,
                    p.id,
                    s.grids.len()
                )));
            }
        }
        match s.kind {
            ShellKind::Cquad4 => {
                let mut g = [s.grids[0], s.grids[1], s.grids[2], s.grids[3]];
                let p4 = g.map(xy);
                let area = 0.5
                    * ((p4[2][0] - p4[0][0]) * (p4[3][1] - p4[1][1])
                        - (p4[3][0] - p4[1][0]) * (p4[2][1] - p4[0][1]));
                if area.is_nan() || area.abs() <= 1e-12 * extent * extent {
                    return Err(fail(format!(
                        "its grids {g:?} enclose no area in the X-Y plane (allowed: a convex quad)"
                    )));
                }
                if area < 0.0 {
                    // Clockwise seen from +Z: the same quad counter-clockwise.
                    g = [g[0], g[3], g[2], g[1]];
                }
                quads.push(g.map(|id| index[&id]));
                quad_ids.push(s.id);
                sections.push(si(section));
            }
            ShellKind::Ctria3 => {
                let mut g = [s.grids[0], s.grids[1], s.grids[2]];
                let p3 = g.map(xy);
                let area = 0.5
                    * ((p3[1][0] - p3[0][0]) * (p3[2][1] - p3[0][1])
                        - (p3[2][0] - p3[0][0]) * (p3[1][1] - p3[0][1]));
                if area.is_nan() || area.abs() <= 1e-12 * extent * extent {
                    return Err(fail(format!(
                        "its grids {g:?} enclose no area in the X-Y plane (allowed: a triangle of three distinct, non-collinear grids)"
                    )));
                }
                if area < 0.0 {
                    // Clockwise seen from +Z: the same triangle counter-clockwise.
                    g = [g[0], g[2], g[1]];
                }
                trias.push(g.map(|id| index[&id]));
                tria_ids.push(s.id);
                tria_sections.push(si(section));
            }
        }
    }
    // Masses.
    let mut masses = Vec::new();
    for m in deck.masses.values() {
        let fail = |msg: String| format!("{}: CONM2 {}: {msg}", place(m.at), m.id);
        let g = grid(m.grid);
        let offset = match m.cid {
            0 => m.offset,
            -1 => [
                m.offset[0] - g.basic[0],
                m.offset[1] - g.basic[1],
                m.offset[2] - g.basic[2],
            ],
            c => {
                return Err(fail(format!(
                    "CID = {c}: a mass in another system is not read (allowed: CID 0 or -1, basic)"
                )));
            }
        };
        if offset[2].abs() > tol {
            return Err(fail(format!(
                "its centre is {} off the plate's plane, which couples membrane and bending (allowed: an offset in the plane)",
                offset[2]
            )));
        }
        let [i11, i21, i22, i31, i32, _] = m.inertia;
        if i31 != 0.0 || i32 != 0.0 {
            return Err(fail(
                "I31 or I32 couples the plate's rotations with its in-plane rotation R3 (allowed: I31 = I32 = 0)".into(),
            ));
        }
        if ![m.mass, i11, i21, i22].iter().all(|v| v.is_finite()) {
            return Err(fail("a mass or inertia is not finite".into()));
        }
        masses.push(PointMass {
            grid: index[&m.grid],
            mass_kg: m.mass * mass,
            offset_m: [offset[0] * length, offset[1] * length],
            inertia_kg_m2: [i11, i21, i22].map(|i| i * mass * length * length),
        });
    }
    let mut notes = Vec::new();
    // Springs.
    let mut springs = Vec::new();
    for s in deck.springs.values() {
        let fail = |msg: String| format!("{}: CELAS2 {}: {msg}", place(s.at), s.id);
        if !s.k.is_finite() {
            return Err(fail(format!("K = {} is not finite", s.k)));
        }
        let ends: Vec<(u32, u8)> = [s.end1, s.end2].into_iter().flatten().collect();
        if ends.iter().any(|&(_, c)| c == 0) {
            return Err(fail(
                "a scalar point (component 0) is not read (allowed: grid components 3, 4, 5)"
                    .into(),
            ));
        }
        let bending: Vec<bool> = ends
            .iter()
            .map(|&(_, c)| component_dof(c).is_some())
            .collect();
        if bending.iter().all(|b| !b) {
            notes.push(format!(
                "CELAS2 {} acts on membrane components only and is left out",
                s.id
            ));
            continue;
        }
        if bending.iter().any(|b| !b) {
            return Err(fail(
                "it joins a bending component (3, 4, 5) to a membrane one (1, 2, 6) (allowed: both ends bending)"
                    .into(),
            ));
        }
        let end = |e: Option<(u32, u8)>| {
            e.map(|(g, c)| {
                let (d, sign) = component_dof(c).expect("a bending component");
                (index[&g], d, sign)
            })
        };
        // K in force per length (T3 to T3), force · length per radian (rotations), or, between
        // a translation and a rotation, force: one factor only in SI.
        let rotations = ends.iter().filter(|&&(_, c)| c != 3).count();
        let factor = match (rotations, ends.len()) {
            (0, _) => keys.units.force() / length,
            (r, n) if r == n => keys.units.force() * length,
            _ if keys.units == Units::Si => 1.0,
            _ => {
                return Err(fail(
                    "it joins a translation (3) to a rotation (4, 5), whose K has no one unit in in-lbf-s (allowed: both ends translations or both rotations; or an SI deck)"
                        .into(),
                ));
            }
        };
        springs.push(Spring {
            stiffness: s.k * factor,
            ends: [end(s.end1), end(s.end2)],
        });
    }
    // Rigid elements.
    let mut links = Vec::new();
    for r in deck.rbe2.values() {
        let dofs = [r.cm.contains(&3), r.cm.contains(&5), r.cm.contains(&4)];
        if !dofs.iter().any(|&d| d) {
            notes.push(format!(
                "RBE2 {} ties membrane components only and is left out",
                r.id
            ));
            continue;
        }
        for &gm in &r.gm {
            if gm == r.gn {
                return Err(format!(
                    "{}: RBE2 {}: grid {gm} is both its independent and a dependent grid",
                    place(r.at),
                    r.id
                ));
            }
            links.push(RigidLink {
                independent: index[&r.gn],
                dependent: index[&gm],
                dofs,
            });
        }
    }
    // Single-point constraints: GRID PS, and one SPC set.
    let mut fixed = BTreeSet::new();
    for &g in &used {
        for &c in &grid(g).ps {
            if let Some((d, _)) = component_dof(c) {
                fixed.insert((index[&g], d));
            }
        }
    }
    let sids: BTreeSet<u32> = deck
        .spc1
        .iter()
        .map(|s| s.sid)
        .chain(deck.spc.iter().map(|s| s.sid))
        .collect();
    let set = match (keys.spc_set, sids.len()) {
        (Some(sid), _) if !sids.contains(&sid) => {
            return Err(format!(
                "structure.nastran.spc_set = {sid}: {} has no SPC1 or SPC of that set (its sets: {:?})",
                path.display(),
                sids
            ));
        }
        (Some(sid), _) => Some(sid),
        (None, 0) => None,
        (None, 1) => sids.first().copied(),
        (None, _) => {
            return Err(format!(
                "{} has SPC1 / SPC cards of the sets {:?}: give structure.nastran.spc_set (the set the case control's SPC = n selects)",
                path.display(),
                sids
            ));
        }
    };
    let mut fix = |g: u32, comps: &[u8], at, card: &str, sid: u32| -> Result<(), String> {
        if comps.contains(&0) {
            return Err(format!(
                "{}: {card} {sid}: a scalar point (component 0) is not read",
                place(at)
            ));
        }
        if let Some(&i) = index.get(&g) {
            for &c in comps {
                if let Some((d, _)) = component_dof(c) {
                    fixed.insert((i, d));
                }
            }
        }
        Ok(())
    };
    for s in deck.spc1.iter().filter(|s| Some(s.sid) == set) {
        for &g in &s.grids {
            fix(g, &s.components, s.at, "SPC1", s.sid)?;
        }
    }
    for s in deck.spc.iter().filter(|s| Some(s.sid) == set) {
        for (g, comps, value) in &s.entries {
            if *value != 0.0 {
                return Err(format!(
                    "{}: SPC {}: grid {g} has the enforced value D = {value}: enforced motion is not read (allowed: D blank or 0)",
                    place(s.at),
                    s.sid
                ));
            }
            fix(*g, comps, s.at, "SPC", s.sid)?;
        }
    }
    // The hinge line's second grid is used (it places the line) though no element may hold it.
    let line_grid_only = keys.hinge_line_grid.is_some_and(|b| !used.contains(&b));
    let unused = deck.grids.len() - used.len() - usize::from(line_grid_only);
    if unused > 0 {
        notes.push(format!(
            "{unused} GRID(s) on no CQUAD4, CTRIA3, CONM2, CELAS2 or RBE2, nor on the hinge line, left out"
        ));
    }
    // The aerodynamic planform on the plates.
    let spline_grids: Vec<usize> = spline_ids.iter().map(|g| index[g]).collect();
    let (mut plo, mut phi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for g in &spline_ids {
        let p = xy(*g);
        for k in 0..2 {
            plo[k] = plo[k].min(p[k]);
            phi[k] = phi[k].max(p[k]);
        }
    }
    let pf = keys.planform;
    let [x0, y0] = keys.root_leading_edge_m;
    let le_tip = pf.leading_edge_x(pf.span_m);
    for (x, y) in [
        (0.0, 0.0),
        (pf.root_chord_m, 0.0),
        (le_tip, pf.span_m),
        (le_tip + pf.tip_chord_m, pf.span_m),
    ] {
        let (gx, gy) = (x + x0, y + y0);
        let slack = 1e-6 * extent * length;
        if gx < plo[0] - slack || gx > phi[0] + slack || gy < plo[1] - slack || gy > phi[1] + slack
        {
            return Err(format!(
                "the aerodynamic planform's corner ({gx}, {gy}) m lies outside the plates of {} (their grids span X {} to {}, Y {} to {} m): the spline would extrapolate (allowed: a planform on the plates; structure.nastran.root_leading_edge_m places its root leading edge)",
                path.display(),
                plo[0],
                phi[0],
                plo[1],
                phi[1]
            ));
        }
    }
    let warning = deck_warning(path, deck, &notes);
    Ok((
        ShellFin {
            grids: used.iter().map(|&g| xy(g)).collect(),
            grid_ids: used.iter().copied().collect(),
            quads,
            quad_ids,
            sections,
            trias,
            tria_ids,
            tria_sections,
            masses,
            springs,
            fixed: fixed.into_iter().collect(),
            links,
            hinge: keys.hinge_grid.map(|h| index[&h]),
            hinge_axis,
            pitch_spring_nm_per_rad: keys.pitch_stiffness_nm_per_rad,
            pitch_inertia_kg_m2: keys.pitch_inertia_kg_m2,
            spline_grids,
            planform_origin_m: keys.root_leading_edge_m,
            n_modes: keys.modes,
            damping_ratio: keys.damping_ratio,
        },
        warning,
    ))
}

/// The factor of the deck's masses into kilograms: its unit system's mass unit times `PARAM,
/// WTMASS` (Nastran multiplies every mass and density by it); `key` is the model key of the
/// unit system, named in the refusals.
pub(crate) fn mass_unit(deck: &BulkDeck, units: Units, key: &str) -> Result<f64, String> {
    let wtmass = match (deck.wtmass, units) {
        (None, _) => 1.0,
        (Some((1.0, _)), Units::Si) => 1.0,
        (Some((w, at)), Units::Si) => {
            return Err(format!(
                "{}: PARAM WTMASS = {w}: the deck's masses and densities are read as SI kilograms (allowed: WTMASS 1 or absent, the deck in SI; or {key} = \"in_lbf_s\", where WTMASS scales the masses as in Nastran)",
                deck.place(at)
            ));
        }
        (Some((w, at)), Units::InLbfS) => {
            if !(w.is_finite() && w > 0.0) {
                return Err(format!(
                    "{}: PARAM WTMASS = {w}: allowed is a factor > 0",
                    deck.place(at)
                ));
            }
            w
        }
    };
    Ok(units.mass() * wtmass)
}

/// The deck's one warning: the cards it did not read ([`BulkDeck::warning`]) and `notes`,
/// prefixed with the deck's path; `None` if there is nothing to say.
pub(crate) fn deck_warning(path: &Path, deck: &BulkDeck, notes: &[String]) -> Option<String> {
    let mut warning = deck.warning();
    if !notes.is_empty() {
        let n = notes.join("; ");
        warning = Some(match warning {
            Some(w) => format!("{w}; {n}"),
            None => n,
        });
    }
    warning.map(|w| format!("{}: {w}", path.display()))
}

/// `(E, G, ν)` of a MAT1 with a usable E and ν (E > 0, −1 < ν < 0.5).
pub(crate) fn mat1_elastic(deck: &BulkDeck, mid: u32) -> Result<(f64, f64, f64), String> {
    let m = &deck.mat1[&mid];
    let fail = |msg: String| format!("{}: MAT1 {mid}: {msg}", deck.place(m.at));
    if !(m.e.is_finite() && m.e > 0.0) {
        return Err(fail(format!("E = {}: allowed is a modulus > 0", m.e)));
    }
    if !(m.nu.is_finite() && m.nu > -1.0 && m.nu < 0.5) {
        return Err(fail(format!("NU = {}: allowed is -1 < NU < 0.5", m.nu)));
    }
    Ok((m.e, m.g, m.nu))
}

/// The unit direction, outboard (`e_y > 0`), of the hinge line from grid `a` to grid `b`:
/// both in the plate's plane, apart, within 75° of basic Y (the pitch is about a spanwise axis;
/// the aerodynamic planform's x is streamwise).
fn hinge_line(
    path: &Path,
    deck: &BulkDeck,
    a: u32,
    b: u32,
    z0: f64,
    tol: f64,
) -> Result<[f64; 2], String> {
    let key = "structure.nastran.hinge_grids";
    let (pa, pb) = (deck.grids[&a].basic, deck.grids[&b].basic);
    if (pb[2] - z0).abs() > tol {
        return Err(format!(
            "{key} = [{a}, {b}]: grid {b} of {} is at basic Z = {} off the plate's plane Z = {z0} (allowed: a hinge line in the plate's plane)",
            path.display(),
            pb[2]
        ));
    }
    let (dx, dy) = (pb[0] - pa[0], pb[1] - pa[1]);
    let length = dx.hypot(dy);
    if length.is_nan() || length <= 1e3 * tol {
        return Err(format!(
            "{key} = [{a}, {b}]: the grids of {} are {length} m apart: they do not define a line (allowed: two distinct grids on the hinge line)",
            path.display()
        ));
    }
    let angle = dx.abs().atan2(dy.abs()).to_degrees();
    if angle > 75.0 {
        return Err(format!(
            "{key} = [{a}, {b}]: the hinge line of {} is {angle:.1}° from basic Y (spanwise) (allowed: within 75°: the fin pitches about a spanwise axis, x streamwise)",
            path.display()
        ));
    }
    let s = if dy > 0.0 { 1.0 } else { -1.0 };
    Ok([s * dx / length, s * dy / length])
}

/// The plate section of a PSHELL (see the module doc for what is allowed).
fn pshell_section(deck: &BulkDeck, pid: u32) -> Result<PlateSection, String> {
    let p = &deck.pshells[&pid];
    let fail = |m: String| format!("{}: PSHELL {pid}: {m}", deck.place(p.at));
    let t = match p.t {
        Some(t) if t.is_finite() && t > 0.0 => t,
        other => {
            return Err(fail(format!("T = {other:?}: allowed is a thickness > 0")));
        }
    };
    let mid2 = match p.mid2 {
        Some(m) if m > 0 => m as u32,
        other => {
            return Err(fail(format!(
                "MID2 = {other:?}: the plate needs a bending material (allowed: a MAT1 id)"
            )));
        }
    };
    let mid1 = p.mid1.ok_or_else(|| {
        fail("MID1 is blank: the plate's mass density is MID1's RHO (allowed: a MAT1 id)".into())
    })?;
    if let Some(m4) = p.mid4 {
        return Err(fail(format!(
            "MID4 = {m4} couples membrane and bending (allowed: blank)"
        )));
    }
    if (p.twelve_i_t3 - 1.0).abs() > 1e-12 {
        return Err(fail(format!(
            "12I/T**3 = {}: our plate's bending inertia is T³/12 (allowed: blank or 1)",
            p.twelve_i_t3
        )));
    }
    if (p.ts_t - SHEAR_CORRECTION).abs() > 1e-6 * SHEAR_CORRECTION {
        return Err(fail(format!(
            "TS/T = {}: our MITC4's transverse shear factor is 5/6 (allowed: blank, Nastran's 0.833333, or 5/6)",
            p.ts_t
        )));
    }
    if p.nsm != 0.0 {
        return Err(fail(format!(
            "NSM = {}: non-structural mass is not read (allowed: blank or 0; a CONM2 for a lumped mass)",
            p.nsm
        )));
    }
    let bending = mat1_checked(deck, mid2)?;
    let mid3 = p.mid3.ok_or_else(|| {
        fail(format!(
            "MID3 is blank (a plate rigid in transverse shear): our MITC4 is a Mindlin plate (allowed: MID3 = {mid2}, the bending material)"
        ))
    })?;
    let shear = mat1_checked(deck, mid3)?;
    if (shear.1 - bending.1).abs() > 1e-12 * bending.1 {
        return Err(fail(format!(
            "MID3 {mid3}'s G = {} differs from MID2 {mid2}'s G = {}: our MITC4's shear modulus is the bending material's E / (2 (1 + ν)) (allowed: MID3 of the same E and ν)",
            shear.1, bending.1
        )));
    }
    let density = deck.mat1[&mid1].rho;
    if !(density.is_finite() && density >= 0.0) {
        return Err(fail(format!(
            "MID1 {mid1}'s RHO = {density}: allowed is a density ≥ 0"
        )));
    }
    Ok(PlateSection {
        young_pa: bending.0,
        poisson_ratio: bending.2,
        density_kg_m3: density,
        thickness_m: t,
    })
}

/// `(E, G, ν)` of a MAT1 that our isotropic plate can represent.
fn mat1_checked(deck: &BulkDeck, mid: u32) -> Result<(f64, f64, f64), String> {
    let m = &deck.mat1[&mid];
    let fail = |msg: String| format!("{}: MAT1 {mid}: {msg}", deck.place(m.at));
    mat1_elastic(deck, mid)?;
    let g = m.e / (2.0 * (1.0 + m.nu));
    if (m.g - g).abs() > 1e-9 * g {
        return Err(fail(format!(
            "G = {} differs from E / (2 (1 + NU)) = {g}: our isotropic plate takes G from E and NU (allowed: G blank or equal to it)",
            m.g
        )));
    }
    Ok((m.e, g, m.nu))
}
