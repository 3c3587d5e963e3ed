//! Operational-space reference trajectories: linear segments with parabolic blends (LSPB,
//! Craig, *Introduction to Robotics*, ch. 7), for the translation of the end effector.
//!
//! - [`Lspb`]: a scalar profile from `s0` to `s1` in time `T`. It accelerates at a constant rate
//!   for the blend time `t_b`, cruises at constant velocity, and decelerates for `t_b`, starting
//!   and ending at rest. Position and velocity are continuous; acceleration is piecewise constant
//!   (`+a`, `0`, `-a`).
//! - [`LinearMove`]: a straight line from `p0` to `p1` (m) whose path parameter follows an LSPB.
//! - [`CircleMove`]: an arc of a [`Circle`] whose angle follows an LSPB; its acceleration holds
//!   the tangential term `r theta''` and the centripetal term `-r theta'^2`.
//! - [`Segment`] and [`Trajectory`]: segments played one after another, and the paper's
//!   section 4.1 scenario ([`Trajectory::paper_section_4_1`]).
//!
//! Orientation is not handled here: the caller holds it constant.
//!
//! # Conventions
//! - SI units: time in s, positions in m, angles in rad.
//! - `sample(t)` returns `(position, velocity, acceleration)`. `t` is measured from the start
//!   of the motion. Before the start (`t < 0`) the motion is at rest at its start point. From its
//!   duration on (`t >= T`) it is at rest at its end point: zero velocity and acceleration.
//!   Acceleration is right-continuous. At a switching instant it is the value of the phase that
//!   begins there, so at `t = 0` it is the blend acceleration and at `t = T` it is 0.
//!   A NaN time is treated like a time before the start: at rest at the start point (no
//!   feed-forward acceleration from an invalid clock), never NaN.
//! - Construction validates every parameter and returns an [`Error`] naming the parameter and
//!   the fix, never panicking. A constructed motion returns finite values for every `t`:
//!   constructors reject parameters whose positions, velocities or accelerations would overflow
//!   `f64` ([`Error::Overflow`]).
//! - Sampling uses only fixed-size stack values (no heap allocation) and is O(1) per motion.
//!   A [`Trajectory`] finds the current segment by binary search over its precomputed segment
//!   start times.

use core::f64::consts::{FRAC_PI_2, TAU};
use nalgebra::Vector3;
use std::fmt;

/// Unit-length and orthogonality tolerance for the circle's axes and normal. A norm must
/// satisfy `|norm - 1| <= AXIS_TOLERANCE`, and the cosine between two axes must satisfy
/// `|cos| <= AXIS_TOLERANCE`. Axes within tolerance are re-orthonormalized exactly
/// (Gram-Schmidt), so the path lies on a circle up to rounding.
pub const AXIS_TOLERANCE: f64 = 1e-9;

/// The largest gap (m) allowed between the end of one [`Segment`] and the start of the next.
/// It is relative for large coordinates: the limit is `CONTINUITY_TOLERANCE * (1 + |p|_inf)`,
/// with `p` the previous segment's end point. It absorbs rounding (e.g. a circle's start point
/// computed by `sin`/`cos` differs from the exact point by about 1e-17 m) but no real jump.
pub const CONTINUITY_TOLERANCE: f64 = 1e-9;

/// Constructors require `HEADROOM` times every peak magnitude to be finite, so sampling
/// (a few more multiplications and additions) cannot overflow.
const HEADROOM: f64 = 4.0;

/// A parameter of a constructor, as named by an [`Error`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Parameter {
    /// The start position (`s0` of an [`Lspb`], `p0` of a [`LinearMove`]).
    Start,
    /// The end position (`s1` of an [`Lspb`], `p1` of a [`LinearMove`]).
    End,
    /// The duration `T` (s).
    Duration,
    /// The blend (acceleration) time `t_b` (s).
    BlendTime,
    /// The acceleration limit (in the profile's unit per s^2: m/s^2 for a line, rad/s^2 for a
    /// circle's angle).
    Acceleration,
    /// The circle's centre (m).
    Center,
    /// The circle's radius (m).
    Radius,
    /// The circle's first in-plane axis `u` (angle 0).
    AxisU,
    /// The circle's second in-plane axis `v` (angle +pi/2).
    AxisV,
    /// The circle's plane normal.
    Normal,
    /// The point the circle passes through ([`Circle::through_point`]).
    Point,
    /// The start angle (rad) of a [`CircleMove`].
    StartAngle,
    /// The swept angle (rad) of a [`CircleMove`].
    Sweep,
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Parameter::Start => "the start position (s0 / p0)",
            Parameter::End => "the end position (s1 / p1)",
            Parameter::Duration => "the duration T (s)",
            Parameter::BlendTime => "the blend time t_b (s)",
            Parameter::Acceleration => "the acceleration limit",
            Parameter::Center => "the circle's centre (m)",
            Parameter::Radius => "the circle's radius (m)",
            Parameter::AxisU => "the circle's in-plane axis u",
            Parameter::AxisV => "the circle's in-plane axis v",
            Parameter::Normal => "the circle's plane normal",
            Parameter::Point => "the circle's point (its offset from the centre)",
            Parameter::StartAngle => "the circle's start angle (rad)",
            Parameter::Sweep => "the circle's swept angle (rad)",
        })
    }
}

/// Why a motion could not be constructed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Error {
    /// A parameter holds NaN or an infinity.
    NonFinite(Parameter),
    /// A parameter that must be positive (duration, acceleration limit, radius) is zero or
    /// negative.
    NotPositive { parameter: Parameter, value: f64 },
    /// The blend time is outside `(0, T/2]`: the two blends would overlap or vanish.
    BlendTimeOutOfRange { blend_time: f64, max: f64 },
    /// The acceleration limit cannot cover the distance in the duration. An LSPB needs
    /// `a >= 4 |s1 - s0| / T^2` (equality: no cruise phase), or equivalently
    /// `T >= 2 sqrt(|s1 - s0| / a)`.
    AccelerationTooSmall { acceleration: f64, minimum: f64, min_duration: f64 },
    /// A direction is not of unit length (within [`AXIS_TOLERANCE`]).
    NotUnit { parameter: Parameter, norm: f64 },
    /// Two directions are not orthogonal (within [`AXIS_TOLERANCE`]).
    NotOrthogonal { first: Parameter, second: Parameter, cosine: f64 },
    /// A position, velocity or acceleration of the motion would overflow `f64`, or the blend
    /// time of an acceleration-limited profile underflows to zero. This only happens for
    /// extreme inputs (e.g. distances near `f64::MAX` or durations near the smallest `f64`).
    Overflow,
    /// A [`Trajectory`] was given no segments.
    NoSegments,
    /// Segment `segment` of a [`Trajectory`] does not start where segment `segment - 1` ends.
    /// `gap` is the distance in m.
    Discontinuous { segment: usize, gap: f64 },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NonFinite(parameter) => write!(f, "{parameter} is NaN or infinite; pass a finite value"),
            Error::NotPositive { parameter, value } => write!(f, "{parameter} must be positive, got {value}; pass a value > 0"),
            Error::BlendTimeOutOfRange { blend_time, max } => write!(
                f,
                "the blend time t_b must lie in (0, T/2] = (0, {max}] s, got {blend_time} s; choose a blend in that range or lengthen the duration T"
            ),
            Error::AccelerationTooSmall { acceleration, minimum, min_duration } => write!(
                f,
                "the acceleration limit {acceleration} is too small to cover the distance in the duration T (needs at least 4|s1 - s0|/T^2 = {minimum}); raise the limit or lengthen T to at least {min_duration} s"
            ),
            Error::NotUnit { parameter, norm } => {
                write!(f, "{parameter} must have unit length (within {AXIS_TOLERANCE:e}), its norm is {norm}; normalize it")
            }
            Error::NotOrthogonal { first, second, cosine } => write!(
                f,
                "{first} and {second} must be orthogonal (|cos| <= {AXIS_TOLERANCE:e}), their cosine is {cosine}; orthogonalize them"
            ),
            Error::Overflow => f.write_str(
                "the motion's positions, velocities or accelerations overflow f64 (or its blend time underflows to zero); use a longer duration, a longer blend or a shorter distance",
            ),
            Error::NoSegments => f.write_str("a trajectory needs at least one segment; pass a non-empty list of segments"),
            Error::Discontinuous { segment, gap } => write!(
                f,
                "segment {segment} starts {gap} m away from the end of segment {}; start it at the previous segment's end point",
                segment.saturating_sub(1)
            ),
        }
    }
}

impl std::error::Error for Error {}

fn finite(x: f64, parameter: Parameter) -> Result<f64, Error> {
    if x.is_finite() { Ok(x) } else { Err(Error::NonFinite(parameter)) }
}

fn positive(x: f64, parameter: Parameter) -> Result<f64, Error> {
    finite(x, parameter)?;
    if x > 0.0 { Ok(x) } else { Err(Error::NotPositive { parameter, value: x }) }
}

fn finite_vector(x: Vector3<f64>, parameter: Parameter) -> Result<Vector3<f64>, Error> {
    if x.iter().all(|c| c.is_finite()) { Ok(x) } else { Err(Error::NonFinite(parameter)) }
}

/// `Ok` if `HEADROOM * magnitude` is finite (`magnitude >= 0`).
fn representable(magnitude: f64) -> Result<(), Error> {
    if (HEADROOM * magnitude).is_finite() { Ok(()) } else { Err(Error::Overflow) }
}

/// The Euclidean norm, scaled by the largest component so that it neither overflows nor
/// underflows for finite vectors whose norm is representable.
fn norm(x: &Vector3<f64>) -> f64 {
    let scale = x.amax();
    if scale == 0.0 || !scale.is_finite() { scale } else { scale * (x / scale).norm() }
}

