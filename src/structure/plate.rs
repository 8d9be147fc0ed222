//! Rectangular plates with any edge condition per edge: the verification problems of Leissa,
//! "Vibration of Plates" (NASA SP-160, 1969), and the structural model of panel flutter.
//!
//! The plate occupies `0 ≤ x ≤ length_x`, `0 ≤ y ≤ width_y`, meshed with `n_x × n_y` MITC4
//! elements. Edge conditions (Mindlin–Reissner, "hard" simple support):
//!
//! | condition        | edge x = const         | edge y = const         |
//! |------------------|------------------------|------------------------|
//! | clamped          | w = βx = βy = 0        | w = βx = βy = 0        |
//! | simply supported | w = 0, βy = 0          | w = 0, βx = 0          |
//! | free             | —                      | —                      |
//!
//! Elastic modes are named `"plate mode (m, n)"` by their half-wave counts (see
//! [`crate::structure::describe`]); rigid modes of an unsupported plate are named `"rigid"`.

use crate::structure::assembly::PLATE_DOFS_PER_NODE;
use crate::structure::constraints::DofTransformBuilder;
use crate::structure::describe::plate_mode_names;
use crate::structure::error::{StructureError, non_negative, poisson, positive};
use crate::structure::fem::mitc4::PlateSection;
use crate::structure::mesh::QuadMesh;
use crate::structure::modal::ModalModel;
use crate::structure::modes::modal_model;
use crate::structure::plate_solve::{nodal_w, solve_plate};
use crate::structure::shapes::PlateModeShapes;

/// Support condition of one plate edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum EdgeCondition {
    Clamped,
    SimplySupported,
    Free,
}

/// Conditions of the four edges.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PlateEdges {
    pub x_min: EdgeCondition,
    pub x_max: EdgeCondition,
    pub y_min: EdgeCondition,
    pub y_max: EdgeCondition,
}

impl PlateEdges {
    /// The same condition on every edge.
    pub fn all(c: EdgeCondition) -> Self {
        Self {
            x_min: c,
            x_max: c,
            y_min: c,
            y_max: c,
        }
    }
}

/// A uniform isotropic rectangular plate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RectangularPlate {
    pub length_x_m: f64,
    pub width_y_m: f64,
    pub thickness_m: f64,
    pub young_pa: f64,
    pub poisson_ratio: f64,
    pub density_kg_m3: f64,
    pub edges: PlateEdges,
    pub n_x: usize,
    pub n_y: usize,
    pub n_modes: usize,
    pub damping_ratio: f64,
}

/// Modes of a rectangular plate.
#[derive(Debug, Clone)]
pub struct PlateModes {
    pub modal: ModalModel,
    pub shapes: PlateModeShapes,
}

impl RectangularPlate {
    /// Leissa's frequency parameter `λ = ω a² √(ρ h / D)` with `a = length_x`, for frequency
    /// `frequency_hz`.
    pub fn frequency_parameter(&self, frequency_hz: f64) -> f64 {
        let section = self.section();
        let omega = 2.0 * std::f64::consts::PI * frequency_hz;
        omega
            * self.length_x_m.powi(2)
            * (self.density_kg_m3 * self.thickness_m / section.flexural_rigidity_nm()).sqrt()
    }

    fn section(&self) -> PlateSection {
        PlateSection {
            young_pa: self.young_pa,
            poisson_ratio: self.poisson_ratio,
            density_kg_m3: self.density_kg_m3,
            thickness_m: self.thickness_m,
        }
    }

    fn validate(&self) -> Result<(), StructureError> {
        positive("length_x_m", self.length_x_m)?;
        positive("width_y_m", self.width_y_m)?;
        positive("thickness_m", self.thickness_m)?;
        positive("young_pa", self.young_pa)?;
        positive("density_kg_m3", self.density_kg_m3)?;
        poisson(self.poisson_ratio)?;
        non_negative("damping_ratio", self.damping_ratio)?;
        Ok(())
    }

    /// Mesh, assemble, constrain and solve.
    pub fn build(&self) -> Result<PlateModes, StructureError> {
        self.validate()?;
        let (a, b) = (self.length_x_m, self.width_y_m);
        let mesh = QuadMesh::structured(self.n_x, self.n_y, |u, v| [u * a, v * b])?;
        let sections = vec![self.section(); mesh.elements.len()];
        let mut tb = DofTransformBuilder::new(PLATE_DOFS_PER_NODE * mesh.n_nodes());
        // Local DOF offsets: 0 = w, 1 = βx, 2 = βy.
        let fixed_by = |c: EdgeCondition, tangential: usize| -> &'static [usize] {
            match (c, tangential) {
                (EdgeCondition::Clamped, _) => &[0, 1, 2],
                (EdgeCondition::SimplySupported, 2) => &[0, 2],
                (EdgeCondition::SimplySupported, _) => &[0, 1],
                (EdgeCondition::Free, _) => &[],
            }
        };
        for i in 0..=self.n_y {
            for j in 0..=self.n_x {
                let node = mesh.node_index(i, j);
                let mut fix = |c: EdgeCondition, tangential: usize| {
                    for &d in fixed_by(c, tangential) {
                        tb.fix(PLATE_DOFS_PER_NODE * node + d);
                    }
                };
                if j == 0 {
                    fix(self.edges.x_min, 2);
                }
                if j == self.n_x {
                    fix(self.edges.x_max, 2);
                }
                if i == 0 {
                    fix(self.edges.y_min, 1);
                }
                if i == self.n_y {
                    fix(self.edges.y_max, 1);
                }
            }
        }
        let transform = tb.build();
        let solved = solve_plate(&mesh, &sections, &transform, &[], self.n_modes, &[])?;
        let shapes: Vec<Option<Vec<f64>>> = (0..self.n_modes)
            .map(|j| (!solved.set.rigid[j]).then(|| nodal_w(&solved.full, j)))
            .collect();
        let descriptions = plate_mode_names(&mesh, &shapes, &solved.set.omega_rad_s);
        let modal = modal_model(
            &solved.set,
            descriptions,
            self.damping_ratio,
            vec![0.0; self.n_modes],
        )?;
        let shapes = PlateModeShapes::from_full_vectors(mesh, &solved.full);
        Ok(PlateModes { modal, shapes })
    }
}
