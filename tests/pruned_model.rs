//! The JS-10 with a pruned controller model (`js10 simulate motion --prune`): the run-time
//! term model equals the generated code when nothing is pruned, stays within the certified
//! bounds when pruned, and tracks the section 4.1 path beside the exact model.

use controller::RobotDynamics;
use js10::pruned::{PrunedJs10, js10_terms};
use js10_sim::scenario::RunOptions;
use js10_sim::scenario::motion::{self, MotionScenario};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::f64::consts::PI;

fn state(rng: &mut SmallRng, speed: f64) -> ([f64; 6], [f64; 6]) {
    (std::array::from_fn(|_| rng.gen_range(-PI..PI)), std::array::from_fn(|_| rng.gen_range(-speed..speed)))
}

/// The JS-10's exact A, b, g from its generated code.
fn exact(q: &[f64; 6], qd: &[f64; 6]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let k = js10_dynamics::Constants::TABLE;
    let a = js10_dynamics::mass_matrix(&k, q).iter().flatten().copied().collect();
    (a, js10_dynamics::bias(&k, q, qd).to_vec(), js10_dynamics::gravity(&k, q).to_vec())
}

#[test]
fn the_unpruned_term_model_is_the_generated_code() {
    let model = PrunedJs10::new(0.0).unwrap();
    // Every term kept; A's lower triangle (a copy of the upper one) is counted once.
    let t = js10_terms();
    let lower: usize = (0..6).flat_map(|i| (0..i).map(move |j| (i, j))).map(|(i, j)| t.quantities[0][i * 6 + j].len()).sum();
    assert_eq!(model.model.term_count(), t.quantities.iter().flatten().map(Vec::len).sum::<usize>() - lower);
    assert!(model.pruning.quantities.iter().flatten().all(|e| e.error_bound == 0.0));
    let mut rng = SmallRng::seed_from_u64(1);
    for _ in 0..1000 {
        let (q, qd) = state(&mut rng, 3.0);
        let (a, b, g) = model.model.dynamics(&q, &qd);
        let (ea, eb, eg) = exact(&q, &qd);
        for (x, y) in a.iter().zip(&ea).chain(b.iter().zip(&eb)).chain(g.iter().zip(&eg)) {
            assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{x} vs {y}");
        }
    }
}

#[test]
fn the_pruned_model_stays_within_its_bounds() {
    let speed = 3.0;
    for tolerance in [0.001, 0.01, 0.05] {
        let model = PrunedJs10::new(tolerance).unwrap();
        let p = &model.pruning;
        let a_bound: Vec<f64> = p.quantities[0].iter().map(|e| e.error_bound).collect();
        let g_bound: Vec<f64> = p.quantities[3].iter().map(|e| e.error_bound).collect();
        let b_bound: Vec<f64> = p.bias_bound(6, &[Some(speed); 6]).into_iter().map(Option::unwrap).collect();
        let mut rng = SmallRng::seed_from_u64(2);
        for _ in 0..10_000 {
            let (q, qd) = state(&mut rng, speed);
            let (a, b, g) = model.model.dynamics(&q, &qd);
            let (ea, eb, eg) = exact(&q, &qd);
            for (k, bound) in [(&a, &ea, &a_bound), (&b, &eb, &b_bound), (&g, &eg, &g_bound)].into_iter().enumerate() {
                let (x, y, bound) = bound;
                for i in 0..x.len() {
                    assert!(
                        (x[i] - y[i]).abs() <= bound[i] + 1e-9 * (1.0 + y[i].abs()),
                        "{tolerance}: quantity {k} [{i}]: {} vs {} bound {}",
                        x[i],
                        y[i],
                        bound[i]
                    );
                }
            }
        }
        // The controller model replaces A, b, g only.
        let (q, qd) = state(&mut rng, speed);
        let (pruned, full) = (model.cycle(&q.into(), &qd.into()), controller::Js10::default().cycle(&q.into(), &qd.into()));
        assert_eq!((pruned.position, pruned.jacobian, pruned.jdot_qdot), (full.position, full.jacobian, full.jdot_qdot));
    }
}

/// Section 4.1 with the controller's model pruned at 1 %: within a millimetre like the exact
/// model (measured: 0.0668 mm pruned, 0.0681 mm exact).
#[test]
fn the_pruned_model_tracks_the_section_4_1_path() {
    let options = RunOptions::default();
    let run = motion::run_with(&MotionScenario::default(), PrunedJs10::new(0.01).unwrap(), &options).unwrap();
    let exact = motion::run(&MotionScenario::default(), &options).unwrap();
    assert!(run.is_finite());
    assert!(run.max_error <= 1e-3 && run.max_error <= 1.5 * exact.max_error, "pruned {} m, exact {} m", run.max_error, exact.max_error);
    assert_eq!((run.saturated_cycles, run.fault_cycles), (0, 0));
}
