//! The `[sweep]` table of a scenario: its axes, as written, and the grid of points they span.
//!
//! ```toml
//! [sweep]
//! "reference.amplitude_rad" = [0.1, 0.15]           # a dotted scenario key and its values
//! "flow.speeds_cm_s" = [[0.0], [22.7]]              # axes multiply unless zipped
//! "control.rate_hz" = { from = 500.0, to = 1000.0, count = 3 }   # 500, 750, 1000
//! "seeds.base" = { from = 1, to = 7, step = 2 }     # 1, 3, 5, 7 (integers stay integers)
//! zip = [["reference.amplitude_rad", "reference.offset_rad"]]    # move together
//! ```
//!
//! A key is any scenario key as a dotted path, array elements by index
//! (`"controllers[1].learning.filter_beta"`). The axes multiply in the order they are
//! written, the first slowest; keys in one `zip` group form one axis (the place of its first
//! key), their lists of equal length. Keys without a dot are the table's own settings (`zip`).

use toml::de::{DeTable, DeValue};

/// Most values one axis may take.
pub const MAX_AXIS_VALUES: usize = 100_000;

/// Most points a sweep may span (their product).
pub const MAX_POINTS: usize = 1_000_000;

/// One axis: the keys that move together (one unless zipped) and their values at each point
/// (`values[p][k]` for key `k` at point `p`).
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    pub keys: Vec<String>,
    pub values: Vec<Vec<toml::Value>>,
}

/// The sweep's axes in the order they multiply.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Axes {
    pub axes: Vec<Axis>,
}

/// A sweep error: the key of `[sweep]` it concerns, the byte offset where it is written, what
/// is wrong.
#[derive(Debug, Clone, PartialEq)]
pub struct AxisError {
    /// The entry of `[sweep]` (a scenario key, or `zip`).
    pub key: String,
    /// Byte offset of the entry in the scenario's text (0 where unknown).
    pub offset: usize,
    pub message: String,
}

impl Axes {
    /// The axes of the `[sweep]` table of scenario `text` (none without one).
    ///
    /// # Errors
    /// [`AxisError`] for a value that is not a list or a range, an empty or too long list, a
    /// bad range, a zip group naming a key that is not an axis or two groups sharing a key,
    /// zipped lists of different lengths, or a grid of more than [`MAX_POINTS`] points.
    pub fn from_text(text: &str) -> Result<Self, AxisError> {
        // values from the owned parse, the written order and places from the spanned one
        let (Ok(owned), Ok(root)) = (toml::from_str::<toml::Table>(text), DeTable::parse(text))
        else {
            // the scenario's own parse reports the syntax error with its place
            return Ok(Self::default());
        };
        let (Some(sweep), Some(spanned)) = (owned.get("sweep"), root.get_ref().get("sweep")) else {
            return Ok(Self::default());
        };
        let sweep_offset = spanned.span().start;
        let (toml::Value::Table(table), DeValue::Table(spans)) = (sweep, spanned.get_ref()) else {
            return Err(AxisError {
                key: "sweep".into(),
                offset: sweep_offset,
                message: "must be a table of scenario keys and their values".into(),
            });
        };
        let mut entries: Vec<(&str, &toml::Value, usize)> = table
            .iter()
            .map(|(k, v)| {
                let offset = spans
                    .iter()
                    .find(|(sk, _)| sk.get_ref().as_ref() == k.as_str())
                    .map_or(sweep_offset, |(sk, _)| sk.span().start);
                (k.as_str(), v, offset)
            })
            .collect();
        entries.sort_by_key(|e| e.2);
        let mut single: Vec<(String, usize, Vec<toml::Value>)> = Vec::new();
        let mut zip: Option<(&toml::Value, usize)> = None;
        for (key, value, offset) in entries {
            if !key.contains(['.', '[']) {
                match key {
                    "zip" => zip = Some((value, offset)),
                    other => {
                        return Err(AxisError {
                            key: other.into(),
                            offset,
                            message: "not a setting of [sweep] (its settings: zip) nor a dotted \
                                      scenario key (\"table.key\")"
                                .into(),
                        });
                    }
                }
                continue;
            }
            let values = axis_values(key, value, offset)?;
            single.push((key.to_owned(), offset, values));
        }
        let groups = match zip {
            Some((value, offset)) => zip_groups(value, offset, &single)?,
            None => Vec::new(),
        };
        let mut axes = Vec::new();
        let mut used = vec![false; single.len()];
        for (k, (key, _, values)) in single.iter().enumerate() {
            if used[k] {
                continue;
            }
            let group = groups.iter().find(|g| g.contains(&k));
            let Some(group) = group else {
                used[k] = true;
                axes.push(Axis {
                    keys: vec![key.clone()],
                    values: values.iter().map(|v| vec![v.clone()]).collect(),
                });
                continue;
            };
            let len = values.len();
            for &m in group {
                used[m] = true;
                let (other, offset, vals) = &single[m];
                if vals.len() != len {
                    return Err(AxisError {
                        key: other.clone(),
                        offset: *offset,
                        message: format!(
                            "zipped with `{key}`: has {} values, `{key}` has {len}",
                            vals.len()
                        ),
                    });
                }
            }
            axes.push(Axis {
                keys: group.iter().map(|&m| single[m].0.clone()).collect(),
                values: (0..len)
                    .map(|p| group.iter().map(|&m| single[m].2[p].clone()).collect())
                    .collect(),
            });
        }
        let axes = Self { axes };
        if axes.point_count().is_none_or(|n| n > MAX_POINTS) {
            return Err(AxisError {
                key: "sweep".into(),
                offset: sweep_offset,
                message: format!(
                    "the axes span more than {MAX_POINTS} points: split the study into several \
                     sweeps"
                ),
            });
        }
        Ok(axes)
    }

