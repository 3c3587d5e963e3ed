//! Identification of the JS-10 from simulated motion: the standard regressor comes from the
//! numeric reference (RNEA is linear in the parameters, so column k is the torque change of a
//! unit change of parameter k), the base parameters from its independent columns.

mod common;

use codegen::model::Robot;
use codegen::numeric::{Model, Vector};
use common::Gaussian;
use js10_identify::{Accumulator, ConsistentProblem, Equality, Estimate, Layout, LinkInertia, Options, check_theta, estimate};
use nalgebra::{DMatrix, DVector};

const N: usize = 6;
const NP: usize = 13 * N;

fn table() -> Robot {
    Robot::from_path(concat!(env!("CARGO_MANIFEST_DIR"), "/../js10-dynamics/js10.toml")).unwrap().robot
}

/// Standard parameters (layout `per_joint`) of the table, with the given armature and friction.
fn table_theta(robot: &Robot, armature: [f64; N], viscous: [f64; N], coulomb: [f64; N]) -> DVector<f64> {
    let mut theta = DVector::zeros(NP);
    for (i, l) in robot.links.iter().enumerate() {
        theta.rows_mut(13 * i, 10).copy_from_slice(&LinkInertia::from_com(l.mass, l.com, l.inertia).to_standard());
        (theta[13 * i + 10], theta[13 * i + 11], theta[13 * i + 12]) = (armature[i], viscous[i], coulomb[i]);
    }
    theta
}

/// The robot with the inertial parameters and armature of theta (friction is not in the model).
fn robot_with(table: &Robot, theta: &DVector<f64>) -> Robot {
    let mut robot = table.clone();
    for i in 0..N {
        let link = LinkInertia::from_standard(&std::array::from_fn(|k| theta[13 * i + k]));
        robot.links[i].mass = link.mass;
        robot.links[i].com = link.com().unwrap();
        robot.links[i].inertia = link.inertia_about_com().unwrap();
        robot.joints[i].rotor_inertia = Some(theta[13 * i + 10]);
        robot.joints[i].gear_ratio = Some(1.0);
    }
    robot
}

/// The standard regressor `W(q, qd, qdd)` (6 x 78) by finite differences of RNEA, which are exact
/// up to rounding because the torques are linear in the parameters.
struct StandardRegressor {
    base: Model<N>,
    perturbed: Vec<Option<Model<N>>>,
}

impl StandardRegressor {
    fn new(table: &Robot, reference: &DVector<f64>) -> Self {
        let layout = Layout::per_joint(N);
        let friction: Vec<bool> =
            layout.kinds().iter().map(|(k, _)| matches!(k, js10_identify::Kind::Viscous | js10_identify::Kind::Coulomb)).collect();
        let perturbed = (0..NP)
            .map(|k| {
                (!friction[k]).then(|| {
                    let mut theta = reference.clone();
                    theta[k] += 1.0;
                    Model::<N>::new(&robot_with(table, &theta)).unwrap()
                })
            })
            .collect();
        StandardRegressor { base: Model::<N>::new(&robot_with(table, reference)).unwrap(), perturbed }
    }

