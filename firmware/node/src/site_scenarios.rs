//! Hardware-in-the-loop scenarios of a site node, the same on the host and on the target: the
//! master's side of the bus is played here (a sync and the site detector pages every tick, the
//! lamp pages and fault reports read back), so the native node (this crate's tests, `sotl-hil
//! site`) and the emulated board (`site_hil` under QEMU) give one verdict list, compared by
//! `tools/site-hil.sh`.
//!
//! Four stories ([`Story`]), each played on a site with the site file's names it needs
//! ([`run_story`]; [`run_all`] plays all four with the four-phase site's names), each with one
//! verdict and a figure:
//! - `pedestrian-call-served-after-clearance`: one press of a pedestrian group's buttons while a
//!   given group is green; the walk must come, and only once every conflicting group's
//!   intergreen to it has passed since its green ended (figure: ticks from the press to the walk);
//! - `intergreen-held`: random demand on every loop and button for 300 s; every go that starts
//!   must start at least the intergreen after the end of every conflicting group's green
//!   (figure: the number of go starts judged);
//! - `monitor-trip-on-injected-conflict`: the monitor watches the lamps read back, and from
//!   tick 1000 two conflicting groups' green lamps read lit together (a welded load switch); the
//!   monitor must trip after more than 200 ms and by 500 ms (NEMA TS2, 100 ms ticks; on the
//!   paper's one-second tick, the paper profile: in the tick of the injection), the node must
//!   flash, flag `fail_safe` in its lamp pages and send its latched fault report (figure:
//!   ticks from the injection to the trip);
//! - `phase-skipped-without-demand`: vehicles on the through lanes only; once a served group was
//!   green, the groups without demand must never be green while two served groups are, in turn
//!   (figure: the served groups' greens counted).
//!
//! The HIL harness's site scenario files (`hil/site-scenarios/*.toml`) give each story its site
//! and names; the emulated board's `site_hil` takes the same on its command line.

use sotl_firmware::Method;
use sotl_firmware::phase_control::PhaseLamps;
use sotl_firmware::safety::supervisor::MonitorSource;
use sotl_firmware::safety::{LampReading, MonitorProfile, MonitorProgram};
use sotl_firmware::site::{GroupId, Indication, Intersection};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE};
use sotl_protocol::frames::sync;
use sotl_protocol::{AliveCounter, FaultCode, Message, NodeId, Page, TickEcho};

use crate::clock::Millis;
use crate::rng::SplitMix64;
use crate::site_node::{SiteNode, SiteNodeConfig};

/// One scenario's outcome.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Verdict {
    /// The scenario's name.
    pub name: &'static str,
    /// True when every expectation held.
    pub passed: bool,
    /// The scenario's figure (see the module docs); 0 when it failed before it.
    pub tick: u32,
}

/// The names of a site's groups and detectors, by index (as the site file gives them).
#[derive(Clone, Copy, Debug)]
pub struct SiteNames<'a> {
    /// Group names.
    pub groups: &'a [&'a str],
    /// Detector names.
    pub detectors: &'a [&'a str],
}

impl SiteNames<'_> {
    fn group(&self, name: &str) -> Option<GroupId> {
        self.groups.iter().position(|g| *g == name).and_then(|i| u8::try_from(i).ok()).map(GroupId)
    }

    /// Detector bits whose name starts with `prefix`.
    fn detectors_of(&self, prefix: &str) -> u64 {
        self.detectors
            .iter()
            .enumerate()
            .filter(|(_, d)| d.starts_with(prefix))
            .fold(0, |bits, (k, _)| bits | 1u64.checked_shl(u32::try_from(k).unwrap_or(64)).unwrap_or(0))
    }
}

/// The master's side of the bus for one site node.
struct Bench<const G: usize, const P: usize, const L: usize> {
    node: SiteNode<G, P, L>,
    id: NodeId,
    pages: u8,
    sync_counter: AliveCounter,
    detector_counter: AliveCounter,
    tick: u32,
    fail_safe_seen: bool,
    fault_report: Option<FaultCode>,
}

