//! The consistent fit on synthetic problems where every standard parameter is seen (P = I).

mod common;

use common::{Gaussian, random_theta};
use js10_identify::{
    Accumulator, Bounds, ConsistentFit, ConsistentOptions, ConsistentProblem, Equality, Error, Estimate, Layout, LinkInertia, Options,
    check_theta, estimate,
};
use nalgebra::{DMatrix, DVector, Matrix3, Vector3};

const DOF: usize = 2;
const NP: usize = 13 * DOF;

/// Weighted least squares on `samples` random rows of `tau = Y theta + noise`.
fn wls(theta: &DVector<f64>, samples: usize, noise: f64, seed: u64) -> Estimate {
    let mut g = Gaussian::new(seed);
    let mut acc = Accumulator::new(DOF, Layout::per_joint(DOF).names()).unwrap();
    for _ in 0..samples {
        let y = DMatrix::from_fn(DOF, NP, |_, _| g.uniform(-1.0, 1.0));
        let tau = &y * theta + DVector::from_fn(DOF, |_, _| noise * g.normal());
        acc.add(&y, &tau).unwrap();
    }
    estimate(&acc.finish(), &Options::default()).unwrap()
}

fn identity() -> DMatrix<f64> {
    DMatrix::identity(NP, NP)
}

/// The data part of the cost: `cost_LS + (theta - beta)^T F (theta - beta)` (P = I).
fn data_cost(estimate: &Estimate, theta: &DVector<f64>) -> f64 {
    let e = theta - &estimate.beta;
    estimate.weighted_cost + e.dot(&(&estimate.information * &e))
}

fn assert_consistent(fit: &ConsistentFit, layout: &Layout) {
    assert!(fit.converged, "not converged: {fit:?}");
    if let Err(violations) = check_theta(&fit.theta, layout, 1e-9) {
        panic!("inconsistent: {violations:?}");
    }
    assert!(fit.min_pseudo_inertia_eigenvalues.iter().all(|&e| e >= 0.0), "{:?}", fit.min_pseudo_inertia_eigenvalues);
    assert!(fit.cost >= fit.least_squares_cost - 1e-9 * fit.least_squares_cost);
    assert!(fit.gap <= 1e-8 * (fit.cost - fit.least_squares_cost).max(1.0));
}

/// Link 2 is an impossible body (principal moments 0.05, 0.1, 0.2) and joint 1 has negative
/// viscous friction: the least squares estimate is not realizable.
fn impossible_theta(g: &mut Gaussian) -> DVector<f64> {
    let mut theta = random_theta(DOF, g);
    let impossible = LinkInertia::from_com(2.0, Vector3::new(0.1, 0.0, -0.05), Matrix3::from_diagonal(&Vector3::new(0.05, 0.1, 0.2)));
    theta.rows_mut(13, 10).copy_from_slice(&impossible.to_standard());
    theta[11] = -0.2;
    theta
}

#[test]
fn unrealizable_least_squares_becomes_the_closest_consistent_robot() {
    let mut g = Gaussian::new(1);
    let layout = Layout::per_joint(DOF);
    let truth = impossible_theta(&mut g);
    let wls = wls(&truth, 2000, 0.01, 2);
    assert!(check_theta(&wls.beta, &layout, 1e-9).is_err(), "the test needs an unrealizable estimate");
    let reference = random_theta(DOF, &mut g);
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &reference).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert!(fit.theta[11].abs() < 1e-6, "fv1 goes to its bound 0: {}", fit.theta[11]);
    assert!(fit.min_pseudo_inertia_eigenvalues[1] < 1e-6, "link 2 ends on the boundary");
    assert!(fit.cost > wls.weighted_cost + 1.0, "being consistent costs something here");
    // No consistent point nearby fits better (the problem is convex: this is the optimum).
    let best = data_cost(&wls, &fit.theta);
    let mut tried = 0;
    for scale in [1e-3, 1e-5, 1e-7] {
        for _ in 0..300 {
            let candidate = &fit.theta + DVector::from_fn(NP, |_, _| scale * g.normal());
            if check_theta(&candidate, &layout, 0.0).is_ok() {
                tried += 1;
                let cost = data_cost(&wls, &candidate);
                assert!(cost >= best - 1e-6, "a consistent point fits better by {:e}", best - cost);
            }
        }
    }
    assert!(tried > 100, "only {tried} feasible candidates");
}

#[test]
fn agrees_with_least_squares_when_that_is_realizable() {
    let mut g = Gaussian::new(3);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 3000, 0.01, 4);
    assert!(check_theta(&wls.beta, &layout, 0.0).is_ok());
    let reference = &truth * 1.3; // a consistent table, 30 % off
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &reference).solve().unwrap();
    assert_consistent(&fit, &layout);
    for k in 0..NP {
        let off = (fit.beta[k] - wls.beta[k]).abs() / wls.std_dev[k];
        assert!(off < 1e-3, "parameter {k} is {off} standard deviations from least squares");
    }
    assert!(fit.cost - fit.least_squares_cost < 1e-4);
    assert_eq!(fit.feasibility_iterations, 0, "the reference is strictly feasible");
}

