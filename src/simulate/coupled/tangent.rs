//! The coupled simulation with its tangent (variational) equations: one run gives the end
//! state and its exact derivative with respect to the start state — over one PWM cycle, the
//! monodromy matrix of the Floquet analysis and the Jacobian of its Newton shooting.
//!
//! The state is `z = {ξ, ξ', G₀, G₁}` (the structural state and both gas masses; the
//! isothermal gas's `c = R T` is fixed). Per piece `[t, t + τ]` of [`CoupledSimulation::run`]
//! the scheme is differentiated as it is computed:
//!
//! * the structure is linear: `δx⁺ = Φ(τ) δx + Γ(τ) δM̄`, with the pitch and rate rows of
//!   `[Φ; c Φ]` giving `δθ_free, δθ'_free` — all `n + 2` columns in one matrix product
//!   ([`crate::simulate::StructuralStepper::free_block`]);
//! * each corrector pass's end pitch and rate are `θ_free + (c_θ Γ) M`, so their tangents are
//!   `δθ_free + (c_θ Γ) δM` (the moment of the previous pass, or the previous piece's for the
//!   predictor);
//! * the gas step returns the derivatives of its end masses and step-mean moment with respect
//!   to its start masses and the Hermite path's four end values
//!   ([`crate::pneumatic::PneumaticActuator::step_in_window_with_tangent`], the chain rule
//!   through its RK4 stages with the orifice law's exact slopes);
//! * the first piece's moment guess is the start state's pressure moment, whose gradient in
//!   the masses and the pitch is closed form.
//!
//! **Saltation.** The valves switch at instants fixed by the PWM clock (the DC and the valve
//! delays), not by the state, so the switch time has zero derivative and the saltation matrix
//! `I + (f⁺ − f⁻) ∂t_s/∂z` of a switch is the identity: the gas state is continuous across the
//! switch and only the right-hand side changes, which the pieces cut at the switch already
//! follow. The other non-smooth points — the orifice law's branch ends (laminar, subsonic,
//! choked), a check valve's `max(0, ·)`, the change of the gas sub-step count with the pitch —
//! are crossed on a set of measure zero; there the one-sided derivative of the branch taken is
//! returned, like the finite differences they replace (which straddle them).
//!
//! **The structural columns** run in the real modal basis of `A` where it has a
//! well-conditioned one ([`super::modal`]: `δy⁺ = D δy + (T⁻¹ Γ) δM̄` with `D` block diagonal,
//! `≈ 5 n` operations per column and piece) beyond [`MODAL_MIN_STATES`] states, otherwise by
//! the dense product `[Φ; c Φ] δx` ([`TangentKernel`]); the two agree to round-off amplified
//! by `cond(T)`.
//!
//! Only for the paper's set-up (isothermal gas, infinite supply, no leak, no friction), the
//! case of the Floquet criterion. Cost per piece: the structural columns (above) and one gas
//! step with its 6-column tangent, against `2(n + 2)` whole runs for the central differences.

use faer::Mat;

use super::CoupledSimulation;
use super::modal::ModalBasis;
use crate::pneumatic::{
    ActuatorState, FrictionLaw, Motion, PneumaticError, SwitchWindow, implicit_coulomb_moment,
};
use crate::simulate::SimulationError;
use crate::simulate::stepper::{StepLength, StructuralStepper};

/// How the structural tangent columns are propagated.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TangentKernel {
    /// [`Self::Modal`] beyond [`MODAL_MIN_STATES`] states, [`Self::Dense`] up to it.
    Auto,
    /// The modal basis where `A` has a well-conditioned one (module doc), else dense.
    Modal,
    /// The dense `[Φ; c Φ] δx` product (faer) always.
    Dense,
}

