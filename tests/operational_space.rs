//! The operational-space dynamics (Lambda, mu, p; paper eqs. 9-11) on the generated code of the
//! JS-10 and of fleet robots, against a direct dense computation with explicit inverses, and at
//! the JS-10's wrist singularity `q = 0`.

#[path = "../benches/common/mod.rs"]
mod bench_states;
mod common;

use codegen::model::{JointKind, Robot};
use codegen::numeric::Model;
use common::load;
use controller::operational_space::Input;
use controller::{Conditioning, CycleState, Error, Js10, Regularization, RobotDynamics, TaskDynamics, TaskRows};
use js10_sim::Numeric;
use nalgebra::{DMatrix, DVector, SVector};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};

controller::generated_robot!(
    /// The 7-joint LBR: J is 6 x 7, so Jbar^T is not J^-T.
    struct Lbr7 for js10::fleet::lbr7
);
controller::generated_robot!(struct Puma560 for js10::fleet::puma560_akb);

const REG: Regularization = Regularization::DEFAULT;
/// Well-conditioned states: both computations lose about `cond * EPSILON`.
const TOLERANCE: f64 = 1e-9;
const WELL_CONDITIONED: f64 = 1e3;

/// Lambda, mu, p and Jbar^T by the textbook formulas, with explicit dense inverses.
struct Dense {
    lambda: DMatrix<f64>,
    mu: DVector<f64>,
    p: DVector<f64>,
    jbar_t: DMatrix<f64>,
    /// 2-norm condition number of J A^-1 J^T.
    condition: f64,
}

fn dense<const N: usize, const M: usize>(s: &CycleState<N>, rows: &TaskRows<M>) -> Dense {
    let (j, jdq) = rows.select(s);
    let a = DMatrix::from_column_slice(N, N, s.mass_matrix.as_slice());
    let j = DMatrix::from_column_slice(M, N, j.as_slice());
    let a_inv = a.try_inverse().unwrap();
    let s_mat = &j * &a_inv * j.transpose();
    let sv = s_mat.clone().singular_values();
    let condition = sv.max() / sv.min();
    let lambda = s_mat.try_inverse().unwrap();
    let jbar_t = &lambda * &j * &a_inv;
    let b = DVector::from_column_slice(s.bias.as_slice());
    let g = DVector::from_column_slice(s.gravity.as_slice());
    let mu = &jbar_t * b - &lambda * DVector::from_column_slice(jdq.as_slice());
    let p = &jbar_t * g;
    Dense { lambda, mu, p, jbar_t, condition }
}

/// `|x - reference| <= TOLERANCE * |reference|` in the max norm, with `scale` as a floor for
/// quantities that can be near zero (mu at small velocities).
fn close(what: &str, x: &[f64], reference: &[f64], scale: f64) {
    assert_eq!(x.len(), reference.len(), "{what}");
    let size = reference.iter().fold(scale, |m, r| m.max(r.abs()));
    let error = x.iter().zip(reference).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
    assert!(error <= TOLERANCE * size, "{what}: error {error:e} relative to {size:e}");
}

fn random_state<const N: usize>(robot: &Robot, rng: &mut SmallRng) -> (SVector<f64, N>, SVector<f64, N>) {
    let q = SVector::from_fn(|i, _| match (robot.joints[i].kind, robot.joints[i].limits.position) {
        (_, Some([lo, hi])) => rng.gen_range(lo..=hi),
        (JointKind::Revolute, None) => rng.gen_range(-std::f64::consts::PI..std::f64::consts::PI),
        (JointKind::Prismatic, None) => rng.gen_range(0.0..0.3),
    });
    (q, SVector::from_fn(|_, _| rng.gen_range(-2.0..2.0)))
}

