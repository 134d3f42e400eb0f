//! `--arrivals` and `--ped-arrivals`: a Poisson rate per group, checked against the site before
//! any work.
//!
//! A flag takes one of three forms:
//! - `RATE`: every group of the flag's kind gets `RATE`;
//! - `R1,R2,...`: one rate per group of the flag's kind, in the site file's group order;
//! - `NAME=RATE,...`: the named groups get their rate, every other group of the kind 0.
//!
//! Vehicle rates are per lane (every lane of the group gets the rate), in vehicles per hour;
//! pedestrian rates are per crosswalk (pedestrian group), in pedestrians per hour. A rate must be
//! a finite number ≥ 0.

use sotl_firmware::site::{GroupKind, Intersection};

use crate::site_sim::error::SiteSimError;

/// Which groups a rate flag is for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RateKind {
    /// `--arrivals`: vehicle groups, per lane.
    Vehicle,
    /// `--ped-arrivals`: pedestrian groups.
    Pedestrian,
}

impl RateKind {
    fn flag(self) -> &'static str {
        match self {
            RateKind::Vehicle => "--arrivals",
            RateKind::Pedestrian => "--ped-arrivals",
        }
    }

    fn noun(self) -> &'static str {
        match self {
            RateKind::Vehicle => "vehicle",
            RateKind::Pedestrian => "pedestrian",
        }
    }

    fn holds(self, kind: &GroupKind) -> bool {
        match self {
            RateKind::Vehicle => matches!(kind, GroupKind::Vehicle(_)),
            RateKind::Pedestrian => matches!(kind, GroupKind::Pedestrian(_)),
        }
    }
}

/// Parses `text` for `site`: the rate per hour of every group, in group order (0 for groups of
/// the other kind).
///
/// # Errors
/// [`SiteSimError::RateNotANumber`] for a rate that is not a number; [`SiteSimError::BadRate`]
/// for one negative or not finite, a list of the wrong length, or a name that is no group of the
/// kind.
pub fn parse_rates<const G: usize, const P: usize, const L: usize>(
    text: &str,
    kind: RateKind,
    site: &Intersection<G, P, L>,
    names: &[String],
) -> Result<Vec<f64>, SiteSimError> {
    let flag = kind.flag();
    let bad = |entry: &str, reason: String| SiteSimError::BadRate { flag, text: entry.to_owned(), reason };
    let eligible: Vec<usize> =
        site.groups().iter().enumerate().filter(|(_, g)| kind.holds(&g.kind)).map(|(i, _)| i).collect();
    let rate = |entry: &str| -> Result<f64, SiteSimError> {
        let value: f64 = entry.trim().parse().map_err(|source| SiteSimError::RateNotANumber {
            flag,
            text: entry.to_owned(),
            source,
        })?;
        if !value.is_finite() || value < 0.0 {
            return Err(bad(entry, "a rate must be a finite number ≥ 0 per hour".to_owned()));
        }
        Ok(value)
    };
    let mut rates = vec![0.0; site.groups().len()];
    let entries: Vec<&str> = text.split(',').collect();
    if entries.iter().any(|e| e.contains('=')) {
        for entry in entries {
            let (name, value) =
                entry.split_once('=').ok_or_else(|| bad(entry, "expected NAME=RATE".to_owned()))?;
            let index =
                names.iter().position(|n| n == name.trim()).filter(|i| eligible.contains(i)).ok_or_else(
                    || bad(entry, format!("the site has no {} group {:?}", kind.noun(), name.trim())),
                )?;
            rates[index] = rate(value)?;
        }
    } else if entries.len() == 1 {
        let value = rate(entries[0])?;
        for &i in &eligible {
            rates[i] = value;
        }
    } else if entries.len() == eligible.len() {
        for (&i, entry) in eligible.iter().zip(entries) {
            rates[i] = rate(entry)?;
        }
    } else {
        return Err(bad(
            text,
            format!(
                "{} rates for {} {} groups (give one, one per group, or NAME=RATE)",
                entries.len(),
                eligible.len(),
                kind.noun()
            ),
        ));
    }
    Ok(rates)
}
