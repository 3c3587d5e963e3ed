//! A link's ten inertial parameters: conversions and physical consistency.
//!
//! The standard parameters are the mass `m`, the first moments `h = m c` and the inertia tensor
//! `I` about the link frame's origin (`I = I_com + m (|c|^2 1 - c c^T)`). They are linear in the
//! torques, and physically meaningful exactly when the pseudo-inertia
//! `J = [[ (1/2) tr(I) 1 - I, h ], [h^T, m]]` (the second moments `int [x; 1] [x; 1]^T dm`) is
//! positive semidefinite (Wensing, Kim, Slotine 2017): that implies `m >= 0` and the triangle
//! inequalities of the principal moments about the centre of mass.

use crate::layout::{Layout, LinkSlots};
use nalgebra::{DVector, Matrix3, Matrix4, SymmetricEigen, Vector3};
use std::fmt;

/// The ten inertial parameters of one link, in its own frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia {
    pub mass: f64,
    /// `h = m c`, kg m.
    pub first_moment: Vector3<f64>,
    /// The inertia tensor about the link frame's origin, kg m^2.
    pub inertia: Matrix3<f64>,
}

impl LinkInertia {
    /// From the mass, the centre of mass and the inertia tensor about the centre of mass (axes
    /// parallel to the link frame).
    ///
    /// ```
    /// use js10_identify::LinkInertia;
    /// use nalgebra::{Matrix3, Vector3};
    /// let link = LinkInertia::from_com(2.0, Vector3::new(0.0, 0.0, 0.5), Matrix3::from_diagonal_element(0.1));
    /// assert_eq!(link.first_moment, Vector3::new(0.0, 0.0, 1.0));
    /// assert!((link.inertia[(0, 0)] - 0.6).abs() < 1e-15); // 0.1 + 2 * 0.5^2
    /// assert!((link.com().unwrap() - Vector3::new(0.0, 0.0, 0.5)).norm() < 1e-15);
    /// assert!((link.inertia_about_com().unwrap() - Matrix3::from_diagonal_element(0.1)).norm() < 1e-15);
    /// ```
    pub fn from_com(mass: f64, com: Vector3<f64>, inertia_about_com: Matrix3<f64>) -> Self {
        LinkInertia { mass, first_moment: com * mass, inertia: inertia_about_com + steiner(mass, &com) }
    }

    /// From `[m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz]` (ixy etc. are tensor entries).
    pub fn from_standard(p: &[f64; 10]) -> Self {
        let inertia = Matrix3::new(p[4], p[7], p[8], p[7], p[5], p[9], p[8], p[9], p[6]);
        LinkInertia { mass: p[0], first_moment: Vector3::new(p[1], p[2], p[3]), inertia }
    }

    /// `[m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz]`.
    pub fn to_standard(&self) -> [f64; 10] {
        let (h, i) = (&self.first_moment, &self.inertia);
        [self.mass, h.x, h.y, h.z, i[(0, 0)], i[(1, 1)], i[(2, 2)], i[(0, 1)], i[(0, 2)], i[(1, 2)]]
    }

    /// The link's parameters read from `theta` at `slots`. `theta` must be long enough for the
    /// layout (the callers in this crate check it).
    pub fn from_theta(theta: &DVector<f64>, slots: &LinkSlots) -> Self {
        Self::from_standard(&slots.inertial.map(|k| theta.get(k).copied().unwrap_or(f64::NAN)))
    }

    /// The centre of mass `h / m`; `None` for a zero, negative or non-finite mass.
    pub fn com(&self) -> Option<Vector3<f64>> {
        (self.mass > 0.0 && self.mass.is_finite()).then(|| self.first_moment / self.mass)
    }

    /// The inertia tensor about the centre of mass; `None` where [`com`](Self::com) is.
    pub fn inertia_about_com(&self) -> Option<Matrix3<f64>> {
        self.com().map(|c| self.inertia - steiner(self.mass, &c))
    }

