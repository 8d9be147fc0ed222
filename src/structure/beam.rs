//! Uniform Euler–Bernoulli beams along x with clamped / pinned / free ends: the verification
//! problems of the beam element (closed-form βL roots, e.g. Blevins, "Formulas for Natural
//! Frequency and Mode Shape", 1979, Table 8-1) and the building block of the missile body.
//!
//! `ω = (βL)² √(EI / (ρA L⁴))`. Rigid modes of a free-free beam are "rigid heave" (w = 1) and
//! "rigid pitch" (w = x − x_cg, after M-orthogonalization); of a pinned-free beam "rigid pitch"
//! about the pin. Elastic modes are "first bending", "second bending", ... in frequency order.
//! Resolution check: a mode with s sign changes of w needs at least 2 s elements.

use faer::Mat;

use crate::structure::assembly::{BEAM_DOFS_PER_NODE, assemble_beam};
use crate::structure::constraints::DofTransformBuilder;
use crate::structure::describe::sign_changes;
use crate::structure::eigen::{RigidShape, lowest_modes};
use crate::structure::error::{StructureError, non_negative, positive};
use crate::structure::fem::beam::hermite;
use crate::structure::modal::{ModalModel, ModeShapeField};
use crate::structure::modes::{modal_model, ordinal};

/// Support condition of a beam end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BeamEnd {
    Clamped,
    Pinned,
    Free,
}

/// A uniform beam on `0 ≤ x ≤ length`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BeamStructure {
    pub length_m: f64,
    pub bending_stiffness_n_m2: f64,
    pub mass_per_length_kg_m: f64,
    pub n_elements: usize,
    pub end_x_min: BeamEnd,
    pub end_x_max: BeamEnd,
    pub n_modes: usize,
    pub damping_ratio: f64,
}

/// Modes of a beam.
#[derive(Debug, Clone)]
pub struct BeamModes {
    pub modal: ModalModel,
    pub shapes: BeamModeShapes,
}

/// Beam mode shapes: Hermite interpolation of nodal `(w, ∂w/∂x)` between the beam's nodes (any
/// spacing: a uniform beam, a missile body with a node at every station); independent of y.
/// Points outside the beam are clamped to its ends.
#[derive(Debug, Clone)]
pub struct BeamModeShapes {
    nodes: Vec<f64>,
    n_modes: usize,
    /// Full body vectors, `2 n_nodes × n_modes`.
    full: Mat<f64>,
}

impl BeamModeShapes {
    pub fn new(nodes: Vec<f64>, full: Mat<f64>) -> Self {
        debug_assert_eq!(full.nrows(), BEAM_DOFS_PER_NODE * nodes.len());
        Self {
            n_modes: full.ncols(),
            nodes,
            full,
        }
    }

    /// Node stations, m.
    pub fn nodes(&self) -> &[f64] {
        &self.nodes
    }

    /// Nodal deflection `w` of mode j at every node, m per unit generalized coordinate.
    pub fn nodal_w(&self, j: usize) -> Vec<f64> {
        (0..self.nodes.len())
            .map(|n| self.full[(BEAM_DOFS_PER_NODE * n, j)])
            .collect()
    }

    /// Nose-up rotation `θ_b = −∂w/∂x` of mode j at node n, rad per unit coordinate.
    pub fn nodal_pitch(&self, n: usize, j: usize) -> f64 {
        -self.full[(BEAM_DOFS_PER_NODE * n + 1, j)]
    }
}

impl ModeShapeField for BeamModeShapes {
    fn n_modes(&self) -> usize {
        self.n_modes
    }

    fn eval(&self, x_m: f64, _y_m: f64, w: &mut [f64], slope: &mut [f64]) {
        let nodes = &self.nodes;
        let x = x_m.clamp(nodes[0], nodes[nodes.len() - 1]);
        let e = nodes.partition_point(|&v| v <= x).clamp(1, nodes.len() - 1) - 1;
        let le = nodes[e + 1] - nodes[e];
        let (n, dn) = hermite((x - nodes[e]) / le, le);
        for j in 0..self.n_modes {
            let (mut wj, mut sj) = (0.0, 0.0);
            for a in 0..4 {
                let u = self.full[(BEAM_DOFS_PER_NODE * e + a, j)];
                wj += n[a] * u;
                sj += dn[a] * u;
            }
            w[j] = wj;
            slope[j] = sj;
        }
    }
}

