//! From TOML text to a validated [`SiteFile`]: names resolved to ids, seconds to milliseconds,
//! every value's span kept so that an error of the site model is reported at its line.

use std::collections::HashMap;
use std::ops::Range;

use sotl_firmware::site::{
    Conflict, Detector, DetectorKind, FlashMode, GroupId, GroupKind, GroupSet, Intersection, LoopId, Millis,
    PedestrianTiming, PermissiveDisplay, Phase, PhaseId, PhaseOrder, SignalGroup, SiteError, TickLength,
    TimeItem, VehicleTiming,
};
use toml::Spanned;

use crate::error::SiteFileError;
use crate::file_format::{RawGroup, RawHeader, RawLoop, RawPhase, RawSite};
use crate::site_file::SiteFile;
use crate::units::{metres, seconds};

/// Reads and validates a site file's text, with the given capacities.
///
/// # Errors
/// [`SiteFileError`] for the first problem, naming its line.
pub fn read_str_sized<const G: usize, const P: usize, const L: usize>(
    text: &str,
) -> Result<SiteFile<G, P, L>, SiteFileError> {
    let raw: RawSite = toml::from_str(text).map_err(|source| SiteFileError::Syntax {
        line: source.span().map(|s| line_of(text, &s)),
        source: Box::new(source),
    })?;
    let mut reader = Reader { text, spans: Spans::default(), names: Names::default() };
    let mut site = reader.header(&raw.site)?;
    for group in &raw.group {
        reader.group(&mut site, group)?;
    }
    for group in &raw.group {
        reader.conflicts(&mut site, group)?;
    }
    reader.intergreens(&mut site, &raw)?;
    for phase in &raw.phase {
        reader.phase(&mut site, phase)?;
    }
    for detector in &raw.loops {
        reader.detector(&mut site, detector)?;
    }
    site.validate().map_err(|e| reader.invalid(e))?;
    Ok(SiteFile {
        name: raw.site.get_ref().name.get_ref().clone(),
        intersection: site,
        group_names: reader.names.groups,
        phase_names: reader.names.phases,
        loop_names: reader.names.loops,
    })
}

/// The line (1-based) where a byte range starts.
fn line_of(text: &str, span: &Range<usize>) -> usize {
    text.get(..span.start).map_or(1, |before| before.matches('\n').count() + 1)
}

#[derive(Default)]
struct Names {
    groups: Vec<String>,
    phases: Vec<String>,
    loops: Vec<String>,
}

/// Where each value of the file sits, by the id it became.
#[derive(Default)]
struct Spans {
    header: Range<usize>,
    min_intergreen: Option<Range<usize>>,
    groups: Vec<GroupSpans>,
    /// The entry naming `b` in `a`'s `forbidden` or `permissive` list.
    conflicts: HashMap<(GroupId, GroupId), Range<usize>>,
    /// The `[intergreen]` value from `a` to `b`.
    intergreens: HashMap<(GroupId, GroupId), Range<usize>>,
    phases: Vec<PhaseSpans>,
    /// Each loop's `name` field.
    loop_names: Vec<Range<usize>>,
    /// Each loop's `group` field.
    loop_groups: Vec<Range<usize>>,
}

#[derive(Default)]
struct GroupSpans {
    name: Range<usize>,
    /// Yellow (vehicle) or flashing don't-walk (pedestrian): the clearance.
    clearance: Range<usize>,
    red_clearance: Option<Range<usize>>,
    red_yellow: Option<Range<usize>>,
    walk: Option<Range<usize>>,
    flash: Option<Range<usize>>,
}

struct PhaseSpans {
    name: Range<usize>,
    groups: Range<usize>,
    entries: HashMap<GroupId, Range<usize>>,
    min_green: Range<usize>,
    max_green: Option<Range<usize>>,
}

struct Reader<'a> {
    text: &'a str,
    spans: Spans,
    names: Names,
}

