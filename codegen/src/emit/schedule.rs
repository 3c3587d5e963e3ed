//! The order in which a function's statements are written.
//!
//! LLVM keeps most of the order it is given, and the order decides how many values are live at
//! once: where they outnumber the floating-point registers they go to the stack and back. Two
//! orders: the one the derivation created the nodes in, and a greedy list schedule for register
//! pressure, which writes first the operation that ends the most live values. On x86-64 without
//! AVX-512 (16 vector registers) the greedy order measured faster on most JS-10 kernels
//! (`regressor` 7 %, `bias` and `forward_dynamics` 4 %, `rnea_derivatives` 1 %; `mass_matrix`
//! and `kinematics` 1-2 % slower); with AVX-512's 32 registers it measured slower (up to 20 %),
//! so there, and on the targets not measured, the creation order is kept.

use crate::graph::{Graph, Id};
use std::cmp::Reverse;
use std::collections::{BTreeSet, HashSet};

/// How the statements of a generated function are ordered.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum StatementOrder {
    /// The order in which the derivation created the nodes (operands before their users).
    Creation,
    /// Greedy list scheduling for register pressure: of the operations whose operands are
    /// computed, the one that is the last user of the most values goes first; ties go to the one
    /// whose operands were computed most recently, then to the one created first.
    #[default]
    RegisterPressure,
}

impl StatementOrder {
    /// The order measured faster on a target of architecture `arch` with the comma-separated
    /// `features` (the build script's `CARGO_CFG_TARGET_ARCH` and `CARGO_CFG_TARGET_FEATURE`):
    /// register pressure on x86 without AVX-512, creation order elsewhere (AVX-512, and the
    /// architectures with 32 floating-point registers, where it was not measured).
    ///
    /// ```
    /// use codegen::emit::StatementOrder;
    /// assert_eq!(StatementOrder::for_target("x86_64", "fxsr,sse,sse2"), StatementOrder::RegisterPressure);
    /// assert_eq!(StatementOrder::for_target("x86_64", "avx2,avx512f,fma"), StatementOrder::Creation);
    /// assert_eq!(StatementOrder::for_target("aarch64", "neon"), StatementOrder::Creation);
    /// ```
    pub fn for_target(arch: &str, features: &str) -> Self {
        let x86 = arch == "x86_64" || arch == "x86";
        if x86 && !features.split(',').any(|f| f == "avx512f") { StatementOrder::RegisterPressure } else { StatementOrder::Creation }
    }

    /// [`for_target`](Self::for_target) of the target being built when called from a build
    /// script; elsewhere (a test, the CLI) of the target this crate was compiled for.
    ///
    /// ```
    /// use codegen::emit::StatementOrder;
    /// // Not in a build script: the target this example was compiled for.
    /// let x86 = cfg!(any(target_arch = "x86", target_arch = "x86_64"));
    /// let expected = if x86 && !cfg!(target_feature = "avx512f") { StatementOrder::RegisterPressure } else { StatementOrder::Creation };
    /// assert_eq!(StatementOrder::of_build_target(), expected);
    /// ```
    pub fn of_build_target() -> Self {
        match (std::env::var("CARGO_CFG_TARGET_ARCH"), std::env::var("CARGO_CFG_TARGET_FEATURE")) {
            (Ok(arch), features) => Self::for_target(&arch, &features.unwrap_or_default()),
            (Err(_), _) => {
                let avx512 = if cfg!(target_feature = "avx512f") { "avx512f" } else { "" };
                Self::for_target(std::env::consts::ARCH, avx512)
            }
        }
    }
}

/// Everything `outputs` need, `given` nodes as leaves, operands before their users, in `order`.
pub fn schedule(g: &Graph, outputs: &[Id], given: &HashSet<Id>, order: StatementOrder) -> Vec<Id> {
    let reachable = g.reachable_given(outputs, given);
    match order {
        StatementOrder::Creation => reachable,
        StatementOrder::RegisterPressure => register_pressure(g, &reachable, outputs, given),
    }
}

/// A ready operation's priority: the values it ends, how recently its operands were computed
/// (0: none computed here), and creation order.
type Priority = (usize, usize, Reverse<Id>);

/// The greedy list schedule: leaves (literals, inputs, `given` nodes) first, as they are read
/// from memory where they are used, then one ready operation at a time.
fn register_pressure(g: &Graph, reachable: &[Id], outputs: &[Id], given: &HashSet<Id>) -> Vec<Id> {
    let computed = |id: Id| g.node(id).is_operation() && !given.contains(&id);
    let (operations, leaves): (Vec<Id>, Vec<Id>) = reachable.iter().partition(|&&id| computed(id));
    let operands = |id: Id| g.node(id).operands().filter(|&x| computed(x)).collect();
    let mut pins = vec![0; g.len()];
    for o in outputs {
        pins[o.0 as usize] += 1;
    }
    let mut order = leaves;
    order.extend(Schedule::new(g.len(), &operations, operands, pins).run());
    order
}