/// The state size above which [`TangentKernel::Auto`] takes the modal basis. At the clamped
/// fin's 10 states faer's `12 × 10 × 12` block product (fused multiply-adds, one kernel call)
/// was no slower than the modal loops (the 20-DC Floquet map took 1.7 s of CPU dense against
/// 1.8-1.9 s modal, docs/performance.md); at 40 states the modal form was faster. Up to it the
/// tangent is the dense one of before, bit for bit.
pub const MODAL_MIN_STATES: usize = 20;

/// The modal basis of a simulation's tangent runs: not yet tried, refused, or built.
#[derive(Debug, Clone, Default)]
pub(super) enum ModalState {
    #[default]
    Untried,
    Refused,
    Built(Box<ModalBasis>),
}

/// The structural tangent columns: `δx` with the scratch of its free response, or the modal
/// coordinates `δy` (and the current piece's block transition).
enum Structural {
    Dense { dx: Mat<f64>, dfree: Mat<f64> },
    Modal { y: Mat<f64>, step: usize },
}

impl Structural {
    /// The free response's pitch and rate tangents of the piece `l` into `dfp`, `dfr`. A modal
    /// basis whose transition for `l` is not block diagonal is dropped: the columns go dense.
    fn free(
        &mut self,
        st: &StructuralStepper,
        l: StepLength,
        modal: &mut ModalState,
        dfp: &mut [f64],
        dfr: &mut [f64],
    ) {
        if let Structural::Modal { y, step } = self {
            match modal {
                ModalState::Built(basis) => match basis.step_index(st, l) {
                    Some(i) => {
                        *step = i;
                        basis.free_outputs(i, y, dfp, dfr);
                        return;
                    }
                    None => {
                        let dx = basis.states_of(y.as_ref());
                        let dfree = Mat::zeros(dx.nrows() + 2, dx.ncols());
                        *self = Structural::Dense { dx, dfree };
                        *modal = ModalState::Refused;
                    }
                },
                _ => unreachable!("modal columns come with a built basis"),
            }
        }
        if let Structural::Dense { dx, dfree } = self {
            let n2 = dx.nrows();
            st.free_block(l, dx.as_ref(), dfree.as_mut());
            for c in 0..dx.ncols() {
                (dfp[c], dfr[c]) = (dfree[(n2, c)], dfree[(n2 + 1, c)]);
            }
        }
    }

    /// The first-order hold's `δx ← Φ δx + Γ₀ δM₀ + Γ₁ δM₁` of the piece `l` whose free
    /// response [`Self::free`] computed.
    fn advance_first_order(
        &mut self,
        st: &StructuralStepper,
        l: StepLength,
        modal: &ModalState,
        du0: &[f64],
        du1: &[f64],
    ) {
        match self {
            Structural::Dense { dx, dfree } => {
                let n2 = dx.nrows();
                for (c, (&u0, &u1)) in du0.iter().zip(du1).enumerate() {
                    st.add_inputs(
                        l,
                        &dfree.col_as_slice(c)[..n2],
                        u0,
                        u1,
                        dx.col_as_slice_mut(c),
                    );
                }
            }
            Structural::Modal { y, step } => match modal {
                ModalState::Built(basis) => basis.advance_first_order(*step, y, du0, du1),
                _ => unreachable!("modal columns come with a built basis"),
            },
        }
    }

    /// `δx ← Φ δx + Γ δM` of the piece `l` whose free response [`Self::free`] computed.
    fn advance(&mut self, st: &StructuralStepper, l: StepLength, modal: &ModalState, du: &[f64]) {
        match self {
            Structural::Dense { dx, dfree } => {
                let n2 = dx.nrows();
                for (c, &du) in du.iter().enumerate() {
                    st.add_input(l, &dfree.col_as_slice(c)[..n2], du, dx.col_as_slice_mut(c));
                }
            }
            Structural::Modal { y, step } => match modal {
                ModalState::Built(basis) => basis.advance(*step, y, du),
                _ => unreachable!("modal columns come with a built basis"),
            },
        }
    }

