//! The early end of a run whose response has become periodic
//! ([`super::SimulationOptions::stop_when_periodic`]).
//!
//! With a constant duty cycle the PWM drive is periodic from `t = 0`, so the coupled system
//! (Eq 9-16) is a periodic map over one PWM period `T_p` (the one-cycle map of the Floquet
//! analysis). When the state at a cycle boundary equals the state one period earlier, the rest
//! of the run repeats that period: nothing is left to learn from it. This module tells when
//! that has happened, to round-off, so that a boundary search can stop the run there instead of
//! marching the remaining cycles of an answer it already has.
//!
//! **The test**, at each cycle boundary `t_c = c T_p` (only where `T_p` is a whole number of
//! steps, so that the boundaries are steps):
//!
//! * the structural state `x = {ξ, ξ', lag states}`: `‖x(t_c) − x(t_{c−1})‖∞ ≤ ε ‖x(t_c)‖∞`;
//! * the gas, per cylinder the mass and `c = P/ρ^n`, and the supply bottle's mass:
//!   `|g(t_c) − g(t_{c−1})| ≤ ε |g(t_c)|` each (the cumulative fill and vent masses grow by one
//!   cycle's flow and are not part of the state);
//! * the pitch residual the classifier reads, `r(t) = θ(t) − θ(t − T_p)` over the whole last
//!   cycle: `max |r| ≤ ε max |θ|` over the two last cycles;
//!
//! with `ε` = [`PERIODIC_TOLERANCE`] (1e-12), for [`PERIODIC_REPEATS`] (3) cycles in a row, and
//! not before [`PERIODIC_MIN_CYCLES`] cycles of run.
//!
//! **Why the class of the full run is kept.** A stopped run's residual is below `1e-12` of the
//! pitch scale, seven orders of magnitude under the classifier's response floor (1e-5 of the
//! largest `|θ|`, [`super::ClassifierOptions::response_floor`]), so it is classified
//! *converging*, with its decay fitted over the cycles above the floor, all of which came
//! before the stop: the class, the fitted decay and the settling time are those of the full run
//! as long as the full run's residual would have stayed under the floor. For it not to, a
//! perturbation of `10⁻¹²` would have to grow by 10⁷ in the cycles left (a multiplier above
//! 1.16 per cycle over the 110 cycles a 6 s run has left at its 40th), while the trajectory
//! stayed within 10⁻¹² of the orbit for three cycles: the trajectory would have to lie on the
//! stable manifold of a strongly unstable orbit, to 10⁻¹⁵ — round-off, which is also all that
//! would have seeded the instability in the full run. `tests/simulate.rs` checks the classes
//! and decays of stopped runs against full runs, with and without friction.

use crate::pneumatic::ActuatorState;

/// Relative difference of the state over one period below which it counts as periodic.
pub const PERIODIC_TOLERANCE: f64 = 1e-12;
/// Consecutive periodic cycles needed.
pub const PERIODIC_REPEATS: usize = 3;
/// Cycles a run lasts at least (the classifier's window, the second half of the run, then holds
/// four or more).
pub const PERIODIC_MIN_CYCLES: usize = 8;

/// The periodicity test of one run (its buffers allocated once, before the run).
#[derive(Debug, Clone)]
pub struct PeriodicStop {
    steps_per_period: usize,
    /// The next cycle boundary's step (a count, not a division per step).
    next_boundary: usize,
    /// The state at the previous cycle boundary: `x`, then the gas entries.
    previous: Vec<f64>,
    have_previous: bool,
    repeats: usize,
    /// The earliest step at which the run may end (the classifier window's needs).
    earliest_step: usize,
}

/// Gas entries compared: mass and `c` of both cylinders, and the supply's mass.
const GAS_ENTRIES: usize = 5;

fn gas_entries(g: &ActuatorState) -> [f64; GAS_ENTRIES] {
    [
        g.gas_mass_kg[0],
        g.gas_mass_kg[1],
        g.polytropic_constant[0],
        g.polytropic_constant[1],
        g.supply_gas_mass_kg,
    ]
}

impl PeriodicStop {
    /// The test for a run of `n_states` structural states at step `dt_s` driven at period
    /// `period_s`, whose classifier window starts at `window_start_s` (`None`: half the run);
    /// `None` when the period is not a whole number of steps (the cycle boundaries are then no
    /// steps, and the run goes to its end).
    pub fn new(
        period_s: f64,
        dt_s: f64,
        n_states: usize,
        window_start_s: Option<f64>,
    ) -> Option<Self> {
        if !(period_s.is_finite() && period_s > 0.0 && dt_s > 0.0) {
            return None;
        }
        let steps = (period_s / dt_s).round();
        if steps < 1.0 || (steps * dt_s - period_s).abs() > 1e-9 * period_s {
            return None;
        }
        let steps_per_period = steps as usize;
        // With an explicit window start the run must reach four cycles past it.
        let window_steps = window_start_s
            .map_or(0.0, |w| (w / dt_s).ceil() + 4.0 * steps)
            .max(0.0);
        let earliest_step = (PERIODIC_MIN_CYCLES * steps_per_period).max(window_steps as usize);
        Some(Self {
            steps_per_period,
            next_boundary: steps_per_period,
            previous: vec![0.0; n_states + GAS_ENTRIES],
            have_previous: false,
            repeats: 0,
            earliest_step,
        })
    }

