//! Coulomb friction of the piston O-rings (paper Eq 15-16) without chattering.
//!
//! Two treatments, chosen by [`FrictionModel`]:
//!
//! * **Regularized** (default, inside the actuator's hinge moment): the sign of Eq 15 becomes
//!   `tanh(θ'/ω_ε)`, a smooth viscous slope `d ΣF/ω_ε` near zero rate. Simple and
//!   differentiable, but a caller that steps the structure explicitly must resolve that slope
//!   (`d ΣF Δt/(ω_ε I) ≲ 2`).
//! * **Implicit** (the caller applies it): Moreau–Jean time stepping of set-valued Coulomb
//!   friction. Over one structural step the end-of-step pitch rate is affine in a constant
//!   friction moment `M`: `θ'_end = θ'_free + s M` with `s = ∂θ'_end/∂M > 0` (for the exact
//!   zero-order-hold step of Eq 10, `s = cᵀ Γ b_hinge`). The friction moment is the one that stops
//!   the hinge if it can, and is saturated at the Eq 16 capacity otherwise:
//!   `M = −clamp(θ'_free/s, −M_cap, M_cap)` ([`implicit_coulomb_moment`]). This sticks exactly
//!   (θ' = 0, no chatter), slides with the full Coulomb moment, and needs no parameter; its only
//!   error is the O(Δt) timing of stick/slip transitions.
//!
//! **The law at rest** in the coupled time marching ([`FrictionLaw`], the `[actuator]` key
//! `friction_law`). Eq 15 gives the sign of the friction "by the piston movement" and leaves
//! the piston at rest open. Three readings, each applied over one held step:
//!
//! * **`stick`** (default): the set-valued Coulomb law above ([`implicit_coulomb_moment`]) — a
//!   fin at rest stays there while the moment it needs is within the Eq 16 capacity, which is
//!   also the breakaway force (one coefficient pair for sticking and sliding, as Eq 16 has).
//!   This is Karnopp's stick band in the limit of a zero velocity window, the discrete form of
//!   Leine & Nijmeijer's switch model.
//! * **`regularized`**: `M = −C tanh(θ'_end/ω_ε)` solved implicitly for the end-of-step rate
//!   ([`implicit_regularized_moment`]): no true stick, a viscous slope `C/ω_ε` at rest; tends to
//!   `stick` as `ω_ε → 0`.
//! * **`sign`**: the pure sign law as an explicit time-marching code (the paper's Eq 10 holds
//!   the forcing over the step) applies it: `M = −C sign(θ'_start)`, 0 at exactly zero rate
//!   ([`explicit_sign_moment`]). It never sticks: at rest it chatters by `±s C` in rate per
//!   step.
//!
//! Reference for the verification: Den Hartog, *Mechanical Vibrations* (4th ed., §8.6), free
//! vibration with Coulomb damping — the amplitude decays by `4F/k` per cycle at the undamped
//! frequency, and the motion stops at the first extreme inside `|x| ≤ F/k`.

/// How the actuator treats O-ring friction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionModel {
    /// `F·tanh(θ'/ω_ε)` inside the hinge moment (ω_ε from the options).
    #[default]
    Regularized,
    /// The hinge moment excludes friction; the caller adds [`implicit_coulomb_moment`] with the
    /// capacity of [`super::PneumaticActuator::friction_capacity_nm`].
    Implicit,
}

/// The O-ring friction law at rest in the coupled time marching (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum FrictionLaw {
    /// Set-valued Coulomb (Moreau–Jean): sticks while the capacity allows.
    #[default]
    Stick,
    /// `−C tanh(θ'_end/ω_ε)`, implicit in the end-of-step rate.
    Regularized,
    /// `−C sign(θ'_start)`, explicit (0 at zero rate).
    Sign,
}

impl FrictionLaw {
    /// The model file's word for the law.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stick => "stick",
            Self::Regularized => "regularized",
            Self::Sign => "sign",
        }
    }

    /// The law a model file's word names (`None` for another word).
    pub fn from_name(word: &str) -> Option<Self> {
        [Self::Stick, Self::Regularized, Self::Sign]
            .into_iter()
            .find(|l| l.name() == word)
    }
}