    /// `δx` at the end.
    fn states(self, modal: &ModalState) -> Mat<f64> {
        match self {
            Structural::Dense { dx, .. } => dx,
            Structural::Modal { y, .. } => match modal {
                ModalState::Built(basis) => basis.states_of(y.as_ref()),
                _ => unreachable!("modal columns come with a built basis"),
            },
        }
    }
}

/// One run with its tangent.
#[derive(Debug, Clone)]
pub struct TangentRun {
    /// The structural state `{ξ, ξ'}` at the end (bit for bit [`CoupledSimulation::run`]'s).
    pub final_state: Vec<f64>,
    /// The gas state at the end (bit for bit `run`'s).
    pub final_gas: ActuatorState,
    /// `∂z_end/∂z_start`, `z = {ξ, ξ', G₀, G₁}`, `(n + 2)` square.
    pub jacobian: Mat<f64>,
    /// Pieces whose friction moment was on a slip branch (the full capacity); 0 without
    /// friction, and for a fin the friction held throughout.
    pub slipping_pieces: usize,
    /// Whether the structural columns ran in the modal basis ([`TangentKernel::Modal`] with a
    /// basis whose transitions were block diagonal throughout) rather than dense.
    pub modal_basis: bool,
}

/// The tangent columns of the state (column `c` = derivative with respect to `z_start[c]`).
struct Tangent {
    /// `δM` of the held moment of the piece (with friction's); the first-order hold's end
    /// moment's in `du1` (its start moment's in `du`).
    du: Vec<f64>,
    du1: Vec<f64>,
    /// The first-order hold's predictor slope's tangent.
    dslope: Vec<f64>,
    dgas: [Vec<f64>; 2],
    dguess: Vec<f64>,
    /// `δθ, δθ'` of the carried outputs, and of the free response's.
    dth: Vec<f64>,
    dom: Vec<f64>,
    dfp: Vec<f64>,
    dfr: Vec<f64>,
    /// Scratch of a pass: the moment's and the masses' new tangents, the end's.
    dm: Vec<f64>,
    dm_new: Vec<f64>,
    dgas_new: [Vec<f64>; 2],
    dend: [Vec<f64>; 2],
    /// The friction moment's tangent, and the capacity's at the piece start and of a pass.
    dmf: Vec<f64>,
    /// `δv` of the free end rate with the pressure moment, `δθ'_free + s δM_p`.
    dv: Vec<f64>,
    dcap_start: Vec<f64>,
    dcap: Vec<f64>,
}

/// The set-valued friction moment `−clamp(v/s, −C, C)` ([`implicit_coulomb_moment`]) and its
/// tangent from those of `v` (the free end rate with the pressure moment) and `C`: the stick
/// branch `−δv/s` inside the capacity, `∓δC` on the slip branches.
#[inline]
fn friction_tangent(
    cap: f64,
    v: f64,
    s: f64,
    dv: &[f64],
    dcap: &[f64],
    out: &mut [f64],
) -> (f64, bool) {
    let r = v / s;
    for (c, o) in out.iter_mut().enumerate() {
        *o = if r > cap {
            -dcap[c]
        } else if r < -cap {
            dcap[c]
        } else {
            -dv[c] / s
        };
    }
    (implicit_coulomb_moment(cap, v, s), r > cap || r < -cap)
}

/// The value of a gas-model call, or out of the tangent pass: `Ok(None)` where a piston
/// bottomed out (a guard of `run`: no map to differentiate), the error otherwise.
macro_rules! gas {
    ($call:expr) => {
        match $call {
            Ok(v) => v,
            Err(PneumaticError::PistonBottomedOut { .. }) => return Ok(None),
            Err(e) => return Err(e.into()),
        }
    };
}

/// `out = g₀ a + g₁ b + g₂ c` per column: the tangent of a function of the two gas masses and
/// the pitch with gradient `g` (the pressure moment, the friction capacity).
#[inline]
fn gradient_tangent(g: &[f64; 3], a: &[f64], b: &[f64], c: &[f64], out: &mut [f64]) {
    for (k, o) in out.iter_mut().enumerate() {
        *o = g[0] * a[k] + g[1] * b[k] + g[2] * c[k];
    }
}

