//! The duty cycle of the paper's PWM command (Eq 11) and the numbering of the two cylinders:
//! one validated type from the model key and the command-line flag (percent) to the valves
//! (a fraction of the PWM period).
//!
//! The actuator is double acting: cylinder 1 pushes the fin nose-up (positive pitch, positive
//! hinge moment), cylinder 2 nose-down. A signed duty cycle commands one of them: positive
//! drives cylinder 1, negative cylinder 2, at its magnitude; the other vents. Every array over
//! both cylinders (pressures, `P/V`, schedules, valves) holds cylinder 1 at index 0, and every
//! output names them 1 and 2 (`pressure_1_pa`, `pressure_2_pa`).

use super::PneumaticError;

/// A cylinder of the double-acting actuator.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Cylinder {
    /// Pushes the fin nose-up (positive pitch).
    One,
    /// Pushes the fin nose-down.
    Two,
}

impl Cylinder {
    /// Both, in their array order.
    pub const BOTH: [Cylinder; 2] = [Cylinder::One, Cylinder::Two];

    /// Its index in the arrays over both cylinders.
    pub fn index(self) -> usize {
        match self {
            Self::One => 0,
            Self::Two => 1,
        }
    }

    /// Its number in outputs and messages (1 or 2).
    pub fn number(self) -> u8 {
        match self {
            Self::One => 1,
            Self::Two => 2,
        }
    }
}

/// A signed duty cycle, checked: the fraction of each PWM period that the commanded cylinder
/// fills, from −1 to 1 (0: no pulse; negative: cylinder 2).
#[derive(Debug, Clone, Copy, PartialEq, PartialOrd)]
pub struct DutyCycle(f64);

/// What a duty cycle may be, in the words of the messages.
pub const DUTY_CYCLE_ALLOWED: &str =
    "a duty cycle 0-100 % (negative, down to -100, drives cylinder 2)";

impl DutyCycle {
    /// From a signed fraction, −1 to 1.
    pub fn from_fraction(fraction: f64) -> Result<Self, PneumaticError> {
        if fraction.is_finite() && (-1.0..=1.0).contains(&fraction) {
            Ok(Self(fraction))
        } else {
            Err(PneumaticError::InvalidDutyCycle {
                dc_percent: 100.0 * fraction,
            })
        }
    }

    /// From a signed percentage, −100 to 100 (the model key and the flags).
    pub fn from_percent(percent: f64) -> Result<Self, PneumaticError> {
        if percent.is_finite() && (-100.0..=100.0).contains(&percent) {
            Ok(Self(percent / 100.0))
        } else {
            Err(PneumaticError::InvalidDutyCycle {
                dc_percent: percent,
            })
        }
    }

    /// The signed fraction.
    pub fn fraction(self) -> f64 {
        self.0
    }

    /// The commanded cylinder (cylinder 1 at 0, which sends no pulse).
    pub fn cylinder(self) -> Cylinder {
        if self.0 >= 0.0 {
            Cylinder::One
        } else {
            Cylinder::Two
        }
    }

    /// The commanded cylinder's fill fraction, 0 to 1.
    pub fn magnitude(self) -> f64 {
        self.0.abs()
    }

    /// The duty of each cylinder, in array order: the commanded one at [`Self::magnitude`],
    /// the other 0 (venting).
    pub fn per_cylinder(self) -> [f64; 2] {
        let mut d = [0.0; 2];
        d[self.cylinder().index()] = self.magnitude();
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sign_selects_the_cylinder_and_the_range_is_checked() {
        let up = DutyCycle::from_percent(37.0).unwrap();
        assert_eq!(
            (up.cylinder(), up.per_cylinder()),
            (Cylinder::One, [0.37, 0.0])
        );
        let down = DutyCycle::from_fraction(-0.25).unwrap();
        assert_eq!(down.cylinder().number(), 2);
        assert_eq!(down.per_cylinder(), [0.0, 0.25]);
        assert_eq!(
            DutyCycle::from_percent(0.0).unwrap().per_cylinder(),
            [0.0, 0.0]
        );
        for bad in [100.5, -101.0, f64::NAN, f64::INFINITY] {
            assert!(DutyCycle::from_percent(bad).is_err(), "{bad}");
            assert!(DutyCycle::from_fraction(bad / 100.0).is_err(), "{bad}");
        }
        assert!(DutyCycle::from_percent(-100.0).is_ok() && DutyCycle::from_fraction(1.0).is_ok());
        assert_eq!(Cylinder::BOTH.map(Cylinder::index), [0, 1]);
    }
}