impl BeamStructure {
    /// Mesh, assemble, constrain and solve.
    pub fn build(&self) -> Result<BeamModes, StructureError> {
        let l = positive("length_m", self.length_m)?;
        positive("bending_stiffness_n_m2", self.bending_stiffness_n_m2)?;
        positive("mass_per_length_kg_m", self.mass_per_length_kg_m)?;
        non_negative("damping_ratio", self.damping_ratio)?;
        let ne = self.n_elements;
        if ne == 0 {
            return Err(StructureError::InvalidMesh {
                n_x: 0,
                n_y: 1,
                reason: "need at least one beam element",
            });
        }
        let x: Vec<f64> = (0..=ne).map(|i| l * i as f64 / ne as f64).collect();
        let (k, m) = assemble_beam(
            &x,
            &vec![self.bending_stiffness_n_m2; ne],
            &vec![self.mass_per_length_kg_m; ne],
        );
        let n_full = BEAM_DOFS_PER_NODE * (ne + 1);
        let mut tb = DofTransformBuilder::new(n_full);
        for (node, end) in [(0, self.end_x_min), (ne, self.end_x_max)] {
            match end {
                BeamEnd::Clamped => {
                    tb.fix(2 * node);
                    tb.fix(2 * node + 1);
                }
                BeamEnd::Pinned => tb.fix(2 * node),
                BeamEnd::Free => {}
            }
        }
        let t = tb.build();
        if self.n_modes == 0 || self.n_modes > t.n_reduced() {
            return Err(StructureError::TooManyModes {
                requested: self.n_modes,
                available: t.n_reduced(),
            });
        }
        let field = |f: &dyn Fn(f64) -> (f64, f64)| {
            let mut u = vec![0.0; n_full];
            for (i, &xi) in x.iter().enumerate() {
                (u[2 * i], u[2 * i + 1]) = f(xi);
            }
            t.restrict(&u, &[])
        };
        let known: Vec<RigidShape> = match (self.end_x_min, self.end_x_max) {
            (BeamEnd::Free, BeamEnd::Free) => vec![
                RigidShape {
                    name: "rigid heave".into(),
                    reduced: field(&|_| (1.0, 0.0)),
                },
                RigidShape {
                    name: "rigid pitch".into(),
                    reduced: field(&|x| (x, 1.0)),
                },
            ],
            (BeamEnd::Pinned, BeamEnd::Free) | (BeamEnd::Free, BeamEnd::Pinned) => {
                let pin = if self.end_x_min == BeamEnd::Pinned {
                    0.0
                } else {
                    l
                };
                vec![RigidShape {
                    name: "rigid pitch".into(),
                    reduced: field(&|x| (x - pin, 1.0)),
                }]
            }
            _ => Vec::new(),
        };
        let k_r = t.reduce(&k);
        let m_r = t.reduce(&m);
        let set = lowest_modes(&k_r, &m_r, self.n_modes, &known)?;
        let mut full = t.expand(&set.vectors);
        let mut descriptions = Vec::with_capacity(self.n_modes);
        let mut n_bending = 0;
        for j in 0..self.n_modes {
            let w: Vec<f64> = (0..=ne).map(|i| full[(2 * i, j)]).collect();
            let peak = w
                .iter()
                .copied()
                .fold(0.0f64, |a, b| if b.abs() > a.abs() { b } else { a });
            if peak < 0.0 {
                for i in 0..n_full {
                    full[(i, j)] = -full[(i, j)];
                }
            }
            if set.rigid[j] {
                descriptions.push(set.rigid_name[j].clone().unwrap_or_else(|| "rigid".into()));
            } else {
                let zero = 1e-3 * peak.abs();
                let s = sign_changes(w.iter().copied(), zero);
                if 2 * s > ne {
                    return Err(StructureError::MeshTooCoarse {
                        mode: j + 1,
                        direction: "x",
                        nodal_lines: s,
                        elements: ne,
                    });
                }
                n_bending += 1;
                descriptions.push(format!("{} bending", ordinal(n_bending)));
            }
        }
        let modal = modal_model(
            &set,
            descriptions,
            self.damping_ratio,
            vec![0.0; self.n_modes],
        )?;
        Ok(BeamModes {
            modal,
            shapes: BeamModeShapes::new(x, full),
        })
    }
}