    /// Whether the scenario sweeps nothing.
    #[must_use]
    pub fn is_empty(&self) -> bool {
        self.axes.is_empty()
    }

    /// The number of points (the product of the axes' lengths; `None` on overflow).
    #[must_use]
    pub fn point_count(&self) -> Option<usize> {
        self.axes
            .iter()
            .try_fold(1_usize, |n, a| n.checked_mul(a.values.len()))
    }

    /// The axis indices of point `p` (row-major, the first axis slowest).
    #[must_use]
    pub fn indices(&self, mut p: usize) -> Vec<usize> {
        let mut out = vec![0; self.axes.len()];
        for (slot, axis) in out.iter_mut().zip(&self.axes).rev() {
            let n = axis.values.len();
            *slot = p % n;
            p /= n;
        }
        out
    }

    /// The (key, value) assignments of point `p`, in axis then key order.
    #[must_use]
    pub fn assignments(&self, p: usize) -> Vec<(String, toml::Value)> {
        self.indices(p)
            .into_iter()
            .zip(&self.axes)
            .flat_map(|(i, axis)| axis.keys.iter().cloned().zip(axis.values[i].clone()))
            .collect()
    }
}

/// The values of one axis: a list, or a range table.
fn axis_values(
    key: &str,
    value: &toml::Value,
    offset: usize,
) -> Result<Vec<toml::Value>, AxisError> {
    let err = |message: String| AxisError {
        key: key.to_owned(),
        offset,
        message,
    };
    let values = match value {
        toml::Value::Array(items) => items.clone(),
        toml::Value::Table(t) => range(t).map_err(err)?,
        _ => {
            return Err(err(
                "must be a list of values (`[a, b]`) or a range (`{ from = a, to = b, count = n }` \
                 or `{ from = a, to = b, step = s }`)"
                    .into(),
            ));
        }
    };
    if values.is_empty() {
        return Err(err("has no values".into()));
    }
    if values.len() > MAX_AXIS_VALUES {
        return Err(err(format!(
            "has {} values, more than {MAX_AXIS_VALUES}",
            values.len()
        )));
    }
    Ok(values)
}

