//! From a validated model to the aeroelastic system of Eq (8)-(9): structure → normal modes →
//! piston-theory integrals once, then the state space at any flight velocity, at the match
//! point (the model's altitude fixes ρ and a; the velocity gives Mach M = U/a and q = ρU²/2).
//!
//! A `[structure.modal]` with tabulated `Q(ik)` is the other kind of system: its matrices are
//! given, its aerodynamics is a rational approximation of the table (Eq 5: Roger or minimum
//! state, lag roots `aerodynamics.rfa_lags`) fitted once ([`crate::aero::rational::mach_rfa`]), and its time-domain state
//! space carries the lag states ([`crate::system::state_space::rational_state_space`]), so the coupled
//! simulation, the boundaries and the equivalent system run on it unchanged; the fin-root pitch
//! row is `structure.modal.hinge_pitch`.

pub mod lag_states;
pub mod state_space;

use crate::aero::piston::PistonTheory;
use crate::aero::piston::panels::{PanelGrid, PanelGridSpec};
use crate::aero::piston::slender_body::SlenderBodyIntegrals;
use crate::aero::piston::{PistonAero, PistonIntegrals, WettedFaces};
use crate::aero::rational::RfaFitter;
use crate::aero::rational::lag_search::{Samples, choose_lags};
use crate::aero::rational::mach_rfa::{MachOutOfRange, MachRfa, MachRfaError};
use crate::aero::unsteady::mach_tables::MachTables;
use crate::aero::unsteady::tabulated::TabulatedQ;
use crate::model::{AeroTheory, Edge, Model, StructureSpec};
use crate::structure::deck::DeckFinModes;
use crate::structure::fin::{FinModes, FinRoot, FinStructure, ThicknessDistribution};
use crate::structure::missile::{BodyFin, MissileModes, MissileStructure};
use crate::structure::modal::{ModalModel, ModeShapeField};
use crate::structure::plate::{EdgeCondition, PlateEdges, PlateModes, RectangularPlate};
use crate::system::state_space::{FlightPoint, StateSpace, rational_state_space, state_space};