impl Tangent {
    /// The gas step's chain rule per column: its Jacobian `jac` (rows: the end masses and the
    /// step-mean moment; columns: the start masses, the start pitch and rate, the end pitch and
    /// rate) times the inputs' tangents, into `dgas_new` (and `dm_new` with `moment`).
    #[inline]
    fn chain_gas_step(&mut self, jac: &[[f64; 6]; 3], moment: bool) {
        for c in 0..self.du.len() {
            let din = [
                self.dgas[0][c],
                self.dgas[1][c],
                self.dth[c],
                self.dom[c],
                self.dend[0][c],
                self.dend[1][c],
            ];
            let dot = |row: &[f64; 6]| row.iter().zip(&din).map(|(a, b)| a * b).sum::<f64>();
            self.dgas_new[0][c] = dot(&jac[0]);
            self.dgas_new[1][c] = dot(&jac[1]);
            if moment {
                self.dm_new[c] = dot(&jac[2]);
            }
        }
    }

    /// The friction moment of a pass and its tangent into `dmf` ([`friction_tangent`]): `v` the
    /// free end rate with the pressure moment and `dv_of` its tangent per column, the capacity
    /// `cap` with its tangent in `dcap_start` (the predictor) or `dcap` (a corrector).
    #[inline]
    fn friction(
        &mut self,
        (cap, v, s): (f64, f64, f64),
        start: bool,
        dv_of: impl Fn(&Self, usize) -> f64,
    ) -> (f64, bool) {
        for c in 0..self.du.len() {
            let dv = dv_of(self, c);
            self.dv[c] = dv;
        }
        let dcap = if start { &self.dcap_start } else { &self.dcap };
        friction_tangent(cap, v, s, &self.dv, dcap, &mut self.dmf)
    }

    /// The corrector's friction capacity `(C_start + C_end)/2`: its tangent into `dcap`, `gce`
    /// the gradient of the end capacity (at the end masses and pitch).
    #[inline]
    fn mean_capacity(&mut self, gce: &[f64; 3]) {
        for c in 0..self.du.len() {
            self.dcap[c] = 0.5
                * (self.dcap_start[c]
                    + gce[0] * self.dgas_new[0][c]
                    + gce[1] * self.dgas_new[1][c]
                    + gce[2] * self.dend[0][c]);
        }
    }
}

impl CoupledSimulation {
    /// Whether [`Self::run_with_tangent`] applies (the paper's set-up, without friction or with
    /// the set-valued stick law).
    pub fn has_tangent(&self) -> bool {
        self.actuator.has_tangent()
            && (!self.friction_on() || self.options.pneumatic.friction_law == FrictionLaw::Stick)
    }

    /// [`Self::run`] without the history, with the derivative of the end state with respect to
    /// the start state (module doc). `Ok(None)` when a guard stopped the run (the pitch limit,
    /// a bottomed piston): no map to differentiate.
    pub fn run_with_tangent(&mut self) -> Result<Option<TangentRun>, SimulationError> {
        self.run_with_tangent_using(TangentKernel::Auto)
    }

    /// [`Self::run_with_tangent`] with the structural columns propagated by `kernel`.
    pub fn run_with_tangent_using(
        &mut self,
        kernel: TangentKernel,
    ) -> Result<Option<TangentRun>, SimulationError> {
        let kernel = match kernel {
            TangentKernel::Auto if self.stepper.n_states() > MODAL_MIN_STATES => {
                TangentKernel::Modal
            }
            TangentKernel::Auto => TangentKernel::Dense,
            k => k,
        };
        let mut modal = std::mem::take(&mut self.modal);
        if kernel == TangentKernel::Modal && matches!(modal, ModalState::Untried) {
            modal = ModalBasis::new(&self.stepper)
                .map_or(ModalState::Refused, |b| ModalState::Built(Box::new(b)));
        }
        let result = self.tangent_pass(kernel, &mut modal);
        self.modal = modal;
        result
    }