/// A scalar LSPB profile (Craig ch. 7): from `s0` at `t = 0` to `s1` at `t = T`, at rest at both
/// ends.
///
/// With blend time `t_b` and `h = s1 - s0`, the cruise velocity is `v = h / (T - t_b)` and the
/// blend acceleration is `a = v / t_b`:
///
/// ```text
/// 0       <= t < t_b      s = s0 + a t^2 / 2          s' = a t          s'' = a
/// t_b     <= t < T - t_b  s = s0 + v (t - t_b / 2)    s' = v            s'' = 0
/// T - t_b <= t < T        s = s1 - a (T - t)^2 / 2    s' = a (T - t)    s'' = -a
/// ```
///
/// `t_b = T/2` leaves no cruise phase (bang-bang, the least acceleration for the move:
/// `4|h|/T^2`). `s0 == s1` is a valid hold: the profile stays at `s0` with zero velocity.
/// Units are whatever `s` measures (m, rad, or a unitless path parameter) per second.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Lspb {
    start: f64,
    end: f64,
    duration: f64,
    blend_time: f64,
    /// Signed cruise velocity `v`.
    velocity: f64,
    /// Signed blend acceleration `a` (the sign of `s1 - s0`).
    acceleration: f64,
}

impl Lspb {
    /// The profile from `start` (`s0`) to `end` (`s1`) in `duration` (`T`, s) with blend time
    /// `blend_time` (`t_b`, s, in `(0, T/2]`).
    ///
    /// Errors: [`Error::NonFinite`] for a NaN or infinite input, [`Error::NotPositive`] for
    /// `T <= 0`, [`Error::BlendTimeOutOfRange`] for `t_b` outside `(0, T/2]`, and
    /// [`Error::Overflow`] if the velocity or acceleration would overflow.
    pub fn new(start: f64, end: f64, duration: f64, blend_time: f64) -> Result<Self, Error> {
        let start = finite(start, Parameter::Start)?;
        let end = finite(end, Parameter::End)?;
        let duration = positive(duration, Parameter::Duration)?;
        let blend_time = finite(blend_time, Parameter::BlendTime)?;
        let max = 0.5 * duration;
        if !(blend_time > 0.0 && blend_time <= max) {
            return Err(Error::BlendTimeOutOfRange { blend_time, max });
        }
        let distance = end - start;
        representable(distance.abs())?;
        // T - t_b >= T/2 > 0.
        let velocity = distance / (duration - blend_time);
        let acceleration = velocity / blend_time;
        representable(velocity.abs())?;
        representable(acceleration.abs())?;
        Ok(Lspb { start, end, duration, blend_time, velocity, acceleration })
    }

    /// The profile from `start` to `end` in `duration` whose blend acceleration has magnitude
    /// `acceleration` (> 0). The blend time is Craig's (ch. 7, linear function with parabolic blends):
    ///
    /// ```text
    /// t_b = T/2 - sqrt(a^2 T^2 - 4 a |s1 - s0|) / (2 a)
    /// ```
    ///
    /// It is evaluated in the cancellation-free form `t_b = (T/2) r / (1 + sqrt(1 - r))` with
    /// `r = 4|s1 - s0| / (a T^2)`. The resulting `|a|` never exceeds the limit (rounding is
    /// clamped). A hold (`s0 == s1`) gets `t_b = T/2` and zero acceleration.
    ///
    /// Errors: those of [`Lspb::new`] plus [`Error::NotPositive`] for `a <= 0` and
    /// [`Error::AccelerationTooSmall`] if `a < 4|s1 - s0|/T^2` (then `t_b` would be complex).
    pub fn with_max_acceleration(start: f64, end: f64, duration: f64, acceleration: f64) -> Result<Self, Error> {
        let start = finite(start, Parameter::Start)?;
        let end = finite(end, Parameter::End)?;
        let duration = positive(duration, Parameter::Duration)?;
        let limit = positive(acceleration, Parameter::Acceleration)?;
        let distance = (end - start).abs();
        representable(distance)?;
        let half = 0.5 * duration;
        if distance == 0.0 {
            return Lspb::new(start, end, duration, half);
        }
        let minimum = 4.0 * distance / duration / duration;
        if limit < minimum {
            return Err(Error::AccelerationTooSmall { acceleration: limit, minimum, min_duration: 2.0 * (distance / limit).sqrt() });
        }
        // r in [0, 1]: IEEE division is monotonic, and limit >= minimum.
        let r = minimum / limit;
        let blend_time = (half * r / (1.0 + (1.0 - r).sqrt())).min(half);
        if blend_time <= 0.0 {
            // The distance is below f64 resolution relative to a T^2 (e.g. 1e-300 m in 1 s).
            return Err(Error::Overflow);
        }
        let mut profile = Lspb::new(start, end, duration, blend_time)?;
        profile.acceleration = profile.acceleration.clamp(-limit, limit);
        Ok(profile)
    }

    /// `(position, velocity, acceleration)` at time `t` (s) since the start; see the module's
    /// conventions for `t` outside `[0, T)` and NaN.
    pub fn sample(&self, t: f64) -> (f64, f64, f64) {
        let (t_b, a, v) = (self.blend_time, self.acceleration, self.velocity);
        if t < 0.0 || t.is_nan() {
            // Before the start, or NaN.
            (self.start, 0.0, 0.0)
        } else if t >= self.duration {
            (self.end, 0.0, 0.0)
        } else if t < t_b {
            (self.start + 0.5 * a * t * t, a * t, a)
        } else if t < self.duration - t_b {
            (self.start + v * (t - 0.5 * t_b), v, 0.0)
        } else {
            let d = self.duration - t;
            (self.end - 0.5 * a * d * d, a * d, -a)
        }
    }

    /// `s0`.
    pub fn start(&self) -> f64 {
        self.start
    }

    /// `s1`.
    pub fn end(&self) -> f64 {
        self.end
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// `t_b` (s): the length of each of the two blends.
    pub fn blend_time(&self) -> f64 {
        self.blend_time
    }

    /// The signed cruise (peak) velocity `v = (s1 - s0) / (T - t_b)`.
    pub fn cruise_velocity(&self) -> f64 {
        self.velocity
    }

    /// The signed acceleration of the first blend, `a = v / t_b` (the second blend has `-a`).
    pub fn acceleration(&self) -> f64 {
        self.acceleration
    }
}

type LineGeometry = (Vector3<f64>, Vector3<f64>, Vector3<f64>, f64);

/// A straight line in operational space from `p0` to `p1` (m). The point is
/// `p(t) = p0 + lambda(t) (p1 - p0)`, with the path parameter `lambda` following an [`Lspb`] from
/// 0 to 1.
///
/// The blend time is therefore the same in time as for the scalar profile, and the velocity and
/// acceleration are `lambda' (p1 - p0)` and `lambda'' (p1 - p0)`: always along the line. The
/// position is interpolated from the nearer end, so `p0` (at `t <= 0`) and `p1` (at `t >= T`)
/// are returned exactly. `p0 == p1` is a valid hold.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearMove {
    start: Vector3<f64>,
    end: Vector3<f64>,
    delta: Vector3<f64>,
    length: f64,
    /// The path parameter, from 0 to 1.
    profile: Lspb,
}

impl LinearMove {
    /// The line from `start` to `end` (m) in `duration` (s) with blend time `blend_time`
    /// (s, in `(0, T/2]`).
    ///
    /// Peak speed is `L / (T - t_b)` and blend acceleration `L / (t_b (T - t_b))`, with
    /// `L = |p1 - p0|`.
    pub fn new(start: Vector3<f64>, end: Vector3<f64>, duration: f64, blend_time: f64) -> Result<Self, Error> {
        let (start, end, delta, length) = Self::geometry(start, end)?;
        let profile = Lspb::new(0.0, 1.0, duration, blend_time)?;
        Self::build(start, end, delta, length, profile)
    }

    /// The line from `start` to `end` (m) in `duration` (s) whose acceleration along the path
    /// has magnitude `acceleration` (m/s^2) during the blends. The blend time is chosen as in
    /// [`Lspb::with_max_acceleration`]. [`Error::AccelerationTooSmall`] is reported in m/s^2
    /// (it occurs if `acceleration < 4 L / T^2`).
    pub fn with_max_acceleration(start: Vector3<f64>, end: Vector3<f64>, duration: f64, acceleration: f64) -> Result<Self, Error> {
        let (start, end, delta, length) = Self::geometry(start, end)?;
        let limit = positive(acceleration, Parameter::Acceleration)?;
        let profile = if length == 0.0 {
            Lspb::with_max_acceleration(0.0, 0.0, duration, limit)?
        } else {
            // The same limit on lambda'' (1/s^2).
            let lambda_limit = limit / length;
            if !lambda_limit.is_finite() {
                return Err(Error::Overflow);
            }
            Lspb::with_max_acceleration(0.0, 1.0, duration, lambda_limit).map_err(|e| match e {
                Error::AccelerationTooSmall { minimum, min_duration, .. } => {
                    Error::AccelerationTooSmall { acceleration: limit, minimum: minimum * length, min_duration }
                }
                other => other,
            })?
        };
        Self::build(start, end, delta, length, profile)
    }

    /// `(p0, p1, p1 - p0, |p1 - p0|)`, validated.
    fn geometry(start: Vector3<f64>, end: Vector3<f64>) -> Result<LineGeometry, Error> {
        let start = finite_vector(start, Parameter::Start)?;
        let end = finite_vector(end, Parameter::End)?;
        let delta = end - start;
        let length = norm(&delta);
        representable(length)?;
        Ok((start, end, delta, length))
    }

    fn build(start: Vector3<f64>, end: Vector3<f64>, delta: Vector3<f64>, length: f64, profile: Lspb) -> Result<Self, Error> {
        representable(length * profile.cruise_velocity().abs())?;
        representable(length * profile.acceleration().abs())?;
        Ok(LinearMove { start, end, delta, length, profile })
    }

    /// `(position (m), velocity (m/s), acceleration (m/s^2))` at time `t` (s) since the start.
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (lambda, lambda_dot, lambda_ddot) = self.profile.sample(t);
        let position = if lambda <= 0.5 { self.start + self.delta * lambda } else { self.end - self.delta * (1.0 - lambda) };
        (position, self.delta * lambda_dot, self.delta * lambda_ddot)
    }

    /// `p0` (m).
    pub fn start(&self) -> Vector3<f64> {
        self.start
    }

    /// `p1` (m).
    pub fn end(&self) -> Vector3<f64> {
        self.end
    }

    /// `|p1 - p0|` (m).
    pub fn length(&self) -> f64 {
        self.length
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.profile.duration()
    }

    /// The path parameter's profile (0 to 1).
    pub fn profile(&self) -> &Lspb {
        &self.profile
    }
}

