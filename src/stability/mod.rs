//! Stability tools for a periodically forced system: Floquet multipliers of a one-period map and
//! the matrix pencil fit of a sampled response (docs/theory.md §9).
//!
//! # What this answers
//!
//! Driven by its PWM valves, the pneumatic actuator never comes to rest: at steady state the fin
//! pitch carries a saw tooth at the PWM frequency `f_p` (the paper's Fig 2, one tooth per 0.04 s
//! cycle), and the structural oscillation rides on top of it. The paper (Yehezkely & Karpel 1996,
//! discussion of Fig 3) observes that "the pneumatic oscillations do not allow easy determination
//! of the structural damping by the curve-fitting methods used to define the flutter boundary in
//! time-marching solutions", and so falls back on a qualitative criterion (converging, beating or
//! diverging envelope). This module gives two quantitative criteria that do not have to fit
//! through the saw tooth:
//!
//! 1. **Perturbation difference + matrix pencil** ([`pencil`]). Two simulations that differ only
//!    by a tiny initial perturbation share the saw tooth; their difference is the perturbation
//!    dynamics alone (linearized about the forced response), a sum of damped exponentials whose
//!    poles, frequencies and damping ratios the matrix pencil method of Hua & Sarkar (1990) reads
//!    directly. Sampling a response once per PWM period (strobing) turns the periodic saw tooth
//!    into a constant (a pole at `z = 1`), so a pencil fit of the strobed signal also works on a
//!    single response or on test data; the strobed poles `z_i` are estimates of the Floquet
//!    multipliers.
//! 2. **Floquet monodromy** ([`floquet`]). At periodic steady state the PWM-driven system is
//!    periodic with period `T = 1/f_p`. The one-period map `F: x(t₀) ↦ x(t₀ + T)` has the periodic
//!    orbit as a fixed point `x*` (found by [`floquet::find_periodic_orbit`]); its Jacobian there,
//!    the monodromy matrix `M = ∂F/∂x(x*)` ([`floquet::monodromy`], central differences), has the
//!    Floquet multipliers `μ_i` as eigenvalues ([`floquet::multipliers`]). The orbit is
//!    asymptotically stable when every `|μ_i| < 1`, and the flutter boundary is where the largest
//!    `|μ|` crosses 1. How it crosses tells the kind of instability: a complex pair (a secondary
//!    Hopf / Neimark–Sacker bifurcation: flutter on top of the PWM cycle), `−1` (period doubling,
//!    a parametric resonance that no averaged or equivalent-spring model can show) or `+1`.
//!
//! `ln|μ|/T` is the Floquet exponent (growth rate, 1/s) and plays the role of `Re s` of a
//! linear system; the multiplier's argument gives the oscillation frequency modulo `f_p`, folded
//! into `[0, f_p/2]` (the strobe cannot tell `f` from `f_p − f` or `f + f_p`).
//!
//! Both are pure numerics here, independent of the simulation: the period map is any closure and
//! the signal any slice, so they are tested on systems with exact answers (LTI and piecewise-LTI
//! monodromies by the matrix exponential, the Mathieu equation's Abel identity and instability
//! tongue, damped sinusoids).
//!
//! # References
//!
//! * G. Floquet, "Sur les équations différentielles linéaires à coefficients périodiques",
//!   Ann. Sci. ENS 12 (1883) 47-88; A. H. Nayfeh & B. Balachandran, *Applied Nonlinear
//!   Dynamics* (Wiley 1995), ch. 3 (monodromy, multipliers, the three ways of leaving the unit
//!   circle) and ch. 6 (shooting).
//! * Y. Hua & T. K. Sarkar, "Matrix pencil method for estimating parameters of exponentially
//!   damped/undamped sinusoids in noise", IEEE Trans. ASSP 38(5) (1990) 814-824.
//! * R. H. Rand, *Lecture Notes on Nonlinear Vibrations* (Cornell University), the chapter on
//!   Mathieu's equation: the transition curves used in the tests.

pub mod floquet;
pub mod pencil;