    fn tangent_pass(
        &mut self,
        kernel: TangentKernel,
        modal: &mut ModalState,
    ) -> Result<Option<TangentRun>, SimulationError> {
        if !self.has_tangent() {
            return Err(SimulationError::InvalidOption {
                name: "tangent",
                value: f64::NAN,
                allowed: "the paper's set-up (isothermal gas, infinite supply, no leak; \
                          friction only with the stick law)",
            });
        }
        let dt = self.options.time_step_s;
        let n2 = self.stepper.n_states();
        let m = n2 + 2;
        let n_steps = (self.options.duration_s / dt).round().max(1.0) as usize;
        let eps = 1e-9 * dt;
        let mut x = self
            .options
            .initial_state
            .clone()
            .unwrap_or_else(|| vec![0.0; n2]);
        let th0 = self.stepper.pitch_of(&x);
        let mut outputs = (th0, self.stepper.rate_of(&x));
        let mut gas = match self.options.initial_gas {
            Some(g) => g,
            None => self.actuator.initial_state(th0)?,
        };
        let (mut guess, grad) = self.actuator.pressure_moment_gradient(&gas, th0)?;
        let col = |row: &dyn Fn(&[f64]) -> f64, c: usize| {
            let mut e = vec![0.0; n2];
            if c < n2 {
                e[c] = 1.0;
            }
            row(&e)
        };
        let pitch = |e: &[f64]| self.stepper.pitch_of(e);
        let rate = |e: &[f64]| self.stepper.rate_of(e);
        let identity = Mat::from_fn(n2, m, |i, c| if i == c { 1.0 } else { 0.0 });
        // The modal columns where the basis has block-diagonal transitions for the full step and
        // the sub-steps cached so far (set up before the marching: no allocation per step).
        if kernel == TangentKernel::Modal
            && let ModalState::Built(basis) = modal
        {
            let st = &self.stepper;
            let blocks = std::iter::once(StepLength::Full)
                .chain(st.cached_lengths())
                .all(|l| basis.step_index(st, l).is_some());
            if !blocks {
                *modal = ModalState::Refused;
            }
        }
        let mut structural = match (&*modal, kernel) {
            (ModalState::Built(basis), TangentKernel::Modal) => Structural::Modal {
                y: basis.modal_of(identity.as_ref()),
                step: 0,
            },
            _ => Structural::Dense {
                dfree: Mat::zeros(n2 + 2, m),
                dx: identity,
            },
        };
        let mut tg = Tangent {
            du: vec![0.0; m],
            du1: vec![0.0; m],
            dslope: vec![0.0; m],
            dgas: [0, 1].map(|i| (0..m).map(|c| f64::from(u8::from(c == n2 + i))).collect()),
            dguess: vec![0.0; m],
            dth: (0..m).map(|c| col(&pitch, c)).collect(),
            dom: (0..m).map(|c| col(&rate, c)).collect(),
            dfp: vec![0.0; m],
            dfr: vec![0.0; m],
            dm: vec![0.0; m],
            dm_new: vec![0.0; m],
            dgas_new: [vec![0.0; m], vec![0.0; m]],
            dend: [vec![0.0; m], vec![0.0; m]],
            dmf: vec![0.0; m],
            dv: vec![0.0; m],
            dcap_start: vec![0.0; m],
            dcap: vec![0.0; m],
        };
        let friction = self.friction_on();
        let first_order = self.stepper.first_order();
        let mut slope = 0.0;
        let mut slipping_pieces = 0;
        gradient_tangent(&grad, &tg.dgas[0], &tg.dgas[1], &tg.dth, &mut tg.dguess);
        let mut free = vec![0.0; n2];
        let mut next = vec![0.0; n2];
        let mut window = SwitchWindow {
            next_switch_s: f64::NEG_INFINITY,
            valves: self.actuator.valves(0.0),
        };
        for k in 0..n_steps {
            let (t0, t1) = (k as f64 * dt, (k + 1) as f64 * dt);
            let mut t = t0;
            let mut finite = true;
            while t < t1 - eps {
                if window.next_switch_s <= t {
                    window = self.actuator.switch_window(t);
                }
                let mut sw = window.next_switch_s;
                while sw <= t + eps {
                    sw = self.actuator.next_switch_time_s(sw);
                }
                let end = if sw < t1 - eps { sw } else { t1 };
                let tau = end - t;
                let l = self.stepper.length(tau)?;
                let st = &self.stepper;
                if first_order {
                    let (free_pitch, free_rate) = st.free_with_outputs(l, &x, &mut free);
                    structural.free(st, l, modal, &mut tg.dfp, &mut tg.dfr);
                    let piece = gas!(self.piece_first_order_tangent(
                        &mut gas,
                        (t, tau, l),
                        outputs,
                        (free_pitch, free_rate),
                        (guess, slope),
                        &window,
                        &mut tg,
                    ));
                    let (end_pr, m1, m_f, slipping) = piece;
                    let st = &self.stepper;
                    slipping_pieces += usize::from(slipping);
                    finite = st.add_inputs(l, &free, guess + m_f, m1 + m_f, &mut next);
                    structural.advance_first_order(st, l, modal, &tg.du, &tg.du1);
                    std::mem::swap(&mut tg.dgas, &mut tg.dgas_new);
                    slope = (m1 - guess) / tau;
                    for c in 0..m {
                        tg.dslope[c] = (tg.dm[c] - tg.dguess[c]) / tau;
                    }
                    std::mem::swap(&mut x, &mut next);
                    outputs = end_pr;
                    // The next piece's start moment, as `run` computes it.
                    let (m0, g0) = gas!(self.actuator.pressure_moment_gradient(&gas, outputs.0));
                    guess = m0;
                    gradient_tangent(&g0, &tg.dgas[0], &tg.dgas[1], &tg.dth, &mut tg.dguess);
                    t = end;
                    continue;
                }
                // The piece of `run`, with the tangent alongside.
                let (free_pitch, free_rate) = st.free_with_outputs(l, &x, &mut free);
                structural.free(st, l, modal, &mut tg.dfp, &mut tg.dfr);
                let (sp, s) = (st.pitch_per_moment(l), st.rate_per_moment(l));
                let end_of = |u: f64| (free_pitch + sp * u, free_rate + s * u);
                // The free end rate's tangent with the pressure moment, `δθ'_free + s δM_p`.
                let dv_zero = |tg: &Tangent, c: usize| tg.dfr[c] + s * tg.dm[c];
                let mut m_p = guess;
                tg.dm.copy_from_slice(&tg.dguess);
                let start_gas = gas;
                let (th_s, om_s) = outputs;
                // The friction of `run`'s piece: the capacity at the start for the predictor,
                // the mean of the start and end capacities for the correctors.
                let (cap_start, gcs) = if friction {
                    gas!(self.actuator.friction_capacity_gradient(&gas, th_s))
                } else {
                    (0.0, [0.0; 3])
                };
                let frictional = friction && s > 0.0;
                let mut m_f = 0.0;
                let mut slipping = false;
                tg.dmf.fill(0.0);
                if frictional {
                    gradient_tangent(&gcs, &tg.dgas[0], &tg.dgas[1], &tg.dth, &mut tg.dcap_start);
                    (m_f, slipping) =
                        tg.friction((cap_start, free_rate + s * m_p, s), true, dv_zero);
                }
                let mut end_pr = end_of(m_p + m_f);
                for pass in 0..self.options.corrections {
                    if pass > 0 {
                        gas = start_gas;
                    }
                    // Without friction the moment's tangent alone (the smooth case's
                    // operations, bit for bit).
                    for c in 0..m {
                        let du = if frictional {
                            tg.dm[c] + tg.dmf[c]
                        } else {
                            tg.dm[c]
                        };
                        tg.dend[0][c] = tg.dfp[c] + sp * du;
                        tg.dend[1][c] = tg.dfr[c] + s * du;
                    }
                    let motion = Motion::Hermite {
                        pitch_start_rad: th_s,
                        rate_start_rad_s: om_s,
                        pitch_end_rad: end_pr.0,
                        rate_end_rad_s: end_pr.1,
                    };
                    let (rep, jac) = gas!(
                        self.actuator
                            .step_in_window_with_tangent(&mut gas, t, tau, &motion, &window)
                    );
                    m_p = rep.hinge_moment_mean_nm;
                    tg.chain_gas_step(&jac, true);
                    std::mem::swap(&mut tg.dm, &mut tg.dm_new);
                    if friction {
                        let (cap_end, gce) =
                            gas!(self.actuator.friction_capacity_gradient(&gas, end_pr.0));
                        let cap = 0.5 * (cap_start + cap_end);
                        if frictional {
                            tg.mean_capacity(&gce);
                            (m_f, slipping) =
                                tg.friction((cap, free_rate + s * m_p, s), false, dv_zero);
                        }
                    }
                    end_pr = end_of(m_p + m_f);
                }
                slipping_pieces += usize::from(slipping);
                finite = st.add_input_checked(l, &free, m_p + m_f, &mut next);
                for c in 0..m {
                    let du = if frictional {
                        tg.dm[c] + tg.dmf[c]
                    } else {
                        tg.dm[c]
                    };
                    tg.du[c] = du;
                    tg.dth[c] = tg.dfp[c] + sp * du;
                    tg.dom[c] = tg.dfr[c] + s * du;
                }
                structural.advance(st, l, modal, &tg.du);
                std::mem::swap(&mut tg.dgas, &mut tg.dgas_new);
                tg.dguess.copy_from_slice(&tg.dm);
                std::mem::swap(&mut x, &mut next);
                outputs = end_pr;
                guess = m_p;
                t = end;
            }
            if !finite {
                let index = x.iter().position(|v| !v.is_finite()).unwrap_or(0);
                return Err(SimulationError::NumericalFailure {
                    time_s: t1,
                    index,
                    n_states: n2,
                    value: x[index],
                });
            }
            if outputs.0.abs() > self.options.pitch_limit_rad {
                return Ok(None);
            }
            // `run` records the step's pressures, which checks the volumes at the end pitch.
            gas!(self.actuator.pressures_pa(&gas, outputs.0));
        }
        let modal_basis = matches!(structural, Structural::Modal { .. });
        let dx = structural.states(modal);
        let jacobian = Mat::from_fn(m, m, |i, c| {
            if i < n2 {
                dx[(i, c)]
            } else {
                tg.dgas[i - n2][c]
            }
        });
        Ok(Some(TangentRun {
            final_state: x,
            final_gas: gas,
            jacobian,
            slipping_pieces,
            modal_basis,
        }))
    }
}

