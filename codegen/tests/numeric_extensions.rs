//! The numeric reference's articulated-body algorithm, dynamics derivatives and torque regressor,
//! each against an independent computation: ABA against CRBA + Cholesky, the derivatives against
//! central finite differences, the regressor against the RNEA (its columns one by one are checked
//! in the module's unit tests, which can set a single parameter).
//!
//! Only the numeric reference is needed: run with
//! `cargo test -p codegen --no-default-features --release --test numeric_extensions`.
//! Every table of the repository is checked: every `robots/*.toml` and `robots/*.urdf` and
//! `js10-dynamics/js10.toml` (the directory is listed, so a new table is covered).

use codegen::model::{JointKind, Robot};
use codegen::numeric::regressor::Regressor;
use codegen::numeric::{Matrix, Model, Vector};
use codegen::parameters::{LinkParameter, PER_LINK, value as parameter_value};
mod common;

use common::{amax, assert_close, model, random_state, tables, uniform};
use rand::SeedableRng;
use rand::rngs::SmallRng;

/// Random states per table and check.
const STATES: usize = 200;

// ---------------------------------------------------------------------------------------------
// Articulated-body algorithm

/// ABA against CRBA + Cholesky. Both solve `A qdd = tau - b - g` with A's conditioning, so the
/// scale is |qdd| plus what round-off in the right-hand side becomes through A^-1.
fn check_aba<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(21);
    for k in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        // Half the torques are what a motion needs, half are arbitrary.
        let tau = if k % 2 == 0 { m.rnea(&q, &qd, &qdd) } else { uniform::<N>(&mut rng, -20.0, 20.0) };
        let expected = m.forward_dynamics(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let actual = m.aba(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at q = {q:?}"));
        let what = format!("{name}: aba vs crba + cholesky at q = {q:?}, qd = {qd:?}, tau = {tau:?}");
        assert_close(&what, actual.as_slice(), expected.as_slice(), 1e-12, amax(expected.as_slice()).max(1.0));
    }
}

#[test]
fn aba_matches_crba_cholesky() {
    on_every_table!(check_aba);
}

/// The fleet has revolute and prismatic joints, so both kinds are covered above.
#[test]
fn fleet_has_both_joint_kinds() {
    let kinds: Vec<JointKind> = tables().iter().flat_map(|(_, r)| r.joints.iter().map(|j| j.kind)).collect();
    assert!(kinds.contains(&JointKind::Revolute) && kinds.contains(&JointKind::Prismatic));
}

// ---------------------------------------------------------------------------------------------
// Derivatives of inverse and forward dynamics

/// Step of the central differences. Truncation is ~h^2 |f'''| (1e-12 here), round-off
/// ~1e-16 |f| / h (1e-10 |f|), so 1e-6 of the scale leaves margin for third derivatives and
/// A's conditioning, yet an error in one term of a derivative (order 1 of the scale) fails.
const H: f64 = 1e-6;
const FD_TOLERANCE: f64 = 1e-6;

fn unit<const N: usize>(i: usize) -> Vector<N> {
    let mut e = Vector::<N>::zeros();
    e[i] = 1.0;
    e
}

/// The central-difference Jacobian of `f` at `x`, column k for `x_k`.
fn central_difference<const N: usize>(x: &Vector<N>, f: impl Fn(&Vector<N>) -> Vector<N>) -> Matrix<N> {
    let mut jac = Matrix::<N>::zeros();
    for k in 0..N {
        let step = unit::<N>(k) * H;
        jac.set_column(k, &((f(&(x + step)) - f(&(x - step))) / (2.0 * H)));
    }
    jac
}

fn check_rnea_derivatives<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(31);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        let (dtau_dq, dtau_dqd) = m.rnea_derivatives(&q, &qd, &qdd);
        let fd_q = central_difference(&q, |q| m.rnea(q, &qd, &qdd));
        let fd_qd = central_difference(&qd, |qd| m.rnea(&q, qd, &qdd));
        let scale = fd_q.amax().max(fd_qd.amax()).max(m.rnea(&q, &qd, &qdd).amax()).max(1.0);
        let at = format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        assert_close(&format!("{name}: dtau/dq at {at}"), dtau_dq.as_slice(), fd_q.as_slice(), FD_TOLERANCE, scale);
        assert_close(&format!("{name}: dtau/dqd at {at}"), dtau_dqd.as_slice(), fd_qd.as_slice(), FD_TOLERANCE, scale);
    }
}

