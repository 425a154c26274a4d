//! Finds where a key path (`controllers[1].learning.filter_beta`) sits in a scenario's text, so
//! that errors found after parsing (out-of-range values) can name the line and column too.

use toml::de::{DeTable, DeValue};

/// 1-based line and column of a byte offset.
pub fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

enum Segment<'a> {
    Key(&'a str),
    Index(usize),
}

fn segments(path: &str) -> Vec<Segment<'_>> {
    let mut out = Vec::new();
    for part in path.split('.') {
        let (key, rest) = part.split_once('[').map_or((part, ""), |(k, r)| (k, r));
        if !key.is_empty() {
            out.push(Segment::Key(key));
        }
        for index in rest.split('[') {
            if let Ok(i) = index.trim_end_matches(']').parse() {
                out.push(Segment::Index(i));
            }
        }
    }
    out
}

/// Byte span of the value at `path`, or of its deepest existing parent (a key left at its
/// default has no place of its own). None if the text does not parse.
pub fn span_of(text: &str, path: &str) -> Option<core::ops::Range<usize>> {
    let root = DeTable::parse(text).ok()?;
    let mut span = None;
    let mut table: Option<&DeTable<'_>> = Some(root.get_ref());
    let mut array: Option<&[toml::Spanned<DeValue<'_>>]> = None;
    for segment in segments(path) {
        let value = match segment {
            Segment::Key(k) => table.and_then(|t| t.get(k)),
            Segment::Index(i) => array.and_then(|a| a.get(i)),
        };
        let Some(value) = value else { break };
        span = Some(value.span());
        table = None;
        array = None;
        match value.get_ref() {
            DeValue::Table(t) => table = Some(t),
            DeValue::Array(a) => array = Some(a),
            _ => {}
        }
    }
    span
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_a_key_inside_an_array_of_tables() {
        let text = "[reference]\nperiod_s = 30.0\n\n[[controllers]]\nname = \"a\"\n\n[[controllers]]\nname = \"b\"\n[controllers.learning]\nfilter_beta = 1.5\n";
        let span = span_of(text, "controllers[1].learning.filter_beta").unwrap();
        assert_eq!(line_column(text, span.start), (10, 15));
        let span = span_of(text, "reference.period_s").unwrap();
        assert_eq!(line_column(text, span.start), (2, 12));
    }
}