/// The explicit sign law over a step: `−capacity · sign(start_rate)`, 0 at zero rate.
#[inline]
pub fn explicit_sign_moment(capacity_nm: f64, start_rate_rad_s: f64) -> f64 {
    if start_rate_rad_s > 0.0 {
        -capacity_nm
    } else if start_rate_rad_s < 0.0 {
        capacity_nm
    } else {
        0.0
    }
}

/// The regularized law implicit in the end-of-step rate: the root `M` of
/// `M + C tanh((θ'_free + s M)/ω_ε) = 0` (`C` = `capacity_nm`, `s` = `rate_per_moment` > 0,
/// `ω_ε` = `velocity_scale_rad_s` > 0). The left side increases strictly in `M` and changes sign
/// on `[−C, C]`, so the root is unique; Newton's method kept inside the bracket (bisection where
/// a step leaves it) finds it to round-off in a few iterations.
#[inline]
pub fn implicit_regularized_moment(
    capacity_nm: f64,
    free_end_rate_rad_s: f64,
    rate_per_moment: f64,
    velocity_scale_rad_s: f64,
) -> f64 {
    let (c, v, s, w) = (
        capacity_nm,
        free_end_rate_rad_s,
        rate_per_moment,
        velocity_scale_rad_s,
    );
    if c <= 0.0 {
        return 0.0;
    }
    let (mut lo, mut hi) = (-c, c);
    // The stick solution clamped to the bracket: exact for ω_ε → 0.
    let mut m = implicit_coulomb_moment(c, v, s);
    for _ in 0..100 {
        let th = ((v + s * m) / w).tanh();
        let g = m + c * th;
        if g == 0.0 {
            return m;
        }
        if g > 0.0 {
            hi = m;
        } else {
            lo = m;
        }
        let slope = 1.0 + c * s / w * (1.0 - th * th);
        let mut next = m - g / slope;
        if !(next > lo && next < hi) {
            next = 0.5 * (lo + hi);
        }
        if (next - m).abs() <= 1e-15 * c || hi - lo <= 1e-15 * c {
            return next;
        }
        m = next;
    }
    m
}