    /// `J = [[ (1/2) tr(I) 1 - I, h ], [h^T, m]]`.
    ///
    /// ```
    /// use js10_identify::LinkInertia;
    /// use nalgebra::{Matrix3, Vector3};
    /// let link = LinkInertia::from_com(1.5, Vector3::new(0.1, -0.2, 0.3), Matrix3::new(0.3, 0.01, 0.0, 0.01, 0.2, 0.02, 0.0, 0.02, 0.25));
    /// let back = LinkInertia::from_pseudo_inertia(&link.pseudo_inertia());
    /// assert!((back.inertia - link.inertia).norm() < 1e-15 && back.mass == 1.5);
    /// ```
    pub fn pseudo_inertia(&self) -> Matrix4<f64> {
        let sigma = Matrix3::identity() * (0.5 * self.inertia.trace()) - self.inertia;
        let h = &self.first_moment;
        let mut j = Matrix4::zeros();
        j.fixed_view_mut::<3, 3>(0, 0).copy_from(&sigma);
        j.fixed_view_mut::<3, 1>(0, 3).copy_from(h);
        j.fixed_view_mut::<1, 3>(3, 0).copy_from(&h.transpose());
        j[(3, 3)] = self.mass;
        j
    }

    /// The inverse of [`pseudo_inertia`](Self::pseudo_inertia) (reads the upper triangle).
    pub fn from_pseudo_inertia(j: &Matrix4<f64>) -> Self {
        let sigma = Matrix3::from_fn(|r, c| j[(r.min(c), r.max(c))]);
        LinkInertia {
            mass: j[(3, 3)],
            first_moment: Vector3::new(j[(0, 3)], j[(1, 3)], j[(2, 3)]),
            inertia: Matrix3::identity() * sigma.trace() - sigma,
        }
    }
}

/// `m (|c|^2 1 - c c^T)`: the parallel-axis shift.
fn steiner(mass: f64, c: &Vector3<f64>) -> Matrix3<f64> {
    (Matrix3::identity() * c.norm_squared() - c * c.transpose()) * mass
}

/// Why a link's parameters are not those of a physical body.
#[derive(Clone, Debug, PartialEq)]
pub enum Inconsistency {
    NonFinite,
    NegativeMass {
        mass: f64,
    },
    /// The principal moments about the centre of mass (ascending) break `a + b >= c`.
    TriangleInequality {
        principal_moments: [f64; 3],
    },
    /// The pseudo-inertia has a negative eigenvalue (with `m = 0`: a first moment or inertia
    /// without mass).
    NotPositiveSemidefinite {
        min_eigenvalue: f64,
    },
    /// A parameter that must be `>= 0` (armature, viscous or Coulomb friction) is negative.
    Negative {
        parameter: String,
        value: f64,
    },
}

impl fmt::Display for Inconsistency {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Inconsistency::NonFinite => write!(f, "a parameter is NaN or infinite"),
            Inconsistency::NegativeMass { mass } => write!(f, "negative mass {mass:.6e} kg"),
            Inconsistency::TriangleInequality { principal_moments: [a, b, c] } => write!(
                f,
                "the principal moments about the centre of mass ({a:.4e}, {b:.4e}, {c:.4e} kg m^2) break the triangle \
                 inequality: {a:.4e} + {b:.4e} < {c:.4e}"
            ),
            Inconsistency::NotPositiveSemidefinite { min_eigenvalue } => {
                write!(f, "the pseudo-inertia is not positive semidefinite (smallest eigenvalue {min_eigenvalue:.4e})")
            }
            Inconsistency::Negative { parameter, value } => write!(f, "{parameter} = {value:.4e} is negative"),
        }
    }
}

