//! The missile body: a free-free Euler–Bernoulli beam along x (bending in the x-z plane, heave
//! and pitch), its property table, lumped masses and the nose shape that the slender-body
//! aerodynamics integrates (the paper's "Full Missile Model", Fig 1b).
//!
//! x runs from the nose tip (x = 0) aft; w is positive up, so a nose-up body rotation is
//! θ_b = −∂w/∂x. Bending stiffness `EI(x)` and mass per length `m(x)` are either given at
//! stations and interpolated linearly, each element taking its mid-point value
//! ([`BodySections::Stations`], the TOML body), or given element by element on the given nodes
//! ([`BodySections::Elements`], a body from a bulk-data deck's CBAR / CBEAM,
//! `model::nastran_body`). Lumped masses (motor, warhead, seeker, electronics) add `m` on a
//! node's `w` and their pitch inertia on its slope DOF. The nodes are the union of the table's
//! uniform grid of `n_elements` elements (or the deck's grids) and every station the model
//! names (property stations, lumped masses, fin attachments, the actuator backup), so an
//! attachment is always a node: a deck's element with an attachment inside it is split there
//! into two of its own section (the same prismatic beam, one more node).

use faer::Mat;

use crate::structure::assembly::{BEAM_DOFS_PER_NODE, assemble_beam};

/// A point mass on the body axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LumpedMass {
    pub name: String,
    pub station_m: f64,
    pub mass_kg: f64,
    /// Pitch inertia about its own centre, kg·m².
    pub pitch_inertia_kg_m2: f64,
}

/// The nose shape (a body of revolution of the body's diameter).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum NoseShape {
    /// Radius linear in x.
    Cone,
    /// Tangent ogive: a circular arc tangent to the cylinder at the nose's end.
    TangentOgive,
}

/// The body beam of the whole missile (the half model takes half of it; see
/// [`crate::structure::missile`]).
#[derive(Debug, Clone, PartialEq)]
pub struct BodyBeam {
    pub length_m: f64,
    pub diameter_m: f64,
    pub nose_length_m: f64,
    pub nose: NoseShape,
    /// The beam's bending stiffness and mass per length.
    pub sections: BodySections,
    pub masses: Vec<LumpedMass>,
}

/// Where the body beam's properties come from.
#[derive(Debug, Clone, PartialEq)]
pub enum BodySections {
    /// A station table (the TOML body): EI and m at stations, linear between.
    Stations {
        /// Property stations, increasing, the first 0 and the last `length_m`.
        stations_m: Vec<f64>,
        bending_stiffness_n_m2: Vec<f64>,
        mass_per_length_kg_m: Vec<f64>,
        /// Elements of the uniform grid (more where stations fall between its nodes).
        n_elements: usize,
    },
    /// Prismatic elements between given nodes (a bulk-data deck).
    Elements(BodyElements),
}

/// Prismatic beam elements between consecutive nodes: element `e` from `nodes_m[e]` to
/// `nodes_m[e + 1]`.
#[derive(Debug, Clone, PartialEq)]
pub struct BodyElements {
    /// Node stations from the nose tip, increasing, m.
    pub nodes_m: Vec<f64>,
    /// Each element's bending stiffness in the pitch plane, N·m².
    pub bending_stiffness_n_m2: Vec<f64>,
    /// Each element's mass per length, kg/m.
    pub mass_per_length_kg_m: Vec<f64>,
}

/// Two stations closer than this fraction of the body length are one node.
pub const SAME_NODE: f64 = 1e-9;

impl BodyBeam {
    /// `(EI, m)` at x: the table linearly interpolated, or the element holding x.
    fn properties_at(&self, x: f64) -> (f64, f64) {
        match &self.sections {
            BodySections::Stations {
                stations_m: s,
                bending_stiffness_n_m2: ei,
                mass_per_length_kg_m: m,
                ..
            } => {
                let i = s.partition_point(|&v| v <= x).clamp(1, s.len() - 1);
                let t = (x - s[i - 1]) / (s[i] - s[i - 1]);
                let lerp = |v: &[f64]| v[i - 1] + t * (v[i] - v[i - 1]);
                (lerp(ei), lerp(m))
            }
            BodySections::Elements(e) => {
                let i = e
                    .nodes_m
                    .partition_point(|&v| v <= x)
                    .clamp(1, e.nodes_m.len() - 1);
                (
                    e.bending_stiffness_n_m2[i - 1],
                    e.mass_per_length_kg_m[i - 1],
                )
            }
        }
    }

    /// Bending stiffness at x, N·m².
    pub fn bending_stiffness_at(&self, x_m: f64) -> f64 {
        self.properties_at(x_m).0
    }

