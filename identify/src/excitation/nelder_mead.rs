//! Nelder-Mead simplex minimization with the dimension-adapted coefficients of Gao & Han (2012),
//! which keep the method from stalling in the 10-50 dimensions of an excitation problem.

/// The best point found.
pub(crate) struct Minimum {
    pub x: Vec<f64>,
    pub value: f64,
    pub evaluations: usize,
}

/// Relative spread of values and absolute size of the simplex below which it stops.
const VALUE_TOLERANCE: f64 = 1e-10;
const SIZE_TOLERANCE: f64 = 1e-9;

/// An objective that counts its evaluations and reads NaN as +infinity.
struct Counted<F> {
    f: F,
    evaluations: usize,
}

impl<F> Counted<F> {
    fn eval<E>(&mut self, x: &[f64]) -> Result<f64, E>
    where
        F: FnMut(&[f64]) -> Result<f64, E>,
    {
        self.evaluations += 1;
        (self.f)(x).map(|v| if v.is_nan() { f64::INFINITY } else { v })
    }
}

/// Minimizes `f` from `x0` with an initial simplex of `step` along each axis, within
/// `max_evaluations` evaluations (a step in progress may take up to n more). NaN values count
/// as +infinity; an `Err` from `f` stops it.
pub(crate) fn minimize<E>(f: impl FnMut(&[f64]) -> Result<f64, E>, x0: &[f64], step: f64, max_evaluations: usize) -> Result<Minimum, E> {
    let n = x0.len();
    let mut objective = Counted { f, evaluations: 0 };
    if n == 0 {
        let value = objective.eval(x0)?;
        return Ok(Minimum { x: Vec::new(), value, evaluations: 1 });
    }
    let mut simplex: Vec<(Vec<f64>, f64)> = Vec::with_capacity(n + 1);
    for i in 0..=n {
        let mut x = x0.to_vec();
        if i > 0 {
            x[i - 1] += step;
        }
        let value = objective.eval(&x)?;
        simplex.push((x, value));
    }
    let d = n.max(2) as f64;
    let (expand, contract, shrink) = (1.0 + 2.0 / d, 0.75 - 1.0 / (2.0 * d), 1.0 - 1.0 / d);
    while objective.evaluations < max_evaluations && !converged(&simplex) {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        let centroid = centroid(&simplex[..n]);
        let worst = simplex[n].clone();
        let along = |t: f64| -> Vec<f64> { centroid.iter().zip(&worst.0).map(|(c, w)| c + t * (c - w)).collect() };
        let reflected = along(1.0);
        let r = objective.eval(&reflected)?;
        if r < simplex[0].1 {
            let expanded = along(expand);
            let e = objective.eval(&expanded)?;
            simplex[n] = if e < r { (expanded, e) } else { (reflected, r) };
        } else if r < simplex[n - 1].1 {
            simplex[n] = (reflected, r);
        } else {
            // Outside the simplex if the reflection beat the worst vertex, inside otherwise.
            let outside = r < worst.1;
            let contracted = along(if outside { contract } else { -contract });
            let c = objective.eval(&contracted)?;
            if (outside && c <= r) || (!outside && c < worst.1) {
                simplex[n] = (contracted, c);
            } else {
                shrink_towards_best(&mut simplex, shrink, &mut objective)?;
            }
        }
    }
    let evaluations = objective.evaluations;
    let best = simplex.into_iter().min_by(|a, b| a.1.total_cmp(&b.1));
    let (x, value) = best.unwrap_or_else(|| (x0.to_vec(), f64::INFINITY));
    Ok(Minimum { x, value, evaluations })
}

fn centroid(points: &[(Vec<f64>, f64)]) -> Vec<f64> {
    let n = points.first().map_or(0, |p| p.0.len());
    let mut c = vec![0.0; n];
    for (x, _) in points {
        c.iter_mut().zip(x).for_each(|(c, x)| *c += x);
    }
    c.iter_mut().for_each(|c| *c /= points.len().max(1) as f64);
    c
}

fn shrink_towards_best<E, F: FnMut(&[f64]) -> Result<f64, E>>(
    simplex: &mut [(Vec<f64>, f64)],
    factor: f64,
    objective: &mut Counted<F>,
) -> Result<(), E> {
    let Some((best, rest)) = simplex.split_first_mut() else { return Ok(()) };
    for (x, value) in rest {
        x.iter_mut().zip(&best.0).for_each(|(x, b)| *x = b + factor * (*x - b));
        *value = objective.eval(x)?;
    }
    Ok(())
}

/// Values within a relative `VALUE_TOLERANCE` and vertices within `SIZE_TOLERANCE` of each other.
fn converged(simplex: &[(Vec<f64>, f64)]) -> bool {
    let (lo, hi) = simplex.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.1), hi.max(p.1)));
    let flat = hi - lo <= VALUE_TOLERANCE * lo.abs().max(1e-300);
    let Some((first, rest)) = simplex.split_first() else { return true };
    let small = rest.iter().all(|(x, _)| x.iter().zip(&first.0).all(|(a, b)| (a - b).abs() <= SIZE_TOLERANCE));
    flat && small
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::convert::Infallible;

    fn rosenbrock(x: &[f64]) -> Result<f64, Infallible> {
        Ok(x.windows(2).map(|w| 100.0 * (w[1] - w[0] * w[0]).powi(2) + (1.0 - w[0]).powi(2)).sum())
    }

    #[test]
    fn finds_the_minimum_of_rosenbrock_in_2_and_4_dimensions() {
        for n in [2, 4] {
            let m = minimize(rosenbrock, &vec![-1.2; n], 0.5, 20_000).unwrap();
            assert!(m.value < 1e-10, "{n}: {} after {}", m.value, m.evaluations);
            assert!(m.x.iter().all(|x| (x - 1.0).abs() < 1e-4), "{:?}", m.x);
        }
    }

    #[test]
    fn stops_at_the_budget_and_passes_errors_on() {
        let m = minimize(rosenbrock, &[-1.2, 1.0], 0.5, 30).unwrap();
        assert!(m.evaluations <= 30 + 3, "{}", m.evaluations);
        let mut calls = 0;
        let failing = |_: &[f64]| {
            calls += 1;
            if calls > 5 { Err("stop") } else { Ok(1.0) }
        };
        assert_eq!(minimize(failing, &[0.0, 0.0, 0.0], 1.0, 100).err(), Some("stop"));
        let nan = minimize(|_: &[f64]| Ok::<_, Infallible>(f64::NAN), &[0.0], 1.0, 50).unwrap();
        assert_eq!(nan.value, f64::INFINITY);
    }
}