/// A circle in 3-D: centre `c`, radius `r` and an orthonormal in-plane basis `(u, v)`. The point
/// at angle `theta` is `c + r (cos(theta) u + sin(theta) v)`. Angles increase from `u` towards
/// `v`, counter-clockwise about the normal `u x v`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Circle {
    center: Vector3<f64>,
    radius: f64,
    u: Vector3<f64>,
    v: Vector3<f64>,
}

impl Circle {
    /// The circle of `radius` (m, > 0) about `center` (m) in the plane spanned by the
    /// orthonormal axes `u` (angle 0) and `v` (angle +pi/2).
    ///
    /// Errors: [`Error::NonFinite`], [`Error::NotPositive`] for the radius, [`Error::NotUnit`]
    /// naming `u` or `v`, and [`Error::NotOrthogonal`] if `|u . v| > AXIS_TOLERANCE`. Axes within
    /// tolerance are re-orthonormalized (u normalized, v made orthogonal to u and normalized).
    pub fn new(center: Vector3<f64>, radius: f64, u: Vector3<f64>, v: Vector3<f64>) -> Result<Self, Error> {
        let center = finite_vector(center, Parameter::Center)?;
        let radius = positive(radius, Parameter::Radius)?;
        let u = finite_vector(u, Parameter::AxisU)?;
        let v = finite_vector(v, Parameter::AxisV)?;
        let norm_u = unit_norm(&u, Parameter::AxisU)?;
        let norm_v = unit_norm(&v, Parameter::AxisV)?;
        let cosine = u.dot(&v) / (norm_u * norm_v);
        if cosine.is_nan() || cosine.abs() > AXIS_TOLERANCE {
            return Err(Error::NotOrthogonal { first: Parameter::AxisU, second: Parameter::AxisV, cosine });
        }
        let u = u / norm_u;
        let v = v - u * u.dot(&v);
        let v = v / norm(&v);
        representable(center.amax() + 2.0 * radius)?;
        Ok(Circle { center, radius, u, v })
    }

    /// The circle about `center` (m) through `point` (m) in the plane with unit `normal`. The
    /// radius is `|point - center|`. The basis is `u = (point - center) / r` and
    /// `v = normal x u`, so angle 0 is `point` and positive angles turn counter-clockwise about
    /// `normal`. This is the natural way to continue a path from `point` on a circle.
    ///
    /// Errors: [`Error::NonFinite`], [`Error::NotUnit`] for the normal, [`Error::NotPositive`]
    /// for the radius if `point == center`, and [`Error::NotOrthogonal`] if `point - center`
    /// is not in the plane (within [`AXIS_TOLERANCE`] in cosine).
    pub fn through_point(center: Vector3<f64>, point: Vector3<f64>, normal: Vector3<f64>) -> Result<Self, Error> {
        let center = finite_vector(center, Parameter::Center)?;
        let point = finite_vector(point, Parameter::Point)?;
        let normal = finite_vector(normal, Parameter::Normal)?;
        let normal = normal / unit_norm(&normal, Parameter::Normal)?;
        let offset = point - center;
        let radius = norm(&offset);
        representable(radius)?;
        if radius == 0.0 {
            return Err(Error::NotPositive { parameter: Parameter::Radius, value: 0.0 });
        }
        let u = offset / radius;
        let cosine = normal.dot(&u);
        if cosine.is_nan() || cosine.abs() > AXIS_TOLERANCE {
            return Err(Error::NotOrthogonal { first: Parameter::Normal, second: Parameter::Point, cosine });
        }
        Circle::new(center, radius, u, normal.cross(&u))
    }

    /// The point (m) at `angle` (rad).
    pub fn point(&self, angle: f64) -> Vector3<f64> {
        let (sin, cos) = angle.sin_cos();
        self.center + (self.u * cos + self.v * sin) * self.radius
    }

    /// `c` (m).
    pub fn center(&self) -> Vector3<f64> {
        self.center
    }

    /// `r` (m).
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The unit axis at angle 0.
    pub fn u(&self) -> Vector3<f64> {
        self.u
    }

    /// The unit axis at angle +pi/2.
    pub fn v(&self) -> Vector3<f64> {
        self.v
    }

    /// The unit normal `u x v`: positive angles turn counter-clockwise about it.
    pub fn normal(&self) -> Vector3<f64> {
        self.u.cross(&self.v)
    }
}

/// The norm of `x`, or [`Error::NotUnit`] unless it is 1 within [`AXIS_TOLERANCE`].
fn unit_norm(x: &Vector3<f64>, parameter: Parameter) -> Result<f64, Error> {
    let n = norm(x);
    if (n - 1.0).abs() <= AXIS_TOLERANCE { Ok(n) } else { Err(Error::NotUnit { parameter, norm: n }) }
}

/// An arc of a [`Circle`] from `start_angle` through `sweep` (rad; positive counter-clockwise
/// about the circle's normal, `2 pi` for a full turn; any finite value, 0 is a hold) in time `T`.
///
/// The angle offset `phi` from the start follows an [`Lspb`] from 0 to `sweep`. With the start's
/// radial and tangential unit vectors `e_r0`, `e_t0`:
///
/// ```text
/// e_r = cos(phi) e_r0 + sin(phi) e_t0            e_t = -sin(phi) e_r0 + cos(phi) e_t0
/// p   = c + r e_r
/// p'  = r phi' e_t
/// p'' = r phi'' e_t - r phi'^2 e_r               (tangential + centripetal)
/// ```
///
/// Measuring from the start angle makes the start point exact (`c + r e_r0`) whatever the start
/// angle. The end point is within rounding of `sin`/`cos`, about 1e-16 r.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CircleMove {
    circle: Circle,
    start_angle: f64,
    radial: Vector3<f64>,
    tangent: Vector3<f64>,
    /// The angle offset from `start_angle`, from 0 to `sweep`.
    profile: Lspb,
}

impl CircleMove {
    /// The arc of `circle` from `start_angle` through `sweep` (rad) in `duration` (s) with blend
    /// time `blend_time` (s, in `(0, T/2]`).
    pub fn new(circle: Circle, start_angle: f64, sweep: f64, duration: f64, blend_time: f64) -> Result<Self, Error> {
        let start_angle = finite(start_angle, Parameter::StartAngle)?;
        let sweep = finite(sweep, Parameter::Sweep)?;
        Self::build(circle, start_angle, Lspb::new(0.0, sweep, duration, blend_time)?)
    }

    /// The arc of `circle` from `start_angle` through `sweep` (rad) in `duration` (s) whose
    /// angular acceleration has magnitude `angular_acceleration` (rad/s^2) during the blends. The
    /// blend time is chosen as in [`Lspb::with_max_acceleration`]. The tangential acceleration
    /// is then `r` times the limit; the centripetal term `r theta'^2` comes on top.
    pub fn with_max_angular_acceleration(
        circle: Circle,
        start_angle: f64,
        sweep: f64,
        duration: f64,
        angular_acceleration: f64,
    ) -> Result<Self, Error> {
        let start_angle = finite(start_angle, Parameter::StartAngle)?;
        let sweep = finite(sweep, Parameter::Sweep)?;
        Self::build(circle, start_angle, Lspb::with_max_acceleration(0.0, sweep, duration, angular_acceleration)?)
    }

    fn build(circle: Circle, start_angle: f64, profile: Lspb) -> Result<Self, Error> {
        let omega = profile.cruise_velocity().abs();
        let alpha = profile.acceleration().abs();
        representable(circle.radius * (alpha + omega * omega))?;
        let (sin, cos) = start_angle.sin_cos();
        let radial = circle.u * cos + circle.v * sin;
        let tangent = circle.v * cos - circle.u * sin;
        Ok(CircleMove { circle, start_angle, radial, tangent, profile })
    }

    /// `(position (m), velocity (m/s), acceleration (m/s^2))` at time `t` (s) since the start.
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        let (phi, omega, alpha) = self.profile.sample(t);
        let (sin, cos) = phi.sin_cos();
        let radial = self.radial * cos + self.tangent * sin;
        let tangent = self.tangent * cos - self.radial * sin;
        let r = self.circle.radius;
        let position = self.circle.center + radial * r;
        let velocity = tangent * (r * omega);
        let acceleration = tangent * (r * alpha) - radial * (r * omega * omega);
        (position, velocity, acceleration)
    }

    /// The circle.
    pub fn circle(&self) -> &Circle {
        &self.circle
    }

    /// The start angle (rad) on the circle.
    pub fn start_angle(&self) -> f64 {
        self.start_angle
    }

    /// The swept angle (rad).
    pub fn sweep(&self) -> f64 {
        self.profile.end()
    }

    /// The start point (m), exactly the position at `t <= 0`.
    pub fn start_point(&self) -> Vector3<f64> {
        self.circle.center + self.radial * self.circle.radius
    }

    /// The end point (m), the position at `t >= T`.
    pub fn end_point(&self) -> Vector3<f64> {
        self.sample(self.duration()).0
    }

    /// `T` (s).
    pub fn duration(&self) -> f64 {
        self.profile.duration()
    }

    /// The angle offset's profile (0 to `sweep`).
    pub fn profile(&self) -> &Lspb {
        &self.profile
    }
}

/// One motion of a [`Trajectory`]. Each segment starts and ends at rest, so consecutive segments
/// that meet in position are continuous in position and velocity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Segment {
    Line(LinearMove),
    Circle(CircleMove),
}

impl Segment {
    /// `(position, velocity, acceleration)` at time `t` (s) since the segment's start.
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        match self {
            Segment::Line(line) => line.sample(t),
            Segment::Circle(circle) => circle.sample(t),
        }
    }

    /// The segment's duration (s).
    pub fn duration(&self) -> f64 {
        match self {
            Segment::Line(line) => line.duration(),
            Segment::Circle(circle) => circle.duration(),
        }
    }

    /// The position (m) at the segment's start.
    pub fn start_point(&self) -> Vector3<f64> {
        match self {
            Segment::Line(line) => line.start(),
            Segment::Circle(circle) => circle.start_point(),
        }
    }

    /// The position (m) at the segment's end.
    pub fn end_point(&self) -> Vector3<f64> {
        match self {
            Segment::Line(line) => line.end(),
            Segment::Circle(circle) => circle.end_point(),
        }
    }
}

impl From<LinearMove> for Segment {
    fn from(line: LinearMove) -> Self {
        Segment::Line(line)
    }
}