/// Checks that a link's parameters are those of a physical body: finite, `m >= 0`, the triangle
/// inequalities about the centre of mass, `J >= 0`. `tolerance` is relative to the largest entry
/// of the pseudo-inertia (1e-9 accepts rounding).
///
/// ```
/// use js10_identify::{Inconsistency, LinkInertia, is_physically_consistent};
/// use nalgebra::{Matrix3, Vector3};
/// let rod = LinkInertia::from_com(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(0.0, 0.1, 0.1)));
/// assert!(is_physically_consistent(&rod, 1e-9).is_ok());
/// let impossible = LinkInertia::from_com(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(0.05, 0.1, 0.2)));
/// assert!(matches!(is_physically_consistent(&impossible, 1e-9), Err(Inconsistency::TriangleInequality { .. })));
/// ```
pub fn is_physically_consistent(link: &LinkInertia, tolerance: f64) -> Result<(), Inconsistency> {
    let j = link.pseudo_inertia();
    if j.iter().any(|v| !v.is_finite()) {
        return Err(Inconsistency::NonFinite);
    }
    let slack = tolerance.max(0.0) * j.amax().max(f64::MIN_POSITIVE);
    if link.mass < -slack {
        return Err(Inconsistency::NegativeMass { mass: link.mass });
    }
    if let Some(moments) = link.inertia_about_com().and_then(principal_moments) {
        let [a, b, c] = moments;
        if link.mass > slack && a + b < c - slack {
            return Err(Inconsistency::TriangleInequality { principal_moments: moments });
        }
    }
    let min_eigenvalue = min_eigenvalue(&j).ok_or(Inconsistency::NonFinite)?;
    if min_eigenvalue < -slack {
        return Err(Inconsistency::NotPositiveSemidefinite { min_eigenvalue });
    }
    Ok(())
}

/// Ascending eigenvalues of a symmetric 3 x 3 matrix.
fn principal_moments(i: Matrix3<f64>) -> Option<[f64; 3]> {
    let eigen = SymmetricEigen::try_new(i, f64::EPSILON, 1000)?;
    let mut m = [eigen.eigenvalues[0], eigen.eigenvalues[1], eigen.eigenvalues[2]];
    m.sort_by(f64::total_cmp);
    Some(m)
}

/// The smallest eigenvalue of a symmetric 4 x 4 matrix.
pub(crate) fn min_eigenvalue(j: &Matrix4<f64>) -> Option<f64> {
    let eigen = SymmetricEigen::try_new(*j, f64::EPSILON, 1000)?;
    Some(eigen.eigenvalues.min())
}

/// A violation found by [`check_theta`]: the link (0-based) and what is wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    pub link: usize,
    pub problem: Inconsistency,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "link {}: {}", self.link + 1, self.problem)
    }
}

/// Checks every link of a full standard parameter vector: [`is_physically_consistent`] and
/// armature, viscous and Coulomb friction `>= -tolerance * (1 + |value|)`. Returns all violations
/// (entries missing from a `theta` shorter than the layout count as non-finite).
///
/// ```
/// use js10_identify::{Layout, check_theta};
/// use nalgebra::DVector;
/// let layout = Layout::per_joint(1);
/// let mut theta = DVector::zeros(13);
/// theta[0] = 1.0; // a point mass at the origin
/// assert!(check_theta(&theta, &layout, 1e-9).is_ok());
/// theta[11] = -0.1; // negative viscous friction
/// let violations = check_theta(&theta, &layout, 1e-9).unwrap_err();
/// assert_eq!(violations[0].to_string(), "link 1: fv1 = -1.0000e-1 is negative");
/// ```
pub fn check_theta(theta: &DVector<f64>, layout: &Layout, tolerance: f64) -> Result<(), Vec<Violation>> {
    let names = layout.names();
    let mut violations = Vec::new();
    for (link, slots) in layout.links().iter().enumerate() {
        if let Err(problem) = is_physically_consistent(&LinkInertia::from_theta(theta, slots), tolerance) {
            violations.push(Violation { link, problem });
        }
        for k in slots.non_negative() {
            let value = theta.get(k).copied().unwrap_or(f64::NAN);
            if !value.is_finite() {
                violations.push(Violation { link, problem: Inconsistency::NonFinite });
            } else if value < -tolerance.max(0.0) * (1.0 + value.abs()) {
                violations.push(Violation { link, problem: Inconsistency::Negative { parameter: names[k].clone(), value } });
            }
        }
    }
    if violations.is_empty() { Ok(()) } else { Err(violations) }
}
