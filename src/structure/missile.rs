//! The full missile (the paper's "Full Missile Model", Figs 1b, 10, 11): a free-free body beam
//! with a movable (forward) fin on a hinge and a fixed (aft) fin, the half model of a symmetric
//! manoeuvre, solved for its normal modes by one finite-element eigenproblem (Eq 1-3).
//!
//! **Half model.** For symmetric (pitch-plane) motion the right half carries the physics: half
//! of the body's bending stiffness, mass and inertias (the plane of symmetry cuts the body) and
//! one fin of each pair. The body's properties are given for the whole missile.
//!
//! **Attachments** (multi-point constraints `u = T u_r`, [`crate::structure::constraints`]).
//! Body DOFs `(w, ∂w/∂x)` per node are independent. The fixed fin's root nodes follow the body
//! rigidly at its attachment node `a` (the root mid-chord station):
//! `w_i = w_a + (∂w/∂x)_a (x_i − x_a)`, `βx_i = (∂w/∂x)_a`, `βy_i = 0`. The movable fin is
//! connected to the body "in all directions except in pitch rotation" about its hinge line at
//! node `h`: with the relative pitch θ_f (nose up) one more independent DOF,
//! `w_i = w_h + ((∂w/∂x)_h − θ_f)(x_i − x_h)`, `βx_i = (∂w/∂x)_h − θ_f`, `βy_i = 0`.
//!
//! **Actuator.** The pneumatic hinge moment acts equal and opposite on the fin hinge and on the
//! body at the actuator's backup station `k` (Eq 1's force vector), so the piston follows the
//! *relative* rotation `θ_rel = θ_fin − θ_b(x_k) = θ_f + θ_b(x_h) − θ_b(x_k)` with the body's
//! nose-up rotation `θ_b = −∂w/∂x`. By virtual work the moment's generalized force is
//! `r M_p` with `r_j = θ_rel(φ_j)`, the modal model's relative-pitch row, and a linearized
//! actuator is a spring `K_θ r rᵀ` on that rotation (a fictitious root inertia `I_f r rᵀ`
//! likewise). With the backup at the hinge station `θ_rel = θ_f`. The clamped fin of
//! [`crate::structure::fin`] is the limit of a rigid, fixed body.
//!
//! **Rigid modes** (known shapes, [`crate::structure::eigen`]): body heave (`w = 1` on body
//! and fins), body pitch (`w = −x`, nose up, the fins rotating with the body) and, without a
//! hinge spring, the fin rigid pitch (θ_f = 1; the Gram–Schmidt orthogonalization in the mass
//! inner product adds the body's reaction, so the mode conserves momentum).
//!
//! **Names.** A rigid mode by its shape ("body rigid heave", "body rigid pitch", "fin rigid
//! pitch"); an elastic mode by where its kinetic energy is: the body ("first body bending",
//! ...), the movable or fixed fin (the plate class of [`crate::structure::describe`] of the
//! fin's deflection relative to its root's rigid motion, e.g. "movable fin first bending"), and
//! "fin pitch" for an elastic mode M-correlated with the fin rigid pitch above 0.5 (the pitch
//! on a hinge spring).

use faer::Mat;

use crate::structure::assembly::{BEAM_DOFS_PER_NODE, PLATE_DOFS_PER_NODE, assemble_plate};
use crate::structure::beam::BeamModeShapes;
use crate::structure::body::BodyBeam;
use crate::structure::constraints::DofTransformBuilder;
use crate::structure::describe::{FinShapeClass, check_resolution, fin_shape_class, sign_changes};
use crate::structure::eigen::{RigidShape, column, lowest_modes, m_correlation};
use crate::structure::error::{StructureError, non_negative};
use crate::structure::fin::FinStructure;
use crate::structure::mesh::QuadMesh;
use crate::structure::modal::ModalModel;
use crate::structure::modes::{modal_model, ordinal};
use crate::structure::shapes::PlateModeShapes;

/// Rigid-mode names.
pub const BODY_HEAVE_NAME: &str = "body rigid heave";
pub const BODY_PITCH_NAME: &str = "body rigid pitch";
pub const FIN_PITCH_NAME: &str = crate::structure::fin::RIGID_PITCH_NAME;