    /// Mass per length at x, kg/m.
    pub fn mass_per_length_at(&self, x_m: f64) -> f64 {
        self.properties_at(x_m).1
    }

    /// Node stations: the uniform grid and the property stations (or the deck's nodes), the
    /// lumped masses and `extra`.
    pub fn nodes(&self, extra: &[f64]) -> Vec<f64> {
        let l = self.length_m;
        let mut x: Vec<f64> = match &self.sections {
            BodySections::Stations {
                stations_m,
                n_elements,
                ..
            } => {
                let ne = (*n_elements).max(1);
                (0..=ne)
                    .map(|i| l * i as f64 / ne as f64)
                    .chain(stations_m.iter().copied())
                    .collect()
            }
            BodySections::Elements(e) => e.nodes_m.clone(),
        };
        x.extend(self.masses.iter().map(|m| m.station_m));
        x.extend(extra.iter().copied());
        x.sort_by(f64::total_cmp);
        x.dedup_by(|a, b| (*a - *b).abs() <= SAME_NODE * l);
        x
    }

    /// The index of the node at station `x_m` (a station given to [`Self::nodes`]).
    pub fn node_at(nodes: &[f64], x_m: f64) -> usize {
        let i = nodes.partition_point(|&v| v < x_m);
        match (i.checked_sub(1), nodes.get(i)) {
            (Some(a), Some(&b)) if (x_m - nodes[a]).abs() < (b - x_m).abs() => a,
            (_, Some(_)) => i,
            (Some(a), None) => a,
            (None, None) => 0,
        }
    }

    /// `(K, M)` of the beam on `nodes`, the lumped masses on their nodes, each scaled by
    /// `share` (½ for the half model of a symmetric manoeuvre).
    pub fn matrices(&self, nodes: &[f64], share: f64) -> (Mat<f64>, Mat<f64>) {
        let mid = |e: usize| 0.5 * (nodes[e] + nodes[e + 1]);
        let ne = nodes.len() - 1;
        let ei: Vec<f64> = (0..ne)
            .map(|e| share * self.bending_stiffness_at(mid(e)))
            .collect();
        let mpl: Vec<f64> = (0..ne)
            .map(|e| share * self.mass_per_length_at(mid(e)))
            .collect();
        let (k, mut m) = assemble_beam(nodes, &ei, &mpl);
        for lm in &self.masses {
            let n = Self::node_at(nodes, lm.station_m);
            m[(BEAM_DOFS_PER_NODE * n, BEAM_DOFS_PER_NODE * n)] += share * lm.mass_kg;
            m[(BEAM_DOFS_PER_NODE * n + 1, BEAM_DOFS_PER_NODE * n + 1)] +=
                share * lm.pitch_inertia_kg_m2;
        }
        (k, m)
    }

    /// Mass of the whole body (beam and lumped masses), kg, by the same element rule as the
    /// mass matrix.
    pub fn mass_kg(&self, nodes: &[f64]) -> f64 {
        let beam: f64 = nodes
            .windows(2)
            .map(|w| (w[1] - w[0]) * self.mass_per_length_at(0.5 * (w[0] + w[1])))
            .sum();
        beam + self.masses.iter().map(|m| m.mass_kg).sum::<f64>()
    }

    /// Radius of the body at x (the nose, then the cylinder), m.
    pub fn radius_at(&self, x_m: f64) -> f64 {
        let (r, l) = (0.5 * self.diameter_m, self.nose_length_m);
        if x_m >= l {
            return r;
        }
        let x = x_m.max(0.0);
        match self.nose {
            NoseShape::Cone => r * x / l,
            NoseShape::TangentOgive => {
                let rho = (r * r + l * l) / (2.0 * r);
                (rho * rho - (l - x).powi(2)).sqrt() - (rho - r)
            }
        }
    }

