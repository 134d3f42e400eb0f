//! Bus load of the lock-step traffic per control tick, from the lengths of the actual frames.
//!
//! ```text
//! cargo run -p sotl-protocol --example bus_load              # the shipped sites, firmware/sites/*.toml
//! cargo run -p sotl-protocol --example bus_load -- SITE.toml # these site files instead
//! ```
//!
//! Per tick the bus carries one sync, then per intersection its detector frame (zone counts, or
//! loop presence when the controller derives the counts itself) and its lamp state; every
//! intersection sends a status heartbeat every `HEARTBEAT_PERIOD_TICKS` ticks. Fault reports
//! are events and come out of the headroom. Two lengths per frame: the worst case over all
//! payloads (Davis et al. 2007, every stuff bit that can occur), and the exact stuffed length
//! of the frames the encoder emits, serialized bit by bit (mean and maximum over 2000 ticks of
//! seeded random field values).
//!
//! Then the same per site file: a site sends `ceil(groups / 8)` SiteLampState pages and
//! `ceil(detectors / 16)` SiteDetectors pages a tick (detectors: loops and push buttons), plus
//! its heartbeat; the table gives its frames and bits per tick and how many such sites one
//! 500 kbit/s bus carries at a 100 ms tick (one sync per tick for the whole bus).

use sotl_protocol::bit_timing::{frame_bits, worst_case_bits};
use sotl_protocol::frames::status::HEARTBEAT_PERIOD_TICKS;
use std::path::{Path, PathBuf};

mod support;

use sotl_firmware::site::GroupKind;
use sotl_protocol::frames::page::Page;
use sotl_protocol::frames::site_detectors::DETECTORS_PER_PAGE;
use sotl_protocol::frames::site_lamp_state::GROUPS_PER_PAGE;
use sotl_protocol::frames::{
    detector_counts, lamp_state, loop_presence, site_detectors, site_lamp_state, status, sync,
};
use sotl_protocol::{
    AliveCounter, Aspect, Bank, CanFrame, FaultFlags, Function, LoopBits, MethodCode, Mode, NodeId,
    SiteAspect, TickEcho, U12, U24, ZoneCounts,
};
use support::Rng;

#[derive(Clone, Copy, PartialEq)]
enum Detectors {
    /// Zone-counting cards: DetectorCounts.
    Counts,
    /// Loop cards: LoopPresence.
    Loops,
}

/// The frames of one tick for `nodes` intersections.
fn tick_frames(rng: &mut Rng, tick: u32, nodes: u8, det: Detectors, out: &mut Vec<CanFrame>) {
    let c = AliveCounter::wrapping(tick as u8);
    out.push(sync::Repr { counter: c, tick, period_ms: 100, ..Default::default() }.emit());
    for n in 1..=nodes {
        let node = NodeId::new(n).unwrap();
        let echo = TickEcho::of(tick);
        out.push(match det {
            Detectors::Counts => {
                // The paper's grid: at most 16 vehicles per block, omega = 4.
                let mut z = || ZoneCounts::saturating(rng.below_u16(17), rng.below_u16(5), rng.below_u16(17));
                detector_counts::Repr {
                    node,
                    counter: c,
                    bank: Bank::AB,
                    degraded: false,
                    tick: echo,
                    counts: [z(), z()],
                }
                .emit()
            }
            Detectors::Loops => loop_presence::Repr {
                node,
                counter: c,
                presence: LoopBits(rng.next() as u16 & 0x00FF),
                tick: echo,
                ..Default::default()
            }
            .emit(),
        });
        let green = rng.next() & 1 == 0;
        out.push(
            lamp_state::Repr {
                node,
                counter: c,
                aspects: [
                    if green { Aspect::Green } else { Aspect::Red },
                    if green { Aspect::Red } else { Aspect::Green },
                    Aspect::Red,
                    Aspect::Red,
                ],
                tick: echo,
                kappa: U12::saturating(u32::from(rng.below_u16(200))),
                phase: U12::saturating(u32::from(rng.below_u16(100))),
                ..Default::default()
            }
            .emit(),
        );
        if (tick + u32::from(n)).is_multiple_of(HEARTBEAT_PERIOD_TICKS) {
            out.push(
                status::Repr {
                    node,
                    method: MethodCode::new(4).unwrap(),
                    mode: Mode::Normal,
                    faults: FaultFlags::NONE,
                    uptime: U24::wrapping(tick),
                    ..Default::default()
                }
                .emit(),
            );
        }
    }
}

/// Frames in the busiest tick: the sync, two per intersection, and the heartbeats, which the
/// intersections stagger (`(tick + node) % period == 0`), so `ceil(nodes / period)` of them.
fn frames_per_tick(nodes: u32) -> u32 {
    1 + 2 * nodes + nodes.div_ceil(HEARTBEAT_PERIOD_TICKS)
}

