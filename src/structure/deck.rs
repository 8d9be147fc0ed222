//! A fin given as the plates, masses, springs and constraints of a bulk-data deck (the
//! `[structure.nastran]` model; the cards are turned into this plain model by
//! `model::nastran`), and its normal modes (Eq 1-3).
//!
//! The same finite elements as the TOML fin ([`crate::structure::fin`]): one MITC4 plate per
//! quad, assembled in the given order, so the same mesh gives the same matrices. Bending only,
//! three DOFs per grid `(w, βx, βy)` in the plate's plane (Nastran's T3, −R2, R1 of a plate in
//! the basic X-Y plane): a flat plate's membrane freedoms (T1, T2, R3) do not couple with its
//! bending, so they are left out, with what acts on them only.
//!
//! * Point masses (CONM2): `m` on the deflection at the mass's offset `w + βx dx + βy dy`, and
//!   the rotary inertia on `(βx, βy)`.
//! * Springs (CELAS2): `k (s₁ u₁ − s₂ u₂)²/2` between two DOFs (one grounded if an end is
//!   absent), `s` the sign of the Nastran component in our DOF.
//! * Fixed DOFs (SPC, SPC1, GRID PS) and rigid links (RBE2): a dependent DOF follows the
//!   independent grid's rigid motion, `w_m = w_n + βx_n (x_m − x_n) + βy_n (y_m − y_n)`,
//!   `βx_m = βx_n`, `βy_m = βy_n`.
//! * The hinge: a grid whose R2 is the fin's pitch θ about the spanwise axis through it (nose
//!   up: `βx = −θ`), with the model's pitch spring and fictitious inertia on θ; θ of each mode
//!   is its relative pitch (the backup structure is ground, as for the TOML fin). Without a
//!   hinge the fin is held as the deck holds it and has no pitch output.
//!
//! Every DOF that is neither fixed nor dependent is a reduced DOF (constraints by
//! transformation, [`crate::structure::constraints`]); the modes are solved as the TOML fin's
//! are ([`crate::structure::eigen::lowest_modes`], the rigid pitch given as a known rigid
//! shape when no spring holds it), named by the same shape classes, their signs fixed by the
//! same rules. The mode shapes reach the aerodynamic panels through the infinite-plate spline
//! of the plate grids' deflections ([`crate::structure::spline`]).

use faer::Mat;

use crate::structure::assembly::PLATE_DOFS_PER_NODE;
use crate::structure::constraints::DofTransformBuilder;
use crate::structure::describe::FinShapeClass;
use crate::structure::eigen::{RigidShape, column, lowest_modes, m_correlation};
use crate::structure::error::StructureError;
use crate::structure::fem::mitc4::{PlateSection, mitc4_matrices};
use crate::structure::fin::RIGID_PITCH_NAME;
use crate::structure::modal::ModalModel;
use crate::structure::modes::{modal_model, ordinal};
use crate::structure::spline::{SplineError, SplineModeShapes};

pub mod mitc3;
use mitc3::mitc3_matrices;

/// A DOF of a grid: 0 `w`, 1 `βx`, 2 `βy`.
pub type Dof = usize;

/// Our DOF and its sign for a Nastran component of a plate in the basic X-Y plane (`None`:
/// a membrane component, T1, T2 or R3).
pub fn component_dof(component: u8) -> Option<(Dof, f64)> {
    match component {
        3 => Some((0, 1.0)),
        4 => Some((2, 1.0)),
        5 => Some((1, -1.0)),
        _ => None,
    }
}

/// A lumped mass at a grid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    pub grid: usize,
    pub mass_kg: f64,
    /// The mass's offset from the grid in the plate's plane, m.
    pub offset_m: [f64; 2],
    /// Nastran's I11, I21, I22 about the mass's centre (kg·m²).
    pub inertia_kg_m2: [f64; 3],
}

/// A scalar spring between two DOFs (`None`: grounded), each with its sign.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Spring {
    pub stiffness: f64,
    pub ends: [Option<(usize, Dof, f64)>; 2],
}

/// A rigid link: the `dofs` of `dependent` follow `independent`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RigidLink {
    pub independent: usize,
    pub dependent: usize,
    pub dofs: [bool; 3],
}

/// A fin's plates, masses, springs and constraints (SI, grids indexed from 0).
#[derive(Debug, Clone, PartialEq)]
pub struct ShellFin {
    /// Grid coordinates in the plate's plane, m.
    pub grids: Vec<[f64; 2]>,
    /// Each grid's name in messages (its deck id).
    pub grid_ids: Vec<u32>,
    /// Quads by grid index, counter-clockwise.
    pub quads: Vec<[usize; 4]>,
    pub quad_ids: Vec<u32>,
    /// Each quad's section.
    pub sections: Vec<PlateSection>,
    /// Triangles (MITC3) by grid index, counter-clockwise.
    pub trias: Vec<[usize; 3]>,
    pub tria_ids: Vec<u32>,
    /// Each triangle's section.
    pub tria_sections: Vec<PlateSection>,
    pub masses: Vec<PointMass>,
    pub springs: Vec<Spring>,
    /// Fixed (grid, DOF).
    pub fixed: Vec<(usize, Dof)>,
    pub links: Vec<RigidLink>,
    /// The hinge grid: its R2 is the pitch θ (or, with `hinge_axis`, its rotation about the
    /// hinge line).
    pub hinge: Option<usize>,
    /// The hinge line's unit direction in the plate's plane, outboard (`e_y > 0`), when the
    /// hinge is a line (`structure.nastran.hinge_grids`): θ is the hinge grid's rotation about
    /// it and the rotation across it is held by the hinge. `None`: θ is R2, about basic Y,
    /// and the grid's R1 is as the deck holds it.
    pub hinge_axis: Option<[f64; 2]>,
    pub pitch_spring_nm_per_rad: f64,
    pub pitch_inertia_kg_m2: f64,
    /// The grids the spline interpolates (the plates' grids).
    pub spline_grids: Vec<usize>,
    /// Grid coordinates of the aerodynamic planform's origin (its root leading edge), m.
    pub planform_origin_m: [f64; 2],
    pub n_modes: usize,
    pub damping_ratio: f64,
}