impl Reader<'_> {
    fn line(&self, span: &Range<usize>) -> usize {
        line_of(self.text, span)
    }

    fn bad(
        &self,
        span: &Range<usize>,
        item: String,
        field: &'static str,
        reason: impl Into<String>,
    ) -> SiteFileError {
        SiteFileError::BadField { line: self.line(span), item, field, reason: reason.into() }
    }

    fn time(&self, value: &Spanned<f64>, item: &str, field: &'static str) -> Result<Millis, SiteFileError> {
        seconds(*value.get_ref()).map_err(|e| self.bad(&value.span(), item.to_owned(), field, e.reason("s")))
    }

    fn keyword<T: Copy>(
        &self,
        value: &Spanned<String>,
        item: &str,
        field: &'static str,
        choices: &[(&str, T)],
    ) -> Result<T, SiteFileError> {
        choices.iter().find(|(word, _)| *word == value.get_ref()).map(|(_, v)| *v).ok_or_else(|| {
            let words: Vec<String> = choices.iter().map(|(w, _)| format!("\"{w}\"")).collect();
            self.bad(&value.span(), item.to_owned(), field, format!("must be one of {}", words.join(", ")))
        })
    }

    fn header<const G: usize, const P: usize, const L: usize>(
        &mut self,
        header: &Spanned<RawHeader>,
    ) -> Result<Intersection<G, P, L>, SiteFileError> {
        self.spans.header = header.span();
        let h = header.get_ref();
        let item = "[site]";
        let tick = match h.tick.get_ref() {
            toml::Value::String(s) if s == "paper" => TickLength::PAPER,
            toml::Value::Float(_) | toml::Value::Integer(_) => {
                let value = h.tick.get_ref().as_float().or(h.tick.get_ref().as_integer().map(|i| i as f64));
                let ms = seconds(value.unwrap_or(-1.0))
                    .map_err(|e| self.bad(&h.tick.span(), item.to_owned(), "tick", e.reason("s")))?;
                TickLength::from_millis(ms.0).ok_or_else(|| {
                    self.bad(&h.tick.span(), item.to_owned(), "tick", "must be longer than zero")
                })?
            }
            _ => {
                return Err(self.bad(
                    &h.tick.span(),
                    item.to_owned(),
                    "tick",
                    "must be seconds or \"paper\"",
                ));
            }
        };
        let mut site = Intersection::new(tick);
        if let Some(min) = &h.min_intergreen {
            site.set_min_intergreen(self.time(min, item, "min_intergreen")?);
            self.spans.min_intergreen = Some(min.span());
        }
        if let Some(order) = &h.order {
            let choices = [("cyclic", PhaseOrder::CyclicSkipping), ("demand", PhaseOrder::DemandDriven)];
            site.set_order(self.keyword(order, item, "order", &choices)?);
        }
        Ok(site)
    }

    /// True when `[site] intergreen = "clearance"` (the NEMA special case).
    fn clearance_mode(&self, header: &RawHeader) -> Result<bool, SiteFileError> {
        match &header.intergreen {
            Some(mode) => {
                self.keyword(mode, "[site]", "intergreen", &[("matrix", false), ("clearance", true)])
            }
            None => Ok(false),
        }
    }

    fn group<'r, const G: usize, const P: usize, const L: usize>(
        &mut self,
        site: &mut Intersection<G, P, L>,
        group: &'r Spanned<RawGroup>,
    ) -> Result<(), SiteFileError> {
        let g = group.get_ref();
        let item = format!("group `{}`", g.name.get_ref());
        self.unique(&g.name, "group", &self.names.groups)?;
        let pedestrian = self.keyword(&g.kind, &item, "kind", &[("vehicle", false), ("pedestrian", true)])?;
        let only_for = |field: Option<&Spanned<f64>>, name: &'static str, kind: &str| match field {
            Some(v) => Err(self.bad(&v.span(), item.clone(), name, format!("is only for {kind} groups"))),
            None => Ok(()),
        };
        let required = |field: Option<&'r Spanned<f64>>, name: &'static str| {
            field.ok_or_else(|| self.bad(&g.name.span(), item.clone(), name, "is missing"))
        };
        let red_clearance = match &g.red_clearance {
            Some(v) => self.time(v, &item, "red_clearance")?,
            None => Millis::ZERO,
        };
        let mut spans = GroupSpans {
            name: g.name.span(),
            red_clearance: g.red_clearance.as_ref().map(Spanned::span),
            red_yellow: g.red_yellow.as_ref().map(Spanned::span),
            walk: g.walk.as_ref().map(Spanned::span),
            flash: g.flash.as_ref().map(Spanned::span),
            ..GroupSpans::default()
        };
        let kind = if pedestrian {
            only_for(g.yellow.as_ref(), "yellow", "vehicle")?;
            only_for(g.red_yellow.as_ref(), "red_yellow", "vehicle")?;
            if let Some(d) = &g.permissive_display {
                return Err(self.bad(
                    &d.span(),
                    item.clone(),
                    "permissive_display",
                    "is only for vehicle groups",
                ));
            }
            let walk = required(g.walk.as_ref(), "walk")?;
            let fdw = required(g.flashing_dont_walk.as_ref(), "flashing_dont_walk")?;
            let length = required(g.crossing_length.as_ref(), "crossing_length")?;
            spans.clearance = fdw.span();
            GroupKind::Pedestrian(PedestrianTiming {
                walk: self.time(walk, &item, "walk")?,
                flashing_dont_walk: self.time(fdw, &item, "flashing_dont_walk")?,
                red_clearance,
                crossing_length: metres(*length.get_ref())
                    .map_err(|e| self.bad(&length.span(), item.clone(), "crossing_length", e.reason("m")))?,
            })
        } else {
            only_for(g.walk.as_ref(), "walk", "pedestrian")?;
            only_for(g.flashing_dont_walk.as_ref(), "flashing_dont_walk", "pedestrian")?;
            only_for(g.crossing_length.as_ref(), "crossing_length", "pedestrian")?;
            let yellow = required(g.yellow.as_ref(), "yellow")?;
            spans.clearance = yellow.span();
            let display = match &g.permissive_display {
                Some(d) => self.keyword(
                    d,
                    &item,
                    "permissive_display",
                    &[
                        ("green", PermissiveDisplay::Green),
                        ("flashing-yellow-arrow", PermissiveDisplay::FlashingYellowArrow),
                    ],
                )?,
                None => PermissiveDisplay::Green,
            };
            GroupKind::Vehicle(VehicleTiming {
                yellow: self.time(yellow, &item, "yellow")?,
                red_clearance,
                red_yellow: g.red_yellow.as_ref().map(|v| self.time(v, &item, "red_yellow")).transpose()?,
                permissive_display: display,
            })
        };
        let flash = match &g.flash {
            Some(f) => self.keyword(
                f,
                &item,
                "flash",
                &[("red", FlashMode::Red), ("yellow", FlashMode::Yellow), ("dark", FlashMode::Dark)],
            )?,
            None if pedestrian => FlashMode::Dark,
            None => FlashMode::Red,
        };
        site.add_group(SignalGroup { kind, flash })
            .map_err(|source| self.invalid_at(&g.name.span(), item, source))?;
        self.names.groups.push(g.name.get_ref().clone());
        self.spans.groups.push(spans);
        Ok(())
    }

    fn conflicts<const G: usize, const P: usize, const L: usize>(
        &mut self,
        site: &mut Intersection<G, P, L>,
        group: &Spanned<RawGroup>,
    ) -> Result<(), SiteFileError> {
        let g = group.get_ref();
        let item = format!("group `{}`", g.name.get_ref());
        let a = self.group_id(&g.name, &item)?;
        let lists = [(&g.forbidden, Conflict::Forbidden), (&g.permissive, Conflict::Permissive)];
        for (list, conflict) in lists {
            for other in list {
                let b = self.group_id(other, &item)?;
                let both = g.forbidden.iter().any(|f| f == other) && g.permissive.iter().any(|p| p == other);
                if both {
                    let reason = format!("lists `{}` that `forbidden` lists too", other.get_ref());
                    return Err(self.bad(&other.span(), item, "permissive", reason));
                }
                site.set_conflict(a, b, conflict)
                    .map_err(|source| self.invalid_at(&other.span(), item.clone(), source))?;
                self.spans.conflicts.insert((a, b), other.span());
            }
        }
        Ok(())
    }

    fn intergreens<const G: usize, const P: usize, const L: usize>(
        &mut self,
        site: &mut Intersection<G, P, L>,
        raw: &RawSite,
    ) -> Result<(), SiteFileError> {
        for (from_name, row) in &raw.intergreen {
            let item = format!("[intergreen] `{}`", from_name.get_ref());
            let from = self.group_id(from_name, &item)?;
            for (to_name, value) in row {
                let to = self.group_id(to_name, &item)?;
                let item = format!("intergreen from `{}` to `{}`", from_name.get_ref(), to_name.get_ref());
                let time = self.time(value, &item, "intergreen")?;
                site.set_intergreen(from, to, time)
                    .map_err(|source| self.invalid_at(&value.span(), item, source))?;
                self.spans.intergreens.insert((from, to), value.span());
            }
        }
        if self.clearance_mode(raw.site.get_ref())? {
            site.fill_intergreens_from_clearances().map_err(|e| self.invalid(e))?;
        }
        Ok(())
    }

    fn phase<const G: usize, const P: usize, const L: usize>(
        &mut self,
        site: &mut Intersection<G, P, L>,
        phase: &Spanned<RawPhase>,
    ) -> Result<(), SiteFileError> {
        let p = phase.get_ref();
        let item = format!("phase `{}`", p.name.get_ref());
        self.unique(&p.name, "phase", &self.names.phases)?;
        let mut groups = GroupSet::EMPTY;
        let mut entries = HashMap::new();
        for name in p.groups.get_ref() {
            let id = self.group_id(name, &item)?;
            groups = groups
                .with(id)
                .ok_or_else(|| self.invalid_at(&name.span(), item.clone(), SiteError::UnknownGroup(id)))?;
            entries.insert(id, name.span());
        }
        let min_green = self.time(&p.min_green, &item, "min_green")?;
        let max_green = p.max_green.as_ref().map(|v| self.time(v, &item, "max_green")).transpose()?;
        site.add_phase(Phase { groups, min_green, max_green })
            .map_err(|source| self.invalid_at(&p.name.span(), item, source))?;
        self.names.phases.push(p.name.get_ref().clone());
        self.spans.phases.push(PhaseSpans {
            name: p.name.span(),
            groups: p.groups.span(),
            entries,
            min_green: p.min_green.span(),
            max_green: p.max_green.as_ref().map(Spanned::span),
        });
        Ok(())
    }

    fn detector<const G: usize, const P: usize, const L: usize>(
        &mut self,
        site: &mut Intersection<G, P, L>,
        detector: &Spanned<RawLoop>,
    ) -> Result<(), SiteFileError> {
        let d = detector.get_ref();
        let item = format!("loop `{}`", d.name.get_ref());
        self.unique(&d.name, "loop", &self.names.loops)?;
        let group = self.group_id(&d.group, &item)?;
        #[derive(Clone, Copy)]
        enum Kind {
            StopLine,
            Advance,
            Exit,
            PushButton,
        }
        let choices = [
            ("stop-line", Kind::StopLine),
            ("advance", Kind::Advance),
            ("exit", Kind::Exit),
            ("push-button", Kind::PushButton),
        ];
        let kind = self.keyword(&d.kind, &item, "kind", &choices)?;
        let distance = match (&d.distance, kind) {
            (Some(v), Kind::Advance | Kind::Exit) => Some(
                metres(*v.get_ref())
                    .map_err(|e| self.bad(&v.span(), item.clone(), "distance", e.reason("m")))?,
            ),
            (Some(v), Kind::StopLine | Kind::PushButton) => {
                return Err(self.bad(&v.span(), item, "distance", "is only for advance and exit loops"));
            }
            (None, Kind::Advance | Kind::Exit) => {
                return Err(self.bad(
                    &d.name.span(),
                    item,
                    "distance",
                    "is missing (advance and exit loops need it)",
                ));
            }
            (None, Kind::StopLine | Kind::PushButton) => None,
        };
        let kind = match (kind, distance) {
            (Kind::Advance, Some(distance)) => DetectorKind::Advance { distance },
            (Kind::Exit, Some(distance)) => DetectorKind::Exit { distance },
            (Kind::PushButton, _) => DetectorKind::PushButton,
            _ => DetectorKind::StopLine,
        };
        let lane = d
            .lane
            .as_ref()
            .map_or(if matches!(kind, DetectorKind::PushButton) { 0 } else { 1 }, |l| *l.get_ref());
        site.add_detector(Detector { kind, group, lane })
            .map_err(|source| self.invalid_at(&d.name.span(), item, source))?;
        self.names.loops.push(d.name.get_ref().clone());
        self.spans.loop_names.push(d.name.span());
        self.spans.loop_groups.push(d.group.span());
        Ok(())
    }

    /// Refuses a second item of kind `what` called `name`.
    fn unique(
        &self,
        name: &Spanned<String>,
        what: &'static str,
        names: &[String],
    ) -> Result<(), SiteFileError> {
        let Some(first) = names.iter().position(|n| n == name.get_ref()) else { return Ok(()) };
        let first = match what {
            "group" => self.spans.groups.get(first).map(|g| g.name.clone()),
            "phase" => self.spans.phases.get(first).map(|p| p.name.clone()),
            _ => self.spans.loop_names.get(first).cloned(),
        };
        Err(SiteFileError::DuplicateName {
            line: self.line(&name.span()),
            first: first.map_or(1, |span| self.line(&span)),
            what,
            name: name.get_ref().clone(),
        })
    }

    fn group_id(&self, name: &Spanned<String>, used_by: &str) -> Result<GroupId, SiteFileError> {
        self.names
            .groups
            .iter()
            .position(|n| n == name.get_ref())
            .and_then(|i| u8::try_from(i).ok())
            .map(GroupId)
            .ok_or_else(|| SiteFileError::UnknownName {
                line: self.line(&name.span()),
                what: "group",
                name: name.get_ref().clone(),
                used_by: used_by.to_owned(),
            })
    }

    fn invalid_at(&self, span: &Range<usize>, item: String, source: SiteError) -> SiteFileError {
        SiteFileError::Invalid { line: self.line(span), item, source }
    }

    fn group_name(&self, id: GroupId) -> String {
        self.names.groups.get(id.index()).map_or_else(|| format!("#{}", id.0), |n| format!("`{n}`"))
    }

    fn phase_name(&self, id: PhaseId) -> String {
        self.names.phases.get(id.index()).map_or_else(|| format!("#{}", id.0), |n| format!("`{n}`"))
    }

    fn loop_name(&self, id: LoopId) -> String {
        self.names.loops.get(id.index()).map_or_else(|| format!("#{}", id.0), |n| format!("`{n}`"))
    }

    /// Places a site-model error at the value that breaks the rule.
    fn invalid(&self, error: SiteError) -> SiteFileError {
        let (span, item) = self.locate(error);
        self.invalid_at(&span, item, error)
    }

    fn locate(&self, error: SiteError) -> (Range<usize>, String) {
        let header = (self.spans.header.clone(), "[site]".to_owned());
        let group = |g: GroupId| self.spans.groups.get(g.index());
        let group_field = |g: GroupId, pick: fn(&GroupSpans) -> Option<Range<usize>>| {
            let span =
                group(g).and_then(|s| pick(s).or(Some(s.name.clone()))).unwrap_or(self.spans.header.clone());
            (span, format!("group {}", self.group_name(g)))
        };
        let phase = |p: PhaseId, pick: fn(&PhaseSpans) -> Option<Range<usize>>| {
            let span = self.spans.phases.get(p.index()).and_then(pick).unwrap_or(self.spans.header.clone());
            (span, format!("phase {}", self.phase_name(p)))
        };
        let pair =
            |a: GroupId, b: GroupId| format!("groups {} and {}", self.group_name(a), self.group_name(b));
        let conflict_entry = |a: GroupId, b: GroupId| {
            self.spans.conflicts.get(&(a, b)).cloned().or(group(a).map(|s| s.name.clone()))
        };
        // An intergreen's value, or what made it: the leaving group's clearance in clearance mode.
        let intergreen = |a: GroupId, b: GroupId| {
            let span = self.spans.intergreens.get(&(a, b)).cloned().or(group(a).map(|s| s.clearance.clone()));
            (
                span.unwrap_or(self.spans.header.clone()),
                format!("intergreen from {} to {}", self.group_name(a), self.group_name(b)),
            )
        };
        match error {
            SiteError::NoGroups | SiteError::CapacityExceeded(_) | SiteError::UnknownGroup(_) => header,
            SiteError::TimeNotOnTick(t) | SiteError::TimeOutOfRange(t) => match t {
                TimeItem::MinIntergreen => (
                    self.spans.min_intergreen.clone().unwrap_or(self.spans.header.clone()),
                    "[site]".to_owned(),
                ),
                TimeItem::Yellow(g) | TimeItem::FlashingDontWalk(g) => {
                    group_field(g, |s| Some(s.clearance.clone()))
                }
                TimeItem::RedClearance(g) => group_field(g, |s| s.red_clearance.clone()),
                TimeItem::RedYellow(g) => group_field(g, |s| s.red_yellow.clone()),
                TimeItem::Walk(g) => group_field(g, |s| s.walk.clone()),
                TimeItem::MinGreen(p) => phase(p, |s| Some(s.min_green.clone())),
                TimeItem::MaxGreen(p) => phase(p, |s| s.max_green.clone()),
                TimeItem::Intergreen(a, b) => intergreen(a, b),
            },
            SiteError::ZeroYellow(g) | SiteError::PedestrianClearanceTooShort(g) => {
                group_field(g, |s| Some(s.clearance.clone()))
            }
            SiteError::WalkTooShort(g) => group_field(g, |s| s.walk.clone()),
            SiteError::FlashModeUnsuited(g) => group_field(g, |s| s.flash.clone()),
            SiteError::SelfConflict(g) => (
                conflict_entry(g, g).unwrap_or(self.spans.header.clone()),
                format!("group {}", self.group_name(g)),
            ),
            SiteError::AsymmetricConflict { a, b } => (
                conflict_entry(a, b).unwrap_or(self.spans.header.clone()),
                format!("{} (listed under {} only)", pair(a, b), self.group_name(a)),
            ),
            SiteError::IntergreenMissing { from, to } => (
                conflict_entry(from, to).unwrap_or(self.spans.header.clone()),
                format!("intergreen from {} to {}", self.group_name(from), self.group_name(to)),
            ),
            SiteError::IntergreenBelowMinimum { from, to }
            | SiteError::IntergreenBelowClearance { from, to }
            | SiteError::IntergreenWithoutConflict { from, to } => intergreen(from, to),
            SiteError::EmptyPhase(p) | SiteError::PhaseHasUnknownGroup { phase: p, .. } => {
                phase(p, |s| Some(s.groups.clone()))
            }
            SiteError::PhaseHoldsForbiddenPair { phase: p, a, b } => {
                let span = self.spans.phases.get(p.index()).and_then(|s| s.entries.get(&b).cloned());
                (
                    span.unwrap_or(self.spans.header.clone()),
                    format!("phase {} with {}", self.phase_name(p), pair(a, b)),
                )
            }
            SiteError::ZeroMinGreen(p) => phase(p, |s| Some(s.min_green.clone())),
            SiteError::MaxGreenBelowMinGreen(p) => phase(p, |s| s.max_green.clone()),
            SiteError::GroupInNoPhase(g) => group_field(g, |s| Some(s.name.clone())),
            SiteError::LoopWithoutGroup(l)
            | SiteError::PushButtonOnVehicleGroup(l)
            | SiteError::VehicleLoopOnPedestrianGroup(l) => (
                self.spans.loop_groups.get(l.index()).cloned().unwrap_or(self.spans.header.clone()),
                format!("loop {}", self.loop_name(l)),
            ),
            _ => header,
        }
    }
}