/// At random well-conditioned states: the generated path agrees with the dense formulas and with
/// the numeric reference through the same code, and Lambda J A^-1 J^T = I. Returns how many
/// states were well conditioned.
fn check_random_states<const N: usize>(name: &str, generated: &impl RobotDynamics<N>, table: &str) -> usize {
    let robot = load(table);
    let numeric = Numeric { model: Model::<N>::new(&robot).unwrap() };
    let mut rng = SmallRng::seed_from_u64(0x6f70_7370);
    let mut checked = 0;
    for _ in 0..2000 {
        let (q, qd) = random_state::<N>(&robot, &mut rng);
        let state = generated.cycle(&q, &qd);
        let reference = dense(&state, &TaskRows::FULL);
        if reference.condition > WELL_CONDITIONED {
            continue;
        }
        checked += 1;
        let t = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG).unwrap();
        assert!(t.conditioning.is_regular(), "{name} at {q}: {}", t.conditioning);
        let force_scale = reference.jbar_t.norm() * state.gravity.norm();
        close(&format!("{name} Lambda"), t.lambda.as_slice(), reference.lambda.as_slice(), 0.0);
        close(&format!("{name} Jbar^T"), t.jbar_t().as_slice(), reference.jbar_t.as_slice(), 0.0);
        close(&format!("{name} mu"), t.mu.as_slice(), reference.mu.as_slice(), force_scale);
        close(&format!("{name} p"), t.p.as_slice(), reference.p.as_slice(), 0.0);

        // Lambda inverts J A^-1 J^T: compare with I in the scale of 1.
        let a_inv_jt = state.mass_matrix.cholesky().unwrap().solve(&state.jacobian.transpose());
        let identity = t.lambda * state.jacobian * a_inv_jt;
        close(&format!("{name} Lambda J A^-1 J^T"), identity.as_slice(), nalgebra::Matrix6::<f64>::identity().as_slice(), 1.0);

        let n = TaskDynamics::from_cycle(&numeric.cycle(&q, &qd), &TaskRows::FULL, &REG).unwrap();
        close(&format!("{name} numeric Lambda"), n.lambda.as_slice(), t.lambda.as_slice(), 0.0);
        close(&format!("{name} numeric mu"), n.mu.as_slice(), t.mu.as_slice(), force_scale);
        close(&format!("{name} numeric p"), n.p.as_slice(), t.p.as_slice(), 0.0);
    }
    checked
}

#[test]
fn js10_matches_dense_formulas_at_well_conditioned_states() {
    let checked = check_random_states::<6>("js10", &Js10::default(), "js10-dynamics/js10.toml");
    assert!(checked >= 500, "only {checked} well-conditioned states");
}

#[test]
fn fleet_robots_match_dense_formulas_at_well_conditioned_states() {
    let checked = check_random_states::<7>("lbr7", &Lbr7::default(), "robots/lbr7.toml");
    assert!(checked >= 500, "lbr7: only {checked} well-conditioned states");
    let checked = check_random_states::<6>("puma560-akb", &Puma560::default(), "robots/puma560-akb.toml");
    assert!(checked >= 200, "puma560-akb: only {checked} well-conditioned states");
}

/// The benchmarks' states keep the JS-10 away from its singularities, as other libraries'
/// harnesses do: every one of them runs the step's regular path, none the damped one.
#[test]
fn benchmark_states_are_regular() {
    let robot = Js10::default();
    for (i, s) in bench_states::states().iter().enumerate() {
        let state = robot.cycle(&s.q.into(), &s.qd.into());
        let task = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG).unwrap();
        assert!(task.conditioning.is_regular(), "benchmark state {i} (q = {:?}): {}", s.q, task.conditioning);
    }
}

const QD: [f64; 6] = [0.3, -0.2, 0.5, -0.1, 0.4, -0.6];

fn js10_state(q: [f64; 6]) -> CycleState<6> {
    Js10::default().cycle(&q.into(), &QD.into())
}

fn all_finite<const M: usize, const N: usize>(t: &TaskDynamics<M, N>) -> bool {
    t.lambda.iter().chain(&t.mu).chain(&t.p).chain(&t.jbar_t()).all(|x| x.is_finite())
}

/// `|J A^-1 J^T|_1` for the 6-D task.
fn s_norm(state: &CycleState<6>) -> f64 {
    let a_inv_jt = state.mass_matrix.cholesky().unwrap().solve(&state.jacobian.transpose());
    let s = state.jacobian * a_inv_jt;
    s.column_iter().map(|c| c.abs().sum()).fold(0.0, f64::max)
}