    /// After step `k` (the state `x`, `gas` at `t = k Δt`, the recorded pitch history
    /// `pitch_deg` ending there; called after every step, in order): whether the run has become
    /// periodic and can end here.
    pub fn at_step(&mut self, k: usize, x: &[f64], gas: &ActuatorState, pitch_deg: &[f64]) -> bool {
        if k < self.next_boundary {
            return false;
        }
        self.next_boundary = k + self.steps_per_period;
        let n = x.len();
        let g = gas_entries(gas);
        let periodic = self.have_previous && {
            let (px, pg) = self.previous.split_at(n);
            let scale = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let structure = x
                .iter()
                .zip(px)
                .all(|(a, b)| (a - b).abs() <= PERIODIC_TOLERANCE * scale);
            let gas_ok = g
                .iter()
                .zip(pg)
                .all(|(a, b)| (a - b).abs() <= PERIODIC_TOLERANCE * a.abs());
            structure && gas_ok && self.pitch_residual_small(pitch_deg)
        };
        self.previous[..n].copy_from_slice(x);
        self.previous[n..].copy_from_slice(&g);
        self.have_previous = true;
        self.repeats = if periodic { self.repeats + 1 } else { 0 };
        self.repeats >= PERIODIC_REPEATS && k >= self.earliest_step
    }

    /// `max |θ(t) − θ(t − T_p)|` over the last cycle against `ε max |θ|` over the last two.
    fn pitch_residual_small(&self, pitch_deg: &[f64]) -> bool {
        let p = self.steps_per_period;
        if pitch_deg.len() < 2 * p + 1 {
            return false;
        }
        let last = &pitch_deg[pitch_deg.len() - (2 * p + 1)..];
        let scale = last.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        (p..=2 * p).all(|j| (last[j] - last[j - p]).abs() <= PERIODIC_TOLERANCE * scale)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gas(m: f64) -> ActuatorState {
        ActuatorState {
            gas_mass_kg: [m, 2.0 * m],
            polytropic_constant: [8.0e4, 8.0e4],
            supply_gas_mass_kg: 0.0,
            filled_kg: [0.0; 2],
            vented_kg: [0.0; 2],
        }
    }

    #[test]
    fn only_whole_step_periods_are_tested() {
        assert!(PeriodicStop::new(0.04, 1e-4, 4, None).is_some());
        assert!(PeriodicStop::new(0.04, 3e-4, 4, None).is_none());
        assert!(PeriodicStop::new(0.04, 0.0, 4, None).is_none());
        assert!(PeriodicStop::new(f64::NAN, 1e-4, 4, None).is_none());
    }

    /// A signal periodic from its 3rd cycle stops at the first boundary with three periodic
    /// cycles behind it and eight cycles of run; one perturbed entry of `x` or of the gas, or a
    /// pitch residual inside a cycle, restarts the count.
    #[test]
    fn stops_after_three_periodic_cycles_and_restarts_on_any_difference() {
        let p = 4;
        let mut s = PeriodicStop::new(p as f64 * 0.01, 0.01, 2, None).unwrap();
        let mut pitch = vec![0.0];
        let shape = |j: usize| [0.0, 1.0, 2.0, 1.0][j % p];
        let mut stopped_at = None;
        for k in 1..=20 * p {
            let c = k / p;
            let transient = if c < 3 { 1.0 / (1 + k) as f64 } else { 0.0 };
            pitch.push(shape(k) + transient);
            let x = [shape(k) + transient, 0.5];
            if s.at_step(k, &x, &gas(1e-3), &pitch) {
                stopped_at = Some(k);
                break;
            }
        }
        // The states at boundaries 3 and 4 are equal, but the pitch residual over cycle 4 still
        // reaches back into the transient: periodic at 5, 6 and 7 (three repeats), and the run
        // lasts the eight cycles it must.
        assert_eq!(stopped_at, Some(8 * p));

        let mut s = PeriodicStop::new(p as f64 * 0.01, 0.01, 2, None).unwrap();
        let mut pitch = vec![0.0];
        let mut stopped_at = None;
        for k in 1..=20 * p {
            pitch.push(shape(k));
            // The gas differs by 1e-10 (relative) at cycle boundary 8: the count restarts.
            let m = if k == 8 * p {
                1e-3 * (1.0 + 1e-10)
            } else {
                1e-3
            };
            let mut x = [shape(k), 0.5];
            if k == 10 * p {
                x[1] += 1e-9;
            }
            if s.at_step(k, &x, &gas(m), &pitch) {
                stopped_at = Some(k);
                break;
            }
        }
        // Boundary 8 differs (gas), 9 differs from 8, 10 differs (x), 11 differs from 10;
        // then 12, 13, 14 repeat.
        assert_eq!(stopped_at, Some(14 * p));
    }

    #[test]
    fn an_explicit_classifier_window_keeps_four_cycles_past_its_start() {
        let p = 4;
        let s = PeriodicStop::new(p as f64 * 0.5, 0.5, 2, Some(20.0)).unwrap();
        assert_eq!(s.earliest_step, 40 + 4 * p);
        let s = PeriodicStop::new(p as f64 * 0.5, 0.5, 2, Some(1.0)).unwrap();
        assert_eq!(s.earliest_step, PERIODIC_MIN_CYCLES * p);
    }
}
