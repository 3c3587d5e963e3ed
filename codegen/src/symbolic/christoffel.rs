//! B(q) and C(q) from the Christoffel symbols of the first kind of A(q):
//! `G_ijk = 1/2 (dA_ij/dq_k + dA_ik/dq_j - dA_jk/dq_i)`, `C_ij = G_ijj`, `B_i(jk) = 2 G_ijk`.

use super::trig::TrigSum;
use crate::model::JointKind;
use symbolica::domains::rational::Rational;

/// `(B, C)`: B is n x n(n-1)/2 in the pair order (1,2), (1,3), ..., C is n x n.
pub(super) fn coriolis_and_centrifugal(
    a: &[Vec<TrigSum>],
    kinds: &[JointKind],
    angles: &[Vec<usize>],
) -> (Vec<Vec<TrigSum>>, Vec<Vec<TrigSum>>) {
    let n = a.len();
    // da[l][j][k] = dA_jk / dq_l
    let da: Vec<Vec<Vec<TrigSum>>> =
        (0..n).map(|l| (0..n).map(|j| (0..n).map(|k| a[j][k].derivative(l, kinds, angles)).collect()).collect()).collect();
    let (one, minus_one, minus_half) = (Rational::one(), -Rational::one(), -(Rational::one() / Rational::from(2)));
    let combination = |terms: &[(&TrigSum, &Rational)]| {
        let mut e = TrigSum::default();
        for (t, factor) in terms {
            e.add_sum(t, factor);
        }
        e
    };
    // C_ij = dA_ij/dq_j - 1/2 dA_jj/dq_i
    let centrifugal = (0..n).map(|i| (0..n).map(|j| combination(&[(&da[j][i][j], &one), (&da[i][j][j], &minus_half)])).collect()).collect();
    // B_i(jk) = dA_ij/dq_k + dA_ik/dq_j - dA_jk/dq_i
    let coriolis = (0..n)
        .map(|i| {
            crate::numeric::christoffel::pairs_dyn(n)
                .map(|(j, k)| combination(&[(&da[k][i][j], &one), (&da[j][i][k], &one), (&da[i][j][k], &minus_one)]))
                .collect()
        })
        .collect();
    (coriolis, centrifugal)
}
