//! The TOML layout of a site file, as serde reads it: every value keeps its span, so a later
//! error can name its line.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Spanned;

/// A whole site file.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawSite {
    pub site: Spanned<RawHeader>,
    #[serde(default)]
    pub group: Vec<Spanned<RawGroup>>,
    #[serde(default)]
    pub phase: Vec<Spanned<RawPhase>>,
    #[serde(default, rename = "loop")]
    pub loops: Vec<Spanned<RawLoop>>,
    /// `[intergreen]`: `FROM = { TO = seconds, ... }`.
    #[serde(default)]
    pub intergreen: BTreeMap<Spanned<String>, BTreeMap<Spanned<String>, Spanned<f64>>>,
}

/// `[site]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawHeader {
    pub name: Spanned<String>,
    /// Seconds, or `"paper"` for the paper profile's abstract tick.
    pub tick: Spanned<toml::Value>,
    #[serde(default)]
    pub min_intergreen: Option<Spanned<f64>>,
    /// `"matrix"` (default) or `"clearance"`.
    #[serde(default)]
    pub intergreen: Option<Spanned<String>>,
    /// `"cyclic"` (default) or `"demand"`.
    #[serde(default)]
    pub order: Option<Spanned<String>>,
}

/// One `[[group]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawGroup {
    pub name: Spanned<String>,
    /// `"vehicle"` or `"pedestrian"`.
    pub kind: Spanned<String>,
    pub yellow: Option<Spanned<f64>>,
    pub red_clearance: Option<Spanned<f64>>,
    pub red_yellow: Option<Spanned<f64>>,
    /// `"green"` (default) or `"flashing-yellow-arrow"`.
    pub permissive_display: Option<Spanned<String>>,
    pub walk: Option<Spanned<f64>>,
    pub flashing_dont_walk: Option<Spanned<f64>>,
    /// Metres.
    pub crossing_length: Option<Spanned<f64>>,
    /// `"red"`, `"yellow"` or `"dark"`; red for vehicle groups and dark for pedestrian groups
    /// by default.
    pub flash: Option<Spanned<String>>,
    #[serde(default)]
    pub forbidden: Vec<Spanned<String>>,
    #[serde(default)]
    pub permissive: Vec<Spanned<String>>,
}

/// One `[[phase]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawPhase {
    pub name: Spanned<String>,
    pub groups: Spanned<Vec<Spanned<String>>>,
    pub min_green: Spanned<f64>,
    pub max_green: Option<Spanned<f64>>,
}

/// One `[[loop]]`.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct RawLoop {
    pub name: Spanned<String>,
    /// `"stop-line"`, `"advance"`, `"exit"` or `"push-button"`.
    pub kind: Spanned<String>,
    pub group: Spanned<String>,
    pub lane: Option<Spanned<u8>>,
    /// Metres upstream (advance) or downstream (exit).
    pub distance: Option<Spanned<f64>>,
}