impl From<CircleMove> for Segment {
    fn from(circle: CircleMove) -> Self {
        Segment::Circle(circle)
    }
}

/// Segments played one after another. Segment `i` runs on `[t_i, t_i + T_i)` with
/// `t_0 = 0` and `t_(i+1) = t_i + T_i`. Before 0 the trajectory rests at the first segment's
/// start. From [`Trajectory::duration`] on it rests at the last segment's end point.
///
/// The segments are stored once at construction (the only allocation). [`Trajectory::sample`]
/// does not allocate.
#[derive(Clone, Debug, PartialEq)]
pub struct Trajectory {
    segments: Vec<Segment>,
    /// `starts[i]` = `t_i`, the start time (s) of `segments[i]`.
    starts: Vec<f64>,
    duration: f64,
}

impl Trajectory {
    /// The end point of the line and start point of the circle in
    /// [`Trajectory::paper_section_4_1`] (m).
    pub const PAPER_LINE_END: Vector3<f64> = Vector3::new(0.4, 0.3, 0.4);
    /// The circle's centre in [`Trajectory::paper_section_4_1`] (m).
    pub const PAPER_CIRCLE_CENTER: Vector3<f64> = Vector3::new(0.4, 0.1, 0.4);
    /// The circle's radius in [`Trajectory::paper_section_4_1`] (m).
    pub const PAPER_CIRCLE_RADIUS: f64 = 0.2;
    /// The line's duration in [`Trajectory::paper_section_4_1`] (s).
    pub const PAPER_LINE_DURATION: f64 = 1.0;
    /// The circle's duration in [`Trajectory::paper_section_4_1`] (s).
    pub const PAPER_CIRCLE_DURATION: f64 = 2.0;
    /// The blend time of each paper segment as a fraction of its duration.
    pub const PAPER_BLEND_FRACTION: f64 = 0.2;

    /// The segments played in order.
    ///
    /// Errors: [`Error::NoSegments`] for an empty list, [`Error::Discontinuous`] if a segment
    /// does not start where the previous one ends (see [`CONTINUITY_TOLERANCE`]), and
    /// [`Error::Overflow`] if the total duration overflows.
    pub fn new(segments: Vec<Segment>) -> Result<Self, Error> {
        if segments.is_empty() {
            return Err(Error::NoSegments);
        }
        for (i, pair) in segments.windows(2).enumerate() {
            let end = pair[0].end_point();
            let gap = (pair[1].start_point() - end).norm();
            if gap.is_nan() || gap > CONTINUITY_TOLERANCE * (1.0 + end.amax()) {
                return Err(Error::Discontinuous { segment: i + 1, gap });
            }
        }
        let mut starts = Vec::with_capacity(segments.len());
        let mut duration = 0.0;
        for segment in &segments {
            starts.push(duration);
            duration += segment.duration();
        }
        if !duration.is_finite() {
            return Err(Error::Overflow);
        }
        Ok(Trajectory { segments, starts, duration })
    }

    /// The scenario of the paper's section 4.1 from `start` (m, the current end-effector
    /// position), 3 s in all:
    ///
    /// 1. a straight line from `start` to `(0.4, 0.3, 0.4)` m in 1 s;
    /// 2. one full counter-clockwise turn (seen from +z, i.e. a sweep of +2 pi) in 2 s on the
    ///    circle of radius 0.2 m centred at `(0.4, 0.1, 0.4)` in the x-y plane (`u = x`,
    ///    `v = y`). It starts at angle +90 degrees, which is `(0.4, 0.3, 0.4)`, the line's end,
    ///    so the path is continuous. It ends there too.
    ///
    /// Blend times: each segment blends for 0.2 of its duration (0.2 s for the line, 0.4 s for
    /// the circle). A blend fraction (not an acceleration limit) is always feasible whatever the
    /// distance from `start`. A fifth of the duration leaves 60 % of each segment at constant
    /// speed. Its peak acceleration is `6.25 h / T^2`, 1.5625 times the bang-bang minimum
    /// `4 h / T^2`, and its peak speed is `1.25 h / T`. For the line from a start `L` m away,
    /// that is `1.25 L` m/s and `6.25 L` m/s^2. For the circle: 3.93 rad/s (0.785 m/s),
    /// 9.82 rad/s^2 (1.96 m/s^2 tangential), 3.08 m/s^2 centripetal at cruise, and at most
    /// 3.66 m/s^2 in total, at the end of the first blend and the start of the last.
    ///
    /// Both segments start and end at rest, so the velocity is continuous at t = 1 s (zero on
    /// both sides). The acceleration steps there, as at every LSPB switching instant.
    ///
    /// Errors: [`Error::NonFinite`] (naming [`Parameter::Start`]) if `start` is not finite,
    /// [`Error::Overflow`] if it is so far away that the line's acceleration overflows.
    pub fn paper_section_4_1(start: Vector3<f64>) -> Result<Self, Error> {
        let line = LinearMove::new(
            start,
            Self::PAPER_LINE_END,
            Self::PAPER_LINE_DURATION,
            Self::PAPER_BLEND_FRACTION * Self::PAPER_LINE_DURATION,
        )?;
        let circle = Circle::new(Self::PAPER_CIRCLE_CENTER, Self::PAPER_CIRCLE_RADIUS, Vector3::x(), Vector3::y())?;
        let turn =
            CircleMove::new(circle, FRAC_PI_2, TAU, Self::PAPER_CIRCLE_DURATION, Self::PAPER_BLEND_FRACTION * Self::PAPER_CIRCLE_DURATION)?;
        Trajectory::new(vec![line.into(), turn.into()])
    }

    /// `(position (m), velocity (m/s), acceleration (m/s^2))` at time `t` (s) since the
    /// trajectory's start. At a segment boundary the next segment's start state is returned
    /// (position and velocity agree; acceleration is right-continuous).
    pub fn sample(&self, t: f64) -> (Vector3<f64>, Vector3<f64>, Vector3<f64>) {
        // NaN: at rest at the start, like any time before it.
        let t = if t.is_nan() { f64::NEG_INFINITY } else { t };
        let last = self.segments.len() - 1;
        if t >= self.duration {
            // Exactly the last end at rest, independent of the rounding of the start times.
            let segment = &self.segments[last];
            return segment.sample(segment.duration());
        }
        let i = self.segment_index(t);
        self.segments[i].sample(t - self.starts[i])
    }

    /// The index of the segment playing at time `t` (s): 0 before the start (and for NaN), the
    /// last index from the end on.
    pub fn segment_index(&self, t: f64) -> usize {
        // starts[0] = 0 and starts is non-decreasing, so this is in 0..len.
        self.starts.partition_point(|&start| start <= t).saturating_sub(1)
    }

    /// The total duration (s): the sum of the segments' durations.
    pub fn duration(&self) -> f64 {
        self.duration
    }

    /// The segments in playing order.
    pub fn segments(&self) -> &[Segment] {
        &self.segments
    }

    /// The start time (s) of each segment.
    pub fn segment_starts(&self) -> &[f64] {
        &self.starts
    }

    /// The position (m) at the start (`t <= 0`).
    pub fn start_point(&self) -> Vector3<f64> {
        self.segments[0].start_point()
    }