impl<const G: usize, const P: usize, const L: usize> Bench<G, P, L> {
    fn new(site: &Intersection<G, P, L>, source: MonitorSource) -> Option<Bench<G, P, L>> {
        let id = NodeId::new(7)?;
        let mut config = SiteNodeConfig::field(id, Method::SotlPhase, site.tick());
        config.source = source;
        let card = MonitorProgram::from_site(&site.safety_program().ok()?).ok()?;
        let node = SiteNode::new(&config, site, card).ok()?;
        let pages = Page::count_for(site.detectors().len(), DETECTORS_PER_PAGE)?;
        Some(Bench {
            node,
            id,
            pages,
            sync_counter: AliveCounter::ZERO,
            detector_counter: AliveCounter::ZERO,
            tick: 0,
            fail_safe_seen: false,
            fault_report: None,
        })
    }

    /// One tick with detector sample `presence`; the lamps handed out. With `readback`, the
    /// lamps read back (with `inject` forced green) go to the monitor.
    fn step(&mut self, presence: u64, readback: bool, inject: &[GroupId]) -> Option<PhaseLamps<G>> {
        let t = self.tick;
        self.tick = t.wrapping_add(1);
        let now = Millis::new(t.wrapping_mul(100));
        self.sync_counter = self.sync_counter.next();
        self.node.handle_message(
            now,
            Message::Sync(sync::Repr { counter: self.sync_counter, tick: t, ..Default::default() }),
        );
        for p in 0..self.pages {
            self.detector_counter = self.detector_counter.next();
            let shift = u32::from(p) * 16;
            let page = site_detectors::Repr {
                node: self.id,
                counter: self.detector_counter,
                page: Page::from_bits(p),
                last: p + 1 == self.pages,
                card_fault: false,
                presence: (presence.checked_shr(shift).unwrap_or(0) & 0xFFFF) as u16,
                fault: 0,
                tick: TickEcho::of(t),
            };
            self.node.handle_frame(now, &page.emit());
        }
        let mut last = None;
        while let Some(lamps) = self.node.poll_lamps() {
            if readback {
                let mut read = [LampReading::default(); G];
                for (r, shown) in read.iter_mut().zip(lamps.as_slice()) {
                    *r = LampReading::of_indication(*shown);
                }
                for g in inject {
                    if let Some(r) = read.get_mut(g.index()) {
                        *r = LampReading { red: false, yellow: false, green: true };
                    }
                }
                self.node.observe_readback(read.get(..lamps.as_slice().len()).unwrap_or(&[]));
            }
            last = Some(lamps);
        }
        while let Some(frame) = self.node.poll_transmit() {
            match Message::parse(&frame) {
                Ok(Message::SiteLampState(p)) => self.fail_safe_seen |= p.fail_safe,
                Ok(Message::FaultReport(r)) if r.latched => self.fault_report = Some(r.code),
                _ => {}
            }
        }
        last
    }
}

/// Which groups show their go (green, walk, flashing yellow arrow) in `lamps`.
fn going(lamps: &[Indication]) -> u64 {
    lamps.iter().enumerate().fold(0, |bits, (g, i)| {
        let go = matches!(i, Indication::Green | Indication::Walk | Indication::FlashingYellow);
        if go { bits | 1u64.checked_shl(u32::try_from(g).unwrap_or(64)).unwrap_or(0) } else { bits }
    })
}

/// Tracks when each group's go last ended, and judges each new go against the intergreens.
struct Intergreens<const G: usize> {
    ended: [Option<u32>; G],
    was: u64,
    starts: u32,
    broken: bool,
}

impl<const G: usize> Intergreens<G> {
    const fn new() -> Intergreens<G> {
        Intergreens { ended: [None; G], was: 0, starts: 0, broken: false }
    }

