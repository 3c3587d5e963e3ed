//! Least squares on synthetic problems with known parameters.

mod common;

use common::{Gaussian, Synthetic, spread_scales};
use js10_identify::{Accumulator, Entry, Error, Options, Weighting, estimate};
use nalgebra::{DMatrix, DVector};

fn random_beta(r: usize, seed: u64) -> DVector<f64> {
    let mut g = Gaussian::new(seed);
    DVector::from_fn(r, |_, _| g.uniform(0.5, 2.0) * if g.uniform(0.0, 1.0) < 0.5 { -1.0 } else { 1.0 })
}

#[test]
fn recovers_beta_exactly_without_noise() {
    let beta = random_beta(50, 1);
    let problem = Synthetic {
        dof: 6,
        beta: &beta,
        samples: 3000,
        column_scale: spread_scales(50),
        noise: vec![0.0; 6],
        regressor_seed: 2,
        noise_seed: 3,
    };
    for weighting in [Weighting::Ordinary, Weighting::TwoStep, Weighting::Iterated { max_iterations: 5, tolerance: 1e-6 }] {
        let equations = problem.equations();
        let fit = estimate(&equations, &Options { weighting, ..Options::default() }).unwrap();
        let error = (&fit.beta - &beta).amax();
        assert!(error < 1e-10, "{weighting:?}: max error {error:e}");
        // From the sums, a residual is only known to ~sqrt(eps) of the torques' rms.
        let torque_rms = (equations.joints().iter().map(|j| j.torque_square).sum::<f64>() / fit.rows as f64).sqrt();
        assert!(fit.residual_rms_overall < 1e-6 * torque_rms, "{} of {torque_rms}", fit.residual_rms_overall);
    }
}

#[test]
fn reported_std_dev_matches_the_scatter_over_draws() {
    let beta = random_beta(8, 4);
    let draws = 200;
    let mut estimates = Vec::new();
    let mut reported = DVector::zeros(8);
    for draw in 0..draws {
        let problem = Synthetic {
            dof: 3,
            beta: &beta,
            samples: 300,
            column_scale: spread_scales(8),
            noise: vec![0.05, 0.1, 0.2],
            regressor_seed: 5,
            noise_seed: 100 + draw,
        };
        let fit = estimate(&problem.equations(), &Options::default()).unwrap();
        reported += &fit.std_dev / draws as f64;
        estimates.push(fit.beta);
    }
    let mean: DVector<f64> = estimates.iter().sum::<DVector<f64>>() / draws as f64;
    for k in 0..8 {
        let scatter = (estimates.iter().map(|b| (b[k] - mean[k]).powi(2)).sum::<f64>() / (draws - 1) as f64).sqrt();
        let ratio = reported[k] / scatter;
        assert!((0.8..1.25).contains(&ratio), "parameter {k}: reported {:.3e}, scatter {scatter:.3e}", reported[k]);
        assert!((mean[k] - beta[k]).abs() < 4.0 * scatter / (draws as f64).sqrt(), "parameter {k} is biased");
    }
}

#[test]
fn a_joint_with_ten_times_the_noise_gets_a_hundredth_of_the_weight() {
    let beta = random_beta(6, 6);
    let problem = Synthetic {
        dof: 2,
        beta: &beta,
        samples: 5000,
        column_scale: vec![1.0; 6],
        noise: vec![1.0, 0.1],
        regressor_seed: 7,
        noise_seed: 8,
    };
    let equations = problem.equations();
    let wls = estimate(&equations, &Options::default()).unwrap();
    let ratio = wls.weights[0] / wls.weights[1];
    assert!((0.009..0.011).contains(&ratio), "weight ratio {ratio}");
    assert!((wls.joint_std_dev[0] - 1.0).abs() < 0.03 && (wls.joint_std_dev[1] - 0.1).abs() < 0.003);
    // The weighting pays: its standard deviations are below the ordinary ones.
    let ols = estimate(&equations, &Options { weighting: Weighting::Ordinary, ..Options::default() }).unwrap();
    assert!((0..6).all(|k| wls.std_dev[k] < 0.5 * ols.std_dev[k]), "wls {} ols {}", wls.std_dev, ols.std_dev);
    assert!((wls.weighted_cost / (wls.rows - 6) as f64 - 1.0).abs() < 0.05);
}