/// Worst-case bits of the busiest tick: every frame is 8 bytes with an 11-bit id.
fn worst_tick_bits(nodes: u32) -> f64 {
    f64::from(frames_per_tick(nodes) * worst_case_bits(Function::Sync.dlc(), false))
}

/// What the bus sees of a site: its name and its group and detector counts.
struct SiteSize {
    name: String,
    vehicle_groups: usize,
    pedestrian_groups: usize,
    loops: usize,
    push_buttons: usize,
}

impl SiteSize {
    fn read(path: &Path) -> Result<SiteSize, sotl_site_file::ReadError> {
        let site = sotl_site_file::read_path(path)?;
        let groups = site.intersection.groups();
        let detectors = site.intersection.detectors();
        let pedestrian_groups = groups.iter().filter(|g| matches!(g.kind, GroupKind::Pedestrian(_))).count();
        let loops = detectors.iter().filter(|d| d.kind.senses_vehicles()).count();
        Ok(SiteSize {
            name: site.name,
            vehicle_groups: groups.len() - pedestrian_groups,
            pedestrian_groups,
            loops,
            push_buttons: detectors.len() - loops,
        })
    }

    fn lamp_pages(&self) -> u8 {
        Page::count_for(self.vehicle_groups + self.pedestrian_groups, GROUPS_PER_PAGE).unwrap()
    }

    fn detector_pages(&self) -> u8 {
        Page::count_for(self.loops + self.push_buttons, DETECTORS_PER_PAGE).unwrap()
    }

    /// Frames of one site in the busiest tick: its pages and its heartbeat.
    fn frames_per_tick(&self) -> u32 {
        u32::from(self.lamp_pages()) + u32::from(self.detector_pages()) + 1
    }
}

/// One tick of `sites` copies of `size`: the sync, each site's detector then lamp pages, and the
/// staggered heartbeats.
fn site_tick_frames(rng: &mut Rng, tick: u32, sites: u8, size: &SiteSize, out: &mut Vec<CanFrame>) {
    let c = AliveCounter::wrapping(tick as u8);
    out.push(sync::Repr { counter: c, tick, period_ms: 100, ..Default::default() }.emit());
    let groups = size.vehicle_groups + size.pedestrian_groups;
    let detectors = size.loops + size.push_buttons;
    for n in 1..=sites {
        let node = NodeId::new(n).unwrap();
        let echo = TickEcho::of(tick);
        for index in 0..size.detector_pages() {
            let page = Page::new(index).unwrap();
            let on_page = detectors.saturating_sub(DETECTORS_PER_PAGE * usize::from(index)).min(16);
            let mask = if on_page == 16 { u16::MAX } else { (1u16 << on_page) - 1 };
            let last = index + 1 == size.detector_pages();
            let presence = rng.next() as u16 & mask;
            out.push(
                site_detectors::Repr {
                    node,
                    counter: c,
                    page,
                    last,
                    presence,
                    tick: echo,
                    ..Default::default()
                }
                .emit(),
            );
        }
        for index in 0..size.lamp_pages() {
            let page = Page::new(index).unwrap();
            let mut aspects = [SiteAspect::Dark; GROUPS_PER_PAGE];
            for (slot, aspect) in aspects.iter_mut().enumerate() {
                if GROUPS_PER_PAGE * usize::from(index) + slot < groups {
                    *aspect = SiteAspect::ALL[usize::from(rng.below_u16(SiteAspect::ALL.len() as u64))];
                }
            }
            let last = index + 1 == size.lamp_pages();
            out.push(
                site_lamp_state::Repr {
                    node,
                    counter: c,
                    page,
                    last,
                    aspects,
                    tick: echo,
                    ..Default::default()
                }
                .emit(),
            );
        }
        if (tick + u32::from(n)).is_multiple_of(HEARTBEAT_PERIOD_TICKS) {
            let st = status::Repr {
                node,
                method: MethodCode::new(4).unwrap(),
                mode: Mode::Normal,
                ..Default::default()
            };
            out.push(st.emit());
        }
    }
}

/// The most sites of `size` whose busiest tick fits in `budget` bits, worst case (counting
/// past the 127 node addresses one bus has, to show the margin).
fn sites_within(size: &SiteSize, budget: f64) -> u32 {
    let frame = f64::from(worst_case_bits(8, false));
    (0..=10_000u32)
        .take_while(|&n| {
            let frames = 1 + n * (size.frames_per_tick() - 1) + n.div_ceil(HEARTBEAT_PERIOD_TICKS);
            f64::from(frames) * frame <= budget
        })
        .last()
        .unwrap_or(0)
}