    fn observe<const P: usize, const L: usize>(
        &mut self,
        site: &Intersection<G, P, L>,
        t: u32,
        lamps: &[Indication],
    ) {
        let now = going(lamps);
        let n = lamps.len().min(G);
        for j in 0..n {
            let bit = 1u64 << j;
            if now & bit != 0 && self.was & bit == 0 {
                self.starts = self.starts.saturating_add(1);
                for (i, ended) in self.ended.iter().enumerate().take(n) {
                    let gi = GroupId(u8::try_from(i).unwrap_or(u8::MAX));
                    let gj = GroupId(u8::try_from(j).unwrap_or(u8::MAX));
                    let need =
                        site.intergreen(gi, gj).and_then(|m| site.tick().ticks(m)).map_or(0, |x| x.get());
                    if let Some(e) = ended
                        && need > 0
                        && t.saturating_sub(*e) < need
                    {
                        self.broken = true;
                    }
                }
            }
            if now & bit == 0
                && self.was & bit != 0
                && let Some(e) = self.ended.get_mut(j)
            {
                *e = Some(t);
            }
        }
        self.was = now;
    }
}

/// Runs every scenario on `site` with the four-phase site's names, reporting each verdict in
/// order.
pub fn run_all<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    names: &SiteNames<'_>,
    mut report: impl FnMut(Verdict),
) {
    let traffic = &FOUR_PHASE_TRAFFIC;
    for story in [
        Story::PedestrianCall { walk: "P_N", buttons: "P_N-button", during: "N_T" },
        Story::IntergreenHeld,
        Story::MonitorTrip { first: "E_T", second: "N_T" },
        Story::PhaseSkipped { skipped: &["N_L", "S_L", "E_L", "W_L"], served: ["N_T", "E_T"] },
    ] {
        report(run_story(site, names, traffic, &story));
    }
}

/// One of the four scenarios, with the site file's names it plays with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Story<'a> {
    /// One press of the `buttons` detectors (names starting so) while `during` is green; the
    /// pedestrian group `walk` must walk, and only after every conflicting intergreen.
    PedestrianCall {
        /// The pedestrian group.
        walk: &'a str,
        /// The name prefix of its push-button detectors.
        buttons: &'a str,
        /// The group whose green the press comes during.
        during: &'a str,
    },
    /// Random demand on every detector for 300 s: every go keeps every intergreen.
    IntergreenHeld,
    /// From tick 1000 the read-back lamps show `first`'s and `second`'s greens lit together.
    MonitorTrip {
        /// One group of a conflicting pair.
        first: &'a str,
        /// The other.
        second: &'a str,
    },
    /// Traffic on the through lanes only: the `skipped` groups are never green once a
    /// through group was, while both `served` groups are served at least twice.
    PhaseSkipped {
        /// Groups without demand.
        skipped: &'a [&'a str],
        /// Two groups of different phases with demand.
        served: [&'a str; 2],
    },
}

/// Which of the four stories, without its names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum StoryKind {
    /// [`Story::PedestrianCall`].
    PedestrianCall,
    /// [`Story::IntergreenHeld`].
    IntergreenHeld,
    /// [`Story::MonitorTrip`].
    MonitorTrip,
    /// [`Story::PhaseSkipped`].
    PhaseSkipped,
}

impl StoryKind {
    /// Every story, in [`run_all`]'s order.
    pub const ALL: [StoryKind; 4] = [
        StoryKind::PedestrianCall,
        StoryKind::IntergreenHeld,
        StoryKind::MonitorTrip,
        StoryKind::PhaseSkipped,
    ];

    /// The story's name: in verdicts, site scenario files' `kind` and `site_hil`'s `story=`.
    #[must_use]
    pub const fn name(self) -> &'static str {
        match self {
            StoryKind::PedestrianCall => "pedestrian-call-served-after-clearance",
            StoryKind::IntergreenHeld => "intergreen-held",
            StoryKind::MonitorTrip => "monitor-trip-on-injected-conflict",
            StoryKind::PhaseSkipped => "phase-skipped-without-demand",
        }
    }

    /// The story called `name`.
    #[must_use]
    pub fn named(name: &str) -> Option<StoryKind> {
        StoryKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

impl Story<'_> {
    /// Which story this is.
    #[must_use]
    pub const fn kind(&self) -> StoryKind {
        match self {
            Story::PedestrianCall { .. } => StoryKind::PedestrianCall,
            Story::IntergreenHeld => StoryKind::IntergreenHeld,
            Story::MonitorTrip { .. } => StoryKind::MonitorTrip,
            Story::PhaseSkipped { .. } => StoryKind::PhaseSkipped,
        }
    }

    /// The scenario's name, as in its verdict.
    #[must_use]
    pub const fn name(&self) -> &'static str {
        self.kind().name()
    }
}