#[test]
fn statistics_are_reported() {
    let beta = random_beta(4, 9);
    let problem = Synthetic {
        dof: 2,
        beta: &beta,
        samples: 400,
        column_scale: vec![1.0, 10.0, 0.1, 1.0],
        noise: vec![0.1, 0.1],
        regressor_seed: 1,
        noise_seed: 2,
    };
    let fit = estimate(&problem.equations(), &Options::default()).unwrap();
    assert_eq!((fit.samples, fit.rows, fit.weighting_iterations), (400, 800, 1));
    assert!(fit.scaled_condition_number >= 1.0 && fit.scaled_condition_number < 2.0, "{}", fit.scaled_condition_number);
    assert!(fit.condition_number > 50.0, "raw columns span 100x: {}", fit.condition_number);
    for k in 0..4 {
        let percent = 100.0 * fit.std_dev[k] / fit.beta[k].abs();
        assert!((fit.relative_std_dev_percent[k] - percent).abs() < 1e-12);
        assert!((fit.covariance[(k, k)].sqrt() - fit.std_dev[k]).abs() < 1e-15);
    }
    assert!((fit.residual_rms[0] - 0.1).abs() < 0.01 && (fit.residual_rms_overall - 0.1).abs() < 0.01);
    let identity = &fit.covariance * &fit.information;
    assert!((identity - DMatrix::identity(4, 4)).amax() < 1e-10);
    let table = fit.to_string();
    assert!(table.contains("beta3") && table.contains("condition number"), "{table}");
}

#[test]
#[allow(clippy::needless_range_loop)] // s indexes the rows of several matrices at once
fn accumulated_sums_equal_the_stacked_regressor() {
    let mut g = Gaussian::new(11);
    let (dof, r, samples) = (3, 7, 300); // not a multiple of the block size
    let mut acc = Accumulator::unnamed(dof, r).unwrap();
    let mut stacked = vec![DMatrix::zeros(samples, r); dof];
    let mut torques = vec![DVector::zeros(samples); dof];
    for s in 0..samples {
        let y = DMatrix::from_fn(dof, r, |_, _| g.normal());
        let tau = DVector::from_fn(dof, |_, _| g.normal());
        for j in 0..dof {
            stacked[j].row_mut(s).copy_from(&y.row(j));
            torques[j][s] = tau[j];
        }
        acc.add(&y, &tau).unwrap();
    }
    let equations = acc.snapshot();
    for (j, sums) in equations.joints().iter().enumerate() {
        assert!((&sums.gram - stacked[j].transpose() * &stacked[j]).amax() < 1e-11);
        assert!((&sums.moment - stacked[j].transpose() * &torques[j]).amax() < 1e-11);
        assert!((sums.torque_square - torques[j].norm_squared()).abs() < 1e-10);
        assert_eq!(sums.rows, samples);
    }
}

#[test]
fn a_zero_column_is_named() {
    let mut g = Gaussian::new(12);
    let names = ["m1", "hx1", "ia2", "fv1"];
    let mut acc = Accumulator::new(2, names).unwrap();
    for _ in 0..100 {
        let y = DMatrix::from_fn(2, 4, |_, k| if k == 2 { 0.0 } else { g.normal() });
        acc.add(&y, &DVector::from_fn(2, |_, _| g.normal())).unwrap();
    }
    let Err(Error::RankDeficient(deficiency)) = estimate(&acc.finish(), &Options::default()) else { panic!("rank deficiency not found") };
    assert_eq!((deficiency.rank, deficiency.unexcited.clone()), (3, vec!["ia2".to_string()]));
    let message = Error::RankDeficient(deficiency).to_string();
    assert!(message.contains("'ia2' (its column is zero)"), "{message}");
}