/// A fin on the body: its plate (fin coordinates) and the body station of its root leading
/// edge.
#[derive(Debug, Clone)]
pub struct BodyFin {
    pub fin: FinStructure,
    pub root_leading_edge_station_m: f64,
}

/// The half model of the missile.
#[derive(Debug, Clone)]
pub struct MissileStructure {
    pub body: BodyBeam,
    /// The movable fin; its `hinge_chord_fraction` places the hinge line.
    pub movable: BodyFin,
    pub fixed: Option<BodyFin>,
    /// Body station of the actuator's backup point, m.
    pub actuator_backup_station_m: f64,
    /// Linearized actuator spring on the relative rotation, N·m/rad (0: free).
    pub pitch_spring_nm_per_rad: f64,
    /// Fictitious inertia on the relative rotation, kg·m².
    pub pitch_inertia_kg_m2: f64,
    pub n_modes: usize,
    /// Modal damping ratio of the elastic modes.
    pub damping_ratio: f64,
}

/// Where the parts of the half model sit and what they weigh.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct MissileLayout {
    pub hinge_station_m: f64,
    pub actuator_backup_station_m: f64,
    pub movable_fin_station_m: f64,
    pub fixed_fin_station_m: Option<f64>,
    /// Centre of mass of the half model, m from the nose.
    pub center_of_mass_station_m: f64,
    /// Mass of the half model (half the body, one fin of each pair), kg.
    pub half_model_mass_kg: f64,
    /// Pitch inertia of the half model about its centre of mass (rigid), kg·m².
    pub half_model_pitch_inertia_kg_m2: f64,
    /// Degrees of freedom of the half model's finite elements after the constraints.
    pub n_dofs: usize,
}

/// The missile's modes with the shapes aerodynamics needs.
#[derive(Debug, Clone)]
pub struct MissileModes {
    pub modal: ModalModel,
    pub body: BeamModeShapes,
    /// Movable-fin shapes in fin coordinates (x from its root leading edge).
    pub movable: PlateModeShapes,
    pub fixed: Option<PlateModeShapes>,
    pub layout: MissileLayout,
    /// Independent DOFs after constraints.
    pub n_dofs: usize,
    /// Mean-axis rigid-body motion per unit generalized coordinate of each mode: the heave of
    /// the centre of mass (m, `hᵀ M φ_j / m`) and the nose-up rotation about it (rad,
    /// `pᵀ M φ_j / I`, `h`, `p` the rigid heave and pitch-about-the-centre-of-mass fields).
    /// Times the modal velocities they give the half model's linear momentum / m and angular
    /// momentum / I.
    pub body_heave: Vec<f64>,
    pub body_pitch: Vec<f64>,
}

/// Offsets of the three parts in the assembled DOF vector.
struct Parts {
    body: usize,
    movable: usize,
    fixed: usize,
    n: usize,
}

impl MissileStructure {
    /// Body stations of the movable fin's hinge and of the fixed fin's attachment (its root
    /// mid-chord), m.
    pub fn attachment_stations(&self) -> (f64, Option<f64>) {
        let mov = &self.movable;
        let hinge_x = mov.root_leading_edge_station_m
            + mov.fin.hinge_chord_fraction * mov.fin.planform.root_chord_m;
        let fixed_x = self
            .fixed
            .as_ref()
            .map(|f| f.root_leading_edge_station_m + 0.5 * f.fin.planform.root_chord_m);
        (hinge_x, fixed_x)
    }

    /// The body beam's nodes: its own ([`BodyBeam::nodes`]) with the hinge, the actuator
    /// backup and the fixed fin's attachment.
    pub fn body_nodes(&self) -> Vec<f64> {
        let (hinge_x, fixed_x) = self.attachment_stations();
        let mut extra = vec![hinge_x, self.actuator_backup_station_m];
        extra.extend(fixed_x);
        self.body.nodes(&extra)
    }

