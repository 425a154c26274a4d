//! Decimation of a long trace for drawing: the first, minimum, maximum and last sample of each
//! time bin, so a 1 kHz bending angle keeps its drawn envelope with a bounded number of points.

/// Reduces a trace to the first, minimum, maximum and last sample of each of `buckets` equal
/// time bins over [t0, t1], which keeps its drawn appearance (the envelope of a fast
/// oscillation) with a bounded number of points.
pub(super) fn decimate(points: &[(f64, f64)], t0: f64, t1: f64, buckets: usize) -> Vec<(f64, f64)> {
    if points.len() <= 4 * buckets || t1 <= t0 {
        return points.to_vec();
    }
    let width = (t1 - t0) / buckets as f64;
    let mut out = Vec::with_capacity(4 * buckets + 4);
    let mut rest = points;
    while let Some(&(t_first, _)) = rest.first() {
        let end = t0 + (((t_first - t0) / width).floor() + 1.0) * width;
        let n = rest.iter().skip(1).take_while(|p| p.0 < end).count() + 1;
        let (bucket, tail) = rest.split_at(n.min(rest.len()));
        let mut idx = [0, 0, 0, bucket.len() - 1];
        for (i, p) in bucket.iter().enumerate() {
            if p.1 < bucket[idx[1]].1 {
                idx[1] = i;
            }
            if p.1 > bucket[idx[2]].1 {
                idx[2] = i;
            }
        }
        idx.sort_unstable();
        let mut last = None;
        for i in idx {
            if last != Some(i) {
                out.push(bucket[i]);
                last = Some(i);
            }
        }
        rest = tail;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decimation_keeps_extremes_and_bounds_the_points() {
        let pts: Vec<(f64, f64)> = (0..30_001)
            .map(|i| {
                let t = i as f64 / 1000.0;
                (
                    t,
                    (2.0 * std::f64::consts::PI * 1.2 * t).sin() * (1.0 + t / 30.0),
                )
            })
            .collect();
        let d = decimate(&pts, 0.0, 30.0, 500);
        assert!(d.len() <= 4 * 501, "{}", d.len());
        assert!(d.windows(2).all(|w| w[1].0 > w[0].0), "time order is kept");
        let max = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MIN, f64::max);
        let min = |v: &[(f64, f64)]| v.iter().map(|p| p.1).fold(f64::MAX, f64::min);
        assert_eq!(max(&d), max(&pts));
        assert_eq!(min(&d), min(&pts));
        assert_eq!(d.first(), pts.first());
        assert_eq!(d.last(), pts.last());
        let short = &pts[..100];
        assert_eq!(decimate(short, 0.0, 30.0, 500), short.to_vec());
    }
}