/// Plays `story` on `site` with through traffic on the detectors named by `traffic` (name
/// prefixes). A name the site does not have fails the story (verdict figure 0).
pub fn run_story<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    names: &SiteNames<'_>,
    traffic: &[&str],
    story: &Story<'_>,
) -> Verdict {
    match *story {
        Story::PedestrianCall { walk, buttons, during } => {
            pedestrian_call(site, names, traffic, [walk, buttons, during])
        }
        Story::IntergreenHeld => intergreen_held(site, names),
        Story::MonitorTrip { first, second } => monitor_trip(site, names, traffic, [first, second]),
        Story::PhaseSkipped { skipped, served } => phase_skipped(site, names, traffic, skipped, served),
    }
}

/// Ticks a scenario runs (300 s of a field site).
const RUN: u32 = 3000;

/// The four-phase site's through lanes, the traffic of [`run_all`].
pub const FOUR_PHASE_TRAFFIC: [&str; 4] = ["N_T", "S_T", "E_T", "W_T"];

/// Traffic on the detectors whose names start with one of `prefixes` (a site's through lanes):
/// every such advance and stop-line loop pulses, a vehicle every 2 s.
fn through_traffic(names: &SiteNames<'_>, prefixes: &[&str], t: u32) -> u64 {
    if t % 20 < 5 { prefixes.iter().fold(0, |bits, p| bits | names.detectors_of(p)) } else { 0 }
}

// One scenario's bench on the stack at a time (its stack peak is a site node's).
#[inline(never)]
fn pedestrian_call<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    names: &SiteNames<'_>,
    traffic: &[&str],
    [walk, buttons, during]: [&str; 3],
) -> Verdict {
    let fail = Verdict { name: StoryKind::PedestrianCall.name(), passed: false, tick: 0 };
    let buttons = names.detectors_of(buttons);
    let (Some(p_n), Some(n_t), Some(mut bench)) =
        (names.group(walk), names.group(during), Bench::new(site, MonitorSource::Commanded))
    else {
        return fail;
    };
    if buttons == 0 {
        return fail;
    }
    let mut ig = Intergreens::<G>::new();
    let mut pressed = None;
    for t in 0..RUN {
        let running_ns = t > 100 && pressed.is_none();
        let press =
            running_ns && bench.node.supervisor().controller().lamps().get(n_t) == Some(Indication::Green);
        if press {
            pressed = Some(t);
        }
        let presence = through_traffic(names, traffic, t) | if press { buttons } else { 0 };
        let Some(lamps) = bench.step(presence, false, &[]) else { return fail };
        ig.observe(site, t, lamps.as_slice());
        if let Some(at) = pressed
            && t > at
            && lamps.get(p_n) == Some(Indication::Walk)
        {
            return Verdict { tick: t - at, passed: !ig.broken, ..fail };
        }
    }
    fail
}

// One scenario's bench on the stack at a time (its stack peak is a site node's).
#[inline(never)]
fn intergreen_held<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    _names: &SiteNames<'_>,
) -> Verdict {
    let fail = Verdict { name: StoryKind::IntergreenHeld.name(), passed: false, tick: 0 };
    let Some(mut bench) = Bench::new(site, MonitorSource::Commanded) else { return fail };
    let mut rng = SplitMix64::new(0x1116);
    let mut ig = Intergreens::<G>::new();
    let mut presence = 0;
    for t in 0..RUN {
        if t % 10 == 0 {
            presence = rng.next() & rng.next();
        }
        let Some(lamps) = bench.step(presence, false, &[]) else { return fail };
        ig.observe(site, t, lamps.as_slice());
    }
    let quiet = bench.node.supervisor().fault().is_none();
    Verdict { passed: !ig.broken && ig.starts > 20 && quiet, tick: ig.starts, ..fail }
}