    /// Assemble body and fins, attach them, and solve the lowest `n_modes` modes.
    pub fn build(&self) -> Result<MissileModes, StructureError> {
        non_negative("damping_ratio", self.damping_ratio)?;
        non_negative("pitch_spring_nm_per_rad", self.pitch_spring_nm_per_rad)?;
        non_negative("pitch_inertia_kg_m2", self.pitch_inertia_kg_m2)?;
        let mov = &self.movable;
        let (hinge_x, fixed_x) = self.attachment_stations();
        let nodes = self.body_nodes();
        let (kb, mb) = self.body.matrices(&nodes, 0.5);
        let (mov_mesh, mov_sections, _) = mov.fin.mesh_sections()?;
        let (km, mm) = assemble_plate(&mov_mesh, &mov_sections)?;
        let fixed = match &self.fixed {
            Some(f) => {
                let (mesh, sections, _) = f.fin.mesh_sections()?;
                let (k, m) = assemble_plate(&mesh, &sections)?;
                Some((f, mesh, k, m))
            }
            None => None,
        };
        let parts = Parts {
            body: 0,
            movable: kb.nrows(),
            fixed: kb.nrows() + km.nrows(),
            n: kb.nrows() + km.nrows() + fixed.as_ref().map_or(0, |f| f.2.nrows()),
        };
        let mut k = Mat::<f64>::zeros(parts.n, parts.n);
        let mut m = Mat::<f64>::zeros(parts.n, parts.n);
        let mut place = |at: usize, kp: &Mat<f64>, mp: &Mat<f64>| {
            for i in 0..kp.nrows() {
                for j in 0..kp.ncols() {
                    k[(at + i, at + j)] = kp[(i, j)];
                    m[(at + i, at + j)] = mp[(i, j)];
                }
            }
        };
        place(parts.body, &kb, &mb);
        place(parts.movable, &km, &mm);
        if let Some((_, _, kf, mf)) = &fixed {
            place(parts.fixed, kf, mf);
        }

        // Body DOFs are the first independents (reduced index = body DOF), then θ_f.
        let n_body = kb.nrows();
        let mut tb = DofTransformBuilder::new(parts.n);
        for d in 0..n_body {
            let r = tb.add_independent();
            tb.tie(parts.body + d, &[(r, 1.0)]);
        }
        let theta = tb.add_independent();
        let h = BodyBeam::node_at(&nodes, hinge_x);
        let (hw, hs) = (BEAM_DOFS_PER_NODE * h, BEAM_DOFS_PER_NODE * h + 1);
        for j in 0..=mov.fin.n_chord {
            let node = mov_mesh.node_index(0, j);
            let base = parts.movable + PLATE_DOFS_PER_NODE * node;
            let dx = mov.root_leading_edge_station_m + mov_mesh.nodes[node][0] - nodes[h];
            tb.tie(base, &[(hw, 1.0), (hs, dx), (theta, -dx)]);
            tb.tie(base + 1, &[(hs, 1.0), (theta, -1.0)]);
            tb.fix(base + 2);
        }
        let attach = fixed_x.map(|x| BodyBeam::node_at(&nodes, x));
        if let (Some((f, mesh, ..)), Some(a)) = (&fixed, attach) {
            let (aw, asl) = (BEAM_DOFS_PER_NODE * a, BEAM_DOFS_PER_NODE * a + 1);
            for j in 0..=f.fin.n_chord {
                let node = mesh.node_index(0, j);
                let base = parts.fixed + PLATE_DOFS_PER_NODE * node;
                let dx = f.root_leading_edge_station_m + mesh.nodes[node][0] - nodes[a];
                tb.tie(base, &[(aw, 1.0), (asl, dx)]);
                tb.tie(base + 1, &[(asl, 1.0)]);
                tb.fix(base + 2);
            }
        }
        let t = tb.build();
        if self.n_modes == 0 || self.n_modes > t.n_reduced() {
            return Err(StructureError::TooManyModes {
                requested: self.n_modes,
                available: t.n_reduced(),
            });
        }

        // The relative rotation θ_rel = θ_f − (∂w/∂x)_h + (∂w/∂x)_k as a reduced vector.
        let backup = BodyBeam::node_at(&nodes, self.actuator_backup_station_m);
        let mut r = vec![0.0; t.n_reduced()];
        r[theta] = 1.0;
        r[hs] -= 1.0;
        r[BEAM_DOFS_PER_NODE * backup + 1] += 1.0;
        let mut k_r = t.reduce(&k);
        let mut m_r = t.reduce(&m);
        for i in 0..r.len() {
            for j in 0..r.len() {
                k_r[(i, j)] += self.pitch_spring_nm_per_rad * r[i] * r[j];
                m_r[(i, j)] += self.pitch_inertia_kg_m2 * r[i] * r[j];
            }
        }

        // Known rigid shapes, from full fields and body (independent) values.
        let fixed_mesh = fixed.as_ref().map(|f| (f.0, &f.1));
        let rigid_field = |body: &dyn Fn(f64) -> (f64, f64), th: f64| -> Vec<f64> {
            let mut full = vec![0.0; parts.n];
            let mut indep = vec![0.0; n_body + 1];
            for (i, &x) in nodes.iter().enumerate() {
                let (w, s) = body(x);
                indep[2 * i] = w;
                indep[2 * i + 1] = s;
            }
            indep[theta] = th;
            let mut fin = |at: usize, mesh: &QuadMesh, x0: f64, pitch: Option<f64>| {
                for (node, &[x, _]) in mesh.nodes.iter().enumerate() {
                    let (mut w, mut s) = body(x0 + x);
                    if let Some(xh) = pitch {
                        w -= th * (x0 + x - xh);
                        s -= th;
                    }
                    full[at + PLATE_DOFS_PER_NODE * node] = w;
                    full[at + PLATE_DOFS_PER_NODE * node + 1] = s;
                }
            };
            fin(
                parts.movable,
                &mov_mesh,
                mov.root_leading_edge_station_m,
                Some(nodes[h]),
            );
            if let Some((f, mesh)) = fixed_mesh {
                fin(parts.fixed, mesh, f.root_leading_edge_station_m, None);
            }
            t.restrict(&full, &indep)
        };
        let mut known = vec![
            RigidShape {
                name: BODY_HEAVE_NAME.into(),
                reduced: rigid_field(&|_| (1.0, 0.0), 0.0),
            },
            RigidShape {
                name: BODY_PITCH_NAME.into(),
                reduced: rigid_field(&|x| (-x, -1.0), 0.0),
            },
        ];
        let fin_pitch = rigid_field(&|_| (0.0, 0.0), 1.0);
        if self.pitch_spring_nm_per_rad == 0.0 {
            known.push(RigidShape {
                name: FIN_PITCH_NAME.into(),
                reduced: fin_pitch.clone(),
            });
        }
        let mut set = lowest_modes(&k_r, &m_r, self.n_modes, &known)?;
        let mut full = t.expand(&set.vectors);

        // Signs: pitch modes θ_f > 0, body pitch nose up, the others their largest |w| > 0.
        let n = self.n_modes;
        let w_rows: Vec<usize> = (0..nodes.len())
            .map(|i| parts.body + BEAM_DOFS_PER_NODE * i)
            .chain((0..mov_mesh.n_nodes()).map(|i| parts.movable + PLATE_DOFS_PER_NODE * i))
            .chain(
                fixed
                    .as_ref()
                    .map_or(0..0, |f| 0..f.1.n_nodes())
                    .map(|i| parts.fixed + PLATE_DOFS_PER_NODE * i),
            )
            .collect();
        let mut names = Vec::with_capacity(n);
        let mut counts = [[0usize; 3]; 2];
        let mut n_body_bending = 0;
        for j in 0..n {
            let phi = column(&set.vectors, j);
            let pitch_like = !set.rigid[j] && m_correlation(&m_r, &phi, &fin_pitch) > 0.5;
            let flip = match set.rigid_name[j].as_deref() {
                Some(BODY_PITCH_NAME) => full[(parts.body + 1, j)] > 0.0,
                Some(FIN_PITCH_NAME) => set.vectors[(theta, j)] < 0.0,
                _ if pitch_like => set.vectors[(theta, j)] < 0.0,
                _ => {
                    let peak = w_rows
                        .iter()
                        .map(|&i| full[(i, j)])
                        .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
                    peak < 0.0
                }
            };
            if flip {
                for i in 0..full.nrows() {
                    full[(i, j)] = -full[(i, j)];
                }
                for i in 0..set.vectors.nrows() {
                    set.vectors[(i, j)] = -set.vectors[(i, j)];
                }
            }
            let energy = |range: std::ops::Range<usize>| -> f64 {
                let mut e = 0.0;
                for a in range.clone() {
                    for b in range.clone() {
                        e += full[(a, j)] * m[(a, b)] * full[(b, j)];
                    }
                }
                e
            };
            let name = if set.rigid[j] {
                set.rigid_name[j].clone().unwrap_or_else(|| "rigid".into())
            } else if pitch_like {
                "fin pitch".into()
            } else {
                let e_body = energy(parts.body..parts.movable);
                let e_mov = energy(parts.movable..parts.fixed);
                let e_fix = energy(parts.fixed..parts.n);
                if e_body >= e_mov.max(e_fix) {
                    let w: Vec<f64> = (0..nodes.len())
                        .map(|i| full[(parts.body + BEAM_DOFS_PER_NODE * i, j)])
                        .collect();
                    let peak = w.iter().fold(0.0f64, |a, b| a.max(b.abs()));
                    let s = sign_changes(w.iter().copied(), 1e-3 * peak);
                    if 2 * s > nodes.len() - 1 {
                        return Err(StructureError::MeshTooCoarse {
                            mode: j + 1,
                            direction: "the body's x",
                            nodal_lines: s,
                            elements: nodes.len() - 1,
                        });
                    }
                    n_body_bending += 1;
                    format!("{} body bending", ordinal(n_body_bending))
                } else {
                    // The fin's deflection relative to its root's rigid motion.
                    let (which, label, mesh, at, x0, root) = if e_mov >= e_fix {
                        (
                            0,
                            "movable fin",
                            &mov_mesh,
                            parts.movable,
                            mov.root_leading_edge_station_m,
                            h,
                        )
                    } else {
                        let (f, mesh, ..) = fixed.as_ref().expect("fixed-fin energy is > 0");
                        (
                            1,
                            "fixed fin",
                            mesh,
                            parts.fixed,
                            f.root_leading_edge_station_m,
                            attach.expect("a fixed fin has an attachment"),
                        )
                    };
                    let wr = full[(parts.body + BEAM_DOFS_PER_NODE * root, j)];
                    let mut sr = full[(parts.body + BEAM_DOFS_PER_NODE * root + 1, j)];
                    if which == 0 {
                        sr -= set.vectors[(theta, j)];
                    }
                    let w: Vec<f64> = mesh
                        .nodes
                        .iter()
                        .enumerate()
                        .map(|(node, &[x, _])| {
                            full[(at + PLATE_DOFS_PER_NODE * node, j)]
                                - wr
                                - sr * (x0 + x - nodes[root])
                        })
                        .collect();
                    check_resolution(j + 1, mesh, &w)?;
                    let class = fin_shape_class(mesh, &w);
                    let slot = match class {
                        FinShapeClass::Bending => 0,
                        FinShapeClass::Torsion => 1,
                        FinShapeClass::ChordwiseBending => 2,
                    };
                    counts[which][slot] += 1;
                    format!("{label} {} {}", ordinal(counts[which][slot]), class.noun())
                }
            };
            names.push(name);
        }
        let relative_pitch: Vec<f64> = (0..n)
            .map(|j| (0..r.len()).map(|i| r[i] * set.vectors[(i, j)]).sum())
            .collect();
        let modal = modal_model(&set, names, self.damping_ratio, relative_pitch)?;

        // Rigid-body layout of the half model (mass, centre of mass, inertia about it).
        let heave = &known[0].reduced;
        let pitch = &known[1].reduced;
        let inner = |u: &[f64], v: &[f64]| crate::structure::eigen::m_inner(&m_r, u, v);
        let mass = inner(heave, heave);
        // Pitch field w = −x: first moment −Σ m x.
        let x_cg = -inner(heave, pitch) / mass;
        let pitch_inertia = inner(pitch, pitch) - mass * x_cg * x_cg;
        // Mean-axis rigid-body motion of each mode: the heave of the centre of mass and the
        // rotation about it that carry the mode's linear and angular momentum.
        let pitch_cg: Vec<f64> = pitch.iter().zip(heave).map(|(p, h)| p + x_cg * h).collect();
        let body_heave: Vec<f64> = (0..n)
            .map(|j| inner(&column(&set.vectors, j), heave) / mass)
            .collect();
        let body_pitch: Vec<f64> = (0..n)
            .map(|j| inner(&column(&set.vectors, j), &pitch_cg) / pitch_inertia)
            .collect();
        let body_rows = Mat::from_fn(n_body, n, |i, j| full[(parts.body + i, j)]);
        let body = BeamModeShapes::new(nodes.clone(), body_rows);
        let movable = PlateModeShapes::from_full_vectors(
            mov_mesh,
            &Mat::from_fn(km.nrows(), n, |i, j| full[(parts.movable + i, j)]),
        );
        let fixed_shapes = fixed.map(|(_, mesh, kf, ..)| {
            PlateModeShapes::from_full_vectors(
                mesh,
                &Mat::from_fn(kf.nrows(), n, |i, j| full[(parts.fixed + i, j)]),
            )
        });
        Ok(MissileModes {
            modal,
            body,
            movable,
            fixed: fixed_shapes,
            layout: MissileLayout {
                hinge_station_m: nodes[h],
                actuator_backup_station_m: nodes[backup],
                movable_fin_station_m: mov.root_leading_edge_station_m,
                fixed_fin_station_m: self.fixed.as_ref().map(|f| f.root_leading_edge_station_m),
                center_of_mass_station_m: x_cg,
                half_model_mass_kg: mass,
                half_model_pitch_inertia_kg_m2: pitch_inertia,
                n_dofs: t.n_reduced(),
            },
            n_dofs: t.n_reduced(),
            body_heave,
            body_pitch,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Planform;
    use crate::structure::body::{BodySections, LumpedMass, NoseShape};
    use crate::structure::modal::ModeKind;

    fn fin(density_kg_m3: f64, hinge: f64) -> FinStructure {
        let mut f = FinStructure::uniform(
            Planform::rectangle(0.1, 0.1),
            0.003,
            71e9,
            0.33,
            density_kg_m3,
            hinge,
        );
        (f.n_span, f.n_chord) = (6, 4);
        f
    }

    fn missile(body: BodyBeam, n_modes: usize) -> MissileStructure {
        MissileStructure {
            body,
            movable: BodyFin {
                fin: fin(2800.0, 0.3),
                root_leading_edge_station_m: 0.8,
            },
            fixed: Some(BodyFin {
                fin: fin(2800.0, 0.5),
                root_leading_edge_station_m: 2.6,
            }),
            actuator_backup_station_m: 1.1,
            pitch_spring_nm_per_rad: 0.0,
            pitch_inertia_kg_m2: 0.0,
            n_modes,
            damping_ratio: 0.02,
        }
    }

    fn uniform_body(elements: usize) -> BodyBeam {
        BodyBeam {
            length_m: 3.0,
            diameter_m: 0.2,
            nose_length_m: 0.5,
            nose: NoseShape::TangentOgive,
            sections: BodySections::Stations {
                stations_m: vec![0.0, 3.0],
                bending_stiffness_n_m2: vec![4e5, 4e5],
                mass_per_length_kg_m: vec![30.0, 30.0],
                n_elements: elements,
            },
            masses: Vec::new(),
        }
    }

    /// A uniform free-free body with (almost) massless fins: its bending frequencies are the
    /// free-free beam's, `f = λ²/(2π L²) √(EI/m)` with λ = 4.73004, 7.85320, 10.99561, 14.13717
    /// (Blevins, "Formulas for Natural Frequency and Mode Shape", 1979, Table 8-1), and its
    /// three rigid modes are the known shapes at zero frequency.
    #[test]
    fn uniform_free_free_body_matches_blevins() {
        let mut s = missile(uniform_body(40), 7);
        s.movable.fin = fin(1.0, 0.3);
        s.fixed.as_mut().unwrap().fin = fin(1.0, 0.5);
        let m = s.build().unwrap();
        let names: Vec<&str> = m
            .modal
            .modes
            .iter()
            .map(|m| m.description.as_str())
            .collect();
        assert_eq!(
            &names[..3],
            &[BODY_HEAVE_NAME, BODY_PITCH_NAME, FIN_PITCH_NAME]
        );
        assert!(
            m.modal.modes[..3]
                .iter()
                .all(|m| m.kind == ModeKind::Rigid && m.frequency_hz == 0.0)
        );
        let scale = (4e5f64 / 30.0).sqrt() / (std::f64::consts::TAU * 9.0);
        for (k, lambda) in [4.73004074f64, 7.85320462, 10.99560784, 14.13716549]
            .iter()
            .enumerate()
        {
            let f = m.modal.modes[3 + k].frequency_hz;
            let exact = lambda * lambda * scale;
            assert!(
                (f - exact).abs() < 2e-5 * exact,
                "mode {}: {f} vs {exact}",
                k + 1
            );
            assert_eq!(
                m.modal.modes[3 + k].description,
                format!("{} body bending", ordinal(k + 1))
            );
        }
        // The half model: half the beam's mass, centre of mass at mid-length, pitch inertia
        // m L²/12 (the two fins weigh 6e-5 kg).
        assert!((m.layout.half_model_mass_kg - 45.0).abs() < 1e-4);
        assert!((m.layout.center_of_mass_station_m - 1.5).abs() < 1e-5);
        assert!((m.layout.half_model_pitch_inertia_kg_m2 - 45.0 * 9.0 / 12.0).abs() < 1e-3);
    }

    /// The actuator is internal: a moment impulse on the relative rotation (generalized
    /// impulse `r`, so `ξ'_j = r_j` for mass-normalized modes) leaves the half model's linear
    /// and angular momentum at zero, with the backup away from the hinge too. The same moment
    /// applied to the fin alone (the fin's absolute rotation `r + θ_b(backup)`) gives the
    /// angular momentum of an external impulse, `1/I` per unit impulse.
    #[test]
    fn the_actuator_moment_is_internal() {
        let mut body = uniform_body(30);
        body.masses.push(LumpedMass {
            name: "warhead".into(),
            station_m: 0.9,
            mass_kg: 20.0,
            pitch_inertia_kg_m2: 0.2,
        });
        for backup in [1.1, 0.8 + 0.03] {
            let mut s = missile(body.clone(), 13);
            s.actuator_backup_station_m = backup;
            let m = s.build().unwrap();
            let r = &m.modal.relative_pitch;
            let linear: f64 = r.iter().zip(&m.body_heave).map(|(a, b)| a * b).sum();
            let angular: f64 = r.iter().zip(&m.body_pitch).map(|(a, b)| a * b).sum();
            let scale: f64 = r
                .iter()
                .zip(&m.body_pitch)
                .map(|(a, b)| (a * b).abs())
                .sum::<f64>()
                + 1.0 / m.layout.half_model_pitch_inertia_kg_m2;
            assert!(
                linear.abs() < 1e-10 * scale && angular.abs() < 1e-10 * scale,
                "{linear} {angular}"
            );
            // The fin-only moment: θ_fin = r + θ_b at the backup station.
            let k = BodyBeam::node_at(m.body.nodes(), m.layout.actuator_backup_station_m);
            let external: f64 = (0..r.len())
                .map(|j| (r[j] + m.body.nodal_pitch(k, j)) * m.body_pitch[j])
                .sum();
            let expected = 1.0 / m.layout.half_model_pitch_inertia_kg_m2;
            assert!(
                (external - expected).abs() < 1e-9 * expected,
                "{external} vs {expected}"
            );
        }
    }
}
