//! The grid both figures share: flow speeds ascending (grouped to the micrometre per second)
//! and controllers in figure order ("PID", "PID-LRLES", then the others).

/// Controllers drawn in this order (columns, violins, boxes); others follow in order of
/// first appearance.
pub(super) const KNOWN_CONTROLLERS: [&str; 2] = ["PID", "PID-LRLES"];

/// Key of a flow speed for grouping: micrometres per second.
pub(super) fn speed_key(v: f64) -> i64 {
    (v * 1e6).round() as i64
}

/// Controllers in figure order: the known ones first, then the others by first appearance.
pub(super) fn order_controllers<'a>(names: impl Iterator<Item = &'a str> + Clone) -> Vec<String> {
    let mut out: Vec<String> = KNOWN_CONTROLLERS
        .iter()
        .filter(|k| names.clone().any(|n| n == **k))
        .map(|k| k.to_string())
        .collect();
    for n in names {
        if !out.iter().any(|o| o == n) {
            out.push(n.to_string());
        }
    }
    out
}

/// Sorted distinct flow speeds (by [`speed_key`]).
pub(super) fn order_speeds(speeds: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = speeds.collect();
    v.sort_by(f64::total_cmp);
    v.dedup_by(|a, b| speed_key(*a) == speed_key(*b));
    v
}
