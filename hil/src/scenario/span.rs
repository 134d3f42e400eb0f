//! Spans: when a loop is occupied, a count holds or a fault is injected, as tick ranges.
//!
//! Three shapes, chosen by the keys present:
//! - segment: `from` (default 0) and `until` (exclusive, default the run's end);
//! - repeated pattern: `from`, `until`, `every = P` and `width = W`: on for `W` ticks every `P`;
//! - single events: `at = [t, ...]`, each on for `width` ticks (default 1).

use std::ops::Range;

use super::error::ScenarioError;
use super::file::SpanFields;

/// A set of ticks, as sorted, non-overlapping ranges.
#[derive(Clone, Debug, PartialEq, Eq, Default)]
pub struct Span {
    ranges: Vec<Range<u32>>,
}

impl Span {
    /// The ticks of `fields` within a run of `ticks` ticks.
    ///
    /// # Errors
    /// [`ScenarioError::TickOutOfRange`] for a tick at or past `ticks`,
    /// [`ScenarioError::BadSpan`] for keys that do not fit together or cover no tick,
    /// [`ScenarioError::Overlap`] for events that overlap each other.
    pub fn compile(fields: &SpanFields, ticks: u32, what: &str) -> Result<Span, ScenarioError> {
        let bad = |why: &str| ScenarioError::BadSpan { what: what.to_owned(), why: why.to_owned() };
        let out_of_range = |tick: u32| ScenarioError::TickOutOfRange { what: what.to_owned(), tick, ticks };
        let width = fields.width.unwrap_or(1);
        if width == 0 {
            return Err(bad("width must be at least 1"));
        }
        let mut ranges = Vec::new();
        if let Some(at) = &fields.at {
            if fields.from.is_some() || fields.until.is_some() || fields.every.is_some() {
                return Err(bad("`at` (single events) cannot be combined with from/until/every"));
            }
            if at.is_empty() {
                return Err(bad("`at` lists no tick"));
            }
            for &t in at {
                let end = t.checked_add(width).ok_or_else(|| out_of_range(t))?;
                if end > ticks {
                    return Err(out_of_range(end - 1));
                }
                ranges.push(t..end);
            }
        } else {
            let from = fields.from.unwrap_or(0);
            let until = fields.until.unwrap_or(ticks);
            if from >= ticks {
                return Err(out_of_range(from));
            }
            if until > ticks {
                return Err(out_of_range(until - 1));
            }
            if until <= from {
                return Err(bad(&format!("empty: from {from} until {until} (until is exclusive)")));
            }
            match fields.every {
                None if fields.width.is_some() => {
                    return Err(bad("`width` needs `every` (a pattern) or `at` (events)"));
                }
                None => ranges.push(from..until),
                Some(0) => return Err(bad("every must be at least 1")),
                Some(every) if width > every => {
                    return Err(bad(&format!("width {width} longer than the period every = {every}")));
                }
                Some(every) => {
                    let mut t = from;
                    while t < until {
                        ranges.push(t..(t + width).min(until));
                        t = t.saturating_add(every);
                    }
                }
            }
        }
        ranges.sort_by_key(|r| (r.start, r.end));
        for pair in ranges.windows(2) {
            if let [a, b] = pair
                && b.start < a.end
            {
                return Err(ScenarioError::Overlap {
                    what: what.to_owned(),
                    first: a.clone(),
                    second: b.clone(),
                });
            }
        }
        Ok(Span { ranges })
    }

    /// True when `t` is in the span.
    #[must_use]
    pub fn contains(&self, t: u32) -> bool {
        self.ranges.iter().any(|r| r.contains(&t))
    }

    /// The ranges, sorted.
    #[must_use]
    pub fn ranges(&self) -> &[Range<u32>] {
        &self.ranges
    }

    /// The first range of `self` that overlaps one of `other`, with it.
    #[must_use]
    pub fn overlap(&self, other: &Span) -> Option<(Range<u32>, Range<u32>)> {
        self.ranges.iter().find_map(|a| {
            other.ranges.iter().find(|b| a.start < b.end && b.start < a.end).map(|b| (a.clone(), b.clone()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fields(from: Option<u32>, until: Option<u32>, every: Option<u32>, width: Option<u32>) -> SpanFields {
        SpanFields { from, until, every, width, at: None }
    }

    #[test]
    fn segment_pattern_and_events() {
        let s = Span::compile(&fields(Some(2), Some(5), None, None), 10, "x").unwrap();
        assert_eq!(s.ranges().to_vec(), vec![2..5]);
        let s = Span::compile(&fields(Some(0), Some(10), Some(4), Some(2)), 10, "x").unwrap();
        assert_eq!(s.ranges(), &[0..2, 4..6, 8..10]);
        let e = SpanFields { at: Some(vec![7, 1]), width: Some(2), ..SpanFields::default() };
        assert_eq!(Span::compile(&e, 10, "x").unwrap().ranges(), &[1..3, 7..9]);
        let whole = Span::compile(&SpanFields::default(), 10, "x").unwrap();
        assert!(whole.contains(0) && whole.contains(9) && !whole.contains(10));
    }

    #[test]
    fn out_of_range_empty_and_overlapping_spans_are_errors() {
        assert!(matches!(
            Span::compile(&fields(Some(3), Some(11), None, None), 10, "x"),
            Err(ScenarioError::TickOutOfRange { tick: 10, ticks: 10, .. })
        ));
        assert!(matches!(
            Span::compile(&fields(Some(10), None, None, None), 10, "x"),
            Err(ScenarioError::TickOutOfRange { tick: 10, .. })
        ));
        assert!(matches!(
            Span::compile(&fields(Some(5), Some(5), None, None), 10, "x"),
            Err(ScenarioError::BadSpan { .. })
        ));
        let e = SpanFields { at: Some(vec![9]), width: Some(2), ..SpanFields::default() };
        assert!(matches!(Span::compile(&e, 10, "x"), Err(ScenarioError::TickOutOfRange { tick: 10, .. })));
        let e = SpanFields { at: Some(vec![1, 2]), width: Some(2), ..SpanFields::default() };
        assert!(matches!(Span::compile(&e, 10, "x"), Err(ScenarioError::Overlap { .. })));
        assert!(matches!(
            Span::compile(&fields(None, None, Some(2), Some(3)), 10, "x"),
            Err(ScenarioError::BadSpan { .. })
        ));
        let e = SpanFields { at: Some(vec![1]), from: Some(0), ..SpanFields::default() };
        assert!(matches!(Span::compile(&e, 10, "x"), Err(ScenarioError::BadSpan { .. })));
        assert!(matches!(
            Span::compile(&SpanFields { at: Some(vec![u32::MAX]), ..SpanFields::default() }, 10, "x"),
            Err(ScenarioError::TickOutOfRange { .. })
        ));
    }
}