/// Errors building or evaluating the aeroelastic system; each says which stage failed.
#[derive(Debug, thiserror::Error)]
pub enum SystemError {
    #[error("structure: {0}")]
    Structure(#[from] crate::structure::error::StructureError),
    #[error("aerodynamic panels: {0}")]
    Panels(#[from] crate::aero::piston::panels::PanelError),
    #[error("piston theory: {0}")]
    Piston(#[from] crate::aero::piston::PistonError),
    #[error("state space: {0}")]
    StateSpace(#[from] crate::system::state_space::StateSpaceError),
    #[error("{0}")]
    NotPistonModel(&'static str),
    #[error("rational-function fit of the Q(ik) table: {0}")]
    Rfa(#[from] crate::aero::rational::rfa::RfaError),
    #[error("{0}")]
    MachRange(#[from] MachOutOfRange),
    #[error("{0}")]
    MachRfa(#[from] MachRfaError),
    #[error("{0}")]
    Modal(String),
}

/// The structure's modes, with the shapes aerodynamics needs.
#[derive(Debug, Clone)]
pub enum BuiltStructure {
    Fin(FinModes),
    Plate(PlateModes),
    /// A `[structure.modal]`: matrices given, no geometry (no mode shapes).
    Modal(ModalModel),
    /// The full missile (half model): body, movable and fixed fin.
    Missile(Box<MissileModes>),
    /// A fin given as a bulk-data deck (`[structure.nastran]`), its shapes splined to the panels.
    Deck(Box<DeckFinModes>),
}

impl BuiltStructure {
    pub fn modal(&self) -> &ModalModel {
        match self {
            Self::Fin(f) => &f.modal,
            Self::Plate(p) => &p.modal,
            Self::Modal(m) => m,
            Self::Missile(m) => &m.modal,
            Self::Deck(d) => &d.modal,
        }
    }

    /// The mode shapes on the lifting surface (the movable fin's for a missile; `None` for a
    /// modal model).
    pub fn shapes(&self) -> Option<&dyn ModeShapeField> {
        match self {
            Self::Fin(f) => Some(&f.shapes),
            Self::Plate(p) => Some(&p.shapes),
            Self::Modal(_) => None,
            Self::Missile(m) => Some(&m.movable),
            Self::Deck(d) => Some(&d.shapes),
        }
    }
}

/// The aerodynamics of a system.
// One per system, built once: the size difference of the variants does not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum SystemAero {
    /// Piston theory on the panel grid (Eq 6-7), at the match point.
    Piston {
        grid: PanelGrid,
        integrals: PistonIntegrals,
        theory: PistonTheory,
        /// A missile's body: slender-body dummy panels on the nose
        /// ([`crate::aero::piston::slender_body`]), Mach-independent.
        body: Option<SlenderBodyIntegrals>,
    },
    /// A tabulated `Q(ik)` (one or several Mach numbers) and its rational approximation (Eq 5;
    /// Roger's or minimum state, `aerodynamics.rfa`), lag states in the state space.
    Rational {
        tables: MachTables,
        rfa: MachRfa,
        /// The lag search behind the fit (`rfa_lags = "auto"` or a count).
        lag_search: Option<crate::aero::rational::lag_search::LagSearch>,
    },
}

impl SystemAero {
    /// The lag-state aerodynamics of `tables` for the structure `modal`: the model's rational
    /// approximation (`aerodynamics.rfa`, its weighting's reference velocity defaulting to the
    /// middle of the analysis sweep) with its lags given or searched over every Mach table,
    /// each table sampled once for both.
    fn rational(
        model: &Model,
        tables: MachTables,
        modal: &ModalModel,
    ) -> Result<Self, SystemError> {
        let fitter = RfaFitter::new(
            &model.aero.rfa,
            modal,
            0.5 * (model.analysis.velocity_min_m_s + model.analysis.velocity_max_m_s),
        );
        let sets: Vec<Samples> = tables.tables().iter().map(|t| Samples::of(t)).collect();
        let (lags, lag_search) = choose_lags(
            &sets,
            &model.aero.rfa_lags,
            model.aero.rfa_lag_search,
            &fitter,
        )?;
        let rfa = MachRfa::fit(tables.tables(), &sets, &lags, &fitter)?;
        Ok(Self::Rational {
            tables,
            rfa,
            lag_search,
        })
    }
}

/// The assembled aeroelastic system of one model.
#[derive(Debug, Clone)]
pub struct AeroelasticSystem {
    pub model: Model,
    pub structure: BuiltStructure,
    pub aero: SystemAero,
    /// Rotational spring on the fin hinge used in the modes (N·m/rad; 0 = free pitch). For a
    /// modal model it is added in modal space, `K r rᵀ` (its modes are given).
    pub pitch_stiffness_nm_per_rad: f64,
    /// Rotational spring on the hinge added in modal space, `K r rᵀ` with `r` the modes'
    /// relative pitch (N·m/rad; 0 = none): the equivalent linear system of Eq 17 on the same
    /// free-pitch basis (and modal damping) as the nonlinear simulation.
    pub modal_pitch_spring_nm_per_rad: f64,
}

fn edge(e: Edge) -> EdgeCondition {
    match e {
        Edge::Clamped => EdgeCondition::Clamped,
        Edge::SimplySupported => EdgeCondition::SimplySupported,
        Edge::Free => EdgeCondition::Free,
    }
}

/// The finite-element fin of a fin spec, with the hinge spring `pitch_stiffness_nm_per_rad`.
pub fn fin_structure(f: &crate::model::FinSpec, pitch_stiffness_nm_per_rad: f64) -> FinStructure {
    let e0 = f.material.youngs_modulus_pa;
    FinStructure {
        planform: f.planform,
        thickness: ThicknessDistribution::Linear {
            root_m: f.thickness_root_m,
            tip_m: f.thickness_tip_m,
            trailing_edge_ratio: f.trailing_edge_thickness_ratio,
        },
        young_front_pa: (2.0 - f.rear_modulus_ratio) * e0,
        young_rear_pa: f.rear_modulus_ratio * e0,
        zone_split_chord_fraction: f.zone_split_chord_fraction,
        poisson_ratio: f.material.poisson_ratio,
        density_kg_m3: f.material.density_kg_m3,
        n_span: f.mesh_span,
        n_chord: f.mesh_chord,
        hinge_chord_fraction: f.hinge_chord_fraction,
        root: FinRoot::Hinged {
            pitch_spring_nm_per_rad: pitch_stiffness_nm_per_rad,
            pitch_inertia_kg_m2: f.fictitious_pitch_inertia_kg_m2,
        },
        damping_ratio: f.damping_ratio,
        n_modes: f.modes,
    }
}

/// The finite-element half model of a missile spec, with the actuator spring
/// `pitch_stiffness_nm_per_rad` on the fin's relative rotation.
pub fn missile_structure(
    m: &crate::model::MissileSpec,
    pitch_stiffness_nm_per_rad: f64,
) -> MissileStructure {
    let body_fin = |f: &crate::model::BodyFinSpec| BodyFin {
        fin: fin_structure(&f.fin, 0.0),
        root_leading_edge_station_m: f.root_leading_edge_station_m,
    };
    MissileStructure {
        body: m.body.clone(),
        movable: body_fin(&m.movable_fin),
        fixed: m.fixed_fin.as_ref().map(body_fin),
        actuator_backup_station_m: m.actuator_backup_station_m,
        pitch_spring_nm_per_rad: pitch_stiffness_nm_per_rad,
        pitch_inertia_kg_m2: m.movable_fin.fin.fictitious_pitch_inertia_kg_m2,
        n_modes: m.modes,
        damping_ratio: m.damping_ratio,
    }
}

/// The finite-element structure of a fin or plate and the hinge spring in its modes
/// (`pitch_stiffness_nm_per_rad` overrides the model's; a plate has none): the modes alone, no
/// aerodynamics.
pub fn build_structure(
    model: &Model,
    pitch_stiffness_nm_per_rad: Option<f64>,
) -> Result<(BuiltStructure, f64), SystemError> {
    Ok(match &model.structure {
        StructureSpec::Fin(f) => {
            let k = pitch_stiffness_nm_per_rad.unwrap_or(f.pitch_stiffness_nm_per_rad);
            (BuiltStructure::Fin(fin_structure(f, k).build()?), k)
        }
        StructureSpec::Plate(p) => {
            let plate = RectangularPlate {
                length_x_m: p.length_m,
                width_y_m: p.width_m,
                thickness_m: p.thickness_m,
                young_pa: p.material.youngs_modulus_pa,
                poisson_ratio: p.material.poisson_ratio,
                density_kg_m3: p.material.density_kg_m3,
                edges: PlateEdges {
                    x_min: edge(p.edges[0]),
                    x_max: edge(p.edges[1]),
                    y_min: edge(p.edges[2]),
                    y_max: edge(p.edges[3]),
                },
                n_x: p.mesh_x,
                n_y: p.mesh_y,
                n_modes: p.modes,
                damping_ratio: p.damping_ratio,
            };
            (BuiltStructure::Plate(plate.build()?), 0.0)
        }
        StructureSpec::Missile(m) => {
            let k =
                pitch_stiffness_nm_per_rad.unwrap_or(m.movable_fin.fin.pitch_stiffness_nm_per_rad);
            (
                BuiltStructure::Missile(Box::new(missile_structure(m, k).build()?)),
                k,
            )
        }
        StructureSpec::Nastran(n) => {
            let k = pitch_stiffness_nm_per_rad.unwrap_or(n.fin.pitch_spring_nm_per_rad);
            if k != 0.0 && n.hinge_grid.is_none() {
                return Err(SystemError::Modal(format!(
                    "{}: a hinge spring of {k} N·m/rad needs structure.nastran.hinge_grid (the grid whose R2 is the fin's pitch) or hinge_grids (a hinge line through two grids)",
                    model.file.display()
                )));
            }
            let mut fin = n.fin.clone();
            fin.pitch_spring_nm_per_rad = k;
            let modes = fin.build().map_err(|e| {
                SystemError::Modal(format!(
                    "{}: structure.nastran.deck = \"{}\": {e}",
                    model.file.display(),
                    n.deck.display()
                ))
            })?;
            (BuiltStructure::Deck(Box::new(modes)), k)
        }
        StructureSpec::TypicalSection(_) => {
            return Err(SystemError::NotPistonModel(
                "a typical section has no finite-element structure; it is analysed by `flutter --method pk|k|root-locus`",
            ));
        }
        StructureSpec::Modal(_) => {
            return Err(SystemError::NotPistonModel(
                "a [structure.modal] gives its modal matrices directly and has no mesh",
            ));
        }
    })
}

impl AeroelasticSystem {
    /// Build modes and piston integrals. `pitch_stiffness_nm_per_rad` overrides the model's
    /// hinge spring; the fin modes are then recomputed with the spring on the hinge (the
    /// paper's linearized system: an elastic fin pitch mode replaces the rigid one).
    pub fn build(
        model: &Model,
        pitch_stiffness_nm_per_rad: Option<f64>,
    ) -> Result<Self, SystemError> {
        if let StructureSpec::Modal(m) = &model.structure {
            return Self::build_modal(model, m, pitch_stiffness_nm_per_rad);
        }
        if model.aero.theory == AeroTheory::Strip
            && let StructureSpec::Fin(f) = &model.structure
        {
            return Self::build_strip_fin(model, f, pitch_stiffness_nm_per_rad);
        }
        let AeroTheory::Piston(piston_theory) = model.aero.theory else {
            return Err(SystemError::NotPistonModel(
                "this analysis needs piston-theory aerodynamics on a fin or plate, a fin with Theodorsen strip theory, or a [structure.modal] with tabulated Q(ik); a typical section with Theodorsen aerodynamics is analysed by `flutter --method pk|k|root-locus`",
            ));
        };
        let (structure, k_theta) = build_structure(model, pitch_stiffness_nm_per_rad)?;
        let a = &model.aero;
        let planform = model
            .structure
            .planform()
            .expect("fin and plate structures have a planform");
        let grid = PanelGrid::new(
            &planform,
            PanelGridSpec {
                n_span: a.panels_span,
                n_chord: a.panels_chord,
                gauss_order: a.gauss_points,
            },
        )?;
        let shapes = structure
            .shapes()
            .expect("fin and plate structures have mode shapes");
        let mut integrals = PistonIntegrals::compute(shapes, &grid)?;
        let mut body = None;
        if let (BuiltStructure::Missile(mm), StructureSpec::Missile(spec)) =
            (&structure, &model.structure)
        {
            // The fixed fin's panels on its own planform, and the body's nose.
            if let (Some(shapes), Some(f)) = (&mm.fixed, &spec.fixed_fin) {
                let fixed_grid = PanelGrid::new(
                    &f.fin.planform,
                    PanelGridSpec {
                        n_span: a.panels_span,
                        n_chord: a.panels_chord,
                        gauss_order: a.gauss_points,
                    },
                )?;
                let fixed = PistonIntegrals::compute(shapes, &fixed_grid)?;
                integrals.ww += &fixed.ww;
                integrals.wx += &fixed.wx;
            }
            let b = &spec.body;
            body = Some(SlenderBodyIntegrals::compute(
                &mm.body,
                b.nose_length_m,
                |x| b.area_slope_at(x),
                0.5,
                spec.nose_panels,
                a.gauss_points,
            ));
        }
        Ok(Self {
            model: model.clone(),
            structure,
            aero: SystemAero::Piston {
                grid,
                integrals,
                theory: piston_theory,
                body,
            },
            pitch_stiffness_nm_per_rad: k_theta,
            modal_pitch_spring_nm_per_rad: 0.0,
        })
    }

    /// A `[structure.modal]` with tabulated `Q(ik)`: the Roger fit of every Mach table with the
    /// model's lag roots; a hinge spring (needs `hinge_pitch`) is added in modal space.
    fn build_modal(
        model: &Model,
        m: &crate::model::ModalStructureSpec,
        pitch_stiffness_nm_per_rad: Option<f64>,
    ) -> Result<Self, SystemError> {
        let table = model.q_table.as_ref().ok_or(SystemError::NotPistonModel(
            "a [structure.modal] needs theory = \"tabulated\" with a q_table",
        ))?;
        let k = pitch_stiffness_nm_per_rad.unwrap_or(0.0);
        if k != 0.0 && m.hinge_pitch.is_none() {
            return Err(SystemError::Modal(format!(
                "{}: a hinge spring of {k} N·m/rad needs structure.modal.hinge_pitch (the fin-root pitch per unit generalized coordinate)",
                model.file.display()
            )));
        }
        let modal = m.modal_model();
        let aero = SystemAero::rational(model, table.tables.clone(), &modal)?;
        Ok(Self {
            model: model.clone(),
            structure: BuiltStructure::Modal(modal),
            aero,
            pitch_stiffness_nm_per_rad: k,
            modal_pitch_spring_nm_per_rad: 0.0,
        })
    }

    /// A `[structure.fin]` with Theodorsen strip theory (incompressible): its `Q(ik)` is
    /// tabulated once on the rational fit's own samples (101 values of `k` in 0 … 2, so the fit
    /// sees the exact strip theory at its nodes) as a fixed-Mach table, and the system is a
    /// lag-state system like a modal model's: the coupled simulation, the boundaries and the
    /// equivalent system run on it. The hinge spring is in the modes, as for a piston fin.
    fn build_strip_fin(
        model: &Model,
        f: &crate::model::FinSpec,
        pitch_stiffness_nm_per_rad: Option<f64>,
    ) -> Result<Self, SystemError> {
        let (structure, k_theta) = build_structure(model, pitch_stiffness_nm_per_rad)?;
        let a = &model.aero;
        let n_strips = a.panels_span * a.gauss_points;
        let shapes = structure.shapes().expect("a fin structure has mode shapes");
        let strip = crate::aero::unsteady::strip::StripTheory::new(
            shapes,
            &f.planform,
            n_strips,
            a.reference_semichord_m,
        )
        .map_err(|e| {
            SystemError::Modal(format!(
                "{}: strip theory: {e} (aerodynamics.panels_span × gauss_points = {n_strips})",
                model.file.display()
            ))
        })?;
        let ks = crate::aero::rational::rfa::fit_frequencies(&strip);
        let table = TabulatedQ::from_fn(0.0, a.reference_semichord_m, ks, |k| strip.q(k))
            .map_err(|e| SystemError::Modal(format!("strip theory as a table: {e}")))?;
        let tables = MachTables::new(vec![table])
            .map_err(|e| SystemError::Modal(format!("strip theory as a table: {e}")))?;
        let aero = SystemAero::rational(model, tables, structure.modal())?;
        Ok(Self {
            model: model.clone(),
            structure,
            aero,
            pitch_stiffness_nm_per_rad: k_theta,
            modal_pitch_spring_nm_per_rad: 0.0,
        })
    }

    /// The piston theory of the aerodynamics (`None` for tabulated aerodynamics).
    pub fn piston_theory(&self) -> Option<PistonTheory> {
        match &self.aero {
            SystemAero::Piston { theory, .. } => Some(*theory),
            SystemAero::Rational { .. } => None,
        }
    }

    /// True where the aerodynamic damping coefficient is an artifact at `mach` (Mach-corrected
    /// piston theory below √2); never for tabulated aerodynamics.
    pub fn unphysical_aero(&self, mach: f64) -> bool {
        self.piston_theory()
            .is_some_and(|t| crate::aero::piston::rate_coefficient_is_unphysical(t, mach))
    }

    pub fn modal(&self) -> &ModalModel {
        self.structure.modal()
    }

    /// The same system with a hinge spring `k_nm_per_rad` added in modal space (see
    /// [`Self::modal_pitch_spring_nm_per_rad`]); the modes are not recomputed.
    pub fn with_modal_pitch_spring(&self, k_nm_per_rad: f64) -> Self {
        Self {
            modal_pitch_spring_nm_per_rad: k_nm_per_rad,
            ..self.clone()
        }
    }

    /// Mach number and flight point at velocity `velocity_m_s` at the model's altitude.
    pub fn flight_point(&self, velocity_m_s: f64) -> (f64, FlightPoint) {
        let atm = self.model.flight.atmosphere;
        let mach = velocity_m_s / atm.speed_of_sound_m_s;
        let q = 0.5 * atm.density_kg_m3 * velocity_m_s * velocity_m_s;
        (
            mach,
            FlightPoint {
                velocity_m_s,
                dynamic_pressure_pa: q,
            },
        )
    }

    /// Piston-theory matrices at velocity `velocity_m_s` (Mach from the model's altitude).
    pub fn aero_at(&self, velocity_m_s: f64) -> Result<PistonAero, SystemError> {
        let SystemAero::Piston {
            integrals,
            theory,
            body,
            ..
        } = &self.aero
        else {
            return Err(SystemError::NotPistonModel(
                "piston-theory matrices are only defined for a fin or plate with piston theory; a modal model's Q(ik) is tabulated",
            ));
        };
        let (mach, _) = self.flight_point(velocity_m_s);
        let faces = if self.model.aero.faces == 1 {
            WettedFaces::One
        } else {
            WettedFaces::Both
        };
        let b = self.model.aero.reference_semichord_m;
        let mut aero = integrals.at_mach(*theory, faces, mach, b)?;
        if let Some(body) = body {
            let (real, imag) = body.q(b);
            aero.q.real += &real;
            aero.q.imag += &imag;
        }
        Ok(aero)
    }

    /// The state space of Eq (9) at velocity `velocity_m_s`, and the aerodynamics used.
    pub fn state_space_at(
        &self,
        velocity_m_s: f64,
    ) -> Result<(StateSpace, PistonAero), SystemError> {
        let aero = self.aero_at(velocity_m_s)?;
        let (_, flight) = self.flight_point(velocity_m_s);
        // A spring given to `build` is in the modes; a modal-space one is added here.
        let ss = state_space(
            self.modal(),
            Some(&aero.q),
            flight,
            self.modal_pitch_spring_nm_per_rad,
        )?;
        Ok((ss, aero))
    }

    /// The tabulated `Q(ik)` at the flight Mach of `velocity_m_s` (`None` for piston theory):
    /// the single table, or the several-Mach tables interpolated in Mach.
    pub fn table_at(&self, velocity_m_s: f64) -> Result<Option<TabulatedQ>, SystemError> {
        match &self.aero {
            SystemAero::Piston { .. } => Ok(None),
            SystemAero::Rational { tables, .. } => {
                let (mach, _) = self.flight_point(velocity_m_s);
                Ok(Some(tables.at_mach(mach)?))
            }
        }
    }

    /// The time-domain state space at velocity `velocity_m_s` (hinge-moment input, pitch and
    /// rate outputs): Eq (9) for piston theory (identical to [`Self::state_space_at`]), with
    /// Roger lag states for tabulated aerodynamics (Mach from the model's altitude).
    pub fn time_state_space(&self, velocity_m_s: f64) -> Result<StateSpace, SystemError> {
        match &self.aero {
            SystemAero::Piston { .. } => Ok(self.state_space_at(velocity_m_s)?.0),
            SystemAero::Rational { rfa, tables, .. } => {
                let (mach, flight) = self.flight_point(velocity_m_s);
                let fit = rfa.at_mach(tables, mach)?;
                // A modal model's hinge spring is added in modal space; a fin's (strip theory)
                // is in its modes already.
                let in_modes = !matches!(self.structure, BuiltStructure::Modal(_));
                let spring = if in_modes {
                    0.0
                } else {
                    self.pitch_stiffness_nm_per_rad
                };
                Ok(rational_state_space(
                    self.modal(),
                    &fit,
                    self.model.flight.atmosphere.density_kg_m3,
                    flight,
                    spring + self.modal_pitch_spring_nm_per_rad,
                )?)
            }
        }
    }
}

impl AeroelasticSystem {
    /// The piston-theory lift of the (movable) fin held in the steady deformation `xi` (modal
    /// coordinates) at `velocity_m_s`, N: `L = ∫ Δp_up dA = −2 n_f q c_s ∫ Σ_j ξ_j ∂φ_j/∂x dA`
    /// over the fin's panel grid (§4; the paper's Fig 9 "commanded lift"). `None` for
    /// aerodynamics other than piston theory, or with the thickness correction (whose slope
    /// field is not kept).
    pub fn fin_lift_n(&self, velocity_m_s: f64, xi: &[f64]) -> Result<Option<f64>, SystemError> {
        let SystemAero::Piston {
            grid,
            integrals,
            theory,
            ..
        } = &self.aero
        else {
            return Ok(None);
        };
        if integrals.thickness.is_some() {
            return Ok(None);
        }
        let Some(shapes) = self.structure.shapes() else {
            return Ok(None);
        };
        let (mach, flight) = self.flight_point(velocity_m_s);
        let c = crate::aero::piston::coefficients(*theory, mach)?;
        let n = shapes.n_modes().min(xi.len());
        let (mut w, mut slope) = (vec![0.0; shapes.n_modes()], vec![0.0; shapes.n_modes()]);
        let mut integral = 0.0;
        for p in &grid.points {
            shapes.eval(p.x_m, p.y_m, &mut w, &mut slope);
            integral += p.weight_m2 * (0..n).map(|j| xi[j] * slope[j]).sum::<f64>();
        }
        let faces = if self.model.aero.faces == 1 { 1.0 } else { 2.0 };
        Ok(Some(
            -2.0 * faces * flight.dynamic_pressure_pa * c.stiffness * integral,
        ))
    }
}

/// Nodal deflections of every mode on the structural mesh (for output).
pub struct NodalShapes {
    pub nodes: Vec<[f64; 2]>,
    /// `w[mode][node]`, m per unit generalized coordinate.
    pub w: Vec<Vec<f64>>,
}

impl BuiltStructure {
    /// Node coordinates and the nodal deflection of each mode (no nodes for a modal model).
    pub fn nodal_shapes(&self) -> NodalShapes {
        let (shapes, n) = match self {
            Self::Fin(f) => (&f.shapes, f.modal.n_modes()),
            Self::Plate(p) => (&p.shapes, p.modal.n_modes()),
            Self::Modal(m) => {
                return NodalShapes {
                    nodes: Vec::new(),
                    w: vec![Vec::new(); m.n_modes()],
                };
            }
            Self::Missile(m) => (&m.movable, m.modal.n_modes()),
            Self::Deck(d) => {
                return NodalShapes {
                    nodes: d.plate_grids.iter().map(|&g| d.grids[g]).collect(),
                    w: (0..d.modal.n_modes())
                        .map(|j| d.plate_grids.iter().map(|&g| d.full[(3 * g, j)]).collect())
                        .collect(),
                };
            }
        };
        NodalShapes {
            nodes: shapes.mesh().nodes.clone(),
            w: (0..n).map(|j| shapes.nodal_w(j)).collect(),
        }
    }

    /// A missile's body: its node stations (m from the nose) and each mode's deflection there;
    /// `None` for a structure without a body.
    pub fn body_shapes(&self) -> Option<(Vec<f64>, Vec<Vec<f64>>)> {
        let Self::Missile(m) = self else {
            return None;
        };
        let w = (0..m.modal.n_modes()).map(|j| m.body.nodal_w(j)).collect();
        Some((m.body.nodes().to_vec(), w))
    }
}

#[cfg(test)]
mod lift_tests {
    use super::*;

    /// The clamped fin held at a rigid pitch θ gets the flat plate's piston-theory lift
    /// `L = (4 q / M) A θ` (two faces, first order; Ashley & Zartarian 1956).
    #[test]
    fn a_rigidly_pitched_fin_gets_the_flat_plate_lift() {
        let path = std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/examples/clamped_fin.toml"
        ));
        let model = crate::model::load(path).unwrap();
        let sys = AeroelasticSystem::build(&model, Some(0.0)).unwrap();
        let r0 = sys.modal().relative_pitch[0];
        assert_eq!(sys.modal().modes[0].description, "fin rigid pitch");
        let theta = 0.01;
        let mut xi = vec![0.0; sys.modal().n_modes()];
        xi[0] = theta / r0;
        let u = 500.0;
        let lift = sys.fin_lift_n(u, &xi).unwrap().unwrap();
        let (mach, flight) = sys.flight_point(u);
        let area = 0.10 * 0.104488;
        let exact = 4.0 * flight.dynamic_pressure_pa / mach * area * theta;
        assert!((lift - exact).abs() < 1e-9 * exact, "{lift} vs {exact}");
    }
}
