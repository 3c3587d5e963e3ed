//! Significance pruning (`codegen::generate::prune`): the certified bound holds.
//!
//! For every table and the tolerances 0.1 %, 1 % and 5 %, at 100 000 random joint positions in
//! the joint-limit box, the pruned graph (what the pruned module's `mass_matrix`,
//! `coriolis_matrix`, `centrifugal_matrix` and `gravity` are printed from) differs from the exact
//! one by at most each element's certified bound, and the exact element never exceeds its
//! certified magnitude bound. Also: the PUMA 560's operation counts, the decisions follow the
//! rule, errors are clear.

mod common;

use codegen::generate::akb::{self, Akb};
use codegen::generate::prune::{self, PruneError};
use codegen::generate::{GenerateError, Options, generate_with};
use codegen::graph::{Id, Input, Node};
use rand::rngs::SmallRng;
use rand::{Rng, SeedableRng};
use std::time::Instant;

const TOLERANCES: [f64; 3] = [0.001, 0.01, 0.05];
const STATES: usize = 100_000;

/// A graph's outputs compiled to a list of instructions (the reachable nodes in evaluation
/// order), so that a state costs one pass without allocation.
struct Compiled {
    nodes: Vec<(usize, Node)>,
    outputs: Vec<usize>,
    values: Vec<f64>,
    /// The constant slots' values.
    constants: Vec<f64>,
    angles: Vec<Vec<usize>>,
}

impl Compiled {
    fn new(akb: &Akb) -> Compiled {
        let outputs: Vec<Id> = akb.outputs();
        let nodes = akb.graph.reachable(&outputs).into_iter().map(|id| (index(id), akb.graph.node(id))).collect();
        Compiled {
            nodes,
            outputs: outputs.iter().map(|&id| index(id)).collect(),
            values: vec![0.0; akb.graph.len()],
            constants: akb.slots.iter().map(|s| s.value).collect(),
            angles: akb.angles.clone(),
        }
    }

    /// Every output (A, B, C, g row-major) at `q`, into `out`.
    fn eval(&mut self, q: &[f64], out: &mut Vec<f64>) {
        let angle = |k: usize| self.angles[k].iter().map(|&j| q[j]).sum::<f64>();
        let trig: Vec<(f64, f64)> = (0..self.angles.len()).map(|k| angle(k).sin_cos()).collect();
        let v = &mut self.values;
        for &(k, node) in &self.nodes {
            v[k] = match node {
                Node::Lit(bits) => f64::from_bits(bits),
                Node::Input(Input::Q(j)) => q[j],
                Node::Input(Input::Sin(j)) => trig[j].0,
                Node::Input(Input::Cos(j)) => trig[j].1,
                Node::Input(Input::Constant(s)) => self.constants[s],
                Node::Input(i) => panic!("the AKB graph reads only q and constants, not {i:?}"),
                Node::Add(a, b) => v[index(a)] + v[index(b)],
                Node::Sub(a, b) => v[index(a)] - v[index(b)],
                Node::Mul(a, b) => v[index(a)] * v[index(b)],
                Node::Div(a, b) => v[index(a)] / v[index(b)],
                Node::Neg(a) => -v[index(a)],
                Node::Sign(a) => codegen::graph::sign(v[index(a)]),
            };
        }
        out.clear();
        out.extend(self.outputs.iter().map(|&k| v[k]));
    }
}

fn index(id: Id) -> usize {
    id.0 as usize
}