#[test]
fn dependent_columns_are_named_with_what_they_depend_on() {
    let mut g = Gaussian::new(13);
    let mut acc = Accumulator::new(2, ["a", "b", "c", "d", "e"]).unwrap();
    for _ in 0..200 {
        let mut y = DMatrix::from_fn(2, 5, |_, _| g.normal());
        for j in 0..2 {
            y[(j, 3)] = 2.0 * y[(j, 1)]; // d = 2 b: only b + 2 d is identifiable
        }
        acc.add(&y, &DVector::from_fn(2, |_, _| g.normal())).unwrap();
    }
    let Err(Error::RankDeficient(deficiency)) = estimate(&acc.finish(), &Options::default()) else { panic!("rank deficiency not found") };
    assert_eq!(deficiency.rank, 4);
    let named = &deficiency.unexcited[0];
    assert!(named == "b" || named == "d", "{deficiency:?}");
    let other = if named == "b" { "d" } else { "b" };
    let tied = &deficiency.tied_to[0];
    assert_eq!(tied.len(), 1, "{tied:?}");
    assert_eq!(tied[0].0, other);
    assert!((tied[0].1 + 1.0).abs() < 1e-6, "scaled columns are equal: coefficient -1, got {}", tied[0].1);
}

#[test]
fn a_nan_names_the_sample_the_joint_and_the_column() {
    let mut acc = Accumulator::new(2, ["m1", "hx1"]).unwrap();
    acc.add_slices(&[1.0, 2.0, 3.0, 4.0], &[1.0, 2.0]).unwrap();
    let error = acc.add_slices(&[1.0, 2.0, 3.0, f64::NAN], &[1.0, 2.0]).unwrap_err();
    let Error::NonFinite { sample: 1, row: 1, entry: Entry::Regressor { column: 1, name }, value } = &error else { panic!("{error:?}") };
    assert!(name == "hx1" && value.is_nan());
    let message = error.to_string();
    assert!(message.contains("sample 1, row 1 (joint 2)") && message.contains("'hx1'"), "{message}");
    let error = acc.add(&DMatrix::from_element(2, 2, 1.0), &DVector::from_vec(vec![f64::INFINITY, 0.0])).unwrap_err();
    assert!(error.to_string().contains("the torque is inf"), "{error}");
    assert_eq!(acc.samples(), 1, "rejected samples are not added");
}

#[test]
fn shapes_and_counts_are_checked() {
    let mut acc = Accumulator::unnamed(2, 3).unwrap();
    let error = acc.add(&DMatrix::zeros(3, 2), &DVector::zeros(2)).unwrap_err();
    assert!(matches!(error, Error::RegressorShape { rows: 3, columns: 2, expected_rows: 2, expected_columns: 3, .. }), "{error}");
    let error = acc.add(&DMatrix::zeros(2, 3), &DVector::zeros(1)).unwrap_err();
    assert!(matches!(error, Error::TorqueLength { len: 1, expected: 2, .. }));
    assert!(acc.add_slices(&[0.0; 5], &[0.0; 2]).is_err());
    acc.add(&DMatrix::identity(2, 3), &DVector::zeros(2)).unwrap();
    let error = estimate(&acc.snapshot(), &Options::default()).unwrap_err();
    assert_eq!(error, Error::TooFewRows { rows: 2, parameters: 3 });
    assert!(Accumulator::unnamed(0, 3).is_err() && Accumulator::unnamed(2, 0).is_err());
    let mut other = Accumulator::unnamed(3, 3).unwrap().finish();
    assert!(other.merge(&acc.finish()).is_err());
    let bad = Options { rank_tolerance: f64::NAN, ..Options::default() };
    assert!(matches!(estimate(&other, &bad), Err(Error::InvalidInput(_))));
}

#[test]
fn empty_problem_is_an_error_not_a_panic() {
    let equations = Accumulator::unnamed(6, 50).unwrap().finish();
    assert!(matches!(estimate(&equations, &Options::default()), Err(Error::TooFewRows { rows: 0, parameters: 50 })));
}

#[test]
fn merged_halves_equal_the_whole() {
    let beta = random_beta(5, 14);
    let half = |seed| {
        Synthetic {
            dof: 2,
            beta: &beta,
            samples: 150,
            column_scale: vec![1.0; 5],
            noise: vec![0.1, 0.2],
            regressor_seed: seed,
            noise_seed: seed + 1,
        }
        .equations()
    };
    let mut merged = half(20);
    merged.merge(&half(30)).unwrap();
    assert_eq!(merged.samples(), 300);
    let fit = estimate(&merged, &Options::default()).unwrap();
    assert!((&fit.beta - &beta).amax() < 0.1);
}