fn site_table(paths: &[PathBuf]) -> Result<(), sotl_site_file::ReadError> {
    const TICKS: u32 = 2000;
    const BITRATE: f64 = 500_000.0;
    const TICK_S: f64 = 0.1;
    println!();
    println!(
        "| site | groups (vehicle + pedestrian) | detectors (loops + push buttons) | frames per tick (lamp + detector pages + heartbeat) | bits per tick, worst case | bits per tick, actual: mean (max) | one site's load at 500 kbit/s, 100 ms | sites per 500 kbit/s bus at 100 ms (100 %) | at 50 % | 100 such sites: buses at 100 ms (50 %), or tick period on one bus (50 %) |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for path in paths {
        let size = SiteSize::read(path)?;
        let mut rng = Rng(0x5EED_5173);
        let mut frames = Vec::new();
        let (mut total, mut max) = (0u64, 0u64);
        for tick in 0..TICKS {
            frames.clear();
            site_tick_frames(&mut rng, tick, 1, &size, &mut frames);
            // The sync belongs to the bus, not to the site.
            let bits: u64 = frames.iter().skip(1).map(|f| u64::from(frame_bits(f))).sum();
            total += bits;
            max = max.max(bits);
        }
        let worst = f64::from(size.frames_per_tick() * worst_case_bits(8, false));
        let budget = BITRATE * TICK_S;
        let at_half = sites_within(&size, budget / 2.0);
        let addressable = |n: u32| if n > 127 { format!("{n} (127 addressable)") } else { n.to_string() };
        let at_full = addressable(sites_within(&size, budget));
        // 100 intersections: the busiest tick's worst-case bits (one sync, staggered heartbeats).
        let grid_frames = 1 + 100 * (size.frames_per_tick() - 1) + 10;
        let grid_bits = f64::from(grid_frames * worst_case_bits(8, false));
        println!(
            "| {} | {} ({} + {}) | {} ({} + {}) | {} ({} + {} + 1) | {worst:.0} | {:.1} ({max}) | {:.1} % | {at_full} | {} | {} buses, or {:.0} ms |",
            size.name,
            size.vehicle_groups + size.pedestrian_groups,
            size.vehicle_groups,
            size.pedestrian_groups,
            size.loops + size.push_buttons,
            size.loops,
            size.push_buttons,
            size.frames_per_tick(),
            size.lamp_pages(),
            size.detector_pages(),
            total as f64 / f64::from(TICKS),
            100.0 * worst / budget,
            addressable(at_half),
            100u32.div_ceil(at_half),
            1000.0 * grid_bits / (BITRATE / 2.0),
        );
    }
    Ok(())
}

/// The site files named on the command line, or every shipped `firmware/sites/*.toml`.
fn site_paths() -> std::io::Result<Vec<PathBuf>> {
    let args: Vec<PathBuf> = std::env::args_os().skip(1).map(PathBuf::from).collect();
    if !args.is_empty() {
        return Ok(args);
    }
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../firmware/sites");
    let mut paths = Vec::new();
    for entry in std::fs::read_dir(&dir)? {
        let path = entry?.path();
        if path.extension().is_some_and(|e| e == "toml") {
            paths.push(path);
        }
    }
    paths.sort();
    Ok(paths)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    two_group_table();
    site_table(&site_paths()?)?;
    Ok(())
}

fn two_group_table() {
    const TICKS: u32 = 2000;
    println!("Frame length, 8 data bytes, 11-bit id: worst case {} bits", worst_case_bits(8, false));
    println!();
    println!(
        "| detectors | intersections | frames in the busiest tick | bits, busiest tick, worst case | bits/tick, actual frames: mean (max) | bitrate | load at 10 ticks/s (worst) | max ticks/s at 100 % (worst) | max ticks/s at 50 % |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    for det in [Detectors::Counts, Detectors::Loops] {
        for nodes in [1u8, 100] {
            let mut rng = Rng(0x5EED_0000 + u64::from(nodes));
            let mut frames = Vec::new();
            let (mut total, mut max) = (0u64, 0u64);
            for tick in 0..TICKS {
                frames.clear();
                tick_frames(&mut rng, tick, nodes, det, &mut frames);
                let bits: u64 = frames.iter().map(|f| u64::from(frame_bits(f))).sum();
                total += bits;
                max = max.max(bits);
            }
            let mean = total as f64 / f64::from(TICKS);
            let worst = worst_tick_bits(u32::from(nodes));
            let per_tick_frames = frames_per_tick(u32::from(nodes));
            for bitrate in [125_000.0f64, 500_000.0] {
                println!(
                    "| {} | {nodes} | {per_tick_frames} | {worst:.0} | {mean:.1} ({max}) | {} kbit/s | {:.1} % | {:.1} | {:.1} |",
                    if det == Detectors::Counts { "zone counts" } else { "loop presence" },
                    bitrate / 1000.0,
                    100.0 * worst * 10.0 / bitrate,
                    bitrate / worst,
                    0.5 * bitrate / worst,
                );
            }
        }
    }
}