impl CoupledSimulation {
    /// The first-order-hold piece of [`Self::run`] (`CoupledSimulation::piece_first_order`,
    /// the same operations in the same order) with its tangent: on entry `tg.dguess` holds
    /// `δM₀`, `tg.dslope` the predictor slope's, `tg.dfp`, `tg.dfr` the free response's pitch
    /// and rate tangents, `tg.dgas`, `tg.dth`, `tg.dom` the start's; on return `tg.dm` holds
    /// `δM₁`, `tg.du` and `tg.du1` the start and end inputs' `δ(M₀ + M_fr)`, `δ(M₁ + M_fr)`,
    /// `tg.dgas_new` the end masses', `tg.dth`, `tg.dom` the end's. Returns the end pitch and
    /// rate, `M₁`, the friction moment and whether it slipped.
    #[allow(clippy::too_many_arguments)]
    fn piece_first_order_tangent(
        &self,
        gas: &mut ActuatorState,
        (t, tau, l): (f64, f64, StepLength),
        (th_s, om_s): (f64, f64),
        (free_pitch, free_rate): (f64, f64),
        (m0, slope): (f64, f64),
        window: &SwitchWindow,
        tg: &mut Tangent,
    ) -> Result<((f64, f64), f64, f64, bool), PneumaticError> {
        let st = &self.stepper;
        let m = tg.du.len();
        let ([sp0, sp1], [s0, s1]) = (st.pitch_per_moment01(l), st.rate_per_moment01(l));
        let (sp, s) = (sp0 + sp1, s0 + s1);
        let end_of = |m1: f64, mf: f64| {
            (
                free_pitch + sp0 * m0 + sp1 * m1 + sp * mf,
                free_rate + s0 * m0 + s1 * m1 + s * mf,
            )
        };
        let friction = self.friction_on();
        let frictional = friction && s > 0.0;
        let (cap_start, gcs) = if friction {
            self.actuator.friction_capacity_gradient(gas, th_s)?
        } else {
            (0.0, [0.0; 3])
        };
        // The free end rate's tangent with the pressure moment, `δθ'_free + s₀ δM₀ + s₁ δM₁`.
        let dv_first = |tg: &Tangent, c: usize| tg.dfr[c] + s0 * tg.dguess[c] + s1 * tg.dm[c];
        let mut m1 = m0 + slope * tau;
        for c in 0..m {
            tg.dm[c] = tg.dguess[c] + tg.dslope[c] * tau;
        }
        let mut m_f = 0.0;
        let mut slipping = false;
        tg.dmf.fill(0.0);
        if frictional {
            gradient_tangent(&gcs, &tg.dgas[0], &tg.dgas[1], &tg.dth, &mut tg.dcap_start);
            (m_f, slipping) = tg.friction(
                (cap_start, free_rate + s0 * m0 + s1 * m1, s),
                true,
                dv_first,
            );
        }
        let mut end_pr = end_of(m1, m_f);
        let start_gas = *gas;
        for pass in 0..self.options.corrections {
            if pass > 0 {
                *gas = start_gas;
            }
            for c in 0..m {
                tg.dend[0][c] = tg.dfp[c] + sp0 * tg.dguess[c] + sp1 * tg.dm[c] + sp * tg.dmf[c];
                tg.dend[1][c] = tg.dfr[c] + s0 * tg.dguess[c] + s1 * tg.dm[c] + s * tg.dmf[c];
            }
            let motion = Motion::Hermite {
                pitch_start_rad: th_s,
                rate_start_rad_s: om_s,
                pitch_end_rad: end_pr.0,
                rate_end_rad_s: end_pr.1,
            };
            let (_, jac) = self
                .actuator
                .step_in_window_with_tangent(gas, t, tau, &motion, window)?;
            tg.chain_gas_step(&jac, false);
            let (m_end, g1) = self.actuator.pressure_moment_gradient(gas, end_pr.0)?;
            m1 = m_end;
            gradient_tangent(
                &g1,
                &tg.dgas_new[0],
                &tg.dgas_new[1],
                &tg.dend[0],
                &mut tg.dm,
            );
            if friction {
                let (cap_end, gce) = self.actuator.friction_capacity_gradient(gas, end_pr.0)?;
                let cap = 0.5 * (cap_start + cap_end);
                if frictional {
                    tg.mean_capacity(&gce);
                    (m_f, slipping) =
                        tg.friction((cap, free_rate + s0 * m0 + s1 * m1, s), false, dv_first);
                }
            }
            end_pr = end_of(m1, m_f);
        }
        for c in 0..m {
            let (u0, u1) = (tg.dguess[c] + tg.dmf[c], tg.dm[c] + tg.dmf[c]);
            tg.du[c] = u0;
            tg.du1[c] = u1;
            tg.dth[c] = tg.dfp[c] + sp0 * u0 + sp1 * u1;
            tg.dom[c] = tg.dfr[c] + s0 * u0 + s1 * u1;
        }
        Ok((end_pr, m1, m_f, slipping))
    }
}
