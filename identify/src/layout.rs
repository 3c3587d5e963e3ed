//! Where each standard parameter sits in the vector `theta`.
//!
//! Per link: the mass, the first moments `h = m c`, the inertia tensor about the link frame's
//! origin, the rotor armature `G^2 Jm`; per joint: viscous and Coulomb friction. The code
//! generator decides the order of `theta` (the columns of `P`); a [`Layout`] records it, so the
//! consistent fit knows which entries form a pseudo-inertia and which must be non-negative.

use crate::error::Error;

/// The ten inertial parameters of a link, in this order inside [`LinkSlots::inertial`].
pub const INERTIAL_NAMES: [&str; 10] = ["m", "hx", "hy", "hz", "ixx", "iyy", "izz", "ixy", "ixz", "iyz"];

/// What physical quantity a standard parameter is (for scales and messages).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Kind {
    Mass,
    FirstMoment,
    Inertia,
    Armature,
    Viscous,
    Coulomb,
}

/// The positions in `theta` of one link's (and its joint's) standard parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct LinkSlots {
    /// m, hx, hy, hz, ixx, iyy, izz, ixy, ixz, iyz (the inertia about the link frame's origin).
    pub inertial: [usize; 10],
    /// The rotor armature `G^2 Jm` (>= 0), if the model has one for this joint.
    pub armature: Option<usize>,
    /// Viscous friction `fv` (>= 0), if modelled.
    pub viscous: Option<usize>,
    /// Coulomb friction `fc` (>= 0), if modelled.
    pub coulomb: Option<usize>,
}

impl LinkSlots {
    /// The slots that hold a parameter constrained to be `>= 0` on their own.
    pub fn non_negative(&self) -> impl Iterator<Item = usize> + '_ {
        [self.armature, self.viscous, self.coulomb].into_iter().flatten()
    }
}

/// The order of the standard parameter vector `theta`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    links: Vec<LinkSlots>,
    len: usize,
}

impl Layout {
    /// A layout from explicit slots. Every index in `0..len` must be used exactly once, where
    /// `len` is the number of slots given.
    ///
    /// ```
    /// use js10_identify::{Layout, LinkSlots};
    /// let slots = LinkSlots { inertial: [0, 1, 2, 3, 4, 5, 6, 7, 8, 9], armature: None, viscous: Some(10), coulomb: None };
    /// let layout = Layout::new(vec![slots]).unwrap();
    /// assert_eq!(layout.len(), 11);
    /// assert!(Layout::new(vec![slots, slots]).is_err()); // indices used twice
    /// ```
    pub fn new(links: Vec<LinkSlots>) -> Result<Self, Error> {
        let used: Vec<usize> = links.iter().flat_map(|l| l.inertial.into_iter().chain(l.non_negative())).collect();
        let len = used.len();
        let mut seen = vec![false; len];
        for &k in &used {
            match seen.get_mut(k) {
                Some(s) if !*s => *s = true,
                Some(_) => return Err(Error::Layout(format!("index {k} is used twice; give every parameter its own index"))),
                None => return Err(Error::Layout(format!("index {k} is out of range: {len} parameters use indices 0..{len}"))),
            }
        }
        Ok(Layout { links, len })
    }

    /// Thirteen parameters per joint: the link's ten inertial parameters, the armature, `fv`,
    /// `fc` (joint 1's, then joint 2's, ...). The first eleven of each group are in the order of
    /// the code generator's `LinkParameter::ALL`.
    ///
    /// ```
    /// let layout = js10_identify::Layout::per_joint(6);
    /// assert_eq!(layout.len(), 78);
    /// assert_eq!(layout.names()[13], "m2");
    /// assert_eq!(layout.names()[12], "fc1");
    /// ```
    pub fn per_joint(dof: usize) -> Self {
        let links = (0..dof)
            .map(|i| {
                let base = 13 * i;
                LinkSlots {
                    inertial: std::array::from_fn(|k| base + k),
                    armature: Some(base + 10),
                    viscous: Some(base + 11),
                    coulomb: Some(base + 12),
                }
            })
            .collect();
        Layout { links, len: 13 * dof }
    }

    /// The code generator's constant table (`link * 11 + parameter`, eleven per link with the
    /// armature) followed by `fv, fc` of joint 1, `fv, fc` of joint 2, ...
    ///
    /// ```
    /// let layout = js10_identify::Layout::links_then_friction(2);
    /// assert_eq!(layout.names(), ["m1", "hx1", "hy1", "hz1", "ixx1", "iyy1", "izz1", "ixy1", "ixz1", "iyz1", "ia1",
    ///     "m2", "hx2", "hy2", "hz2", "ixx2", "iyy2", "izz2", "ixy2", "ixz2", "iyz2", "ia2", "fv1", "fc1", "fv2", "fc2"]);
    /// ```
    pub fn links_then_friction(dof: usize) -> Self {
        let links = (0..dof)
            .map(|i| LinkSlots {
                inertial: std::array::from_fn(|k| 11 * i + k),
                armature: Some(11 * i + 10),
                viscous: Some(11 * dof + 2 * i),
                coulomb: Some(11 * dof + 2 * i + 1),
            })
            .collect();
        Layout { links, len: 13 * dof }
    }

    /// Number of standard parameters.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True for a layout without parameters.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The links' slots, link 1 first.
    pub fn links(&self) -> &[LinkSlots] {
        &self.links
    }

    /// The kind of parameter at each index and the (0-based) link it belongs to.
    pub fn kinds(&self) -> Vec<(Kind, usize)> {
        let mut kinds = vec![(Kind::Mass, 0); self.len];
        for (link, s) in self.links.iter().enumerate() {
            for (k, &slot) in s.inertial.iter().enumerate() {
                kinds[slot] = (inertial_kind(k), link);
            }
            let scalars = [(s.armature, Kind::Armature), (s.viscous, Kind::Viscous), (s.coulomb, Kind::Coulomb)];
            for (slot, kind) in scalars {
                if let Some(slot) = slot {
                    kinds[slot] = (kind, link);
                }
            }
        }
        kinds
    }

    /// Names `m1, hx1, ..., ia1, fv1, fc1, m2, ...` (joints and links numbered from 1), in the
    /// order of `theta`.
    pub fn names(&self) -> Vec<String> {
        let mut names = vec![String::new(); self.len];
        for (link, s) in self.links.iter().enumerate() {
            let n = link + 1;
            for (k, &slot) in s.inertial.iter().enumerate() {
                names[slot] = format!("{}{n}", INERTIAL_NAMES[k]);
            }
            for (slot, prefix) in [(s.armature, "ia"), (s.viscous, "fv"), (s.coulomb, "fc")] {
                if let Some(slot) = slot {
                    names[slot] = format!("{prefix}{n}");
                }
            }
        }
        names
    }
}

fn inertial_kind(k: usize) -> Kind {
    match k {
        0 => Kind::Mass,
        1..=3 => Kind::FirstMoment,
        _ => Kind::Inertia,
    }
}