/// Identities that hold exactly: b is quadratic in qd, so `(dtau/dqd) qd = 2 b` and
/// `dtau/dqd = 0` at rest; at rest `dtau/dq = dg/dq`, the Hessian of the potential energy, is
/// symmetric; qdd enters linearly, so `dtau/dq` at `qd = 0` is `dg/dq + dA/dq qdd`.
fn check_rnea_derivative_identities<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(32);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        let at = format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        let (_, dtau_dqd) = m.rnea_derivatives(&q, &qd, &qdd);
        let bias = m.bias(&q, &qd);
        let euler = dtau_dqd * qd;
        assert_close(
            &format!("{name}: (dtau/dqd) qd vs 2 b at {at}"),
            euler.as_slice(),
            (2.0 * bias).as_slice(),
            1e-12,
            bias.amax().max(1.0),
        );

        let zero = Vector::<N>::zeros();
        let (_, at_rest) = m.rnea_derivatives(&q, &zero, &qdd);
        assert!(at_rest.iter().all(|x| x.abs() <= 1e-12), "{name}: dtau/dqd at qd = 0 is {at_rest} at {at}");

        let (hessian, _) = m.rnea_derivatives(&q, &zero, &zero);
        let what = format!("{name}: dg/dq symmetric at {at}");
        assert_close(&what, hessian.as_slice(), hessian.transpose().as_slice(), 1e-12, hessian.amax().max(1.0));
        // The gravity part of dtau/dq does not depend on qd or qdd: the rest is dA/dq qdd and db/dq.
        let (without_gravity, _) = m.rnea_derivatives(&q, &zero, &qdd);
        let (gravity_free, _) =
            Model::<N>::new(&Robot { gravity: nalgebra::Vector3::zeros(), ..robot.clone() }).unwrap().rnea_derivatives(&q, &zero, &qdd);
        let what = format!("{name}: dtau/dq = dg/dq + d(A qdd)/dq at {at}");
        assert_close(&what, without_gravity.as_slice(), (hessian + gravity_free).as_slice(), 1e-12, without_gravity.amax().max(1.0));
    }
}

fn check_forward_dynamics_derivatives<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let mut rng = SmallRng::seed_from_u64(33);
    for _ in 0..STATES {
        let (q, qd, _) = random_state::<N>(robot, &mut rng);
        let tau = uniform::<N>(&mut rng, -20.0, 20.0);
        let at = format!("q = {q:?}, qd = {qd:?}, tau = {tau:?}");
        let fd = |q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>| {
            m.forward_dynamics(q, qd, tau).unwrap_or_else(|e| panic!("{name}: {e} at {at}"))
        };
        let (dq, dqd, dtau) = m.forward_dynamics_derivatives(&q, &qd, &tau).unwrap_or_else(|e| panic!("{name}: {e} at {at}"));
        let fd_q = central_difference(&q, |q| fd(q, &qd, &tau));
        let fd_qd = central_difference(&qd, |qd| fd(&q, qd, &tau));
        let fd_tau = central_difference(&tau, |tau| fd(&q, &qd, tau));
        let scale = fd_q.amax().max(fd_qd.amax()).max(fd_tau.amax()).max(fd(&q, &qd, &tau).amax()).max(1.0);
        assert_close(&format!("{name}: dqdd/dq at {at}"), dq.as_slice(), fd_q.as_slice(), FD_TOLERANCE, scale);
        assert_close(&format!("{name}: dqdd/dqd at {at}"), dqd.as_slice(), fd_qd.as_slice(), FD_TOLERANCE, scale);
        assert_close(&format!("{name}: dqdd/dtau at {at}"), dtau.as_slice(), fd_tau.as_slice(), FD_TOLERANCE, scale);
        // And exactly (no differences): dqdd/dtau A = 1.
        let identity = dtau * m.mass_matrix(&q);
        assert_close(&format!("{name}: dqdd/dtau A at {at}"), identity.as_slice(), Matrix::<N>::identity().as_slice(), 1e-10, 1.0);
    }
}

#[test]
fn rnea_derivatives_match_finite_differences() {
    on_every_table!(check_rnea_derivatives);
}

#[test]
fn rnea_derivatives_satisfy_identities() {
    on_every_table!(check_rnea_derivative_identities);
}

#[test]
fn forward_dynamics_derivatives_match_finite_differences() {
    on_every_table!(check_forward_dynamics_derivatives);
}

// ---------------------------------------------------------------------------------------------
// Joint-torque regressor

/// The table's standard parameters, by `parameter_value` (the generator's definition).
fn standard_parameters<const N: usize>(robot: &Robot) -> [[f64; PER_LINK]; N] {
    std::array::from_fn(|link| LinkParameter::ALL.map(|p| parameter_value(robot, link, p)))
}

fn check_regressor<const N: usize>(name: &str, robot: &Robot) {
    let m = model::<N>(name, robot);
    let p = standard_parameters::<N>(robot);
    assert_eq!(Regressor::<N>::parameters(robot).unwrap(), p, "{name}: Regressor::parameters");
    let mut rng = SmallRng::seed_from_u64(51);
    for _ in 0..STATES {
        let (q, qd, qdd) = random_state::<N>(robot, &mut rng);
        let y = m.torque_regressor(&q, &qd, &qdd);
        let expected = m.rnea(&q, &qd, &qdd);
        let at = format!("q = {q:?}, qd = {qd:?}, qdd = {qdd:?}");
        assert_close(
            &format!("{name}: Y p vs rnea at {at}"),
            y.torques(&p).as_slice(),
            expected.as_slice(),
            1e-12,
            expected.amax().max(1.0),
        );
        // A link loads only the joints before it.
        for joint in 0..N {
            for link in 0..joint {
                assert!(y.columns[joint][link].iter().all(|&c| c == 0.0), "{name}: joint {joint} sees link {link} at {at}");
            }
        }
    }
}

#[test]
fn regressor_times_parameters_is_rnea() {
    on_every_table!(check_regressor);
}