/// What can go wrong building a deck fin's modes.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum DeckFinError {
    #[error("{0}")]
    Structure(#[from] StructureError),
    #[error("the spline of the plate grids to the aerodynamic panels: {0}")]
    Spline(#[from] SplineError),
    #[error("{0}")]
    Constraint(String),
    /// A mode's half-wave carried by one grid (see [`ShellFin::check_resolution`]).
    #[error(
        "mesh too coarse for mode {mode}: the deflection of grid {grid} has the sign opposite to that of every neighbouring grid of its plates (a half-wave on one grid: fewer than about two elements per half-wave); allowed: a mesh with at least two elements per half-wave of every retained mode (refine the deck's plates or keep fewer modes, structure.nastran.modes)"
    )]
    MeshTooCoarse { mode: usize, grid: u32 },
}

/// The modes of a deck fin.
#[derive(Debug, Clone)]
pub struct DeckFinModes {
    pub modal: ModalModel,
    pub shapes: SplineModeShapes,
    /// Full mode vectors, `3 n_grids × n_modes` (grid i's `(w, βx, βy)` at rows 3i..3i+3).
    pub full: Mat<f64>,
    /// Grid coordinates (the rows of `full`), m.
    pub grids: Vec<[f64; 2]>,
    /// The plates' grids (the spline's), indices into `grids`.
    pub plate_grids: Vec<usize>,
    /// The hinge axis x (grid coordinates), m, if hinged.
    pub hinge_x_m: Option<f64>,
    /// Plates and point masses, kg.
    pub mass_kg: f64,
    /// Independent DOFs after the constraints.
    pub n_dofs: usize,
}

enum State {
    Master(usize),
    Fixed,
    Dependent(usize),
    /// A rotation of the hinge grid on a hinge line: this coefficient times θ (reduced index).
    Hinge(usize, f64),
}

impl ShellFin {
    /// Assembled `(K, M)` over all grids' `(w, βx, βy)`: the MITC4 quads, the MITC3 triangles, then the point
    /// masses and springs.
    pub fn assemble(&self) -> Result<(Mat<f64>, Mat<f64>), StructureError> {
        let n = PLATE_DOFS_PER_NODE * self.grids.len();
        let mut k = Mat::<f64>::zeros(n, n);
        let mut m = Mat::<f64>::zeros(n, n);
        for (e, (nodes, section)) in self.quads.iter().zip(&self.sections).enumerate() {
            let xy = nodes.map(|g| self.grids[g]);
            let em = mitc4_matrices(&xy, section, e)?;
            for (p, &np) in nodes.iter().enumerate() {
                for (q, &nq) in nodes.iter().enumerate() {
                    for a in 0..3 {
                        for b in 0..3 {
                            let (gi, gj) = (3 * np + a, 3 * nq + b);
                            k[(gi, gj)] += em.stiffness[3 * p + a][3 * q + b];
                            m[(gi, gj)] += em.mass[3 * p + a][3 * q + b];
                        }
                    }
                }
            }
        }
        for (e, (nodes, section)) in self.trias.iter().zip(&self.tria_sections).enumerate() {
            let xy = nodes.map(|g| self.grids[g]);
            let em = mitc3_matrices(&xy, section, self.quads.len() + e)?;
            for (p, &np) in nodes.iter().enumerate() {
                for (q, &nq) in nodes.iter().enumerate() {
                    for a in 0..3 {
                        for b in 0..3 {
                            let (gi, gj) = (3 * np + a, 3 * nq + b);
                            k[(gi, gj)] += em.stiffness[3 * p + a][3 * q + b];
                            m[(gi, gj)] += em.mass[3 * p + a][3 * q + b];
                        }
                    }
                }
            }
        }
        for pm in &self.masses {
            let b = 3 * pm.grid;
            // w at the mass: w + βx dx + βy dy.
            let t = [1.0, pm.offset_m[0], pm.offset_m[1]];
            for a in 0..3 {
                for c in 0..3 {
                    m[(b + a, b + c)] += pm.mass_kg * t[a] * t[c];
                }
            }
            // Rotary inertia: R1 = βy, R2 = −βx, Nastran's [[I11, −I21], [−I21, I22]] on (R1, R2).
            let [i11, i21, i22] = pm.inertia_kg_m2;
            m[(b + 1, b + 1)] += i22;
            m[(b + 2, b + 2)] += i11;
            m[(b + 1, b + 2)] += i21;
            m[(b + 2, b + 1)] += i21;
        }
        for s in &self.springs {
            let terms: Vec<(usize, f64)> = s
                .ends
                .iter()
                .enumerate()
                .filter_map(|(e, end)| {
                    end.map(|(g, d, sign)| (3 * g + d, if e == 0 { sign } else { -sign }))
                })
                .collect();
            for &(i, a) in &terms {
                for &(j, b) in &terms {
                    k[(i, j)] += s.stiffness * a * b;
                }
            }
        }
        Ok((k, m))
    }

    /// Plates and point masses, kg.
    pub fn mass_kg(&self) -> f64 {
        let plates: f64 = self
            .quads
            .iter()
            .zip(&self.sections)
            .map(|(q, s)| {
                let xy = q.map(|g| self.grids[g]);
                let area = 0.5
                    * ((xy[2][0] - xy[0][0]) * (xy[3][1] - xy[1][1])
                        - (xy[3][0] - xy[1][0]) * (xy[2][1] - xy[0][1]));
                s.density_kg_m3 * s.thickness_m * area
            })
            .sum();
        let trias: f64 = self
            .trias
            .iter()
            .zip(&self.tria_sections)
            .map(|(t, s)| {
                let xy = t.map(|g| self.grids[g]);
                let area = 0.5
                    * ((xy[1][0] - xy[0][0]) * (xy[2][1] - xy[0][1])
                        - (xy[2][0] - xy[0][0]) * (xy[1][1] - xy[0][1]));
                s.density_kg_m3 * s.thickness_m * area
            })
            .sum();
        plates + trias + self.masses.iter().map(|m| m.mass_kg).sum::<f64>()
    }