    /// `dS/dx` of the cross-section area `S = π r²` of the whole body at x, m (0 on the
    /// cylinder): slender-body theory's normal-force distribution per unit angle of attack and
    /// dynamic pressure is `2 dS/dx`.
    pub fn area_slope_at(&self, x_m: f64) -> f64 {
        let (r, l) = (0.5 * self.diameter_m, self.nose_length_m);
        if !(0.0..l).contains(&x_m) {
            return 0.0;
        }
        let dr = match self.nose {
            NoseShape::Cone => r / l,
            NoseShape::TangentOgive => {
                let rho = (r * r + l * l) / (2.0 * r);
                (l - x_m) / (rho * rho - (l - x_m).powi(2)).sqrt()
            }
        };
        2.0 * std::f64::consts::PI * self.radius_at(x_m) * dr
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(nose: NoseShape) -> BodyBeam {
        BodyBeam {
            length_m: 3.0,
            diameter_m: 0.2,
            nose_length_m: 0.6,
            nose,
            sections: BodySections::Stations {
                stations_m: vec![0.0, 1.0, 3.0],
                bending_stiffness_n_m2: vec![1.0e5, 3.0e5, 3.0e5],
                mass_per_length_kg_m: vec![10.0, 30.0, 20.0],
                n_elements: 10,
            },
            masses: vec![LumpedMass {
                name: "warhead".into(),
                station_m: 1.234,
                mass_kg: 5.0,
                pitch_inertia_kg_m2: 0.1,
            }],
        }
    }

    /// The nose's area slope integrates to the base area (∫₀ᴸ dS/dx dx = π R²), for both
    /// shapes; the cone's area centroid of dS/dx lies at 2L/3 (slender-body centre of
    /// pressure of a cone, Nielsen, "Missile Aerodynamics", 1960, §3).
    #[test]
    fn nose_area_slope_integrates_to_the_base_area() {
        for nose in [NoseShape::Cone, NoseShape::TangentOgive] {
            let b = body(nose);
            let (n, l) = (20_000, b.nose_length_m);
            let (mut s, mut sx) = (0.0, 0.0);
            for i in 0..n {
                let x = (i as f64 + 0.5) * l / n as f64;
                s += b.area_slope_at(x) * l / n as f64;
                sx += x * b.area_slope_at(x) * l / n as f64;
            }
            let base = std::f64::consts::PI * 0.01;
            assert!((s - base).abs() < 1e-6 * base, "{nose:?}: {s} vs {base}");
            if nose == NoseShape::Cone {
                assert!((sx / s - 2.0 * l / 3.0).abs() < 1e-6);
            }
            assert!((b.radius_at(l) - 0.1).abs() < 1e-12 && b.radius_at(0.0).abs() < 1e-12);
        }
    }

    /// Nodes include every station; the mass matrix's total translational mass is the body
    /// mass (rigid heave: 1ᵀ M_ww 1 = ∫ m dx + Σ m_k for the consistent Hermite mass).
    #[test]
    fn nodes_include_the_stations_and_the_mass_matrix_carries_the_mass() {
        let b = body(NoseShape::Cone);
        let nodes = b.nodes(&[0.777]);
        for x in [0.0, 1.0, 1.234, 0.777, 3.0] {
            let n = BodyBeam::node_at(&nodes, x);
            assert!((nodes[n] - x).abs() < 1e-12, "{x}");
        }
        let (_, m) = b.matrices(&nodes, 1.0);
        let heave: f64 = (0..nodes.len())
            .flat_map(|i| (0..nodes.len()).map(move |j| (i, j)))
            .map(|(i, j)| m[(2 * i, 2 * j)])
            .sum();
        assert!((heave - b.mass_kg(&nodes)).abs() < 1e-9 * heave);
    }

    /// A body of given elements (a deck's): an attachment inside an element splits it into two
    /// of its own section, and the mass matrix still carries the beam's mass, Σ m_e L_e plus
    /// the lumped masses (rigid heave `1ᵀ M_ww 1`, as for the station table).
    #[test]
    fn given_elements_split_at_an_attachment_keep_their_sections_and_mass() {
        let mut b = body(NoseShape::Cone);
        b.sections = BodySections::Elements(BodyElements {
            nodes_m: vec![0.0, 1.0, 1.234, 3.0],
            bending_stiffness_n_m2: vec![1.0e5, 2.0e5, 3.0e5],
            mass_per_length_kg_m: vec![10.0, 20.0, 30.0],
        });
        let nodes = b.nodes(&[0.4]);
        assert_eq!(nodes, [0.0, 0.4, 1.0, 1.234, 3.0]);
        assert_eq!(b.bending_stiffness_at(0.2), 1.0e5);
        assert_eq!(b.bending_stiffness_at(0.7), 1.0e5);
        assert_eq!(b.mass_per_length_at(2.0), 30.0);
        let (_, m) = b.matrices(&nodes, 1.0);
        let heave: f64 = (0..nodes.len())
            .flat_map(|i| (0..nodes.len()).map(move |j| (i, j)))
            .map(|(i, j)| m[(2 * i, 2 * j)])
            .sum();
        let expected = 10.0 + 20.0 * 0.234 + 30.0 * 1.766 + 5.0;
        assert!(
            (heave - expected).abs() < 1e-12 * expected,
            "{heave} {expected}"
        );
        assert!((b.mass_kg(&nodes) - expected).abs() < 1e-12 * expected);
    }
}