/// The state of the greedy list schedule: which nodes wait for operands, which values are still
/// needed, and the ready nodes by priority.
struct Schedule {
    /// The nodes to schedule.
    nodes: Vec<Id>,
    /// Distinct scheduled operands of each node.
    operands: Vec<Vec<Id>>,
    /// The nodes using each value, each once.
    users: Vec<Vec<Id>>,
    /// Per node: operands not yet scheduled.
    waiting: Vec<usize>,
    /// Per value: users not yet scheduled, plus the pins that keep it live to the end.
    needed: Vec<usize>,
    /// Per node: its position in the schedule plus one, 0 until scheduled.
    time: Vec<usize>,
    ready: BTreeSet<Priority>,
    priority: Vec<Option<Priority>>,
}

impl Schedule {
    fn new(n: usize, nodes: &[Id], operands: impl Fn(Id) -> Vec<Id>, pins: Vec<usize>) -> Self {
        let mut s = Schedule {
            nodes: nodes.to_vec(),
            operands: vec![Vec::new(); n],
            users: vec![Vec::new(); n],
            waiting: vec![0; n],
            needed: pins,
            time: vec![0; n],
            ready: BTreeSet::new(),
            priority: vec![None; n],
        };
        for &id in nodes {
            let mut ops = operands(id);
            ops.sort();
            ops.dedup();
            for &x in &ops {
                s.users[x.0 as usize].push(id);
                s.needed[x.0 as usize] += 1;
            }
            s.waiting[id.0 as usize] = ops.len();
            s.operands[id.0 as usize] = ops;
        }
        s
    }

    fn run(mut self) -> Vec<Id> {
        let mut order = Vec::with_capacity(self.nodes.len());
        for id in std::mem::take(&mut self.nodes) {
            if self.waiting[id.0 as usize] == 0 {
                self.make_ready(id);
            }
        }
        while let Some(p) = self.ready.pop_last() {
            let id = p.2.0;
            self.priority[id.0 as usize] = None;
            order.push(id);
            self.time[id.0 as usize] = order.len();
            self.written(id);
        }
        order
    }

    /// Updates the schedule after `id` was written: its operands are needed once less (the
    /// last remaining user of one gains priority) and its users wait for one operand less.
    fn written(&mut self, id: Id) {
        for k in 0..self.operands[id.0 as usize].len() {
            let x = self.operands[id.0 as usize][k].0 as usize;
            self.needed[x] -= 1;
            if self.needed[x] == 1
                && let Some(&last) = self.users[x].iter().find(|u| self.time[u.0 as usize] == 0)
                && self.priority[last.0 as usize].is_some()
            {
                self.make_ready(last);
            }
        }
        for k in 0..self.users[id.0 as usize].len() {
            let u = self.users[id.0 as usize][k];
            self.waiting[u.0 as usize] -= 1;
            if self.waiting[u.0 as usize] == 0 {
                self.make_ready(u);
            }
        }
    }

    /// Enters (or re-enters, with its priority recomputed) a ready operation.
    fn make_ready(&mut self, id: Id) {
        if let Some(old) = self.priority[id.0 as usize].take() {
            self.ready.remove(&old);
        }
        let ops = &self.operands[id.0 as usize];
        let ends = ops.iter().filter(|x| self.needed[x.0 as usize] == 1).count();
        let latest = ops.iter().map(|x| self.time[x.0 as usize]).max().unwrap_or(0);
        let p = (ends, latest, Reverse(id));
        self.ready.insert(p);
        self.priority[id.0 as usize] = Some(p);
    }
}

