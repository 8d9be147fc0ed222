//! The unit systems of matrices that come from Nastran. Inside pneuflutter everything is SI;
//! a Nastran model built in inches, pounds-force and seconds has its generalized matrices
//! converted on input, once.
//!
//! The generalized coordinates of Nastran's MHH, BHH, KHH and QHH are modal amplitudes, without
//! a unit of their own (the mode shapes carry the length unit): a generalized mass is a mass
//! times a length squared (lbf·s²·in → kg·m²), a generalized stiffness or damping a moment
//! (lbf·in → N·m, times s for damping), and QHH a generalized force per unit dynamic pressure
//! (lbf·in per psi = in³ → m³). Exact factors: 1 in = 0.0254 m, 1 lbf = 4.448 221 615 260 5 N.

/// Metres per inch.
pub const M_PER_IN: f64 = 0.0254;
/// Newtons per pound-force.
pub const N_PER_LBF: f64 = 4.448_221_615_260_5;
/// Kilograms per lbf·s²/in (the in-lbf-s system's mass unit, the "slinch").
pub const KG_PER_LBF_S2_PER_IN: f64 = N_PER_LBF / M_PER_IN;

/// Newton-metres per pound-force inch: the factor of MHH, BHH and KHH.
pub const NM_PER_LBF_IN: f64 = 4.448_221_615_260_5 * 0.0254;
/// Cubic metres per cubic inch: the factor of QHH.
pub const M3_PER_IN3: f64 = 0.0254 * 0.0254 * 0.0254;

/// The system of a modal model's Nastran matrices (`[structure.modal] units`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Units {
    /// Metres, kilograms, seconds (newtons): taken as they are.
    #[default]
    Si,
    /// Inches, pounds-force, seconds (mass in lbf·s²/in), Nastran's customary US system.
    InLbfS,
}

impl Units {
    /// The factor of a generalized mass, damping or stiffness into SI.
    pub fn structural(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::InLbfS => NM_PER_LBF_IN,
        }
    }

    /// The factor of a length (the AERO card's REFC) into metres.
    pub fn length(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::InLbfS => 0.0254,
        }
    }

    /// The factor of a force into newtons.
    pub fn force(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::InLbfS => N_PER_LBF,
        }
    }

    /// The factor of a mass (force · s² / length) into kilograms.
    pub fn mass(self) -> f64 {
        self.force() / self.length()
    }

    /// The factor of a generalized aerodynamic matrix (per unit dynamic pressure) into SI.
    pub fn aerodynamic(self) -> f64 {
        match self {
            Self::Si => 1.0,
            Self::InLbfS => M3_PER_IN3,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn factors_are_the_exact_definitions() {
        // 1 lbf·in = 0.112 984 829 027 6 N·m (NIST SP 811, B.9).
        assert!((NM_PER_LBF_IN - 0.112_984_829_027_616_7).abs() < 1e-16);
        assert!((M3_PER_IN3 - 1.638_706_4e-5).abs() < 1e-20);
        assert_eq!(Units::Si.structural(), 1.0);
        assert_eq!(Units::InLbfS.aerodynamic(), M3_PER_IN3);
        // 1 slinch = 175.126 835 25 kg (1 lbf·s²/in).
        assert!((Units::InLbfS.mass() - 175.126_835_246_476_36).abs() < 1e-12);
        assert_eq!(Units::InLbfS.mass(), KG_PER_LBF_S2_PER_IN);
        assert_eq!(Units::Si.mass(), 1.0);
    }
}
