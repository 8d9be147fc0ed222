//! Pulse-width modulation of the two solenoid valves (paper Eq 11) and the exact switch instants.
//!
//! Cycle `k` spans `[kT, (k+1)T)`, `T = 1/f_p`. The commanded valve of a cylinder *fills* on
//! `[kT, kT + DC_k T)` and *vents* for the rest of the cycle; `DC_k` is the cylinder's duty
//! schedule sampled at the cycle start `kT` (a step at `t = 0` or a piecewise-linear `DC(t)`).
//! Before `t = 0` every valve vents.
//!
//! Valve delays (beyond the paper, default 0): a commanded switch to fill takes effect `d_o`
//! later, a switch to vent `d_c` later. With `c(t)` the commanded position (1 = fill), the
//! actual position is `c(t − d_o) ∧ c(t − d_c)` if `d_o ≥ d_c` and `c(t − d_o) ∨ c(t − d_c)`
//! otherwise — the exact asymmetric transport delay: a pulse shorter than `d_o − d_c` never opens
//! the valve, a gap shorter than `d_c − d_o` never closes it.
//!
//! [`PwmCommand::next_switch_time_s`] gives the next instant at which any valve *may* switch
//! (it may also return cycle starts at which nothing changes, e.g. at DC = 0 or 100 %), so a
//! caller that splits its steps there integrates exactly across switches for any DC and `f_p`.

use super::PneumaticError;
use super::cylinder::Valve;
use super::duty::DutyCycle;

/// The duty cycle of one cylinder as a function of time (fractions 0-1, sampled per PWM cycle).
#[derive(Debug, Clone, PartialEq)]
pub enum DutySchedule {
    /// A constant DC from `t = 0` (the paper's step command; 0 = always venting).
    Constant(f64),
    /// Piecewise-linear `DC(t)` through `(time_s, duty)` points with increasing times; constant
    /// before the first and after the last point.
    PiecewiseLinear(Vec<(f64, f64)>),
}

impl DutySchedule {
    fn validate(&self) -> Result<(), PneumaticError> {
        let ok = |dc: f64| (0.0..=1.0).contains(&dc);
        match self {
            Self::Constant(dc) if ok(*dc) => Ok(()),
            Self::Constant(dc) => Err(PneumaticError::InvalidSchedule {
                message: format!("duty cycle {dc} is outside 0-1"),
            }),
            Self::PiecewiseLinear(points) => {
                if points.is_empty() {
                    return Err(PneumaticError::InvalidSchedule {
                        message: "a piecewise-linear schedule needs at least one point".into(),
                    });
                }
                for (i, &(t, dc)) in points.iter().enumerate() {
                    if !t.is_finite() || !ok(dc) {
                        return Err(PneumaticError::InvalidSchedule {
                            message: format!("point {i} ({t} s, {dc}) is not finite or DC ∉ 0-1"),
                        });
                    }
                    if i > 0 && t <= points[i - 1].0 {
                        return Err(PneumaticError::InvalidSchedule {
                            message: format!("point {i} time {t} s does not increase"),
                        });
                    }
                }
                Ok(())
            }
        }
    }

    /// The duty cycle at time `t` (interpolated; the PWM samples it at cycle starts).
    pub fn duty_at(&self, time_s: f64) -> f64 {
        match self {
            Self::Constant(dc) => *dc,
            Self::PiecewiseLinear(p) => {
                let i = p.partition_point(|&(t, _)| t <= time_s);
                if i == 0 {
                    p[0].1
                } else if i == p.len() {
                    p[p.len() - 1].1
                } else {
                    let (t0, d0) = p[i - 1];
                    let (t1, d1) = p[i];
                    d0 + (d1 - d0) * (time_s - t0) / (t1 - t0)
                }
            }
        }
    }
}

/// The PWM command of both cylinders (index 0: cylinder 1, nose-up; index 1: cylinder 2,
/// nose-down; [`super::duty`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PwmCommand {
    period_s: f64,
    duty: [DutySchedule; 2],
    opening_delay_s: f64,
    closing_delay_s: f64,
}