// One scenario's bench on the stack at a time (its stack peak is a site node's).
#[inline(never)]
fn monitor_trip<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    names: &SiteNames<'_>,
    traffic: &[&str],
    [first, second]: [&str; 2],
) -> Verdict {
    let fail = Verdict { name: StoryKind::MonitorTrip.name(), passed: false, tick: 0 };
    let (Some(e_t), Some(n_t), Some(mut bench)) =
        (names.group(first), names.group(second), Bench::new(site, MonitorSource::ReadBack))
    else {
        return fail;
    };
    const FROM: u32 = 1000;
    for t in 0..RUN {
        let inject: &[GroupId] = if t >= FROM { &[e_t, n_t] } else { &[] };
        if bench.step(through_traffic(names, traffic, t), true, inject).is_none() {
            return fail;
        }
        if bench.node.supervisor().fault().is_some() {
            let after = t + 1 - FROM.min(t + 1);
            let flashing = bench.step(0, true, inject).is_some_and(|l| {
                l.as_slice().iter().all(|i| {
                    matches!(i, Indication::FlashingRed | Indication::FlashingYellow | Indication::Dark)
                })
            });
            // TS2 at 100 ms ticks: more than 200 ms (2 ticks) and by 500 ms (5 ticks); the paper
            // profile (the paper's one-second tick) trips in the tick of the conflict.
            let timed = match SiteNodeConfig::field(bench.id, Method::SotlPhase, site.tick()).profile {
                MonitorProfile::Paper => after == 1,
                MonitorProfile::Field => (3..=5).contains(&after),
            };
            let reported = bench.fault_report == Some(FaultCode::ConflictingGreens);
            return Verdict {
                passed: timed && flashing && bench.fail_safe_seen && reported && t >= FROM,
                tick: after,
                ..fail
            };
        }
    }
    fail
}

// One scenario's bench on the stack at a time (its stack peak is a site node's).
#[inline(never)]
fn phase_skipped<const G: usize, const P: usize, const L: usize>(
    site: &Intersection<G, P, L>,
    names: &SiteNames<'_>,
    traffic: &[&str],
    skipped: &[&str],
    served: [&str; 2],
) -> Verdict {
    let fail = Verdict { name: StoryKind::PhaseSkipped.name(), passed: false, tick: 0 };
    let Some(mut bench) = Bench::new(site, MonitorSource::Commanded) else { return fail };
    if skipped.is_empty() || skipped.iter().chain(&served).any(|n| names.group(n).is_none()) {
        return fail;
    }
    let lefts: &[&str] = skipped;
    let throughs = served.map(|n| names.group(n));
    let mut served_left = false;
    let mut greens = [0u32; 2];
    let mut was = [false; 2];
    for t in 0..RUN {
        let Some(lamps) = bench.step(through_traffic(names, traffic, t), false, &[]) else { return fail };
        // The controller takes over with phase 0 (the north-south lefts) green: judged from the
        // first through green on.
        if greens.iter().any(|g| *g > 0) {
            served_left |=
                lefts.iter().filter_map(|n| names.group(n)).any(|g| lamps.get(g) == Some(Indication::Green));
        }
        for (k, g) in throughs.iter().enumerate() {
            let green = g.is_some_and(|g| lamps.get(g) == Some(Indication::Green));
            if let (Some(count), Some(w)) = (greens.get_mut(k), was.get_mut(k)) {
                if green && !*w {
                    *count += 1;
                }
                *w = green;
            }
        }
    }
    let [a, b] = greens;
    Verdict { passed: !served_left && a >= 2 && b >= 2, tick: a + b, ..fail }
}
