//! The header line: which field holds which quantity of which joint.

use super::error::{LogError, excerpt};
use std::collections::HashMap;

/// A per-joint quantity, named in the header by its prefix and the 1-based joint number.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub(crate) enum Group {
    Q,
    Qd,
    Qdd,
    Tau,
}

impl Group {
    pub(crate) const ALL: [Group; 4] = [Group::Q, Group::Qd, Group::Qdd, Group::Tau];

    pub(crate) fn prefix(self) -> &'static str {
        match self {
            Group::Q => "q",
            Group::Qd => "qd",
            Group::Qdd => "qdd",
            Group::Tau => "tau",
        }
    }

    /// The header name of joint `j` (0-based).
    pub(crate) fn name(self, j: usize) -> String {
        format!("{}{}", self.prefix(), j + 1)
    }
}

/// What a header name means, whatever the robot's joint count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
enum Name {
    Time,
    /// Group and 0-based joint.
    Joint(Group, usize),
}

fn parse_name(name: &str) -> Option<Name> {
    if name == "t" {
        return Some(Name::Time);
    }
    let digits = name.find(|c: char| c.is_ascii_digit())?;
    let (prefix, number) = name.split_at(digits);
    let group = Group::ALL.into_iter().find(|g| g.prefix() == prefix)?;
    // No leading zeros, no signs: `q01` is not `q1`.
    if number.starts_with('0') || !number.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let joint: usize = number.parse().ok()?;
    Some(Name::Joint(group, joint - 1))
}

/// Field positions (0-based) of each quantity in a validated header.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Header {
    pub line: usize,
    pub names: Vec<String>,
    pub time: usize,
    pub q: Vec<usize>,
    pub tau: Vec<usize>,
    pub qd: Option<Vec<usize>>,
    pub qdd: Option<Vec<usize>>,
}

/// Reads and checks the header of a log for `dof` joints.
pub(crate) fn parse_header(text: &str, line: usize, dof: usize) -> Result<Header, LogError> {
    let names: Vec<String> = text.split(',').map(|s| s.trim().to_string()).collect();
    if let Some(position) = names.iter().position(|n| n.is_empty()) {
        return Err(LogError::EmptyColumnName { line, position: position + 1 });
    }
    let positions = unique_positions(&names, line)?;
    let parsed: Vec<Option<Name>> = names.iter().map(|n| parse_name(n)).collect();
    if let Some(found) = implied_dof(&parsed).filter(|&m| m != dof) {
        return Err(LogError::JointCountMismatch { line, found, expected: dof });
    }
    let unknown: Vec<String> = names
        .iter()
        .zip(&parsed)
        .filter(|(_, p)| !matches!(p, Some(Name::Time)) && !matches!(p, Some(Name::Joint(_, j)) if *j < dof))
        .map(|(n, _)| excerpt(n))
        .collect();
    if !unknown.is_empty() {
        return Err(LogError::UnknownColumns { line, names: unknown, dof });
    }
    let find = |name: &str| positions.get(name).copied();
    let group = |g: Group| (0..dof).map(|j| find(&g.name(j)).ok_or_else(|| g.name(j))).collect::<Vec<_>>();
    let required = [group(Group::Q), group(Group::Tau)];
    let mut missing: Vec<String> = find("t").map_or_else(|| vec!["t".to_string()], |_| vec![]);
    missing.extend(required.iter().flatten().filter_map(|r| r.clone().err()));
    if !missing.is_empty() {
        return Err(LogError::MissingColumns { line, names: missing });
    }
    let [q, tau] = required.map(|r| r.into_iter().flatten().collect());
    let qd = optional_group(group(Group::Qd), Group::Qd, line, dof)?;
    let qdd = optional_group(group(Group::Qdd), Group::Qdd, line, dof)?;
    Ok(Header { line, time: find("t").unwrap_or(0), q, tau, qd, qdd, names })
}

/// Name to position, or the first repeated name.
fn unique_positions(names: &[String], line: usize) -> Result<HashMap<&str, usize>, LogError> {
    let mut positions = HashMap::with_capacity(names.len());
    for (i, name) in names.iter().enumerate() {
        if let Some(first) = positions.insert(name.as_str(), i) {
            return Err(LogError::DuplicateColumn { line, name: excerpt(name), first: first + 1, second: i + 1 });
        }
    }
    Ok(positions)
}

/// The joint count of a header that is a complete log for some robot: every name known, `q` and
/// `tau` for joints 1..m, `qd` and `qdd` for all of them or none.
fn implied_dof(parsed: &[Option<Name>]) -> Option<usize> {
    let mut count: HashMap<Group, usize> = HashMap::new();
    let mut m = 0;
    for p in parsed {
        match p {
            Some(Name::Time) => {}
            Some(Name::Joint(g, j)) => {
                *count.entry(*g).or_default() += 1;
                m = m.max(j + 1);
            }
            None => return None,
        }
    }
    let has = |g: Group| count.get(&g).copied().unwrap_or(0);
    let complete = has(Group::Q) == m && has(Group::Tau) == m && [Group::Qd, Group::Qdd].iter().all(|&g| has(g) == 0 || has(g) == m);
    // Names are unique, so m of them numbered 1..=m are exactly joints 1..m.
    (m > 0 && complete && parsed.contains(&Some(Name::Time))).then_some(m)
}

/// All positions of an optional group, none, or an error naming the missing ones.
fn optional_group(found: Vec<Result<usize, String>>, group: Group, line: usize, dof: usize) -> Result<Option<Vec<usize>>, LogError> {
    let missing: Vec<String> = found.iter().filter_map(|r| r.clone().err()).collect();
    match missing.len() {
        0 => Ok(Some(found.into_iter().flatten().collect())),
        n if n == dof => Ok(None),
        _ => Err(LogError::PartialGroup { line, group: group.prefix().to_string(), missing, dof }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_positions() {
        assert_eq!(parse_name("t"), Some(Name::Time));
        assert_eq!(parse_name("qdd12"), Some(Name::Joint(Group::Qdd, 11)));
        assert_eq!(parse_name("tau1"), Some(Name::Joint(Group::Tau, 0)));
        for bad in ["q0", "q01", "q", "q+1", "x1", "Q1", "q1a", "q99999999999999999999999"] {
            assert_eq!(parse_name(bad), None, "{bad}");
        }
        let h = parse_header("tau2, q2 ,t,q1,tau1", 3, 2).unwrap();
        assert_eq!((h.line, h.time, h.q.clone(), h.tau.clone(), h.qd.clone()), (3, 2, vec![3, 1], vec![4, 0], None));
    }

    #[test]
    fn joint_count_of_a_complete_header() {
        let names = |s: &str| s.split(',').map(parse_name).collect::<Vec<_>>();
        assert_eq!(implied_dof(&names("t,q1,q2,tau1,tau2,qd1,qd2")), Some(2));
        assert_eq!(implied_dof(&names("t,q1,q2,tau1,tau2,qd1")), None);
        assert_eq!(implied_dof(&names("t,q1,q3,tau1,tau2")), None);
        assert_eq!(implied_dof(&names("q1,tau1")), None);
        assert_eq!(implied_dof(&names("t,q1,tau1,x")), None);
    }
}