/// At q = 0 (joints 4 and 6 aligned) and approaching it along q5, the 6-D task is flagged and
/// the result stays finite, with Lambda bounded as documented; far enough away it is regular.
#[test]
fn js10_wrist_singularity_is_flagged_and_finite() {
    let t = TaskDynamics::from_cycle(&js10_state([0.0; 6]), &TaskRows::FULL, &REG).unwrap();
    assert!(!t.conditioning.is_regular(), "{}", t.conditioning);
    assert!(all_finite(&t));
    for q5 in [0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-3, 5e-3] {
        for sign in [1.0, -1.0] {
            let state = js10_state([0.0, 0.0, 0.0, 0.0, sign * q5, 0.0]);
            let t = TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG).unwrap();
            assert!(!t.conditioning.is_regular(), "q5 = {}: {}", sign * q5, t.conditioning);
            assert!(all_finite(&t), "q5 = {}", sign * q5);
            // The damped Lambda's largest eigenvalue is at most threshold / |J A^-1 J^T|_1.
            let largest = t.lambda.symmetric_eigenvalues().max();
            let bound = REG.condition_threshold() / s_norm(&state);
            assert!(largest <= bound * (1.0 + 1e-9), "q5 = {}: {largest:e} > {bound:e}", sign * q5);
        }
    }
    let regular = TaskDynamics::from_cycle(&js10_state([0.0, 0.0, 0.0, 0.0, 0.5, 0.0]), &TaskRows::FULL, &REG).unwrap();
    assert!(regular.conditioning.is_regular(), "{}", regular.conditioning);
}

/// Lambda has no jump where damping starts: sweeping q5 towards the singularity in steps of
/// 0.01 %, it changes by no more than the exact inverse's own rate (2 / q5 per unit q5).
#[test]
fn js10_lambda_is_continuous_across_the_threshold() {
    let (mut q5, mut previous, mut regular, mut damped) = (0.03, None::<TaskDynamics<6, 6>>, 0, 0);
    while q5 > 1e-4 {
        let t = TaskDynamics::from_cycle(&js10_state([0.1, -0.4, 0.7, 0.2, q5, 0.3]), &TaskRows::FULL, &REG).unwrap();
        if let Some(p) = previous {
            let change = (t.lambda - p.lambda).norm() / p.lambda.norm();
            assert!(change <= 1e-3, "q5 = {q5}: Lambda changed by {change:e} ({} -> {})", p.conditioning, t.conditioning);
        }
        match t.conditioning {
            Conditioning::Regular { .. } => regular += 1,
            Conditioning::Damped { .. } => damped += 1,
            Conditioning::Singular { .. } => panic!("q5 = {q5}: {}", t.conditioning),
        }
        previous = Some(t);
        q5 *= 1.0 - 1e-4;
    }
    // The sweep crosses the threshold (near q5 = 0.015 at this pose).
    assert!(regular > 1000 && damped > 1000, "{regular} regular, {damped} damped");
}

/// The position-only task is regular at q = 0 and matches the dense formulas there.
#[test]
fn js10_position_task_is_regular_at_zero() {
    let state = js10_state([0.0; 6]);
    let t = TaskDynamics::from_cycle(&state, &TaskRows::POSITION, &REG).unwrap();
    assert!(t.conditioning.is_regular(), "{}", t.conditioning);
    let reference = dense(&state, &TaskRows::POSITION);
    assert!(reference.condition < WELL_CONDITIONED, "{}", reference.condition);
    close("Lambda", t.lambda.as_slice(), reference.lambda.as_slice(), 0.0);
    close("mu", t.mu.as_slice(), reference.mu.as_slice(), reference.jbar_t.norm() * state.gravity.norm());
    close("p", t.p.as_slice(), reference.p.as_slice(), 0.0);
    // Any selection works, e.g. position and the yaw rate.
    let rows = TaskRows::new([0, 1, 2, 5]).unwrap();
    let t = TaskDynamics::from_cycle(&state, &rows, &REG).unwrap();
    assert!(all_finite(&t));
    close("Lambda (x, y, z, wz)", t.lambda.as_slice(), dense(&state, &rows).lambda.as_slice(), 0.0);
}

#[test]
fn non_finite_state_is_an_error() {
    let mut state = js10_state([0.1, -0.4, 0.7, 0.2, -0.5, 0.3]);
    state.bias[2] = f64::NAN;
    assert_eq!(TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG), Err(Error::NonFinite(Input::Bias)));
    // NaN joint positions reach A first.
    let q = SVector::<f64, 6>::from([0.1, f64::NAN, 0.7, 0.2, -0.5, 0.3]);
    let state = Js10::default().cycle(&q, &QD.into());
    assert_eq!(TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG), Err(Error::NonFinite(Input::MassMatrix)));
    // Only the selected rows of J and Jdot qd enter the computation.
    let mut state = js10_state([0.1, -0.4, 0.7, 0.2, -0.5, 0.3]);
    state.jdot_qdot[4] = f64::INFINITY;
    assert_eq!(TaskDynamics::from_cycle(&state, &TaskRows::FULL, &REG), Err(Error::NonFinite(Input::JdotQdot)));
    assert!(TaskDynamics::from_cycle(&state, &TaskRows::POSITION, &REG).is_ok());
}