/// The most values computed here that are live at once when `order` is followed (a value is
/// live from its computation to its last user, outputs to the end), counted after each
/// operation.
pub fn peak_live(g: &Graph, order: &[Id], outputs: &[Id], given: &HashSet<Id>) -> usize {
    let computed = |id: Id| g.node(id).is_operation() && !given.contains(&id);
    let mut last_use = vec![0usize; g.len()];
    for (t, &id) in order.iter().enumerate().filter(|&(_, &id)| computed(id)) {
        for x in g.node(id).operands() {
            last_use[x.0 as usize] = t;
        }
    }
    for o in outputs {
        last_use[o.0 as usize] = usize::MAX;
    }
    let (mut live, mut peak) = (0usize, 0usize);
    let mut ending = vec![0usize; order.len()];
    for (t, &id) in order.iter().enumerate() {
        if computed(id) {
            live += 1;
            // A value nothing uses ends where it is computed.
            if let Some(e) = ending.get_mut(last_use[id.0 as usize].max(t)) {
                *e += 1;
            }
        }
        // Counted after the operation: its result may take the register of an operand it ends.
        live -= ending[t];
        peak = peak.max(live);
    }
    peak
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::graph::Input;
    use rand::rngs::SmallRng;
    use rand::{Rng, SeedableRng};

    /// Every reachable node once, each computed node after its computed operands.
    fn assert_valid(g: &Graph, order: &[Id], outputs: &[Id], given: &HashSet<Id>) {
        let mut sorted = order.to_vec();
        sorted.sort();
        assert_eq!(sorted, g.reachable_given(outputs, given), "exactly the reachable nodes, each once");
        let mut position = vec![usize::MAX; g.len()];
        for (t, id) in order.iter().enumerate() {
            position[id.0 as usize] = t;
        }
        for (t, &id) in order.iter().enumerate().filter(|(_, id)| !given.contains(id)) {
            for x in g.node(id).operands() {
                assert!(position[x.0 as usize] < t, "{x:?} is written after its user {id:?}");
            }
        }
    }

    /// A random graph of `size` operations on a few inputs, with some nodes given.
    fn random_graph(rng: &mut SmallRng, size: usize) -> (Graph, Vec<Id>, HashSet<Id>) {
        let mut g = Graph::new();
        let mut nodes: Vec<Id> = (0..6).map(|i| g.input(Input::Q(i))).collect();
        nodes.push(g.lit(0.5));
        while nodes.len() < size {
            let (a, b) = (nodes[rng.gen_range(0..nodes.len())], nodes[rng.gen_range(0..nodes.len())]);
            let id = match rng.gen_range(0..5) {
                0 => g.add(a, b),
                1 => g.sub(a, b),
                2 => g.mul(a, b),
                3 => g.neg(a),
                _ => g.mul(a, a),
            };
            nodes.push(id);
        }
        let outputs: Vec<Id> = (0..8).map(|_| nodes[rng.gen_range(nodes.len() / 2..nodes.len())]).collect();
        let given = (0..4).map(|_| nodes[rng.gen_range(7..nodes.len())]).filter(|&id| g.node(id).is_operation()).collect();
        (g, outputs, given)
    }

    #[test]
    fn both_orders_write_every_needed_node_after_its_operands() {
        let mut rng = SmallRng::seed_from_u64(7);
        for _ in 0..200 {
            let (g, outputs, given) = random_graph(&mut rng, 300);
            for order in [StatementOrder::Creation, StatementOrder::RegisterPressure] {
                assert_valid(&g, &schedule(&g, &outputs, &given, order), &outputs, &given);
            }
        }
    }

    /// Eight products summed at the end: written as created, all eight are live at once; the
    /// greedy order adds each product as soon as it is computed.
    #[test]
    fn register_pressure_adds_each_product_as_soon_as_it_exists() {
        let mut g = Graph::new();
        let products: Vec<Id> = (0..8)
            .map(|i| {
                let (q, qd) = (g.input(Input::Q(i)), g.input(Input::Qd(i)));
                g.mul(q, qd)
            })
            .collect();
        let sum = products[1..].iter().fold(products[0], |s, &p| g.add(s, p));
        let none = HashSet::new();
        let peak = |order| peak_live(&g, &schedule(&g, &[sum], &none, order), &[sum], &none);
        assert_eq!(peak(StatementOrder::Creation), 8);
        assert_eq!(peak(StatementOrder::RegisterPressure), 2);
    }

    /// On the JS-10's bias forces (b = N(q, qd) qd), computed from the parameters alone: written
    /// as created, 96 values are live at some point; in the greedy order at most 50.
    #[test]
    fn register_pressure_keeps_fewer_values_live_in_the_js10_bias() {
        let robot = crate::fleet::tables().pop().unwrap().1;
        let fused = crate::generate::fused::Fused::build(&robot);
        let outputs = fused.quantity("bias").unwrap();
        let none = HashSet::new();
        let peak = |order| peak_live(&fused.graph, &schedule(&fused.graph, &outputs, &none, order), &outputs, &none);
        let (creation, pressure) = (peak(StatementOrder::Creation), peak(StatementOrder::RegisterPressure));
        assert!(pressure * 3 < creation * 2, "live at once: {pressure} in the greedy order, {creation} as created");
    }

    #[test]
    fn the_target_decides_the_order() {
        assert_eq!(StatementOrder::for_target("x86_64", ""), StatementOrder::RegisterPressure);
        assert_eq!(StatementOrder::for_target("x86", "sse2,avx2,fma"), StatementOrder::RegisterPressure);
        assert_eq!(StatementOrder::for_target("x86_64", "avx2,avx512bw,avx512f"), StatementOrder::Creation);
        // A feature whose name only contains avx512f is not it.
        assert_eq!(StatementOrder::for_target("x86_64", "avx512fp16x"), StatementOrder::RegisterPressure);
        assert_eq!(StatementOrder::for_target("aarch64", "neon,fp-armv8"), StatementOrder::Creation);
        assert_eq!(StatementOrder::for_target("riscv64", ""), StatementOrder::Creation);
    }
}