#[test]
fn the_certified_bound_holds_at_random_states_for_every_table_and_tolerance() {
    let start = Instant::now();
    let mut rng = SmallRng::seed_from_u64(14);
    let mut tightest: f64 = 0.0;
    for (name, robot) in common::tables() {
        let exact = akb::build(&robot).unwrap().unwrap_or_else(|e| panic!("{name}: {e}"));
        let pruned: Vec<Akb> = TOLERANCES.iter().map(|&t| akb::build_with(&robot, Some(t)).unwrap().unwrap()).collect();
        let joint_box = prune::joint_box(&robot).unwrap();
        // Per tolerance, element in output order: (error bound, magnitude bound).
        let bounds: Vec<Vec<(f64, f64)>> = pruned
            .iter()
            .map(|p| p.pruning.as_ref().unwrap().quantities.iter().flatten().map(|e| (e.error_bound, e.magnitude_bound)).collect())
            .collect();
        let mut exact_code = Compiled::new(&exact);
        let mut pruned_code: Vec<Compiled> = pruned.iter().map(Compiled::new).collect();
        let (mut e, mut p) = (Vec::new(), Vec::new());
        let mut largest = vec![0.0f64; TOLERANCES.len()];
        for _ in 0..STATES {
            let q: Vec<f64> = joint_box.iter().map(|&[lo, hi]| rng.gen_range(lo..=hi)).collect();
            exact_code.eval(&q, &mut e);
            for (t, code) in pruned_code.iter_mut().enumerate() {
                code.eval(&q, &mut p);
                assert_eq!(p.len(), bounds[t].len(), "{name}");
                for (k, ((&pk, &ek), &(bound, magnitude))) in p.iter().zip(&e).zip(&bounds[t]).enumerate() {
                    // Rounding: both sides are sums of up to a few hundred terms.
                    let allowance = 1e-12 * magnitude + 1e-300;
                    let error = (pk - ek).abs();
                    assert!(
                        error <= bound + allowance,
                        "{name} at {}: output {k}: |pruned - exact| = {error:e} > bound {bound:e} at q = {q:?}",
                        TOLERANCES[t]
                    );
                    assert!(
                        ek.abs() <= magnitude + allowance,
                        "{name}: output {k}: |exact| = {} > its magnitude bound {magnitude}",
                        ek.abs()
                    );
                    if bound > 0.0 {
                        largest[t] = largest[t].max(error / bound);
                    }
                }
            }
        }
        eprintln!("{name}: largest |pruned - exact| / bound at 0.1, 1, 5 %: {largest:.3?}");
        tightest = tightest.max(largest.iter().copied().fold(0.0, f64::max));
    }
    // The bound is not vacuous: somewhere the error comes within a factor of a few of it.
    assert!(tightest > 0.2, "the largest error reached only {tightest} of its bound");
    eprintln!("{STATES} states x {} tolerances x every table: {:.1} s", TOLERANCES.len(), start.elapsed().as_secs_f64());
}

#[test]
fn decisions_follow_the_rule() {
    for (name, robot) in common::tables() {
        let table = akb::build(&robot).unwrap().unwrap().table;
        for t in TOLERANCES {
            let p = prune::prune(&table, t).unwrap();
            for e in p.quantities.iter().flatten() {
                let largest = e.bounds.iter().copied().fold(0.0, f64::max);
                assert_eq!(e.reference, largest, "{name}");
                assert!(e.reference <= e.magnitude_bound, "{name}");
                let mut dropped = 0.0;
                for (&b, &keep) in e.bounds.iter().zip(&e.keep) {
                    assert_eq!(keep, b >= t * e.reference, "{name}: a bound {b} against {t} x {}", e.reference);
                    dropped += if keep { 0.0 } else { b };
                }
                assert!(e.error_bound >= dropped && e.error_bound <= dropped * (1.0 + 1e-9), "{name}");
                assert!(e.keep.is_empty() || e.keep.iter().any(|k| *k), "{name}: an element lost every term");
            }
            // Deterministic.
            assert_eq!(prune::prune(&table, t).unwrap(), p, "{name}");
        }
    }
}

/// The operation counts of A, B, C and g together (the report's combined row), measured.
#[test]
fn puma560_operation_counts_fall_with_the_tolerance() {
    let robot = common::table("puma560-akb.toml");
    let count = |prune: Option<f64>| akb::build_with(&robot, prune).unwrap().unwrap().operations();
    let exact = count(None);
    let counts: Vec<usize> = TOLERANCES.iter().map(|&t| count(Some(t))).collect();
    eprintln!("PUMA 560: exact {exact}, at 0.1 / 1 / 5 %: {counts:?} operations");
    assert_eq!(exact, 612);
    // Measured: 542, 472, 388. 250 at 1 % (AKB: 305) is below what any per-element rule can
    // reach on this table (447): see docs/pruning.md.
    assert!(counts[0] <= 542 && counts[1] <= 472 && counts[2] <= 388, "{counts:?}");
    assert!(counts.windows(2).all(|w| w[1] < w[0]) && counts[0] < exact, "{counts:?}");
}

