//! The fields of the generated `Constants` struct, contributed by both backends: the AKB
//! combined constants and their scaled variants, and the standard parameters the fused
//! functions read. Also the combinations the generated code assumes to stay zero.

/// How a field is computed from the standard parameters `s` (see [`crate::parameters`]).
#[derive(Clone, Debug, PartialEq)]
pub enum Formula {
    /// `sum c * s[p]` over `(p, c)`.
    Linear(Vec<(usize, f64)>),
    /// `scale * field[base]`: a scaled use of another field, folded so it costs no run-time product.
    Scaled { base: usize, scale: f64 },
    /// The standard parameter `s[p]` itself.
    Standard(usize),
    /// A parameter-only node of the fused graph (its `k`-th precomputed node), computed once
    /// per parameter set so that run-time code reads it instead of recomputing it.
    Derived(usize),
}

/// One field.
#[derive(Clone, Debug, PartialEq)]
pub struct Slot {
    pub name: String,
    /// The formula as a person reads it (`izz3 + 0.649*hx3 - ixx3`).
    pub formula_text: String,
    pub value: f64,
    pub formula: Formula,
}

/// A combination of standard parameters that is zero for the table and that the generated code
/// treats as a structural zero: a parameter change that makes it non-zero needs regeneration.
#[derive(Clone, Debug, PartialEq)]
pub struct StructureCheck {
    pub combination: String,
    pub terms: Vec<(usize, f64)>,
}

/// The `Constants` fields in order, and the structure checks.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ConstantTable {
    pub slots: Vec<Slot>,
    pub checks: Vec<StructureCheck>,
}

impl ConstantTable {
    /// Appends the standard parameters that run-time code reads (`fields`, named after the
    /// parameters) and the checks that the parameters which are not `live` (zero in the table,
    /// built in by the fused backend as literal zeros) stay zero.
    pub fn add_standard(&mut self, fields: &[usize], values: &[f64], live: &[usize]) {
        for &p in fields {
            let name = crate::parameters::name(p);
            self.slots.push(Slot { formula_text: name.clone(), name, value: values[p], formula: Formula::Standard(p) });
        }
        for (p, _) in values.iter().enumerate().filter(|(p, v)| **v == 0.0 && !live.contains(p)) {
            self.add_check(StructureCheck { combination: crate::parameters::name(p), terms: vec![(p, 1.0)] });
        }
    }

    /// Adds a check unless the same combination is already checked.
    pub fn add_check(&mut self, check: StructureCheck) {
        if !self.checks.iter().any(|c| c.combination == check.combination) {
            self.checks.push(check);
        }
    }

    /// The slot holding standard parameter `p`, if the fused functions read it.
    pub fn standard_slot(&self, p: usize) -> Option<usize> {
        self.slots.iter().position(|s| s.formula == Formula::Standard(p))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn standard_parameters_and_unique_checks() {
        let mut table = ConstantTable::default();
        table.add_check(StructureCheck { combination: "hy2".into(), terms: vec![(13, 1.0)] });
        let mut values = [0.0; 22];
        (values[0], values[12], values[5]) = (2.0, 0.5, 0.1);
        // The armatures (10 and 21) are live: zero, yet not structure.
        table.add_standard(&[0, 12], &values, &[0, 5, 10, 12, 21]);
        assert_eq!(table.slots.iter().map(|s| s.name.as_str()).collect::<Vec<_>>(), ["m1", "hx2"]);
        assert_eq!(table.standard_slot(12), Some(1));
        assert_eq!(table.checks.iter().filter(|c| c.combination == "hy2").count(), 1, "no duplicated check");
        assert_eq!(table.checks.len(), 17, "every zero parameter that is not live, once");
        assert!(!table.checks.iter().any(|c| c.combination == "ia1" || c.combination == "ia2"));
    }
}