    fn at(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> DMatrix<f64> {
        let base = self.base.rnea(q, qd, qdd);
        let mut w = DMatrix::zeros(N, NP);
        for (k, model) in self.perturbed.iter().enumerate() {
            match model {
                Some(m) => w.column_mut(k).copy_from(&(m.rnea(q, qd, qdd) - base)),
                None if k % 13 == 11 => w[(k / 13, k)] = qd[k / 13],
                None => w[(k / 13, k)] = qd[k / 13].signum(),
            }
        }
        w
    }
}

fn random_state(g: &mut Gaussian) -> (Vector<N>, Vector<N>, Vector<N>) {
    let q = Vector::<N>::from_fn(|_, _| g.uniform(-3.0, 3.0));
    let qd = Vector::<N>::from_fn(|_, _| g.uniform(-2.0, 2.0));
    let qdd = Vector::<N>::from_fn(|_, _| g.uniform(-6.0, 6.0));
    (q, qd, qdd)
}

/// The base parameters: the independent columns of the standard regressor (in order, judged on
/// unit-norm columns) and `P` with `beta = P theta`.
fn base_parameters(regressor: &StandardRegressor, g: &mut Gaussian) -> (Vec<usize>, DMatrix<f64>) {
    let rows: Vec<DMatrix<f64>> = (0..400).map(|_| random_state(g)).map(|(q, qd, qdd)| regressor.at(&q, &qd, &qdd)).collect();
    let mut stacked = DMatrix::zeros(rows.len() * N, NP);
    for (s, w) in rows.iter().enumerate() {
        stacked.view_mut((s * N, 0), (N, NP)).copy_from(w);
    }
    let mut basis: Vec<DVector<f64>> = Vec::new();
    let mut independent = Vec::new();
    let largest = stacked.column_iter().map(|c| c.norm()).fold(0.0, f64::max);
    for k in 0..NP {
        let column = stacked.column(k).into_owned();
        let norm = column.norm();
        if norm <= 1e-9 * largest {
            continue; // rounding of the differences: the parameter does not act
        }
        let mut v = &column / norm;
        for b in &basis {
            v -= b * b.dot(&v);
        }
        if v.norm() > 1e-6 {
            basis.push(&v / v.norm());
            independent.push(k);
        }
    }
    // W_dependent = W_independent K, so beta = theta_independent + K theta_dependent.
    let w1 = DMatrix::from_fn(stacked.nrows(), independent.len(), |i, c| stacked[(i, independent[c])]);
    let k = (w1.transpose() * &w1).cholesky().unwrap().solve(&(w1.transpose() * &stacked));
    (independent, k)
}

struct Log {
    estimate: Estimate,
    projection: DMatrix<f64>,
    truth: DVector<f64>,
    reference: DVector<f64>,
    regressor: StandardRegressor,
}

/// A simulated log of the JS-10 whose links are 0-25 % heavier than its table, with armature and
/// friction the table does not have; noise of 0.5 % of the largest torque per joint.
fn log(samples: usize, noise: bool, seed: u64) -> Log {
    let table = table();
    let mut g = Gaussian::new(seed);
    let reference = table_theta(&table, [0.02, 0.02, 0.01, 0.002, 0.002, 0.001], [0.0; N], [0.0; N]);
    let mut truth =
        table_theta(&table, [0.03, 0.025, 0.012, 0.003, 0.002, 0.0015], [2.0, 3.0, 1.5, 0.2, 0.1, 0.05], [1.0, 2.0, 1.0, 0.1, 0.05, 0.02]);
    for i in 0..N {
        truth.rows_mut(13 * i, 10).scale_mut(1.0 + 0.05 * i as f64);
    }
    let regressor = StandardRegressor::new(&table, &reference);
    let (independent, projection) = base_parameters(&regressor, &mut g);
    let names: Vec<String> = independent.iter().map(|&k| Layout::per_joint(N).names()[k].clone()).collect();
    let sigma = [0.2, 0.3, 0.2, 0.02, 0.01, 0.005];
    let mut acc = Accumulator::new(N, names).unwrap();
    for _ in 0..samples {
        let (q, qd, qdd) = random_state(&mut g);
        let w = regressor.at(&q, &qd, &qdd);
        let tau = &w * &truth + DVector::from_fn(N, |j, _| if noise { sigma[j] * g.normal() } else { 0.0 });
        let y = DMatrix::from_fn(N, independent.len(), |j, c| w[(j, independent[c])]);
        acc.add(&y, &tau).unwrap();
    }
    let estimate = estimate(&acc.finish(), &Options::default()).unwrap();
    Log { estimate, projection, truth, reference, regressor }
}

#[test]
fn js10_base_parameters_are_recovered_without_noise() {
    let log = log(600, false, 1);
    let beta = &log.projection * &log.truth;
    assert!(beta.len() > 30 && beta.len() < NP, "{} base parameters", beta.len());
    // The finite-difference regressor, P (from its normal equations here) and the condition
    // number (~2e3 with unit columns, squared in the normal equations) limit this to ~1e-8.
    let error = (&log.estimate.beta - &beta).abs().component_div(&beta.abs().add_scalar(1e-3)).amax();
    assert!(error < 1e-6, "relative error {error:e}; scaled condition {:e}", log.estimate.scaled_condition_number);
}

#[test]
fn js10_consistent_fit_from_noisy_data() {
    let log = log(3000, true, 2);
    let layout = Layout::per_joint(N);
    let beta = &log.projection * &log.truth;
    let wls = &log.estimate;
    for k in 0..beta.len() {
        let off = (wls.beta[k] - beta[k]).abs() / wls.std_dev[k];
        assert!(off < 5.0, "{}: {off} standard deviations off", wls.names[k]);
    }
    // The table's zeros (first moments and products of inertia that are zero) are structural.
    let zeros = Equality::table_zeros(&log.reference, &layout);
    assert!(!zeros.is_empty());
    let fit = ConsistentProblem::new(wls, &log.projection, &layout, &log.reference).with_equalities(zeros.clone()).solve().unwrap();
    assert!(fit.converged, "{fit:?}");
    check_theta(&fit.theta, &layout, 1e-9).unwrap();
    assert!(zeros.iter().all(|e| fit.theta[e.coefficients[0].0] == 0.0));
    for k in 0..beta.len() {
        let off = (fit.beta[k] - beta[k]).abs() / wls.std_dev[k];
        assert!(off < 5.0, "{}: the consistent fit is {off} standard deviations off", wls.names[k]);
    }
    assert!(fit.cost - fit.least_squares_cost < 0.05 * wls.rows as f64, "cost {} vs {}", fit.cost, fit.least_squares_cost);
    // The fitted robot's mass matrix is positive definite everywhere we look.
    let model = Model::<N>::new(&robot_with(&table(), &fit.theta)).unwrap();
    let mut g = Gaussian::new(3);
    for _ in 0..100 {
        let (q, _, _) = random_state(&mut g);
        assert!(model.mass_matrix(&q).cholesky().is_some());
    }
    // It predicts torques of fresh motion as well as the truth does, up to the noise.
    let (q, qd, qdd) = random_state(&mut g);
    let w = log.regressor.at(&q, &qd, &qdd);
    let error = &w * (&fit.theta - &log.truth);
    assert!(error.amax() < 0.5, "torque error {error}");
}