    /// Solve the lowest `n_modes` modes and carry them to the panels.
    pub fn build(&self) -> Result<DeckFinModes, DeckFinError> {
        let n_grids = self.grids.len();
        let n_full = PLATE_DOFS_PER_NODE * n_grids;
        let name = |g: usize| self.grid_ids[g];
        let dof_name = |d: Dof| ["T3", "R2", "R1"][d];
        // Fixed first, then each link's dependents.
        let mut fixed = vec![false; n_full];
        for &(g, d) in &self.fixed {
            fixed[3 * g + d] = true;
        }
        let mut dependent_of: Vec<Option<usize>> = vec![None; n_full];
        for (l, link) in self.links.iter().enumerate() {
            for d in (0..3).filter(|&d| link.dofs[d]) {
                let i = 3 * link.dependent + d;
                if fixed[i] {
                    return Err(DeckFinError::Constraint(format!(
                        "grid {} {} is both fixed (SPC, SPC1 or GRID PS) and dependent on grid {} (RBE2): allowed is one of the two",
                        name(link.dependent),
                        dof_name(d),
                        name(link.independent)
                    )));
                }
                if let Some(other) = dependent_of[i] {
                    return Err(DeckFinError::Constraint(format!(
                        "grid {} {} is dependent on grid {} and on grid {} (two RBE2s): allowed is one",
                        name(link.dependent),
                        dof_name(d),
                        name(self.links[other].independent),
                        name(link.independent)
                    )));
                }
                dependent_of[i] = Some(l);
            }
        }
        let mut tb = DofTransformBuilder::new(n_full);
        let mut state = Vec::with_capacity(n_full);
        // A hinge line: the hinge grid's (βx, βy) = θ (−e_y, e_x), the rotation across the line
        // held; a rotation the deck fixes or ties must be the held one.
        let hinge_line = self.hinge.zip(self.hinge_axis);
        let mut hinge_theta = None;
        for i in 0..n_full {
            if let Some((h, [ex, ey])) = hinge_line
                && (i == 3 * h + 1 || i == 3 * h + 2)
            {
                let c = if i == 3 * h + 1 { -ey } else { ex };
                if (fixed[i] || dependent_of[i].is_some()) && c != 0.0 {
                    return Err(DeckFinError::Constraint(format!(
                        "the hinge grid {} has its {} {}: on a hinge line (structure.nastran.hinge_grids) its rotation about the line is the pitch and the hinge holds the rotation across it (allowed: R1 and R2 of the hinge grid free; R1 may be fixed when the line is along basic Y)",
                        name(h),
                        dof_name(i % 3),
                        if fixed[i] {
                            "fixed"
                        } else {
                            "dependent (RBE2)"
                        }
                    )));
                }
                let th = *hinge_theta.get_or_insert_with(|| tb.add_independent());
                state.push(State::Hinge(th, c));
                continue;
            }
            state.push(if fixed[i] {
                State::Fixed
            } else if let Some(l) = dependent_of[i] {
                State::Dependent(l)
            } else {
                State::Master(tb.add_independent())
            });
        }
        for i in 0..n_full {
            match state[i] {
                State::Master(r) => tb.tie(i, &[(r, 1.0)]),
                State::Hinge(_, 0.0) => tb.fix(i),
                State::Hinge(r, c) => tb.tie(i, &[(r, c)]),
                State::Fixed => tb.fix(i),
                State::Dependent(l) => {
                    let link = self.links[l];
                    let (gm, gn) = (link.dependent, link.independent);
                    let d = i % 3;
                    let coefficients: [(Dof, f64); 3] = if d == 0 {
                        let dx = self.grids[gm][0] - self.grids[gn][0];
                        let dy = self.grids[gm][1] - self.grids[gn][1];
                        [(0, 1.0), (1, dx), (2, dy)]
                    } else {
                        [(d, 1.0), (0, 0.0), (0, 0.0)]
                    };
                    let mut terms = Vec::with_capacity(3);
                    for (dn, c) in coefficients {
                        if c == 0.0 {
                            continue;
                        }
                        match state[3 * gn + dn] {
                            State::Master(r) => terms.push((r, c)),
                            State::Hinge(r, ch) => {
                                if ch != 0.0 {
                                    terms.push((r, c * ch));
                                }
                            }
                            State::Fixed => {}
                            State::Dependent(_) => {
                                return Err(DeckFinError::Constraint(format!(
                                    "grid {} {} is the independent DOF of an RBE2 and itself dependent on another RBE2: chains of rigid elements are not read (allowed: an independent grid whose DOFs are free or fixed)",
                                    name(gn),
                                    dof_name(dn)
                                )));
                            }
                        }
                    }
                    tb.tie(i, &terms);
                }
            }
        }
        let transform = tb.build();
        let n_reduced = transform.n_reduced();
        if self.n_modes == 0 || self.n_modes > n_reduced {
            return Err(StructureError::TooManyModes {
                requested: self.n_modes,
                available: n_reduced,
            }
            .into());
        }
        // The pitch of the hinge grid, a reduced DOF and its sign: θ = −βx, or θ itself on a
        // hinge line.
        let theta: Option<(usize, f64)> = match self.hinge {
            None => None,
            Some(h) => match state[3 * h + 1] {
                State::Master(r) => Some((r, -1.0)),
                State::Hinge(r, _) => Some((r, 1.0)),
                _ => {
                    return Err(DeckFinError::Constraint(format!(
                        "the hinge grid {} has its pitch R2 fixed or dependent: allowed is a hinge grid free in R2 (the pitch)",
                        name(h)
                    )));
                }
            },
        };
        let (k, m) = self.assemble()?;
        let mut k_r = transform.reduce(&k);
        let mut m_r = transform.reduce(&m);
        let mut known_rigid = Vec::new();
        let mut pitch_field = None;
        let hinge_x_m = self.hinge.map(|h| self.grids[h][0]);
        if let (Some((th, _)), Some(h)) = (theta, self.hinge) {
            k_r[(th, th)] += self.pitch_spring_nm_per_rad;
            m_r[(th, th)] += self.pitch_inertia_kg_m2;
            // The rigid pitch: every grid rotating by θ = 1 about the hinge axis through the
            // hinge grid, direction e: w = e_x (y − y_h) − e_y (x − x_h), β = (−e_y, e_x).
            let [ex, ey] = self.hinge_axis.unwrap_or([0.0, 1.0]);
            let [x_h, y_h] = self.grids[h];
            let mut reduced = vec![0.0; n_reduced];
            for (i, s) in state.iter().enumerate() {
                let g = i / 3;
                match *s {
                    State::Master(r) => {
                        reduced[r] = match i % 3 {
                            0 => ex * (self.grids[g][1] - y_h) - ey * (self.grids[g][0] - x_h),
                            1 => -ey,
                            _ => ex,
                        };
                    }
                    State::Hinge(r, _) => reduced[r] = 1.0,
                    _ => {}
                }
            }
            if self.pitch_spring_nm_per_rad == 0.0 {
                known_rigid.push(RigidShape {
                    name: RIGID_PITCH_NAME.to_string(),
                    reduced: reduced.clone(),
                });
            }
            pitch_field = Some(reduced);
        }
        let mut set = lowest_modes(&k_r, &m_r, self.n_modes, &known_rigid)?;
        let mut full = transform.expand(&set.vectors);
        let flip = |set: &mut crate::structure::eigen::ModeSet, full: &mut Mat<f64>, j: usize| {
            for i in 0..full.nrows() {
                full[(i, j)] = -full[(i, j)];
            }
            for i in 0..set.vectors.nrows() {
                set.vectors[(i, j)] = -set.vectors[(i, j)];
            }
        };
        let mut descriptions = Vec::with_capacity(self.n_modes);
        let mut counts = [0usize; 3];
        for j in 0..self.n_modes {
            // The largest |w| positive (as the TOML fin's).
            let peak = (0..n_grids)
                .map(|g| full[(3 * g, j)])
                .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
            if peak < 0.0 {
                flip(&mut set, &mut full, j);
            }
            let phi = column(&set.vectors, j);
            let pitch_like = pitch_field
                .as_ref()
                .is_some_and(|r| m_correlation(&m_r, &phi, r) > 0.5);
            if let Some((th, sign)) = theta
                && (set.rigid[j] || pitch_like)
                && sign * set.vectors[(th, j)] < 0.0
            {
                flip(&mut set, &mut full, j);
            }
            let name = if set.rigid[j] {
                set.rigid_name[j]
                    .clone()
                    .unwrap_or_else(|| "rigid".to_string())
            } else if pitch_like {
                "fin pitch".to_string()
            } else {
                let w: Vec<f64> = (0..n_grids).map(|g| full[(3 * g, j)]).collect();
                match self.shape_class(&w) {
                    Some(class) => {
                        let slot = match class {
                            FinShapeClass::Bending => 0,
                            FinShapeClass::Torsion => 1,
                            FinShapeClass::ChordwiseBending => 2,
                        };
                        counts[slot] += 1;
                        format!("{} {}", ordinal(counts[slot]), class.noun())
                    }
                    None => format!("elastic mode {}", j + 1),
                }
            };
            descriptions.push(name);
        }
        let w_free: Vec<bool> = (0..n_grids)
            .map(|g| matches!(state[3 * g], State::Master(_)))
            .collect();
        for j in (0..self.n_modes).filter(|&j| !set.rigid[j]) {
            let w: Vec<f64> = (0..n_grids).map(|g| full[(3 * g, j)]).collect();
            self.check_resolution(j + 1, &w, &w_free)?;
        }
        let relative_pitch = (0..self.n_modes)
            .map(|j| theta.map_or(0.0, |(th, sign)| sign * set.vectors[(th, j)]))
            .collect();
        let modal = modal_model(&set, descriptions, self.damping_ratio, relative_pitch)?;
        let points: Vec<[f64; 2]> = self.spline_grids.iter().map(|&g| self.grids[g]).collect();
        let w = Mat::<f64>::from_fn(points.len(), self.n_modes, |i, j| {
            full[(3 * self.spline_grids[i], j)]
        });
        let shapes = SplineModeShapes::new(&points, &w, self.planform_origin_m)?;
        Ok(DeckFinModes {
            modal,
            shapes,
            full,
            grids: self.grids.clone(),
            plate_grids: self.spline_grids.clone(),
            hinge_x_m,
            mass_kg: self.mass_kg(),
            n_dofs: n_reduced,
        })
    }