/// The constant friction moment over a step by Moreau–Jean time stepping (module doc):
/// `capacity_nm` = `d ΣF` ≥ 0, `free_end_rate_rad_s` the end-of-step pitch rate without friction,
/// `rate_per_moment` = `∂θ'_end/∂M` (> 0, rad/s per N·m).
#[inline]
pub fn implicit_coulomb_moment(
    capacity_nm: f64,
    free_end_rate_rad_s: f64,
    rate_per_moment: f64,
) -> f64 {
    -(free_end_rate_rad_s / rate_per_moment).clamp(-capacity_nm, capacity_nm)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Exact step of `I θ'' + K θ = M` with M constant over `h`.
    fn exact_step(th: f64, om: f64, m: f64, k: f64, w: f64, h: f64) -> (f64, f64) {
        let (c, s) = ((w * h).cos(), (w * h).sin());
        let x = th - m / k;
        (m / k + x * c + om / w * s, -x * w * s + om * c)
    }

    #[test]
    fn coulomb_damped_oscillator_matches_den_hartog() {
        // Den Hartog §8.6: from rest at x0 the extremes are x0 − 2nF/k with alternating sign,
        // one per half period π/ω, until an extreme falls inside |x| ≤ F/k.
        let (inertia, k, cap): (f64, f64, f64) = (1e-3, 400.0, 0.5);
        let w = (k / inertia).sqrt();
        let unit = cap / k;
        let h = 1e-6;
        let rate_per_moment = (w * h).sin() / (inertia * w);
        let (mut th, mut om) = (10.5 * unit, 0.0);
        let mut extremes = vec![];
        let mut prev_om: f64 = 0.0;
        let mut stuck_at = None;
        let steps = (6.0 * std::f64::consts::PI / w / h) as usize;
        for n in 0..steps {
            let (_, free) = exact_step(th, om, 0.0, k, w, h);
            let m = implicit_coulomb_moment(cap, free, rate_per_moment);
            (th, om) = exact_step(th, om, m, k, w, h);
            // A turning point: the rate reaches or crosses zero (recorded once per extreme).
            let turning = om == 0.0 || (om.signum() != prev_om.signum() && prev_om != 0.0);
            let new_extreme = extremes
                .last()
                .is_none_or(|&(_, x): &(usize, f64)| (x - th).abs() > 1e-3 * unit);
            if turning && new_extreme {
                extremes.push((n, th));
            }
            if om.abs() < 1e-12 && stuck_at.is_none() && extremes.len() >= 5 {
                stuck_at = Some(n);
            }
            prev_om = om;
        }
        let expected = [-8.5, 6.5, -4.5, 2.5, -0.5];
        assert!(extremes.len() >= expected.len(), "{extremes:?}");
        for (i, (&(n, x), e)) in extremes.iter().zip(expected).enumerate() {
            assert!(
                (x / unit - e).abs() < 2e-3,
                "extreme {i}: {} vs {e}",
                x / unit
            );
            let t = (n + 1) as f64 * h;
            let t_expected = (i + 1) as f64 * std::f64::consts::PI / w;
            assert!(
                (t - t_expected).abs() < 3.0 * h,
                "extreme {i} at {t} vs {t_expected}"
            );
        }
        // At rest for good at −0.5 F/k: the last extreme, stuck with zero rate.
        assert!(
            (th / unit + 0.5).abs() < 2e-3 && om.abs() < 1e-12,
            "{} {om}",
            th / unit
        );
        assert!(stuck_at.is_some());
    }

    #[test]
    fn the_regularized_law_solves_its_equation_and_tends_to_stick() {
        // The root satisfies M + C tanh((v + s M)/ω) = 0 to round-off, and for ω → 0 it is the
        // set-valued law's moment (stick inside the capacity, the full capacity outside).
        let (c, s) = (2.0, 0.1);
        for v in [-3.0, -0.15, -1e-6, 0.0, 1e-9, 0.05, 0.19, 0.21, 4.0] {
            for w in [1e-1, 1e-3, 1e-6] {
                let m = implicit_regularized_moment(c, v, s, w);
                let res = m + c * ((v + s * m) / w).tanh();
                assert!(
                    res.abs() <= 1e-12 * c * (1.0 + c * s / w),
                    "v {v} ω {w}: {m} residual {res}"
                );
                assert!(m.abs() <= c);
            }
            let stick = implicit_coulomb_moment(c, v, s);
            let m = implicit_regularized_moment(c, v, s, 1e-9);
            assert!((m - stick).abs() <= 1e-6 * c, "v {v}: {m} vs {stick}");
        }
        assert_eq!(implicit_regularized_moment(0.0, 1.0, s, 1e-3), 0.0);
    }

    #[test]
    fn the_sign_law_opposes_the_start_rate_and_is_zero_at_rest() {
        assert_eq!(explicit_sign_moment(2.0, 1e-300), -2.0);
        assert_eq!(explicit_sign_moment(2.0, -3.0), 2.0);
        assert_eq!(explicit_sign_moment(2.0, 0.0), 0.0);
        for l in [
            FrictionLaw::Stick,
            FrictionLaw::Regularized,
            FrictionLaw::Sign,
        ] {
            assert_eq!(FrictionLaw::from_name(l.name()), Some(l));
        }
        assert_eq!(FrictionLaw::from_name("karnopp"), None);
        assert_eq!(FrictionLaw::default(), FrictionLaw::Stick);
    }

    #[test]
    fn sticks_when_the_capacity_suffices_and_slides_with_full_capacity_otherwise() {
        assert_eq!(implicit_coulomb_moment(2.0, 0.1, 0.1), -1.0);
        assert_eq!(implicit_coulomb_moment(2.0, 1.0, 0.1), -2.0);
        assert_eq!(implicit_coulomb_moment(2.0, -1.0, 0.1), 2.0);
        assert_eq!(implicit_coulomb_moment(0.0, -1.0, 0.1), 0.0);
    }
}