#[test]
fn a_pruned_module_reports_its_bounds_and_says_so_in_its_docs() {
    let robot = common::table("puma560-akb.toml");
    let g = generate_with(&robot, "puma560-akb.toml", &Options { prune: Some(0.01), ..Options::default() }).unwrap();
    let p = g.report.pruning.as_ref().expect("a pruning report");
    assert_eq!(p.tolerance, 0.01);
    assert_eq!(p.functions.len(), 4);
    for f in &p.functions {
        assert_eq!(
            f.elements.len(),
            match f.name.as_str() {
                "coriolis_matrix" => 6 * 15,
                "gravity" => 6,
                _ => 36,
            },
            "{}",
            f.name
        );
        let largest = f.elements.iter().map(|e| e.error_bound).fold(0.0, f64::max);
        assert_eq!(f.max_error_bound, largest);
    }
    assert!(g.code.contains("Pruned at 1 %:"), "a pruned function's docs say so");
    assert!(g.code.contains("Exact: pruning at 1 % applies to the AKB forms"), "the fused functions' docs say they are exact");
    let json = serde_json::to_value(&g.report).unwrap();
    assert!(json["pruning"]["functions"][0]["elements"][0]["error_bound"].is_number());
    // The unpruned report has no pruning field.
    let exact = codegen::generate::generate(&robot, "puma560-akb.toml").unwrap();
    assert!(serde_json::to_value(&exact.report).unwrap().get("pruning").is_none());
    assert!(!exact.code.contains("Pruned at"));
}

#[test]
fn invalid_tolerances_and_unbounded_prismatic_joints_are_clear_errors() {
    let robot = common::table("planar-2r.toml");
    for t in [f64::NAN, -0.5, 1.0, 2.0] {
        let e = generate_with(&robot, "planar-2r.toml", &Options { prune: Some(t), ..Options::default() }).unwrap_err();
        assert!(matches!(e, GenerateError::Prune(PruneError::Tolerance(_))), "{e}");
        assert!(e.to_string().contains(&format!("prune tolerance {t}")) && e.to_string().contains("[0, 1)"), "{e}");
    }
    let text = std::fs::read_to_string(common::root("robots/scara.toml")).unwrap();
    let unlimited =
        text.replace("limits = { position = [0.0, 0.3], velocity = 1.1, torque = 200 }", "limits = { velocity = 1.1, torque = 200 }");
    assert_ne!(text, unlimited, "the SCARA's prismatic joint has these limits");
    let scara = codegen::model::Robot::from_toml_str(&unlimited).unwrap().robot;
    let e = generate_with(&scara, "scara.toml", &Options { prune: Some(0.01), ..Options::default() }).unwrap_err();
    assert!(e.to_string().contains("joint 3 is prismatic and has no `limits.position`"), "{e}");
    // Without pruning the same table generates.
    assert!(generate_with(&scara, "scara.toml", &Options::default()).is_ok());
}

/// The JS-10's counts at 1 % (README), and its term model at run time agrees with the table.
#[test]
fn js10_operation_count_at_one_percent() {
    let robot = common::load(&common::root("js10-dynamics/js10.toml"));
    let exact = akb::build(&robot).unwrap().unwrap();
    let pruned = akb::build_with(&robot, Some(0.01)).unwrap().unwrap();
    eprintln!("JS-10: exact {}, at 1 %: {} operations", exact.operations(), pruned.operations());
    assert_eq!(exact.operations(), 2516);
    assert!(pruned.operations() <= 1865, "{}", pruned.operations());
    assert_eq!(pruned.table, exact.table, "pruning decides on the exact module's terms");
}