    /// The deck's equivalent of the TOML fin's mesh check
    /// ([`crate::structure::describe::check_resolution`], at least about two elements per
    /// half-wave along every row of nodes) on an unstructured mesh: no plate grid may carry a
    /// half-wave alone, its deflection of the sign opposite to that of every neighbour along
    /// its plates' edges and at least half the largest of theirs (a grid on a nodal line has
    /// a deflection small beside its neighbours'; deflections below 1e-3 of the mode's peak
    /// are zero, as there, and a neighbour below 0.1 of the grid's own is on a nodal line
    /// and not counted: a half-wave of exactly two elements has its neighbours there). A
    /// row of nodes whose sign changes exceed half its elements, the TOML fin's refusal, has
    /// such a grid along the row; the deck's check asks it of all the grid's neighbours, so it
    /// refuses a mode under-resolved around a grid in every direction (weaker than the TOML
    /// check's one direction, which an unstructured mesh does not have). Grids whose
    /// deflection is fixed or follows an RBE2 (`w_free` false: a root on the hinge moves
    /// rigidly, a sign change at the hinge line is no half-wave) are not judged.
    pub fn check_resolution(
        &self,
        mode: usize,
        w: &[f64],
        w_free: &[bool],
    ) -> Result<(), DeckFinError> {
        let zero = 1e-3 * w.iter().fold(0.0f64, |a, b| a.max(b.abs()));
        let mut neighbours: Vec<Vec<usize>> = vec![Vec::new(); self.grids.len()];
        let mut edge = |a: usize, b: usize| {
            neighbours[a].push(b);
            neighbours[b].push(a);
        };
        for q in &self.quads {
            for k in 0..4 {
                edge(q[k], q[(k + 1) % 4]);
            }
        }
        for t in &self.trias {
            for k in 0..3 {
                edge(t[k], t[(k + 1) % 3]);
            }
        }
        for &g in &self.spline_grids {
            if !w_free[g] || w[g].abs() <= zero {
                continue;
            }
            let signed: Vec<f64> = neighbours[g]
                .iter()
                .map(|&n| w[n])
                .filter(|v| v.abs() > zero.max(0.1 * w[g].abs()))
                .collect();
            let largest = signed.iter().fold(0.0f64, |a, b| a.max(b.abs()));
            if !signed.is_empty()
                && signed.iter().all(|v| v.signum() != w[g].signum())
                && w[g].abs() >= 0.5 * largest
            {
                return Err(DeckFinError::MeshTooCoarse {
                    mode,
                    grid: self.grid_ids[g],
                });
            }
        }
        Ok(())
    }

