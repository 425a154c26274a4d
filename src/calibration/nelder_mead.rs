//! Nelder-Mead simplex minimisation (Nelder & Mead 1965; the standard coefficients
//! reflection 1, expansion 2, contraction 1/2, shrink 1/2), deterministic.

// Index loops over the N coordinates read like the textbook update formulas.
#![allow(clippy::needless_range_loop)]

/// Minimises `f` from `start` with initial step `step` per coordinate, for at most
/// `max_evaluations`; returns the best point and its value. `f` returns None where it cannot
/// be evaluated (treated as +inf).
pub fn minimize<const N: usize>(
    mut f: impl FnMut([f64; N]) -> Option<f64>,
    start: [f64; N],
    step: [f64; N],
    max_evaluations: usize,
    mut progress: impl FnMut(usize, f64),
) -> ([f64; N], f64) {
    let mut evaluations = 0usize;
    let mut eval = |x: [f64; N], evaluations: &mut usize| {
        *evaluations += 1;
        f(x).filter(|v| v.is_finite()).unwrap_or(f64::INFINITY)
    };
    let mut simplex: Vec<([f64; N], f64)> = Vec::with_capacity(N + 1);
    simplex.push((start, eval(start, &mut evaluations)));
    for i in 0..N {
        let mut x = start;
        x[i] += step[i];
        simplex.push((x, eval(x, &mut evaluations)));
    }
    while evaluations < max_evaluations {
        simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
        progress(evaluations, simplex[0].1);
        let worst = simplex[N];
        let mut centroid = [0.0; N];
        for (x, _) in &simplex[..N] {
            for i in 0..N {
                centroid[i] += x[i] / N as f64;
            }
        }
        let along = |t: f64| {
            let mut x = [0.0; N];
            for i in 0..N {
                x[i] = centroid[i] + t * (worst.0[i] - centroid[i]);
            }
            x
        };
        let reflected = along(-1.0);
        let fr = eval(reflected, &mut evaluations);
        if fr < simplex[0].1 {
            let expanded = along(-2.0);
            let fe = eval(expanded, &mut evaluations);
            simplex[N] = if fe < fr {
                (expanded, fe)
            } else {
                (reflected, fr)
            };
        } else if fr < simplex[N - 1].1 {
            simplex[N] = (reflected, fr);
        } else {
            let contracted = if fr < worst.1 {
                along(-0.5)
            } else {
                along(0.5)
            };
            let fc = eval(contracted, &mut evaluations);
            if fc < worst.1.min(fr) {
                simplex[N] = (contracted, fc);
            } else {
                let best = simplex[0].0;
                for point in simplex.iter_mut().skip(1) {
                    for i in 0..N {
                        point.0[i] = best[i] + 0.5 * (point.0[i] - best[i]);
                    }
                    point.1 = eval(point.0, &mut evaluations);
                }
            }
        }
        let spread = simplex
            .iter()
            .map(|p| p.1)
            .fold(f64::NEG_INFINITY, f64::max)
            - simplex.iter().map(|p| p.1).fold(f64::INFINITY, f64::min);
        if spread.abs() < 1e-10 {
            break;
        }
    }
    simplex.sort_by(|a, b| a.1.total_cmp(&b.1));
    (simplex[0].0, simplex[0].1)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_the_rosenbrock_function() {
        let (x, v) = minimize(
            |x: [f64; 2]| Some((1.0 - x[0]).powi(2) + 100.0 * (x[1] - x[0] * x[0]).powi(2)),
            [-1.2, 1.0],
            [0.5, 0.5],
            2000,
            |_, _| {},
        );
        assert!(
            (x[0] - 1.0).abs() < 1e-3 && (x[1] - 1.0).abs() < 1e-3 && v < 1e-6,
            "{x:?} {v}"
        );
    }
}
