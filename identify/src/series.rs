//! One quantity for every joint at every sample, stored sample by sample.

/// Values of one quantity (q, qd, qdd or tau) for `dof` joints at each of `len` samples.
///
/// Sample `k` is the contiguous slice [`at(k)`](Self::at), which is what a regressor takes;
/// [`joint(j)`](Self::joint) walks one joint's signal over time.
#[derive(Clone, Debug, PartialEq)]
pub struct JointSeries {
    dof: usize,
    values: Vec<f64>,
}

impl JointSeries {
    /// Samples given one after the other: `values[k * dof + j]` is joint `j` at sample `k`.
    /// `None` when `dof` is 0 or `values.len()` is not a multiple of `dof`.
    ///
    /// ```
    /// use js10_identify::JointSeries;
    /// let q = JointSeries::from_flat(2, vec![0.0, 1.0, 0.5, 1.5]).unwrap();
    /// assert_eq!((q.len(), q.at(1)), (2, Some(&[0.5, 1.5][..])));
    /// assert!(JointSeries::from_flat(2, vec![0.0; 3]).is_none());
    /// ```
    pub fn from_flat(dof: usize, values: Vec<f64>) -> Option<Self> {
        (dof > 0 && values.len().is_multiple_of(dof)).then_some(JointSeries { dof, values })
    }

    /// One signal per joint, all of the same length. `None` when `columns` is empty or ragged.
    ///
    /// ```
    /// use js10_identify::JointSeries;
    /// let q = JointSeries::from_columns(&[vec![0.0, 0.5], vec![1.0, 1.5]]).unwrap();
    /// assert_eq!(q.at(1), Some(&[0.5, 1.5][..]));
    /// assert_eq!(q.joint(1).collect::<Vec<_>>(), [1.0, 1.5]);
    /// ```
    pub fn from_columns(columns: &[Vec<f64>]) -> Option<Self> {
        let len = columns.first()?.len();
        if columns.iter().any(|c| c.len() != len) {
            return None;
        }
        let values = (0..len).flat_map(|k| columns.iter().map(move |c| c[k])).collect();
        Some(JointSeries { dof: columns.len(), values })
    }

    /// The number of joints.
    pub fn dof(&self) -> usize {
        self.dof
    }

    /// The number of samples.
    pub fn len(&self) -> usize {
        self.values.len() / self.dof
    }

    /// True when there are no samples.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// Every joint's value at sample `k`, or `None` past the last sample.
    pub fn at(&self, k: usize) -> Option<&[f64]> {
        let start = k.checked_mul(self.dof)?;
        self.values.get(start..start.checked_add(self.dof)?)
    }

    /// The samples in order, each `dof` values long.
    pub fn iter(&self) -> std::slice::ChunksExact<'_, f64> {
        self.values.chunks_exact(self.dof)
    }

    /// Joint `j`'s values over time (empty past the last joint).
    pub fn joint(&self, j: usize) -> impl Iterator<Item = f64> + '_ {
        let skip = if j < self.dof { j } else { self.values.len() };
        self.values.iter().skip(skip).step_by(self.dof).copied()
    }

    /// All values, sample after sample.
    pub fn as_flat(&self) -> &[f64] {
        &self.values
    }

    /// Joint `j`'s values over time as a vector: the layout filters work on.
    pub(crate) fn column(&self, j: usize) -> Vec<f64> {
        self.joint(j).collect()
    }

    /// Samples `start..end` (clamped to the samples there are).
    pub(crate) fn slice(&self, start: usize, end: usize) -> JointSeries {
        let end = end.min(self.len());
        let start = start.min(end);
        JointSeries { dof: self.dof, values: self.values[start * self.dof..end * self.dof].to_vec() }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_accessors_and_bounds() {
        let s = JointSeries::from_flat(3, (0..12).map(f64::from).collect()).unwrap();
        assert_eq!((s.dof(), s.len(), s.is_empty()), (3, 4, false));
        assert_eq!(s.at(3), Some(&[9.0, 10.0, 11.0][..]));
        assert_eq!((s.at(4), s.at(usize::MAX / 3 + 1)), (None, None));
        assert_eq!(s.joint(2).collect::<Vec<_>>(), [2.0, 5.0, 8.0, 11.0]);
        assert_eq!(s.joint(3).count(), 0);
        assert_eq!(s.iter().count(), 4);
        assert_eq!(s.slice(1, 3).as_flat(), &[3.0, 4.0, 5.0, 6.0, 7.0, 8.0]);
        assert_eq!(s.slice(3, 99).len(), 1);
        assert_eq!(s.slice(9, 2).len(), 0);
        assert!(JointSeries::from_flat(0, vec![]).is_none());
        assert!(JointSeries::from_columns(&[]).is_none());
        assert!(JointSeries::from_columns(&[vec![1.0], vec![]]).is_none());
    }
}