#[test]
fn equalities_hold_exactly() {
    let mut g = Gaussian::new(5);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 1000, 0.01, 6);
    let reference = truth.clone();
    let (ixy1, ixz2, m1, m2) = (7, 13 + 8, 0, 13);
    let equalities = [Equality::fixed(ixy1, 0.0), Equality::fixed(ixz2, 0.0), Equality::new(vec![(m1, 1.0), (m2, 1.0)], 5.0)];
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &reference).with_equalities(equalities).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert_eq!((fit.theta[ixy1], fit.theta[ixz2]), (0.0, 0.0));
    assert!((fit.theta[m1] + fit.theta[m2] - 5.0).abs() < 1e-12, "{}", fit.theta[m1] + fit.theta[m2]);
}

#[test]
fn table_zeros_stay_zero() {
    let mut g = Gaussian::new(7);
    let layout = Layout::per_joint(DOF);
    let mut truth = random_theta(DOF, &mut g);
    for k in [7, 8, 9, 13 + 10] {
        truth[k] = 0.0; // products of inertia of link 1, armature of joint 2
    }
    let wls = wls(&truth, 1000, 0.01, 8);
    let zeros = Equality::table_zeros(&truth, &layout);
    assert_eq!(zeros.len(), 4);
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_equalities(zeros).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert!([7, 8, 9, 23].iter().all(|&k| fit.theta[k] == 0.0));
}

#[test]
fn masses_stay_within_their_bounds() {
    let mut g = Gaussian::new(9);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 1000, 0.01, 10);
    let mut reference = truth.clone();
    reference.rows_mut(0, 13).scale_mut(0.5); // link 1 of the table is half as heavy: truth is outside +-40 %
    let bounds = Bounds::masses_within(&layout, &reference, 0.4);
    let upper = bounds.upper[0];
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &reference).with_bounds(bounds).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert!(fit.theta[0] <= upper && fit.theta[0] > upper - 1e-6, "m1 = {} at its bound {upper}", fit.theta[0]);
}

#[test]
fn a_reference_on_the_boundary_starts_through_phase_one() {
    let mut g = Gaussian::new(11);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 1000, 0.01, 12);
    // Point masses (singular pseudo-inertias) without armature or friction: consistent, but not
    // strictly inside.
    let mut reference = DVector::zeros(NP);
    for i in 0..DOF {
        let point = LinkInertia::from_com(1.0, Vector3::new(0.1, 0.2, 0.3), Matrix3::zeros());
        reference.rows_mut(13 * i, 10).copy_from_slice(&point.to_standard());
    }
    assert!(check_theta(&reference, &layout, 1e-12).is_ok());
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &reference).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert!(fit.feasibility_iterations > 0);
    assert!((&fit.beta - &wls.beta).component_div(&wls.std_dev).amax() < 1e-3);
}

#[test]
fn impossible_constraints_are_named() {
    let mut g = Gaussian::new(13);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 500, 0.01, 14);
    let bounds = Bounds::none(NP).with(13, -2.0, -1.0); // m2 negative
    let error = ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_bounds(bounds).solve().unwrap_err();
    let Error::Infeasible(message) = &error else { panic!("{error:?}") };
    assert!(message.contains("link 2") || message.contains("m2"), "{message}");
    // Every inertial parameter of link 1 fixed to an impossible body.
    let impossible = LinkInertia::from_com(1.0, Vector3::zeros(), Matrix3::from_diagonal(&Vector3::new(0.05, 0.1, 0.2))).to_standard();
    let fixed = (0..10).map(|k| Equality::fixed(k, impossible[k]));
    let error = ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_equalities(fixed).solve().unwrap_err();
    assert!(matches!(&error, Error::Infeasible(m) if m.contains("link 1")), "{error}");
    // Contradictory equalities.
    let contradiction = [Equality::fixed(0, 1.0), Equality::fixed(0, 2.0)];
    let error = ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_equalities(contradiction).solve().unwrap_err();
    assert!(matches!(error, Error::ContradictoryEqualities { .. }), "{error}");
}

#[test]
fn a_link_fixed_to_a_consistent_body_is_left_alone() {
    let mut g = Gaussian::new(15);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 500, 0.01, 16);
    let fixed: Vec<Equality> = (13..23).map(|k| Equality::fixed(k, truth[k])).collect();
    let fit = ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_equalities(fixed).solve().unwrap();
    assert_consistent(&fit, &layout);
    assert!((13..23).all(|k| fit.theta[k] == truth[k]));
}

#[test]
fn bad_inputs_are_errors() {
    let mut g = Gaussian::new(17);
    let layout = Layout::per_joint(DOF);
    let truth = random_theta(DOF, &mut g);
    let wls = wls(&truth, 200, 0.01, 18);
    let wrong = DMatrix::identity(NP - 1, NP);
    assert!(matches!(ConsistentProblem::new(&wls, &wrong, &layout, &truth).solve(), Err(Error::Dimension { .. })));
    let mut nan = truth.clone();
    nan[3] = f64::NAN;
    let error = ConsistentProblem::new(&wls, &identity(), &layout, &nan).solve().unwrap_err();
    assert!(error.to_string().contains("'hz1'"), "{error}");
    let options = ConsistentOptions { regularization: 0.0, ..ConsistentOptions::default() };
    assert!(matches!(
        ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_options(options).solve(),
        Err(Error::InvalidInput(_))
    ));
    let empty = Bounds::none(NP).with(0, 2.0, 1.0);
    assert!(matches!(ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_bounds(empty).solve(), Err(Error::InvalidInput(_))));
    let out_of_range = [Equality::fixed(NP, 0.0)];
    assert!(ConsistentProblem::new(&wls, &identity(), &layout, &truth).with_equalities(out_of_range).solve().is_err());
}