impl PwmCommand {
    /// Both schedules at period `T`, with the valve delays (s).
    pub fn new(
        period_s: f64,
        duty: [DutySchedule; 2],
        opening_delay_s: f64,
        closing_delay_s: f64,
    ) -> Result<Self, PneumaticError> {
        if !(period_s > 0.0 && period_s.is_finite()) {
            return Err(PneumaticError::invalid("pwm_period_s", period_s, "> 0"));
        }
        for d in &duty {
            d.validate()?;
        }
        for (name, v) in [
            ("valve_opening_delay_s", opening_delay_s),
            ("valve_closing_delay_s", closing_delay_s),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(PneumaticError::invalid(name, v, "≥ 0"));
            }
        }
        Ok(Self {
            period_s,
            duty,
            opening_delay_s,
            closing_delay_s,
        })
    }

    /// A signed step command (a [`DutyCycle`] fraction): `dc > 0` drives cylinder 1 (index 0,
    /// nose-up) at `dc`, `dc < 0` cylinder 2 (index 1) at `|dc|`; the other vents throughout.
    pub fn signed_step(
        period_s: f64,
        dc: f64,
        opening_delay_s: f64,
        closing_delay_s: f64,
    ) -> Result<Self, PneumaticError> {
        let duty = DutyCycle::from_fraction(dc)?
            .per_cylinder()
            .map(DutySchedule::Constant);
        Self::new(period_s, duty, opening_delay_s, closing_delay_s)
    }

    pub fn period_s(&self) -> f64 {
        self.period_s
    }

    /// The PWM cycle containing `t` (robust to rounding at cycle starts).
    #[inline]
    fn cycle(&self, t: f64) -> i64 {
        let q = t / self.period_s;
        // For q ≥ 0 the truncating cast *is* the floor (and inlines, unlike `floor` on the
        // baseline x86_64 target, which is a library call).
        let mut k = if q >= 0.0 { q as i64 } else { q.floor() as i64 };
        if (k as f64) * self.period_s > t {
            k -= 1;
        } else if ((k + 1) as f64) * self.period_s <= t {
            k += 1;
        }
        k
    }

    /// The duty of cylinder `i` in cycle `k` (0 before `t = 0`).
    #[inline]
    fn cycle_duty(&self, i: usize, k: i64) -> f64 {
        if k < 0 {
            0.0
        } else {
            self.duty[i].duty_at(k as f64 * self.period_s)
        }
    }

    /// The commanded valve position of cylinder `i` at `t`.
    pub fn commanded_fill(&self, i: usize, t: f64) -> bool {
        let k = self.cycle(t);
        let start = k as f64 * self.period_s;
        t < start + self.cycle_duty(i, k) * self.period_s
    }

    /// The actual valve position of cylinder `i` at `t` (delays applied).
    pub fn valve(&self, i: usize, t: f64) -> Valve {
        let a = self.commanded_fill(i, t - self.opening_delay_s);
        // Equal delays (the paper: both 0) shift both edges alike: one look-up.
        if self.opening_delay_s == self.closing_delay_s {
            return if a { Valve::Fill } else { Valve::Vent };
        }
        let b = self.commanded_fill(i, t - self.closing_delay_s);
        let open = if self.opening_delay_s >= self.closing_delay_s {
            a && b
        } else {
            a || b
        };
        if open { Valve::Fill } else { Valve::Vent }
    }

    /// The commanded positions of both cylinders at `t` (one cycle look-up).
    fn commanded_fills(&self, t: f64) -> [bool; 2] {
        let k = self.cycle(t);
        let start = k as f64 * self.period_s;
        [0, 1].map(|i| t < start + self.cycle_duty(i, k) * self.period_s)
    }

    /// Both actual valve positions at `t`, equal to `[valve(0, t), valve(1, t)]`.
    pub fn valves(&self, t: f64) -> [Valve; 2] {
        let a = self.commanded_fills(t - self.opening_delay_s);
        let open = if self.opening_delay_s == self.closing_delay_s {
            a
        } else {
            let b = self.commanded_fills(t - self.closing_delay_s);
            if self.opening_delay_s >= self.closing_delay_s {
                [a[0] && b[0], a[1] && b[1]]
            } else {
                [a[0] || b[0], a[1] || b[1]]
            }
        };
        open.map(|o| if o { Valve::Fill } else { Valve::Vent })
    }

    /// The first commanded PWM edge (cycle start or fill end, any cylinder) strictly after `t`.
    fn next_command_edge(&self, t: f64) -> f64 {
        if t < 0.0 {
            return 0.0;
        }
        let k = self.cycle(t);
        let start = k as f64 * self.period_s;
        let mut next = (k + 1) as f64 * self.period_s;
        for i in 0..2 {
            let off = start + self.cycle_duty(i, k) * self.period_s;
            if off > t && off < next {
                next = off;
            }
        }
        next
    }

    /// The next instant strictly after `t` at which a valve may switch (see the module doc).
    pub fn next_switch_time_s(&self, t: f64) -> f64 {
        // An edge `e` of the commanded signal appears in the actual one at `e + delay`; rounding
        // of `t − delay + delay` may land on `t` itself, so skip edges whose image is ≤ t.
        let image = |delay: f64| {
            let mut e = self.next_command_edge(t - delay);
            while e + delay <= t {
                e = self.next_command_edge(e);
            }
            e + delay
        };
        if self.opening_delay_s == self.closing_delay_s {
            return image(self.opening_delay_s);
        }
        image(self.opening_delay_s).min(image(self.closing_delay_s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: f64 = 0.04;

    #[test]
    fn switch_instants_are_exact_for_duty_cycles_off_the_time_grid() {
        // Paper Eq 11: fill for DC·T at the start of each cycle. DC = 0.37 at 25 Hz switches at
        // 14.8 ms, not a multiple of Δt = 0.1 ms·k for integer ... nor of any coarse step.
        let c = PwmCommand::signed_step(T, 0.37, 0.0, 0.0).expect("valid");
        let s1 = c.next_switch_time_s(0.0);
        assert!((s1 - 0.37 * T).abs() < 1e-17, "{s1}");
        assert_eq!(c.next_switch_time_s(s1), T);
        let s3 = c.next_switch_time_s(T);
        assert!((s3 - (T + 0.37 * T)).abs() < 1e-15);
        assert_eq!(c.valve(0, 0.5 * s1), Valve::Fill);
        assert_eq!(c.valve(0, s1 + 1e-9), Valve::Vent);
        assert_eq!(c.valve(1, 0.5 * s1), Valve::Vent);
        // Just before the start every valve vents; the first edge is t = 0.
        assert_eq!(c.next_switch_time_s(-1.0), 0.0);
        assert_eq!(c.valve(0, -1e-9), Valve::Vent);
    }

    #[test]
    fn negative_command_drives_the_second_cylinder() {
        let c = PwmCommand::signed_step(T, -0.25, 0.0, 0.0).expect("valid");
        assert_eq!(c.valve(1, 0.001), Valve::Fill);
        assert_eq!(c.valve(0, 0.001), Valve::Vent);
        assert_eq!(c.valve(1, 0.011), Valve::Vent);
    }

    #[test]
    fn delays_shift_the_edges_and_swallow_short_pulses() {
        let c = PwmCommand::signed_step(T, 0.25, 0.002, 0.001).expect("valid");
        // Commanded fill [0, 10 ms); actual [2 ms, 11 ms).
        assert_eq!(c.valve(0, 0.0019), Valve::Vent);
        assert_eq!(c.valve(0, 0.0021), Valve::Fill);
        assert_eq!(c.valve(0, 0.0109), Valve::Fill);
        assert_eq!(c.valve(0, 0.0111), Valve::Vent);
        let e1 = c.next_switch_time_s(0.0);
        assert!((e1 - 0.001).abs() < 1e-15, "{e1}"); // a may-switch instant (closing-delay image)
        let e2 = c.next_switch_time_s(e1);
        assert!((e2 - 0.002).abs() < 1e-15, "{e2}");
        // A 0.5 ms pulse with d_o − d_c = 1 ms never opens the valve.
        let short = PwmCommand::signed_step(T, 0.0125, 0.002, 0.001).expect("valid");
        for i in 0..400 {
            assert_eq!(short.valve(0, i as f64 * 1e-4), Valve::Vent);
        }
    }

    #[test]
    fn piecewise_linear_schedule_is_sampled_at_cycle_starts() {
        let sched = DutySchedule::PiecewiseLinear(vec![(0.0, 0.0), (0.4, 0.8)]);
        assert!((sched.duty_at(0.2) - 0.4).abs() < 1e-15);
        assert_eq!(sched.duty_at(1.0), 0.8);
        let c = PwmCommand::new(T, [sched, DutySchedule::Constant(0.0)], 0.0, 0.0).expect("ok");
        // Cycle 5 starts at 0.2 s with DC = 0.4 → fill ends at 0.2 + 0.016 s.
        let e = c.next_switch_time_s(0.2);
        assert!((e - 0.216).abs() < 1e-12, "{e}");
        assert_eq!(c.valve(0, 0.215), Valve::Fill);
        assert_eq!(c.valve(0, 0.217), Valve::Vent);
    }

    #[test]
    fn both_valves_at_once_equal_the_single_valve_look_ups() {
        let ramp = DutySchedule::PiecewiseLinear(vec![(0.0, 0.1), (0.3, 0.9)]);
        for (d_o, d_c) in [(0.0, 0.0), (0.002, 0.001), (0.001, 0.002), (0.0015, 0.0015)] {
            let c = PwmCommand::new(T, [ramp.clone(), DutySchedule::Constant(0.3)], d_o, d_c)
                .expect("valid");
            for i in -20..12_000 {
                let t = i as f64 * 3.7e-5;
                assert_eq!(c.valves(t), [c.valve(0, t), c.valve(1, t)], "t = {t}");
                // The cycle look-up brackets t (negative times included).
                let k = c.cycle(t);
                assert!(
                    k as f64 * T <= t && t < (k + 1) as f64 * T,
                    "t = {t}, k = {k}"
                );
            }
        }
    }

    #[test]
    fn invalid_schedules_are_rejected() {
        assert!(PwmCommand::signed_step(T, 1.5, 0.0, 0.0).is_err());
        let back = DutySchedule::PiecewiseLinear(vec![(1.0, 0.1), (0.5, 0.2)]);
        assert!(PwmCommand::new(T, [back, DutySchedule::Constant(0.0)], 0.0, 0.0).is_err());
        assert!(PwmCommand::signed_step(0.0, 0.5, 0.0, 0.0).is_err());
    }
}