    /// The TOML fin's shape classes ([`crate::structure::describe::fin_shape_class`]) on the
    /// plate grids grouped into spanwise stations of equal y (`None` when no station has two
    /// grids at different x).
    fn shape_class(&self, w: &[f64]) -> Option<FinShapeClass> {
        let mut order: Vec<usize> = self.spline_grids.clone();
        order.sort_by(|&a, &b| self.grids[a][1].total_cmp(&self.grids[b][1]));
        let extent = order
            .last()
            .map_or(0.0, |&g| self.grids[g][1] - self.grids[order[0]][1])
            .abs()
            .max(f64::MIN_POSITIVE);
        let (mut bend, mut tors, mut chord, mut rows) = (0.0, 0.0, 0.0, 0);
        let mut start = 0;
        while start < order.len() {
            let y0 = self.grids[order[start]][1];
            let mut end = start + 1;
            while end < order.len() && self.grids[order[end]][1] - y0 <= 1e-9 * extent {
                end += 1;
            }
            let row = &order[start..end];
            start = end;
            let nc = row.len() as f64;
            let x = |g: usize| self.grids[g][0];
            let xbar = row.iter().map(|&g| x(g)).sum::<f64>() / nc;
            let var = row.iter().map(|&g| (x(g) - xbar).powi(2)).sum::<f64>() / nc;
            if row.len() < 2 || var == 0.0 {
                continue;
            }
            let a = row.iter().map(|&g| w[g]).sum::<f64>() / nc;
            let b = row.iter().map(|&g| (x(g) - xbar) * w[g]).sum::<f64>() / (nc * var);
            let resid = row
                .iter()
                .map(|&g| (w[g] - a - b * (x(g) - xbar)).powi(2))
                .sum::<f64>()
                / nc;
            bend += a * a;
            tors += b * b * var;
            chord += resid;
            rows += 1;
        }
        (rows > 0).then_some({
            if bend >= tors && bend >= chord {
                FinShapeClass::Bending
            } else if tors >= chord {
                FinShapeClass::Torsion
            } else {
                FinShapeClass::ChordwiseBending
            }
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::aero::piston::panels::{PanelGrid, PanelGridSpec};
    use crate::geometry::Planform;
    use crate::structure::fin::{FinRoot, FinStructure};
    use crate::structure::modal::ModeShapeField;

    /// The clamped fin of `examples/clamped_fin.toml` (12 × 8 MITC4, hinge at 25 % chord).
    fn toml_fin(spring: f64, inertia: f64) -> FinStructure {
        let mut f = FinStructure::uniform(
            Planform::rectangle(0.10, 0.104488),
            0.00227387,
            71e9,
            0.33,
            2800.0,
            0.25,
        );
        f.root = FinRoot::Hinged {
            pitch_spring_nm_per_rad: spring,
            pitch_inertia_kg_m2: inertia,
        };
        f.damping_ratio = 0.03;
        f
    }

    /// The TOML fin's mesh as a deck holds it (`export --format bdf`): grid i = node i, a
    /// hinge grid at (x_h, 0) with the root grids on it by an RBE2, fixed but in R2.
    fn as_shell(f: &FinStructure) -> ShellFin {
        let (mesh, sections, _) = f.mesh_sections().unwrap();
        let n = mesh.n_nodes();
        let x_h = f.hinge_chord_fraction * f.planform.root_chord_m;
        let mut grids = mesh.nodes.clone();
        grids.push([x_h, 0.0]);
        let (spring, inertia) = match f.root {
            FinRoot::Hinged {
                pitch_spring_nm_per_rad,
                pitch_inertia_kg_m2,
            } => (pitch_spring_nm_per_rad, pitch_inertia_kg_m2),
            FinRoot::Clamped => unreachable!(),
        };
        ShellFin {
            grid_ids: (1..=n as u32 + 1).collect(),
            quads: mesh.elements.clone(),
            quad_ids: (1..=mesh.elements.len() as u32).collect(),
            sections,
            trias: Vec::new(),
            tria_ids: Vec::new(),
            tria_sections: Vec::new(),
            masses: Vec::new(),
            springs: Vec::new(),
            fixed: vec![(n, 0), (n, 2)],
            links: (0..=mesh.n_x)
                .map(|j| RigidLink {
                    independent: n,
                    dependent: mesh.node_index(0, j),
                    dofs: [true; 3],
                })
                .collect(),
            hinge: Some(n),
            hinge_axis: None,
            pitch_spring_nm_per_rad: spring,
            pitch_inertia_kg_m2: inertia,
            spline_grids: (0..n).collect(),
            planform_origin_m: [0.0, 0.0],
            n_modes: f.n_modes,
            damping_ratio: f.damping_ratio,
            grids,
        }
    }

    /// The same mesh, elements and hinge give the TOML fin's modes: frequencies, names, the
    /// relative pitch and the nodal deflections (up to round-off, 1e-10), with a free pitch and
    /// with a spring and a fictitious inertia on it.
    #[test]
    fn deck_fin_of_the_toml_mesh_has_the_toml_fins_modes() {
        for (spring, inertia) in [(0.0, 0.0), (150.5, 2.5e-6)] {
            let f = toml_fin(spring, inertia);
            let toml = f.build().unwrap();
            let deck = as_shell(&f).build().unwrap();
            assert_eq!(deck.n_dofs, toml.n_dofs);
            assert!((deck.mass_kg - toml.mass_kg).abs() < 1e-15 * toml.mass_kg);
            for (j, (a, b)) in toml.modal.modes.iter().zip(&deck.modal.modes).enumerate() {
                assert_eq!(a.description, b.description, "mode {}", j + 1);
                assert_eq!(a.kind, b.kind);
                let df = (a.frequency_hz - b.frequency_hz).abs();
                assert!(
                    df <= 1e-10 * a.frequency_hz.max(1.0),
                    "mode {}: {a:?} {b:?}",
                    j + 1
                );
                let dp = toml.modal.relative_pitch[j] - deck.modal.relative_pitch[j];
                assert!(dp.abs() < 1e-10 * toml.modal.relative_pitch[j].abs().max(1.0));
                let w = toml.shapes.nodal_w(j);
                let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                for (node, wn) in w.iter().enumerate() {
                    let d = (deck.full[(3 * node, j)] - wn).abs();
                    assert!(d < 1e-10 * peak, "mode {} node {node}: {d:e}", j + 1);
                }
            }
        }
    }

    /// A fin of two grids and no plates, with the given masses and springs.
    fn bare(masses: Vec<PointMass>, springs: Vec<Spring>) -> ShellFin {
        ShellFin {
            grids: vec![[0.0, 0.0], [0.3, 0.1]],
            grid_ids: vec![1, 2],
            quads: Vec::new(),
            quad_ids: Vec::new(),
            sections: Vec::new(),
            trias: Vec::new(),
            tria_ids: Vec::new(),
            tria_sections: Vec::new(),
            masses,
            springs,
            fixed: Vec::new(),
            links: Vec::new(),
            hinge: None,
            hinge_axis: None,
            pitch_spring_nm_per_rad: 0.0,
            pitch_inertia_kg_m2: 0.0,
            spline_grids: Vec::new(),
            planform_origin_m: [0.0, 0.0],
            n_modes: 1,
            damping_ratio: 0.0,
        }
    }

    /// CONM2 inertia by its definition (MSC Quick Reference Guide: the rotational block
    /// `[[I11, −I21], [−I21, I22]]` on (R1, R2), I21 = ∫ x y dm) against the kinematics of point
    /// masses (`w + βx dx + βy dy` at an offset): two masses m/2 at ±(a, a) from a grid have the
    /// mass matrix of one mass m at the grid with I11 = I22 = I21 = m a²; at ±(a, 0) that of I22
    /// = m a² alone.
    #[test]
    fn conm2_inertia_and_offsets_are_those_of_point_masses() {
        let (m, a) = (0.7, 0.04);
        for (d, inertia) in [([a, a], [m * a * a; 3]), ([a, 0.0], [0.0, 0.0, m * a * a])] {
            let half = |s: f64| PointMass {
                grid: 0,
                mass_kg: 0.5 * m,
                offset_m: [s * d[0], s * d[1]],
                inertia_kg_m2: [0.0; 3],
            };
            let (_, points) = bare(vec![half(1.0), half(-1.0)], Vec::new())
                .assemble()
                .unwrap();
            let one = PointMass {
                grid: 0,
                mass_kg: m,
                offset_m: [0.0, 0.0],
                inertia_kg_m2: inertia,
            };
            let (_, lumped) = bare(vec![one], Vec::new()).assemble().unwrap();
            assert!(
                (&points - &lumped).norm_max() < 1e-15,
                "{d:?}: {points:?} vs {lumped:?}"
            );
        }
    }

    /// CELAS2 by its definition (force k (u1 − u2) on the two components, MSC QRG) with
    /// Nastran's components in our DOFs (T3 = w, R1 = βy, R2 = −βx): a spring from grid 1's T3
    /// to grid 2's R2 stores k (w₁ − R2₂)²/2 = k (w₁ + βx₂)²/2.
    #[test]
    fn celas2_couples_nastran_components_with_their_signs() {
        let k = 250.0;
        let end = |g: usize, c: u8| {
            let (d, s) = component_dof(c).unwrap();
            Some((g, d, s))
        };
        let (stiffness, _) = bare(
            Vec::new(),
            vec![Spring {
                stiffness: k,
                ends: [end(0, 3), end(1, 5)],
            }],
        )
        .assemble()
        .unwrap();
        let (w1, bx2) = (0, 3 + 1);
        assert_eq!(stiffness[(w1, w1)], k);
        assert_eq!(stiffness[(bx2, bx2)], k);
        assert_eq!(stiffness[(w1, bx2)], k);
        assert_eq!(stiffness[(bx2, w1)], k);
        assert_eq!(stiffness.norm_l1(), 4.0 * k);
        assert_eq!(component_dof(4), Some((2, 1.0)));
        assert_eq!(component_dof(1), None);
    }

    /// The spline of the grid deflections against the TOML fin's own interpolation (bilinear
    /// w and βx in the element) at the Gauss points of the clamped fin's 6 × 4 panels, per mode
    /// relative to the mode's largest |w| (and largest slope): the two interpolations of the
    /// same nodal values differ by the mesh's discretization, not more. Measured on modes 2-5:
    /// w within 0.36, 1.1, 2.6 and 3.7 % of its peak, ∂w/∂x within 1.4, 1.9, 2.3 and 2.3 %
    /// (between the nodes the FE interpolation is bilinear in w and in the rotation βx, which
    /// differs from ∂w/∂x by the shear strain; the spline is smooth and differentiates w).
    #[test]
    fn spline_gives_the_panels_what_the_fe_interpolation_gives() {
        let f = toml_fin(0.0, 0.0);
        let toml = f.build().unwrap();
        let deck = as_shell(&f).build().unwrap();
        let grid = PanelGrid::new(
            &f.planform,
            PanelGridSpec {
                n_span: 6,
                n_chord: 4,
                gauss_order: 2,
            },
        )
        .unwrap();
        let n = f.n_modes;
        let (mut w1, mut s1, mut w2, mut s2) =
            (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut worst = vec![(0.0f64, 0.0f64); n];
        let mut peak = vec![(0.0f64, 0.0f64); n];
        for p in &grid.points {
            toml.shapes.eval(p.x_m, p.y_m, &mut w1, &mut s1);
            deck.shapes.eval(p.x_m, p.y_m, &mut w2, &mut s2);
            for j in 0..n {
                worst[j].0 = worst[j].0.max((w1[j] - w2[j]).abs());
                worst[j].1 = worst[j].1.max((s1[j] - s2[j]).abs());
                peak[j].0 = peak[j].0.max(w1[j].abs());
                peak[j].1 = peak[j].1.max(s1[j].abs());
            }
        }
        let rel: Vec<(f64, f64)> = (0..n)
            .map(|j| (worst[j].0 / peak[j].0, worst[j].1 / peak[j].1))
            .collect();
        eprintln!("spline vs FE interpolation at the panel points, per mode (w, slope): {rel:?}");
        // The rigid pitch is linear: the spline reproduces it exactly.
        assert!(rel[0].0 < 1e-12 && rel[0].1 < 1e-10, "{rel:?}");
        for (j, &(dw, ds)) in rel.iter().enumerate() {
            assert!(dw < 5e-2 && ds < 3e-2, "mode {}: {dw:e} {ds:e}", j + 1);
        }
    }

    /// The shell with every quad split into two MITC3 triangles (along the diagonal 0-2, or
    /// alternately 0-2 and 1-3 when `alternate`), the same grids, sections and constraints.
    fn triangulated(shell: &ShellFin, alternate: bool) -> ShellFin {
        let mut t = shell.clone();
        t.trias.clear();
        t.tria_sections.clear();
        for (e, (q, s)) in shell.quads.iter().zip(&shell.sections).enumerate() {
            let pair = if alternate && e % 2 == 1 {
                [[q[0], q[1], q[3]], [q[1], q[2], q[3]]]
            } else {
                [[q[0], q[1], q[2]], [q[0], q[2], q[3]]]
            };
            t.trias.extend(pair);
            t.tria_sections.extend([*s, *s]);
        }
        t.tria_ids = (1..=t.trias.len() as u32).collect();
        t.quads.clear();
        t.quad_ids.clear();
        t.sections.clear();
        t
    }

    /// Leissa's simply supported square plate (a = 1 m, h/a = 0.01, ν = 0.3) on n × n quads,
    /// w fixed on the four edges.
    fn ssss_square(n: usize, n_modes: usize) -> ShellFin {
        let section = PlateSection {
            young_pa: 200e9,
            poisson_ratio: 0.3,
            density_kg_m3: 7800.0,
            thickness_m: 0.01,
        };
        let h = 1.0 / n as f64;
        let id = |i: usize, j: usize| i * (n + 1) + j;
        let mut grids = Vec::new();
        let mut fixed = Vec::new();
        for i in 0..=n {
            for j in 0..=n {
                grids.push([j as f64 * h, i as f64 * h]);
                if i == 0 || j == 0 || i == n || j == n {
                    fixed.push((id(i, j), 0));
                }
            }
        }
        let quads: Vec<[usize; 4]> = (0..n)
            .flat_map(|i| {
                (0..n).map(move |j| [id(i, j), id(i, j + 1), id(i + 1, j + 1), id(i + 1, j)])
            })
            .collect();
        let n_grids = grids.len();
        ShellFin {
            grid_ids: (1..=n_grids as u32).collect(),
            quad_ids: (1..=quads.len() as u32).collect(),
            sections: vec![section; quads.len()],
            quads,
            trias: Vec::new(),
            tria_ids: Vec::new(),
            tria_sections: Vec::new(),
            masses: Vec::new(),
            springs: Vec::new(),
            fixed,
            links: Vec::new(),
            hinge: None,
            hinge_axis: None,
            pitch_spring_nm_per_rad: 0.0,
            pitch_inertia_kg_m2: 0.0,
            spline_grids: (0..n_grids).collect(),
            planform_origin_m: [0.0, 0.0],
            n_modes,
            damping_ratio: 0.0,
            grids,
        }
    }

    /// Leissa's λ = ω a² √(ρ h / D) of a deck plate's modes.
    fn ssss_lambdas(shell: &ShellFin) -> Vec<f64> {
        let s = shell
            .sections
            .first()
            .or(shell.tria_sections.first())
            .unwrap();
        let scale = (s.density_kg_m3 * s.thickness_m / s.flexural_rigidity_nm()).sqrt();
        shell
            .build()
            .unwrap()
            .modal
            .modes
            .iter()
            .map(|m| 2.0 * std::f64::consts::PI * m.frequency_hz * scale)
            .collect()
    }

    /// CTRIA3 as the stabilized MITC3 against the closed form: the simply supported square
    /// plate's λ = π² (m² + n²) (Leissa 1969, Eq 4.25, exact for Kirchhoff; at h/a = 0.01
    /// Mindlin's correction, ~1e-3, is below the mesh error), on n × n squares each split into
    /// two triangles (one diagonal, and alternating diagonals): the error of every one of the
    /// four modes falls with each halving, by at least 2.5 × from 8 to 16 (about second
    /// order), and at 16 × 16 is within 3 % (λ1 within 1 %; the quads of the same grids, printed
    /// beside, 0.3 % and 1.5 %). Measured (one diagonal): 16 × 16 errors 0.3, 1.3, 2.0, 2.7 %.
    #[test]
    fn triangle_plates_converge_to_leissas_simply_supported_square() {
        let exact = [2.0, 5.0, 5.0, 8.0].map(|c| c * std::f64::consts::PI.powi(2));
        for alternate in [false, true] {
            let mut errors = Vec::new();
            for n in [4, 8, 16] {
                let quad = ssss_square(n, 4);
                let tri = ssss_lambdas(&triangulated(&quad, alternate));
                let q = ssss_lambdas(&quad);
                let e: Vec<f64> = tri
                    .iter()
                    .zip(&exact)
                    .map(|(g, x)| ((g - x) / x).abs())
                    .collect();
                eprintln!(
                    "SSSS {n}x{n} triangles (alternate {alternate}): λ {tri:.4?}, errors {e:.4?}; quads λ {q:.4?}"
                );
                errors.push(e);
            }
            for (m, &e16) in errors[2].iter().enumerate() {
                let (e4, e8) = (errors[0][m], errors[1][m]);
                assert!(e8 < e4 && e16 < e8, "mode {}: {e4} {e8} {e16}", m + 1);
                assert!(e8 / e16 > 2.5, "mode {}: ratio {}", m + 1, e8 / e16);
                assert!(e16 < 0.03, "mode {}: {e16}", m + 1);
            }
            assert!(errors[2][0] < 0.01, "{:?}", errors[2]);
        }
    }

    /// The clamped fin (12 × 8, hinged, free pitch) with each quad split into two triangles
    /// against the TOML fin of quads: the rigid pitch is exact (the spline and the element
    /// reproduce a rigid rotation) and the elastic modes agree to the mesh's discretization,
    /// which halves with the mesh: the 24 × 16 triangle fin is closer to the 24 × 16 quad fin
    /// than the 12 × 8 one is to the 12 × 8 quads, and both approach each other (the
    /// difference falls by at least 2.5 × per halving; measured values printed). Names and
    /// kinds are the same.
    #[test]
    fn a_triangulated_fin_converges_to_the_quad_fin() {
        let mut diffs = Vec::new();
        for (n_span, n_chord) in [(12, 8), (24, 16)] {
            let mut f = toml_fin(0.0, 0.0);
            f.n_span = n_span;
            f.n_chord = n_chord;
            let quad = f.build().unwrap();
            let tri = triangulated(&as_shell(&f), false).build().unwrap();
            assert!((tri.mass_kg - quad.mass_kg).abs() < 1e-12 * quad.mass_kg);
            let mut d = Vec::new();
            for (a, b) in quad.modal.modes.iter().zip(&tri.modal.modes) {
                assert_eq!(a.description, b.description);
                assert_eq!(a.kind, b.kind);
                if a.frequency_hz == 0.0 {
                    assert_eq!(b.frequency_hz, 0.0);
                    continue;
                }
                d.push((b.frequency_hz - a.frequency_hz) / a.frequency_hz);
            }
            eprintln!(
                "fin {n_span}x{n_chord}: quads {:.3?} Hz, triangles {:.3?} Hz, relative {d:.5?}",
                quad.modal
                    .modes
                    .iter()
                    .map(|m| m.frequency_hz)
                    .collect::<Vec<_>>(),
                tri.modal
                    .modes
                    .iter()
                    .map(|m| m.frequency_hz)
                    .collect::<Vec<_>>()
            );
            diffs.push(d);
        }
        for (m, (c, f)) in diffs[0].iter().zip(&diffs[1]).enumerate() {
            assert!(c.abs() < 0.05, "mode {}: {c}", m + 2);
            assert!(c.abs() / f.abs() > 2.5, "mode {}: {c} then {f}", m + 2);
        }
    }

    /// A hinge line (`hinge_axis`) by its kinematics: the clamped fin's deck rotated by ψ in its
    /// plane (grids about the hinge grid), with the hinge line along the rotated span and the
    /// deck's R1 constraint of the hinge grid left to the hinge, has the TOML fin's modes
    /// (frequencies, relative pitch, nodal deflections up to sign) to 1e-10 — the plate
    /// elements are isotropic, so only a wrong hinge axis (its rigid pitch, the held rotation,
    /// the RBE2 ties through θ) could change them; along basic Y the hinge line is the hinge
    /// grid's R2, the deck's R1 constraint kept, as without it.
    #[test]
    fn a_hinge_line_at_any_angle_gives_the_fins_modes() {
        for (spring, inertia) in [(0.0, 0.0), (150.5, 2.5e-6)] {
            let f = toml_fin(spring, inertia);
            let toml = f.build().unwrap();
            for psi_deg in [0.0f64, 17.0, -40.0] {
                let mut shell = as_shell(&f);
                let h = shell.hinge.unwrap();
                let (sn, c) = psi_deg.to_radians().sin_cos();
                let [xh, yh] = shell.grids[h];
                for g in shell.grids.iter_mut() {
                    let (dx, dy) = (g[0] - xh, g[1] - yh);
                    *g = [xh + c * dx - sn * dy, yh + sn * dx + c * dy];
                }
                shell.hinge_axis = Some([-sn, c]);
                if psi_deg != 0.0 {
                    shell.fixed.retain(|&(g, d)| !(g == h && d == 2));
                }
                let deck = shell.build().unwrap();
                for j in 0..f.n_modes {
                    let (a, b) = (&toml.modal.modes[j], &deck.modal.modes[j]);
                    let df = (a.frequency_hz - b.frequency_hz).abs();
                    assert!(
                        df <= 1e-10 * a.frequency_hz.max(1.0),
                        "ψ {psi_deg}: mode {}: {} vs {} Hz",
                        j + 1,
                        a.frequency_hz,
                        b.frequency_hz
                    );
                    let (pa, pb) = (toml.modal.relative_pitch[j], deck.modal.relative_pitch[j]);
                    let w = toml.shapes.nodal_w(j);
                    let peak = w.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                    let dot: f64 = (0..w.len()).map(|i| w[i] * deck.full[(3 * i, j)]).sum();
                    let sign = dot.signum();
                    assert!(
                        (pa - sign * pb).abs() < 1e-10 * pa.abs().max(1.0),
                        "ψ {psi_deg}: mode {} pitch {pa} vs {pb}",
                        j + 1
                    );
                    for (node, wn) in w.iter().enumerate() {
                        let d = (sign * deck.full[(3 * node, j)] - wn).abs();
                        assert!(d < 1e-10 * peak, "ψ {psi_deg}: mode {} node {node}", j + 1);
                    }
                }
                // On the unrotated fin the names are the TOML fin's too.
                if psi_deg == 0.0 {
                    for (a, b) in toml.modal.modes.iter().zip(&deck.modal.modes) {
                        assert_eq!(a.description, b.description);
                    }
                }
            }
        }
        // An inclined hinge line whose grid the deck fixes in R1 is refused, naming the grid.
        let f = toml_fin(0.0, 0.0);
        let mut shell = as_shell(&f);
        shell.hinge_axis = Some([0.6, 0.8]);
        let err = shell.build().unwrap_err().to_string();
        assert!(
            err.contains("hinge grid 118") && err.contains("R1 fixed"),
            "{err}"
        );
    }

    /// The mesh check against the TOML fin's: on the same fin meshes (12 × 8 to 3 × 2, quads
    /// and triangles) with more and more modes, the deck refuses a mode with a half-wave on
    /// one grid, naming the mode and the grid, never earlier than the TOML fin refuses it
    /// (which counts nodal lines along rows, two elements per half-wave), and refuses every
    /// mesh the TOML fin refuses once enough modes are kept. Measured first refused mode,
    /// TOML / deck quads / deck triangles: 12 × 8 with 50 modes 24 / 34 / 28; 6 × 4 9 / 11 /
    /// 10; 4 × 2 4 / 6 / 6; 3 × 2 4 / 6 / 6; the clamped fin's 5 modes pass (30 on the 12 × 8
    /// quads too, the triangles refusing mode 28).
    /// A checkerboard deflection fails and a smooth one passes on a triangulated mesh.
    #[test]
    fn too_coarse_decks_are_refused_never_before_the_toml_fin() {
        let first = |e: Option<String>| {
            e.map(|m| {
                assert!(m.starts_with("mesh too coarse for mode "), "{m}");
                m["mesh too coarse for mode ".len()..]
                    .split(|c: char| !c.is_ascii_digit())
                    .next()
                    .unwrap()
                    .parse::<usize>()
                    .unwrap()
            })
        };
        for (ns, nc, modes) in [
            (12, 8, 5),
            (12, 8, 30),
            (12, 8, 50),
            (6, 4, 20),
            (4, 2, 12),
            (3, 2, 8),
        ] {
            let mut f = toml_fin(0.0, 0.0);
            f.n_span = ns;
            f.n_chord = nc;
            f.n_modes = modes;
            let t = first(f.build().err().map(|e| e.to_string()));
            let d = first(as_shell(&f).build().err().map(|e| e.to_string()));
            let dt = first(
                triangulated(&as_shell(&f), false)
                    .build()
                    .err()
                    .map(|e| e.to_string()),
            );
            eprintln!(
                "{ns}x{nc}, {modes} modes: first refused TOML {t:?}, deck {d:?}, triangles {dt:?}"
            );
            for deck in [d, dt] {
                match (t, deck) {
                    (None, Some(m)) => {
                        panic!("{ns}x{nc}: the deck refuses mode {m}, the TOML fin none")
                    }
                    (Some(a), Some(b)) => assert!(b >= a, "{ns}x{nc}: {b} before {a}"),
                    _ => {}
                }
            }
            if modes == 5 {
                assert_eq!((t, d, dt), (None, None, None));
            } else if modes != 30 {
                assert!(t.is_some() && d.is_some() && dt.is_some());
            }
        }
        let shell = triangulated(&as_shell(&toml_fin(0.0, 0.0)), true);
        let n = shell.grids.len();
        let smooth: Vec<f64> = (0..n)
            .map(|g| (20.0 * shell.grids[g][0]).sin() + 0.1)
            .collect();
        assert!(shell.check_resolution(2, &smooth, &vec![true; n]).is_ok());
        let checker: Vec<f64> = (0..n)
            .map(|g| if (g / 9 + g % 9) % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!(matches!(
            shell.check_resolution(7, &checker, &vec![true; n]),
            Err(DeckFinError::MeshTooCoarse { mode: 7, .. })
        ));
    }
}