/// A range `{ from, to, count }` (evenly spaced, both ends included) or `{ from, to, step }`
/// (from `from` by `step` while not past `to`; integers when all three are).
fn range(t: &toml::Table) -> Result<Vec<toml::Value>, String> {
    let number = |name: &str| -> Result<Option<(f64, Option<i64>)>, String> {
        match t.get(name) {
            None => Ok(None),
            Some(toml::Value::Integer(i)) => Ok(Some((*i as f64, Some(*i)))),
            Some(toml::Value::Float(x)) => Ok(Some((*x, None))),
            Some(_) => Err(format!("the range's `{name}` must be a number")),
        }
    };
    if let Some(k) = t
        .keys()
        .find(|k| !["from", "to", "count", "step"].contains(&k.as_str()))
    {
        return Err(format!(
            "the range has an unknown setting `{k}` (settings: from, to, count or step)"
        ));
    }
    let (Some(from), Some(to)) = (number("from")?, number("to")?) else {
        return Err("a range needs `from` and `to`".into());
    };
    if !(from.0.is_finite() && to.0.is_finite()) {
        return Err("the range's ends must be finite".into());
    }
    match (number("count")?, number("step")?) {
        (Some(_), Some(_)) => Err("a range takes `count` or `step`, not both".into()),
        (None, None) => Err("a range needs `count` (values, ends included) or `step`".into()),
        (Some((_, count)), None) => {
            let n = count
                .filter(|&n| (1..=MAX_AXIS_VALUES as i64).contains(&n))
                .ok_or(format!(
                    "the range's `count` must be an integer from 1 to {MAX_AXIS_VALUES}"
                ))? as usize;
            if n == 1 {
                return Ok(vec![toml::Value::Float(from.0)]);
            }
            Ok((0..n)
                .map(|k| {
                    let s = k as f64 / (n - 1) as f64;
                    toml::Value::Float(from.0 + s * (to.0 - from.0))
                })
                .collect())
        }
        (None, Some(step)) => {
            if !(step.0.is_finite() && step.0 != 0.0) || (to.0 - from.0) * step.0 < 0.0 {
                return Err(
                    "the range's `step` must be non-zero and lead from `from` to `to`".into(),
                );
            }
            // a relative allowance so that 0.1 by 0.1 to 0.3 keeps its end
            let n = ((to.0 - from.0) / step.0 * (1.0 + 1e-12)).floor() + 1.0;
            if n > MAX_AXIS_VALUES as f64 {
                return Err(format!("the range has more than {MAX_AXIS_VALUES} values"));
            }
            let n = n as usize;
            Ok(match (from.1, step.1, to.1) {
                (Some(a), Some(s), Some(_)) => (0..n)
                    .map(|k| toml::Value::Integer(a + s * k as i64))
                    .collect(),
                _ => (0..n)
                    .map(|k| toml::Value::Float(from.0 + step.0 * k as f64))
                    .collect(),
            })
        }
    }
}

