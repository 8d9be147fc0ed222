//! `CORD2R`, `CORD2C`, `CORD2S`: a rectangular, cylindrical or spherical system by three points
//! A (origin), B (on the z axis) and C (in the xz plane), given in a reference system RID (0:
//! basic), resolved to basic. A point of a cylindrical system is `(R, θ, Z)` (θ in degrees from
//! the x axis toward y): `(R cos θ, R sin θ, Z)` in its rectangular axes; of a spherical one
//! `(R, θ, φ)` (θ from the z axis, φ from the x axis toward y, degrees):
//! `(R sin θ cos φ, R sin θ sin φ, R cos θ)` (MSC Nastran Quick Reference Guide, CORD2C and
//! CORD2S).

/// Which of the three systems.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CoordKind {
    Rectangular,
    Cylindrical,
    Spherical,
}

impl CoordKind {
    /// The card's name.
    pub fn card(self) -> &'static str {
        match self {
            Self::Rectangular => "CORD2R",
            Self::Cylindrical => "CORD2C",
            Self::Spherical => "CORD2S",
        }
    }
}

/// A `CORD2R`, `CORD2C` or `CORD2S`: the points as written (in `rid`) and the system in basic:
/// its origin and the unit vectors of its x, y, z axes (`axes[0]`, `axes[1]`, `axes[2]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Cord2r {
    pub id: u32,
    pub kind: CoordKind,
    pub rid: u32,
    pub a: [f64; 3],
    pub b: [f64; 3],
    pub c: [f64; 3],
    pub origin: [f64; 3],
    pub axes: [[f64; 3]; 3],
    pub at: super::Location,
}

impl Cord2r {
    /// A point's coordinates in this system (`(x, y, z)`, `(R, θ°, Z)` or `(R, θ°, φ°)`) as
    /// rectangular coordinates along its axes.
    pub fn rectangular(&self, p: [f64; 3]) -> [f64; 3] {
        match self.kind {
            CoordKind::Rectangular => p,
            CoordKind::Cylindrical => {
                let (s, c) = p[1].to_radians().sin_cos();
                [p[0] * c, p[0] * s, p[2]]
            }
            CoordKind::Spherical => {
                let (st, ct) = p[1].to_radians().sin_cos();
                let (sp, cp) = p[2].to_radians().sin_cos();
                [p[0] * st * cp, p[0] * st * sp, p[0] * ct]
            }
        }
    }

    /// A point given in this system, in basic.
    pub fn point_to_basic(&self, p: [f64; 3]) -> [f64; 3] {
        let v = self.vector_to_basic(self.rectangular(p));
        [
            self.origin[0] + v[0],
            self.origin[1] + v[1],
            self.origin[2] + v[2],
        ]
    }

    /// A vector's components along this system's rectangular axes, in basic.
    pub fn vector_to_basic(&self, v: [f64; 3]) -> [f64; 3] {
        let e = &self.axes;
        std::array::from_fn(|i| v[0] * e[0][i] + v[1] * e[1][i] + v[2] * e[2][i])
    }
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> Option<[f64; 3]> {
    let n = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
    (n.is_finite() && n > 0.0).then(|| [a[0] / n, a[1] / n, a[2] / n])
}

/// Origin and axes in basic from A, B, C given in basic; `Err` if the points do not define a
/// system (B on A, or C on the line AB).
pub(crate) fn axes(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> Result<[[f64; 3]; 3], String> {
    let ez = unit(sub(b, a)).ok_or("B is at A: the z axis has no direction")?;
    let ac = sub(c, a);
    let ey = unit(cross(ez, ac)).ok_or("C is on the line AB: the xz plane is not defined")?;
    // Relative to the lengths: a C almost on AB gives an ill-defined x axis.
    let n = |v: [f64; 3]| (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if n(cross(ez, ac)) <= 1e-12 * n(ac) {
        return Err("C is on the line AB: the xz plane is not defined".into());
    }
    let ex = unit(cross(ey, ez)).ok_or("the x axis has no direction")?;
    Ok([ex, ey, ez])
}