    /// The position (m) at the end (`t >= duration`).
    pub fn end_point(&self) -> Vector3<f64> {
        self.segments[self.segments.len() - 1].end_point()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    type State3 = (Vector3<f64>, Vector3<f64>, Vector3<f64>);

    /// Finite-difference step (s). Central differences are exact for the quadratic pieces
    /// (up to rounding, ~1e-16 / H), with an O(H) error only within H of a switching instant.
    const H: f64 = 1e-6;

    fn close(a: f64, b: f64, tol: f64) -> bool {
        (a - b).abs() <= tol
    }

    fn close3(a: &Vector3<f64>, b: &Vector3<f64>, tol: f64) -> bool {
        (a - b).norm() <= tol
    }

    /// `n + 1` evenly spaced times in `[from, to]`.
    fn times(from: f64, to: f64, n: usize) -> impl Iterator<Item = f64> {
        (0..=n).map(move |i| from + (to - from) * i as f64 / n as f64)
    }

    fn all_finite(state: &State3) -> bool {
        state.0.iter().chain(state.1.iter()).chain(state.2.iter()).all(|x| x.is_finite())
    }

    // ---------------------------------------------------------------- LSPB

    #[test]
    fn lspb_matches_hand_computed_values() {
        // h = 10, T = 5, t_b = 1: v = 10 / 4 = 2.5, a = 2.5.
        let p = Lspb::new(0.0, 10.0, 5.0, 1.0).unwrap();
        assert_eq!(p.cruise_velocity(), 2.5);
        assert_eq!(p.acceleration(), 2.5);
        assert_eq!(p.sample(0.5), (0.3125, 1.25, 2.5));
        // End of the first blend: a t_b^2 / 2 = 1.25.
        let (s, v, _) = p.sample(1.0);
        assert!(close(s, 1.25, 1e-15) && close(v, 2.5, 1e-15));
        // Midpoint by symmetry.
        assert_eq!(p.sample(2.5), (5.0, 2.5, 0.0));
        // In the last blend, 0.5 s before the end: 10 - 0.3125.
        let (s, v, a) = p.sample(4.5);
        assert!(close(s, 9.6875, 1e-14) && close(v, 1.25, 1e-14));
        assert_eq!(a, -2.5);
        // Downward moves mirror upward ones.
        let q = Lspb::new(3.0, -7.0, 5.0, 1.0).unwrap();
        for t in times(-1.0, 6.0, 70) {
            let (s, v, a) = q.sample(t);
            let (s_up, v_up, a_up) = p.sample(t);
            assert!(close(s, 3.0 - s_up, 1e-13), "t = {t}");
            assert!(close(v, -v_up, 1e-13) && close(a, -a_up, 1e-13), "t = {t}");
        }
    }

    #[test]
    fn lspb_exact_timing_and_rest_outside() {
        for (s0, s1, t_total, t_b) in [(0.0, 1.0, 1.0, 0.2), (-0.3, 0.7, 2.5, 1.25), (1.0, -2.0, 0.1, 0.01), (0.1, 0.3, 3.0, 0.7)] {
            let p = Lspb::new(s0, s1, t_total, t_b).unwrap();
            assert_eq!(p.duration(), t_total);
            let (s, v, _) = p.sample(0.0);
            assert_eq!((s, v), (s0, 0.0));
            assert_eq!(p.sample(t_total), (s1, 0.0, 0.0));
            for t in [-1e300, -1.0, -1e-12, f64::NEG_INFINITY, f64::NAN] {
                assert_eq!(p.sample(t), (s0, 0.0, 0.0), "t = {t}");
            }
            for t in [t_total + 1e-12, t_total + 1.0, 1e300, f64::INFINITY] {
                assert_eq!(p.sample(t), (s1, 0.0, 0.0), "t = {t}");
            }
        }
    }

    #[test]
    fn lspb_continuous_at_switching_instants() {
        for (s0, s1, t_total, t_b) in [(0.0, 1.0, 1.0, 0.2), (2.0, -1.0, 3.0, 0.5), (0.0, 1.0, 2.0, 1.0), (0.0, 1.0, 2.0, 0.999)] {
            let p = Lspb::new(s0, s1, t_total, t_b).unwrap();
            for instant in [0.0, t_b, t_total - t_b, t_total] {
                let (s_l, v_l, _) = p.sample(instant - 1e-9);
                let (s_r, v_r, _) = p.sample(instant + 1e-9);
                assert!(close(s_l, s_r, 1e-6), "position jumps at {instant}: {s_l} vs {s_r}");
                assert!(close(v_l, v_r, 1e-6), "velocity jumps at {instant}: {v_l} vs {v_r}");
                // Tighter: the two formulas agree at the instant itself.
                let (s_at, v_at, _) = p.sample(instant);
                assert!(close(s_at, s_l, 1e-8) && close(v_at, v_l, 1e-8 * p.acceleration().abs().max(1.0)));
            }
            // The acceleration does switch: +a, 0, -a.
            let a = p.acceleration();
            assert_eq!(p.sample(t_b * 0.5).2, a);
            assert_eq!(p.sample(t_total - t_b * 0.5).2, -a);
            if t_b < 0.5 * t_total {
                assert_eq!(p.sample(0.5 * t_total).2, 0.0);
            }
        }
    }

    #[test]
    fn lspb_velocity_and_acceleration_are_derivatives() {
        for (s0, s1, t_total, t_b) in [(0.0, 1.0, 1.0, 0.2), (2.0, -1.0, 3.0, 0.5), (0.5, 4.0, 2.0, 1.0)] {
            let p = Lspb::new(s0, s1, t_total, t_b).unwrap();
            let switches = [0.0, t_b, t_total - t_b, t_total];
            for t in times(2.0 * H, t_total - 2.0 * H, 997) {
                let (_, v, a) = p.sample(t);
                let dp = (p.sample(t + H).0 - p.sample(t - H).0) / (2.0 * H);
                // Position is C1: the central difference is within O(H |a|) even across a switch.
                assert!(close(v, dp, 1e-5 * (1.0 + p.acceleration().abs())), "t = {t}: v = {v}, ds/dt = {dp}");
                if switches.iter().all(|&w| (t - w).abs() > 2.0 * H) {
                    let dv = (p.sample(t + H).1 - p.sample(t - H).1) / (2.0 * H);
                    assert!(close(a, dv, 1e-6 * (1.0 + p.acceleration().abs())), "t = {t}: a = {a}, dv/dt = {dv}");
                }
            }
        }
    }

    #[test]
    fn lspb_hold_is_valid() {
        let p = Lspb::new(0.7, 0.7, 2.0, 0.5).unwrap();
        for t in times(-1.0, 3.0, 40) {
            assert_eq!(p.sample(t), (0.7, 0.0, 0.0));
        }
        let q = Lspb::with_max_acceleration(0.7, 0.7, 2.0, 1.0).unwrap();
        assert_eq!(q.blend_time(), 1.0);
        for t in times(-1.0, 3.0, 40) {
            assert_eq!(q.sample(t), (0.7, 0.0, 0.0));
        }
    }

    #[test]
    fn lspb_max_acceleration_uses_craigs_blend_time() {
        // s: 0 -> 1 in 2 s at a = 2: t_b = 1 - sqrt(4 * 4 - 4 * 2) / 4 = 1 - sqrt(2) / 2.
        let p = Lspb::with_max_acceleration(0.0, 1.0, 2.0, 2.0).unwrap();
        assert!(close(p.blend_time(), 1.0 - 0.5 * 2f64.sqrt(), 1e-15), "t_b = {}", p.blend_time());
        assert!(close(p.acceleration(), 2.0, 1e-14));
        assert_eq!(p.sample(2.0), (1.0, 0.0, 0.0));
        // Craig's formula verbatim on other cases, and the limit is never exceeded.
        for (s0, s1, t_total, a) in [(0.0, 1.0, 1.0, 4.5), (3.0, -2.0, 4.0, 10.0), (0.0, 0.1, 10.0, 1e3), (1.0, 2.0, 1.0, 4.0)] {
            let p = Lspb::with_max_acceleration(s0, s1, t_total, a).unwrap();
            let h = (s1 - s0).abs();
            let craig = t_total / 2.0 - (a * a * t_total * t_total - 4.0 * a * h).sqrt() / (2.0 * a);
            assert!(close(p.blend_time(), craig, 1e-12 * t_total), "{} vs {craig}", p.blend_time());
            assert!(p.acceleration().abs() <= a);
            assert!(close(p.acceleration().abs(), a, 1e-12 * a));
            for t in times(-0.5, t_total + 0.5, 500) {
                assert!(p.sample(t).2.abs() <= a);
            }
            assert_eq!(p.sample(t_total).0, s1);
        }
        // At exactly the minimum 4 h / T^2 = 4 there is no cruise phase.
        let p = Lspb::with_max_acceleration(1.0, 2.0, 1.0, 4.0).unwrap();
        assert_eq!(p.blend_time(), 0.5);
        assert_eq!(p.sample(0.5).1, 2.0);
    }

    #[test]
    fn lspb_max_acceleration_errors_when_infeasible() {
        // h = 1, T = 1: needs a >= 4; T >= 2 sqrt(1 / 3) for a = 3.
        let e = Lspb::with_max_acceleration(0.0, 1.0, 1.0, 3.0).unwrap_err();
        match e {
            Error::AccelerationTooSmall { acceleration, minimum, min_duration } => {
                assert_eq!(acceleration, 3.0);
                assert_eq!(minimum, 4.0);
                assert!(close(min_duration, 2.0 / 3f64.sqrt(), 1e-15));
            }
            other => panic!("unexpected {other:?}"),
        }
        assert!(e.to_string().contains("acceleration limit"));
        assert!(matches!(Lspb::with_max_acceleration(0.0, 1.0, 1.0, 4.0 * (1.0 - 1e-12)), Err(Error::AccelerationTooSmall { .. })));
        assert!(matches!(
            Lspb::with_max_acceleration(0.0, 1.0, 1.0, 0.0),
            Err(Error::NotPositive { parameter: Parameter::Acceleration, .. })
        ));
        assert!(matches!(
            Lspb::with_max_acceleration(0.0, 1.0, 1.0, -2.0),
            Err(Error::NotPositive { parameter: Parameter::Acceleration, .. })
        ));
        assert_eq!(Lspb::with_max_acceleration(0.0, 1.0, 1.0, f64::NAN), Err(Error::NonFinite(Parameter::Acceleration)));
        assert_eq!(Lspb::with_max_acceleration(0.0, 1.0, 1.0, f64::INFINITY), Err(Error::NonFinite(Parameter::Acceleration)));
        assert!(matches!(Lspb::with_max_acceleration(0.0, 1.0, 0.0, 5.0), Err(Error::NotPositive { parameter: Parameter::Duration, .. })));
    }

    #[test]
    fn lspb_validation_errors() {
        let not_positive_duration = |e: Result<Lspb, Error>| matches!(e, Err(Error::NotPositive { parameter: Parameter::Duration, .. }));
        assert!(not_positive_duration(Lspb::new(0.0, 1.0, 0.0, 0.1)));
        assert!(not_positive_duration(Lspb::new(0.0, 1.0, -0.0, 0.1)));
        assert!(not_positive_duration(Lspb::new(0.0, 1.0, -1.0, 0.1)));
        assert_eq!(Lspb::new(0.0, 1.0, f64::NAN, 0.1), Err(Error::NonFinite(Parameter::Duration)));
        assert_eq!(Lspb::new(0.0, 1.0, f64::INFINITY, 0.1), Err(Error::NonFinite(Parameter::Duration)));
        // Blend time too long, zero, negative, NaN.
        assert_eq!(Lspb::new(0.0, 1.0, 1.0, 0.6), Err(Error::BlendTimeOutOfRange { blend_time: 0.6, max: 0.5 }));
        assert_eq!(Lspb::new(0.0, 1.0, 1.0, 0.5000001), Err(Error::BlendTimeOutOfRange { blend_time: 0.5000001, max: 0.5 }));
        assert_eq!(Lspb::new(0.0, 1.0, 1.0, 0.0), Err(Error::BlendTimeOutOfRange { blend_time: 0.0, max: 0.5 }));
        assert_eq!(Lspb::new(0.0, 1.0, 1.0, -0.1), Err(Error::BlendTimeOutOfRange { blend_time: -0.1, max: 0.5 }));
        assert_eq!(Lspb::new(0.0, 1.0, 1.0, f64::NAN), Err(Error::NonFinite(Parameter::BlendTime)));
        assert!(Lspb::new(0.0, 1.0, 1.0, 0.5).is_ok());
        // Non-finite ends.
        assert_eq!(Lspb::new(f64::NAN, 1.0, 1.0, 0.1), Err(Error::NonFinite(Parameter::Start)));
        assert_eq!(Lspb::new(0.0, f64::NEG_INFINITY, 1.0, 0.1), Err(Error::NonFinite(Parameter::End)));
        // Overflowing distance or velocity.
        assert_eq!(Lspb::new(-f64::MAX, f64::MAX, 1.0, 0.1), Err(Error::Overflow));
        assert_eq!(Lspb::new(0.0, 1.0, 1e-310, 1e-311), Err(Error::Overflow));
        assert_eq!(Lspb::with_max_acceleration(-f64::MAX, f64::MAX, 1.0, 1.0), Err(Error::Overflow));
    }

    #[test]
    fn error_messages_name_the_parameter_and_the_fix() {
        let msg = Lspb::new(0.0, 1.0, -1.0, 0.1).unwrap_err().to_string();
        assert!(msg.contains("duration") && msg.contains("> 0"), "{msg}");
        let msg = Lspb::new(0.0, 1.0, 1.0, 0.7).unwrap_err().to_string();
        assert!(msg.contains("blend time") && msg.contains("(0, 0.5]") && msg.contains("lengthen"), "{msg}");
        let msg = Lspb::new(0.0, 1.0, f64::NAN, 0.1).unwrap_err().to_string();
        assert!(msg.contains("duration") && msg.contains("finite"), "{msg}");
        let msg = Circle::new(Vector3::zeros(), -1.0, Vector3::x(), Vector3::y()).unwrap_err().to_string();
        assert!(msg.contains("radius") && msg.contains("-1"), "{msg}");
        let msg = Circle::new(Vector3::zeros(), 1.0, Vector3::x(), Vector3::new(0.1, 1.0, 0.0).normalize()).unwrap_err().to_string();
        assert!(msg.contains("axis u") && msg.contains("axis v") && msg.contains("orthogonal"), "{msg}");
        let msg = Circle::new(Vector3::zeros(), 1.0, Vector3::x() * 2.0, Vector3::y()).unwrap_err().to_string();
        assert!(msg.contains("axis u") && msg.contains("unit length") && msg.contains("normalize"), "{msg}");
        let msg = Trajectory::new(vec![]).unwrap_err().to_string();
        assert!(msg.contains("at least one segment"), "{msg}");
    }

    // ---------------------------------------------------------------- line

    fn check_derivatives(sample: impl Fn(f64) -> State3, duration: f64, switches: &[f64], scale: f64) {
        for t in times(2.0 * H, duration - 2.0 * H, 613) {
            let (_, v, a) = sample(t);
            let (p_plus, v_plus, _) = sample(t + H);
            let (p_minus, v_minus, _) = sample(t - H);
            let dp = (p_plus - p_minus) / (2.0 * H);
            assert!(close3(&v, &dp, 1e-5 * scale), "t = {t}: v = {v:?}, dp/dt = {dp:?}");
            if switches.iter().all(|&w| (t - w).abs() > 2.0 * H) {
                let dv = (v_plus - v_minus) / (2.0 * H);
                assert!(close3(&a, &dv, 1e-5 * scale), "t = {t}: a = {a:?}, dv/dt = {dv:?}");
            }
        }
    }

    #[test]
    fn line_endpoints_exact_and_path_on_segment() {
        let p0 = Vector3::new(0.1, -0.25, 0.7);
        let p1 = Vector3::new(0.4, 0.3, 0.4);
        let line = LinearMove::new(p0, p1, 1.5, 0.3).unwrap();
        assert_eq!(line.sample(0.0).0, p0);
        assert_eq!(line.sample(-1.0), (p0, Vector3::zeros(), Vector3::zeros()));
        assert_eq!(line.sample(1.5), (p1, Vector3::zeros(), Vector3::zeros()));
        assert_eq!(line.sample(9.0), (p1, Vector3::zeros(), Vector3::zeros()));
        assert_eq!(line.sample(0.0).1, Vector3::zeros());
        let d = p1 - p0;
        let length = d.norm();
        assert!(close(line.length(), length, 1e-15));
        for t in times(0.0, 1.5, 300) {
            let (p, v, a) = line.sample(t);
            // On the line: no component orthogonal to d, and between the endpoints.
            assert!((p - p0).cross(&d).norm() / length <= 1e-12, "t = {t}");
            let lambda = (p - p0).dot(&d) / (length * length);
            assert!((-1e-12..=1.0 + 1e-12).contains(&lambda), "t = {t}");
            assert!(v.cross(&d).norm() <= 1e-12 && a.cross(&d).norm() <= 1e-12);
            // Same timing as the scalar profile on the arc length.
            let (s, s_dot, s_ddot) = Lspb::new(0.0, length, 1.5, 0.3).unwrap().sample(t);
            assert!(close(lambda * length, s, 1e-12) && close(v.norm(), s_dot.abs(), 1e-12) && close(a.norm(), s_ddot.abs(), 1e-12));
        }
        // Midpoint by symmetry; cruise speed L / (T - t_b) along d.
        assert!(close3(&line.sample(0.75).0, &((p0 + p1) / 2.0), 1e-15));
        assert!(close3(&line.sample(0.75).1, &(d / 1.2), 1e-15));
        check_derivatives(|t| line.sample(t), 1.5, &[0.0, 0.3, 1.2, 1.5], 1.0 + d.norm() / (0.3 * 1.2));
    }

    #[test]
    fn line_max_acceleration_and_hold() {
        let p0 = Vector3::new(0.0, 0.0, 0.0);
        let p1 = Vector3::new(3.0, 4.0, 0.0); // L = 5
        let line = LinearMove::with_max_acceleration(p0, p1, 2.0, 10.0).unwrap();
        // t_b = 1 - sqrt(100 * 4 - 4 * 10 * 5) / 20 = 1 - sqrt(200) / 20.
        assert!(close(line.profile().blend_time(), 1.0 - 200f64.sqrt() / 20.0, 1e-14));
        for t in times(0.0, 2.0, 400) {
            assert!(line.sample(t).2.norm() <= 10.0 * (1.0 + 1e-14));
        }
        assert!(close(line.sample(0.01).2.norm(), 10.0, 1e-12));
        assert_eq!(line.sample(2.0).0, p1);
        // Needs a >= 4 * 5 / 4 = 5 m/s^2, or T >= 2 sqrt(5 / 4).
        match LinearMove::with_max_acceleration(p0, p1, 2.0, 4.0) {
            Err(Error::AccelerationTooSmall { acceleration, minimum, min_duration }) => {
                assert_eq!(acceleration, 4.0);
                assert!(close(minimum, 5.0, 1e-14));
                assert!(close(min_duration, 2.0 * 1.25f64.sqrt(), 1e-14));
            }
            other => panic!("unexpected {other:?}"),
        }
        let hold = LinearMove::new(p1, p1, 1.0, 0.2).unwrap();
        let hold_a = LinearMove::with_max_acceleration(p1, p1, 1.0, 1.0).unwrap();
        for t in times(-1.0, 2.0, 30) {
            assert_eq!(hold.sample(t), (p1, Vector3::zeros(), Vector3::zeros()));
            assert_eq!(hold_a.sample(t), (p1, Vector3::zeros(), Vector3::zeros()));
        }
    }

    #[test]
    fn line_validation_errors() {
        let (p0, p1) = (Vector3::zeros(), Vector3::x());
        assert!(matches!(LinearMove::new(p0, p1, 0.0, 0.1), Err(Error::NotPositive { parameter: Parameter::Duration, .. })));
        assert!(matches!(LinearMove::new(p0, p1, -2.0, 0.1), Err(Error::NotPositive { parameter: Parameter::Duration, .. })));
        assert_eq!(LinearMove::new(p0, p1, f64::NAN, 0.1), Err(Error::NonFinite(Parameter::Duration)));
        assert_eq!(LinearMove::new(p0, p1, 1.0, 0.75), Err(Error::BlendTimeOutOfRange { blend_time: 0.75, max: 0.5 }));
        assert_eq!(LinearMove::new(Vector3::new(0.0, f64::NAN, 0.0), p1, 1.0, 0.1), Err(Error::NonFinite(Parameter::Start)));
        assert_eq!(LinearMove::new(p0, Vector3::new(0.0, 0.0, f64::INFINITY), 1.0, 0.1), Err(Error::NonFinite(Parameter::End)));
        assert_eq!(LinearMove::new(Vector3::x() * -f64::MAX, Vector3::x() * f64::MAX, 1.0, 0.1), Err(Error::Overflow));
        assert!(matches!(
            LinearMove::with_max_acceleration(p0, p1, 1.0, 0.0),
            Err(Error::NotPositive { parameter: Parameter::Acceleration, .. })
        ));
    }

    // ---------------------------------------------------------------- circle

    fn tilted_circle() -> Circle {
        // An orthonormal basis of a tilted plane.
        let u = Vector3::new(1.0, 2.0, 2.0) / 3.0;
        let v = Vector3::new(2.0, 1.0, -2.0) / 3.0;
        Circle::new(Vector3::new(0.3, -0.2, 0.5), 0.25, u, v).unwrap()
    }

    #[test]
    fn circle_stays_on_circle_with_exact_start() {
        let circle = tilted_circle();
        let (c, r, n) = (circle.center(), circle.radius(), circle.normal());
        for (start_angle, sweep) in [(0.3, TAU), (-1.0, -2.5), (FRAC_PI_2, 0.5), (10.0, 3.0 * TAU)] {
            let arc = CircleMove::new(circle, start_angle, sweep, 2.0, 0.5).unwrap();
            let start = c + (circle.u() * start_angle.cos() + circle.v() * start_angle.sin()) * r;
            assert!(close3(&arc.start_point(), &start, 1e-15));
            assert_eq!(arc.sample(0.0).0, arc.start_point());
            assert_eq!(arc.sample(-3.0), (arc.start_point(), Vector3::zeros(), Vector3::zeros()));
            let end = circle.point(start_angle + sweep);
            assert!(close3(&arc.sample(2.0).0, &end, 1e-12), "{:?} vs {end:?}", arc.sample(2.0).0);
            assert_eq!(arc.sample(2.0).1, Vector3::zeros());
            assert_eq!(arc.sample(5.0), (arc.end_point(), Vector3::zeros(), Vector3::zeros()));
            for t in times(0.0, 2.0, 400) {
                let (p, v, _) = arc.sample(t);
                assert!(close((p - c).norm(), r, 1e-12), "t = {t}: |p - c| = {}", (p - c).norm());
                assert!((p - c).dot(&n).abs() <= 1e-12, "out of plane at {t}");
                assert!(v.dot(&(p - c)).abs() <= 1e-12, "velocity not tangent at {t}");
                // The angle travelled matches the scalar profile.
                let phi = arc.profile().sample(t).0;
                assert!(close3(&p, &circle.point(start_angle + phi), 1e-12));
            }
        }
    }

    #[test]
    fn circle_velocity_and_acceleration_match_finite_differences() {
        let circle = tilted_circle();
        for (start_angle, sweep, t_b) in [(0.3, TAU, 0.5), (-1.0, -2.5, 1.0), (2.0, 1.0, 0.2)] {
            let arc = CircleMove::new(circle, start_angle, sweep, 2.0, t_b).unwrap();
            let (omega, alpha) = (arc.profile().cruise_velocity().abs(), arc.profile().acceleration().abs());
            let scale = 1.0 + circle.radius() * (alpha + omega * omega);
            check_derivatives(|t| arc.sample(t), 2.0, &[0.0, t_b, 2.0 - t_b, 2.0], scale);
        }
    }

    #[test]
    fn circle_acceleration_has_centripetal_and_tangential_terms() {
        // Quarter turn from angle 0 in the x-y plane about the origin, r = 2, T = 2, t_b = 0.5:
        // omega = (pi/2) / 1.5 = pi/3, alpha = omega / 0.5 = 2 pi / 3.
        let circle = Circle::new(Vector3::zeros(), 2.0, Vector3::x(), Vector3::y()).unwrap();
        let arc = CircleMove::new(circle, 0.0, FRAC_PI_2, 2.0, 0.5).unwrap();
        let omega = core::f64::consts::PI / 3.0;
        assert!(close(arc.profile().cruise_velocity(), omega, 1e-15));
        // Cruise (t = 1, the half-way angle pi/4): purely centripetal, omega^2 r towards the centre.
        let (p, v, a) = arc.sample(1.0);
        let radial = Vector3::new(1.0, 1.0, 0.0) / 2f64.sqrt();
        assert!(close3(&p, &(radial * 2.0), 1e-15));
        assert!(close3(&v, &(Vector3::new(-1.0, 1.0, 0.0) / 2f64.sqrt() * 2.0 * omega), 1e-14));
        assert!(close3(&a, &(-radial * 2.0 * omega * omega), 1e-14));
        // At t = 0: at rest, tangential r alpha along +y, no centripetal term.
        let (p, v, a) = arc.sample(0.0);
        assert_eq!(p, Vector3::new(2.0, 0.0, 0.0));
        assert_eq!(v, Vector3::zeros());
        assert!(close3(&a, &Vector3::new(0.0, 2.0 * 2.0 * omega / 1.0, 0.0), 1e-14));
        // Ends exactly at (0, 2, 0) up to sin/cos rounding.
        assert!(close3(&arc.end_point(), &Vector3::new(0.0, 2.0, 0.0), 1e-15));
        // Max angular acceleration: alpha = 2 pi / 3 gives the same profile.
        let limited = CircleMove::with_max_angular_acceleration(circle, 0.0, FRAC_PI_2, 2.0, 2.0 * omega).unwrap();
        assert!(close(limited.profile().blend_time(), 0.5, 1e-14));
        assert!(matches!(
            CircleMove::with_max_angular_acceleration(circle, 0.0, FRAC_PI_2, 2.0, 0.1),
            Err(Error::AccelerationTooSmall { .. })
        ));
    }

    #[test]
    fn circle_through_point_starts_there_and_turns_about_the_normal() {
        let center = Vector3::new(0.4, 0.1, 0.4);
        let point = Vector3::new(0.4, 0.3, 0.4);
        let circle = Circle::through_point(center, point, Vector3::z()).unwrap();
        assert!(close(circle.radius(), 0.2, 1e-16));
        let arc = CircleMove::new(circle, 0.0, FRAC_PI_2, 1.0, 0.25).unwrap();
        assert!(close3(&arc.start_point(), &point, 1e-16));
        // Counter-clockwise about +z from +y goes to -x.
        assert!(close3(&arc.end_point(), &Vector3::new(0.2, 0.1, 0.4), 1e-15));
        assert!(close3(&circle.normal(), &Vector3::z(), 1e-15));
    }

    #[test]
    fn circle_validation_errors() {
        let c = Vector3::new(0.4, 0.1, 0.4);
        let (x, y) = (Vector3::x(), Vector3::y());
        assert_eq!(Circle::new(c, -0.2, x, y), Err(Error::NotPositive { parameter: Parameter::Radius, value: -0.2 }));
        assert_eq!(Circle::new(c, 0.0, x, y), Err(Error::NotPositive { parameter: Parameter::Radius, value: 0.0 }));
        assert_eq!(Circle::new(c, f64::NAN, x, y), Err(Error::NonFinite(Parameter::Radius)));
        assert_eq!(Circle::new(Vector3::new(f64::NAN, 0.0, 0.0), 0.2, x, y), Err(Error::NonFinite(Parameter::Center)));
        assert_eq!(Circle::new(c, 0.2, Vector3::new(f64::NAN, 0.0, 0.0), y), Err(Error::NonFinite(Parameter::AxisU)));
        assert_eq!(Circle::new(c, 0.2, x, Vector3::new(0.0, f64::INFINITY, 0.0)), Err(Error::NonFinite(Parameter::AxisV)));
        // Not unit.
        assert!(matches!(Circle::new(c, 0.2, x * (1.0 + 1e-8), y), Err(Error::NotUnit { parameter: Parameter::AxisU, .. })));
        assert!(matches!(Circle::new(c, 0.2, x, y * 0.5), Err(Error::NotUnit { parameter: Parameter::AxisV, norm }) if norm == 0.5));
        assert!(matches!(Circle::new(c, 0.2, Vector3::zeros(), y), Err(Error::NotUnit { parameter: Parameter::AxisU, .. })));
        // Not orthogonal: 1e-8 off is rejected, 1e-10 off is accepted and re-orthonormalized.
        let skew = Vector3::new(1e-8, 1.0, 0.0).normalize();
        assert!(matches!(
            Circle::new(c, 0.2, x, skew),
            Err(Error::NotOrthogonal { first: Parameter::AxisU, second: Parameter::AxisV, cosine }) if close(cosine, 1e-8, 1e-15)
        ));
        assert!(matches!(Circle::new(c, 0.2, x, x), Err(Error::NotOrthogonal { .. })));
        let nearly = Circle::new(c, 0.2, x * (1.0 + 1e-10), Vector3::new(1e-10, 1.0 + 5e-10, 0.0)).unwrap();
        assert!(nearly.u().dot(&nearly.v()).abs() <= 1e-16);
        assert!(close(nearly.u().norm(), 1.0, 1e-15) && close(nearly.v().norm(), 1.0, 1e-15));
        // through_point.
        assert!(matches!(
            Circle::through_point(c, c + y * 0.2, Vector3::z() * 2.0),
            Err(Error::NotUnit { parameter: Parameter::Normal, .. })
        ));
        assert!(matches!(
            Circle::through_point(c, c + Vector3::new(0.0, 0.2, 0.01), Vector3::z()),
            Err(Error::NotOrthogonal { first: Parameter::Normal, second: Parameter::Point, .. })
        ));
        assert_eq!(Circle::through_point(c, c, Vector3::z()), Err(Error::NotPositive { parameter: Parameter::Radius, value: 0.0 }));
        assert_eq!(Circle::through_point(c, Vector3::new(0.0, f64::NAN, 0.0), Vector3::z()), Err(Error::NonFinite(Parameter::Point)));
        // CircleMove parameters.
        let circle = Circle::new(c, 0.2, x, y).unwrap();
        assert!(matches!(CircleMove::new(circle, 0.0, TAU, 0.0, 0.1), Err(Error::NotPositive { parameter: Parameter::Duration, .. })));
        assert!(matches!(CircleMove::new(circle, 0.0, TAU, -1.0, 0.1), Err(Error::NotPositive { parameter: Parameter::Duration, .. })));
        assert_eq!(CircleMove::new(circle, 0.0, TAU, f64::NAN, 0.1), Err(Error::NonFinite(Parameter::Duration)));
        assert_eq!(CircleMove::new(circle, 0.0, TAU, 2.0, 1.5), Err(Error::BlendTimeOutOfRange { blend_time: 1.5, max: 1.0 }));
        assert_eq!(CircleMove::new(circle, f64::NAN, TAU, 2.0, 0.4), Err(Error::NonFinite(Parameter::StartAngle)));
        assert_eq!(CircleMove::new(circle, 0.0, f64::INFINITY, 2.0, 0.4), Err(Error::NonFinite(Parameter::Sweep)));
        // A zero sweep is a hold at the start point.
        let hold = CircleMove::new(circle, 1.0, 0.0, 2.0, 0.4).unwrap();
        assert_eq!(hold.sample(1.0), (hold.start_point(), Vector3::zeros(), Vector3::zeros()));
        // Overflowing centripetal acceleration.
        let huge = Circle::new(Vector3::zeros(), 1e300, x, y).unwrap();
        assert_eq!(CircleMove::new(huge, 0.0, 1e10, 1.0, 0.5), Err(Error::Overflow));
    }

    // ---------------------------------------------------------------- trajectory

    #[test]
    fn paper_trajectory() {
        let start = Vector3::new(0.6, -0.1, 0.55);
        let traj = Trajectory::paper_section_4_1(start).unwrap();
        assert_eq!(traj.duration(), 3.0);
        assert_eq!(traj.segments().len(), 2);
        assert_eq!(traj.segment_starts(), &[0.0, 1.0]);
        let corner = Vector3::new(0.4, 0.3, 0.4);
        let center = Vector3::new(0.4, 0.1, 0.4);
        // Documented blend times: 0.2 of each duration.
        match traj.segments() {
            [Segment::Line(line), Segment::Circle(turn)] => {
                assert_eq!(line.profile().blend_time(), 0.2);
                assert_eq!(turn.profile().blend_time(), 0.4);
                assert_eq!(turn.sweep(), TAU);
                assert_eq!(turn.start_angle(), FRAC_PI_2);
            }
            other => panic!("unexpected segments {other:?}"),
        }
        // Start, corner, end.
        assert_eq!(traj.sample(0.0).0, start);
        assert_eq!(traj.sample(-1.0), (start, Vector3::zeros(), Vector3::zeros()));
        assert_eq!(traj.sample(f64::NAN), (start, Vector3::zeros(), Vector3::zeros()));
        let (p, v, _) = traj.sample(1.0);
        assert!(close3(&p, &corner, 1e-15) && v == Vector3::zeros());
        let (p, v, a) = traj.sample(3.0);
        assert!(close3(&p, &corner, 1e-12), "end {p:?}");
        assert_eq!((v, a), (Vector3::zeros(), Vector3::zeros()));
        assert!(close3(&traj.end_point(), &corner, 1e-12));
        for t in [3.0 + 1e-12, 4.0, 1e9, f64::INFINITY] {
            assert_eq!(traj.sample(t), traj.sample(3.0));
        }
        // Continuity at the junction t = 1 s and inside each segment.
        for instant in [0.2, 0.8, 1.0, 1.4, 2.6, 3.0] {
            let (p_l, v_l, _) = traj.sample(instant - 1e-9);
            let (p_r, v_r, _) = traj.sample(instant + 1e-9);
            assert!(close3(&p_l, &p_r, 1e-6) && close3(&v_l, &v_r, 1e-6), "jump at {instant}");
        }
        // The line part is the straight line; halfway through the turn (t = 2 s) the arm is
        // diametrically opposite the corner.
        assert!(close3(&traj.sample(0.5).0, &((start + corner) / 2.0), 1e-15));
        assert!(close3(&traj.sample(2.0).0, &Vector3::new(0.4, -0.1, 0.4), 1e-12), "{:?}", traj.sample(2.0).0);
        // The turn stays on the circle in the plane z = 0.4.
        let mut peak_speed: f64 = 0.0;
        let mut peak_acceleration: f64 = 0.0;
        for t in times(1.0, 3.0, 2000) {
            let (p, v, a) = traj.sample(t);
            assert!(close((p - center).norm(), 0.2, 1e-12) && close(p.z, 0.4, 1e-15), "t = {t}");
            peak_speed = peak_speed.max(v.norm());
            peak_acceleration = peak_acceleration.max(a.norm());
        }
        // The documented peaks: 0.2 * 2 pi / 1.6 m/s and |(r alpha, r omega^2)| at the blend end.
        let omega = TAU / 1.6;
        assert!(close(peak_speed, 0.2 * omega, 1e-12), "{peak_speed}");
        let documented_peak = 0.2 * ((omega / 0.4).powi(2) + omega.powi(4)).sqrt();
        assert!(close(documented_peak, 3.656, 1e-3), "{documented_peak}");
        assert!(peak_acceleration <= documented_peak * (1.0 + 1e-12), "{peak_acceleration}");
        assert!(close(traj.sample(1.4 - 1e-9).2.norm(), documented_peak, 1e-6));
        assert!(close(traj.sample(2.6).2.norm(), documented_peak, 1e-12));
        check_derivatives(|t| traj.sample(t), 3.0, &[0.0, 0.2, 0.8, 1.0, 1.4, 2.6, 3.0], 10.0);
    }

    #[test]
    fn paper_trajectory_from_the_corner_and_bad_starts() {
        // Already at the corner: the line is a 1 s hold.
        let traj = Trajectory::paper_section_4_1(Vector3::new(0.4, 0.3, 0.4)).unwrap();
        assert_eq!(traj.sample(0.5), (Vector3::new(0.4, 0.3, 0.4), Vector3::zeros(), Vector3::zeros()));
        assert_eq!(Trajectory::paper_section_4_1(Vector3::new(f64::NAN, 0.0, 0.0)), Err(Error::NonFinite(Parameter::Start)));
        assert_eq!(Trajectory::paper_section_4_1(Vector3::new(f64::MAX, 0.0, 0.0)), Err(Error::Overflow));
    }

    #[test]
    fn trajectory_rejects_gaps_and_empty_lists() {
        let a = LinearMove::new(Vector3::zeros(), Vector3::x(), 1.0, 0.2).unwrap();
        let b = LinearMove::new(Vector3::x() + Vector3::y() * 1e-3, Vector3::y(), 1.0, 0.2).unwrap();
        match Trajectory::new(vec![a.into(), b.into()]) {
            Err(Error::Discontinuous { segment, gap }) => {
                assert_eq!(segment, 1);
                assert!(close(gap, 1e-3, 1e-15));
            }
            other => panic!("unexpected {other:?}"),
        }
        assert_eq!(Trajectory::new(vec![]), Err(Error::NoSegments));
        // A circle that does not start at the line's end (angle 0 instead of +90 degrees).
        let line = LinearMove::new(Vector3::zeros(), Trajectory::PAPER_LINE_END, 1.0, 0.2).unwrap();
        let circle = Circle::new(Trajectory::PAPER_CIRCLE_CENTER, 0.2, Vector3::x(), Vector3::y()).unwrap();
        let wrong = CircleMove::new(circle, 0.0, TAU, 2.0, 0.4).unwrap();
        assert!(matches!(Trajectory::new(vec![line.into(), wrong.into()]), Err(Error::Discontinuous { segment: 1, .. })));
        // Total duration overflow.
        let long = LinearMove::new(Vector3::x(), Vector3::x(), f64::MAX, 1.0).unwrap();
        assert_eq!(Trajectory::new(vec![long.into(), long.into()]), Err(Error::Overflow));
    }

    #[test]
    fn trajectory_of_three_segments_picks_the_right_one() {
        let p0 = Vector3::zeros();
        let p1 = Vector3::new(1.0, 0.0, 0.0);
        let l1 = LinearMove::new(p0, p1, 0.5, 0.1).unwrap();
        let circle = Circle::through_point(Vector3::new(1.0, 1.0, 0.0), p1, Vector3::x()).unwrap();
        let turn = CircleMove::new(circle, 0.0, -core::f64::consts::PI, 1.25, 0.3).unwrap();
        let l2 = LinearMove::new(turn.end_point(), p0, 0.75, 0.2).unwrap();
        let traj = Trajectory::new(vec![l1.into(), turn.into(), l2.into()]).unwrap();
        assert_eq!(traj.duration(), 2.5);
        assert_eq!(traj.segment_starts(), &[0.0, 0.5, 1.75]);
        for (t, index) in [(-1.0, 0), (0.0, 0), (0.49, 0), (0.5, 1), (1.7, 1), (1.75, 2), (2.5, 2), (7.0, 2)] {
            assert_eq!(traj.segment_index(t), index, "t = {t}");
        }
        assert_eq!(traj.sample(0.3), l1.sample(0.3));
        assert_eq!(traj.sample(1.0), turn.sample(0.5));
        assert_eq!(traj.sample(2.0), l2.sample(0.25));
        assert_eq!(traj.sample(2.5), (p0, Vector3::zeros(), Vector3::zeros()));
        for instant in [0.5, 1.75] {
            let (p_l, v_l, _) = traj.sample(instant - 1e-9);
            let (p_r, v_r, _) = traj.sample(instant + 1e-9);
            assert!(close3(&p_l, &p_r, 1e-6) && close3(&v_l, &v_r, 1e-6), "jump at {instant}");
        }
    }

    /// Random and extreme parameters never panic, and every motion that constructs samples to
    /// finite values at every time, including NaN and the infinities.
    #[test]
    fn no_panic_no_nan_on_any_input() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        const SPECIAL: [f64; 16] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            2.0,
            1e-300,
            5e-324,
            1e300,
            f64::MAX,
            -f64::MAX,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            1e-9,
        ];
        let mut value = move || {
            let r = next();
            if r % 3 == 0 { SPECIAL[(r >> 8) as usize % SPECIAL.len()] } else { ((r >> 11) as f64 / (1u64 << 53) as f64) * 8.0 - 4.0 }
        };
        let times = [f64::NAN, f64::NEG_INFINITY, -1.0, 0.0, 1e-12, 0.3, 1.0, 2.5, 1e9, f64::INFINITY];
        let (mut built, mut rejected) = (0, 0);
        for _ in 0..20_000 {
            let (s0, s1, t_total, t_b, acc) = (value(), value(), value(), value(), value());
            let vector = |a: f64, b: f64, c: f64| Vector3::new(a, b, c);
            let p0 = vector(value(), value(), value());
            let p1 = vector(value(), value(), value());
            let (u, v) = (vector(value(), value(), value()), vector(value(), value(), value()));
            let radius = value();
            let mut motions: Vec<Result<Segment, Error>> = Vec::new();
            for profile in [Lspb::new(s0, s1, t_total, t_b), Lspb::with_max_acceleration(s0, s1, t_total, acc)] {
                match profile {
                    Ok(p) => {
                        built += 1;
                        for t in times.into_iter().chain([p.blend_time(), p.duration() - p.blend_time(), p.duration()]) {
                            let (s, sd, sdd) = p.sample(t);
                            assert!(s.is_finite() && sd.is_finite() && sdd.is_finite(), "{p:?} at {t}");
                        }
                    }
                    Err(e) => {
                        rejected += 1;
                        assert!(!e.to_string().is_empty());
                    }
                }
            }
            motions.push(LinearMove::new(p0, p1, t_total, t_b).map(Segment::from));
            motions.push(LinearMove::with_max_acceleration(p0, p1, t_total, acc).map(Segment::from));
            // Random axes are rarely orthonormal: also try the exact basis.
            for (cu, cv) in [(u, v), (Vector3::x(), Vector3::y())] {
                if let Ok(circle) = Circle::new(p0, radius, cu, cv) {
                    motions.push(CircleMove::new(circle, s0, s1, t_total, t_b).map(Segment::from));
                    motions.push(CircleMove::with_max_angular_acceleration(circle, s0, s1, t_total, acc).map(Segment::from));
                }
            }
            if let Ok(circle) = Circle::through_point(p1, p0, Vector3::z()) {
                motions.push(CircleMove::new(circle, 0.0, s1, t_total, t_b).map(Segment::from));
            }
            for motion in motions {
                match motion {
                    Ok(segment) => {
                        built += 1;
                        for t in times.into_iter().chain([segment.duration()]) {
                            assert!(all_finite(&segment.sample(t)), "{segment:?} at {t}");
                        }
                        if let Ok(traj) = Trajectory::new(vec![segment, segment]) {
                            for t in times.into_iter().chain([traj.duration(), 0.5 * traj.duration()]) {
                                assert!(all_finite(&traj.sample(t)), "{traj:?} at {t}");
                            }
                        }
                        if let Ok(traj) = Trajectory::paper_section_4_1(segment.end_point()) {
                            assert!(all_finite(&traj.sample(value())));
                        }
                    }
                    Err(e) => {
                        rejected += 1;
                        assert!(!e.to_string().is_empty());
                    }
                }
            }
        }
        // Both outcomes are exercised.
        assert!(built > 1000 && rejected > 1000, "built {built}, rejected {rejected}");
    }
}