/// The zip groups as indices into `single`.
fn zip_groups(
    value: &toml::Value,
    offset: usize,
    single: &[(String, usize, Vec<toml::Value>)],
) -> Result<Vec<Vec<usize>>, AxisError> {
    let err = |message: String| AxisError {
        key: "zip".into(),
        offset,
        message,
    };
    let shape = "must be a list of groups of keys, `[[\"a.b\", \"c.d\"]]`";
    let toml::Value::Array(groups) = value else {
        return Err(err(shape.into()));
    };
    let mut out: Vec<Vec<usize>> = Vec::new();
    for group in groups {
        let toml::Value::Array(keys) = group else {
            return Err(err(shape.into()));
        };
        let mut members = Vec::new();
        for key in keys {
            let toml::Value::String(k) = key else {
                return Err(err(shape.into()));
            };
            let Some(m) = single.iter().position(|s| &s.0 == k) else {
                return Err(err(format!("`{k}` is not an axis of [sweep]")));
            };
            if out.iter().flatten().chain(&members).any(|&x| x == m) {
                return Err(err(format!("`{k}` is in two zip groups (or twice in one)")));
            }
            members.push(m);
        }
        if members.len() < 2 {
            return Err(err("a zip group needs at least two keys".into()));
        }
        members.sort_unstable();
        out.push(members);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn axes(sweep: &str) -> Result<Axes, AxisError> {
        Axes::from_text(&format!("name = \"x\"\n\n[sweep]\n{sweep}"))
    }

    #[test]
    fn lists_multiply_in_written_order_the_first_axis_slowest() {
        let a = axes("\"z.b\" = [1, 2, 3]\n\"a.c\" = [[0.0], [22.7]]\n").unwrap();
        assert_eq!(a.point_count(), Some(6));
        assert_eq!(a.axes[0].keys, ["z.b"]);
        let p = a.assignments(4);
        assert_eq!(p[0], ("z.b".into(), toml::Value::Integer(3)));
        assert_eq!(
            p[1],
            (
                "a.c".into(),
                toml::Value::Array(vec![toml::Value::Float(0.0)])
            )
        );
    }

    #[test]
    fn ranges_by_count_include_both_ends_and_integer_steps_stay_integers() {
        let a = axes("\"c.r\" = { from = 500.0, to = 1000.0, count = 3 }\n\"s.b\" = { from = 1, to = 7, step = 2 }\n")
            .unwrap();
        let floats: Vec<f64> = a.axes[0]
            .values
            .iter()
            .map(|v| v[0].as_float().unwrap())
            .collect();
        assert_eq!(floats, [500.0, 750.0, 1000.0]);
        let ints: Vec<i64> = a.axes[1]
            .values
            .iter()
            .map(|v| v[0].as_integer().unwrap())
            .collect();
        assert_eq!(ints, [1, 3, 5, 7]);
    }

    #[test]
    fn zipped_keys_form_one_axis_and_must_have_equal_lengths() {
        let a = axes("\"r.a\" = [0.1, 0.2]\n\"f.s\" = [[0.0], [1.0], [2.0]]\n\"r.o\" = [0.5, 0.6]\nzip = [[\"r.a\", \"r.o\"]]\n")
            .unwrap();
        assert_eq!(a.point_count(), Some(6));
        assert_eq!(a.axes[0].keys, ["r.a", "r.o"]);
        assert_eq!(
            a.assignments(3)[..2],
            [
                ("r.a".into(), toml::Value::Float(0.2)),
                ("r.o".into(), toml::Value::Float(0.6))
            ]
        );
        let e = axes("\"r.a\" = [0.1, 0.2]\n\"r.o\" = [0.5]\nzip = [[\"r.a\", \"r.o\"]]\n")
            .unwrap_err();
        assert_eq!(e.key, "r.o");
        assert!(e.message.contains("1 values"), "{}", e.message);
    }

    #[test]
    fn malformed_axes_are_refused_naming_their_entry() {
        for (sweep, key, says) in [
            ("\"r.a\" = 0.1\n", "r.a", "list of values"),
            ("\"r.a\" = []\n", "r.a", "no values"),
            ("\"r.a\" = { from = 1.0, to = 2.0 }\n", "r.a", "count"),
            (
                "\"r.a\" = { from = 2.0, to = 1.0, step = 0.5 }\n",
                "r.a",
                "step",
            ),
            ("\"r.a\" = { from = 1, to = 2, cont = 2 }\n", "r.a", "cont"),
            ("speeds = [1]\n", "speeds", "dotted"),
            ("\"r.a\" = [1]\nzip = [[\"r.a\", \"q.b\"]]\n", "zip", "q.b"),
        ] {
            let e = axes(sweep).unwrap_err();
            assert_eq!(e.key, key, "{sweep}");
            assert!(e.message.contains(says), "{sweep}: {}", e.message);
            assert!(e.offset > 0);
        }
    }

    #[test]
    fn a_grid_past_the_point_limit_is_refused() {
        let e = axes("\"a.a\" = { from = 1, to = 2000, step = 1 }\n\"b.b\" = { from = 1, to = 1000, step = 1 }\n")
            .unwrap_err();
        assert_eq!(e.key, "sweep");
    }
}
