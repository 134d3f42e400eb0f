//! Writes a candump `-L` log of protocol traffic made by the encoder, and beside it the signal
//! values the encoder put in every frame, for `tools/check_dbc.py` to compare with what python
//! `cantools` decodes from the same log with `sotl.dbc`.
//!
//! ```text
//! cargo run -p sotl-protocol --example candump_log -- --ticks 50 --nodes 4 --seed 7 \
//!     --out /tmp/sotl.log --expect /tmp/sotl.expect
//! python3 protocol/tools/check_dbc.py /tmp/sotl.log --expect /tmp/sotl.expect
//! ```
//!
//! Traffic per tick: a sync, then per node detector counts (bank AB, and bank CD for every
//! fourth node), loop presence, and the lamp state; every 10 ticks a status per node, and now
//! and then a fault report. Every fifth node is also a site of its own size (1..=32 groups,
//! 0..=62 detectors, so every page count occurs) and sends its paged site detector sample after
//! its loop presence and its paged site lamp command after its lamp state. Field values come
//! from seeded xorshift generators, over their whole wire ranges; the site frames draw from a
//! generator of their own, so the two-group frames are those of a log without sites; so do the
//! event records a third of the nodes send after their lamp state, now and then (a logging
//! controller's hi-resolution events).

use std::fmt::Write as _;
use std::io::Write as _;

use embedded_can::Frame;
mod support;

use sotl_protocol::frames::page::Page;
use sotl_protocol::frames::site_detectors::DETECTORS_PER_PAGE;
use sotl_protocol::frames::site_lamp_state::GROUPS_PER_PAGE;
use sotl_protocol::frames::{
    detector_counts, event_record, fault_report, lamp_state, loop_presence, site_detectors, site_lamp_state,
    status, sync,
};
use sotl_protocol::{
    AliveCounter, Aspect, Bank, CanFrame, FaultCode, FaultFlags, LoopBits, Message, MethodCode, Mode, NodeId,
    SiteAspect, TickEcho, U12, U24, ZoneCounts,
};
use support::Rng;

struct Args {
    ticks: u32,
    nodes: u8,
    seed: u64,
    out: String,
    expect: Option<String>,
}

fn parse_args() -> Result<Args, String> {
    let mut a = Args { ticks: 20, nodes: 3, seed: 1, out: "-".into(), expect: None };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let mut value = || it.next().ok_or(format!("{flag} needs a value"));
        match flag.as_str() {
            "--ticks" => a.ticks = value()?.parse().map_err(|e| format!("--ticks: {e}"))?,
            "--nodes" => a.nodes = value()?.parse().map_err(|e| format!("--nodes: {e}"))?,
            "--seed" => a.seed = value()?.parse().map_err(|e| format!("--seed: {e}"))?,
            "--out" => a.out = value()?,
            "--expect" => a.expect = Some(value()?),
            other => return Err(format!("unknown argument {other}")),
        }
    }
    if a.nodes == 0 || a.nodes > 127 {
        return Err("--nodes must be 1..=127".into());
    }
    Ok(a)
}

/// Per-id alive counters, as a sender keeps them.
struct Counters([[AliveCounter; 128]; 8]);

impl Counters {
    fn next(&mut self, function: usize, node: NodeId) -> AliveCounter {
        let c = &mut self.0[function][usize::from(node.get())];
        let now = *c;
        *c = c.next();
        now
    }
}

/// The size of a node's made-up site: `groups` signal groups and `detectors` loops and buttons.
#[derive(Clone, Copy)]
struct Site {
    groups: usize,
    detectors: usize,
}

impl Site {
    /// Spreads the sizes of the sites (every fifth node, `k = n / 5`) over `1..=32` groups and
    /// `0..=64` detectors: node 5 has 8 groups and 23 detectors, node 45 all 32 groups.
    fn of_node(n: u8) -> Site {
        let k = usize::from(n / 5);
        Site { groups: 1 + k * 7 % 32, detectors: k * 23 % 65 }
    }

    /// The tick's site detector pages, `0..=last`, in order.
    fn push_detectors(
        self,
        rng: &mut Rng,
        counters: &mut Counters,
        node: NodeId,
        tick: u32,
        frames: &mut Vec<(u32, Message)>,
    ) -> Result<(), String> {
        let pages = Page::count_for(self.detectors, DETECTORS_PER_PAGE).ok_or("too many detectors")?;
        let card_fault = rng.below(20) == 0;
        for index in 0..pages {
            let on_page = self.detectors.saturating_sub(DETECTORS_PER_PAGE * usize::from(index)).min(16);
            let mask = if on_page == 16 { u16::MAX } else { (1u16 << on_page) - 1 };
            let fault = if rng.below(8) == 0 { rng.next() as u16 } else { 0 };
            let sample = site_detectors::Repr {
                node,
                counter: counters.next(7, node),
                page: Page::new(index).ok_or("page")?,
                last: index + 1 == pages,
                card_fault,
                presence: rng.next() as u16 & mask,
                fault: fault & mask,
                tick: TickEcho::of(tick),
            };
            frames.push((tick, sample.into()));
        }
        Ok(())
    }

    /// The tick's site lamp pages, `0..=last`, in order; slots past the last group dark.
    fn push_lamps(
        self,
        rng: &mut Rng,
        counters: &mut Counters,
        node: NodeId,
        tick: u32,
        frames: &mut Vec<(u32, Message)>,
    ) -> Result<(), String> {
        let pages = Page::count_for(self.groups, GROUPS_PER_PAGE).ok_or("too many groups")?;
        let fail_safe = rng.below(30) == 0;
        for index in 0..pages {
            let mut aspects = [SiteAspect::Dark; GROUPS_PER_PAGE];
            let first = GROUPS_PER_PAGE * usize::from(index);
            for (slot, aspect) in aspects.iter_mut().enumerate() {
                if first + slot < self.groups {
                    *aspect = SiteAspect::ALL[rng.below(SiteAspect::ALL.len() as u64) as usize];
                }
            }
            let lamp = site_lamp_state::Repr {
                node,
                counter: counters.next(6, node),
                page: Page::new(index).ok_or("page")?,
                last: index + 1 == pages,
                fail_safe,
                aspects,
                tick: TickEcho::of(tick),
            };
            frames.push((tick, lamp.into()));
        }
        Ok(())
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = parse_args()?;
    let mut rng = Rng(args.seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    let mut counters = Counters([[AliveCounter::ZERO; 128]; 8]);
    let mut site_rng = Rng(args.seed.wrapping_mul(0xD1B5_4A32_D192_ED03) | 1);
    let mut event_rng = Rng(args.seed.wrapping_mul(0x94D0_49BB_1331_11EB) | 1);
    let mut event_sequence = vec![0u8; usize::from(u8::MAX) + 1];
    let mut frames: Vec<(u32, Message)> = Vec::new();
    for tick in 0..args.ticks {
        let sync = sync::Repr {
            counter: counters.next(0, NodeId::MASTER),
            tick,
            period_ms: 100,
            reset: tick == 7,
            flash: false,
            end: tick + 1 == args.ticks,
        };
        frames.push((tick, sync.into()));
        for n in 1..=args.nodes {
            let node = NodeId::new(n).ok_or("node")?;
            let zone = |rng: &mut Rng| {
                ZoneCounts::saturating(rng.below(80) as u16, rng.below(20) as u16, rng.below(80) as u16)
            };
            let banks: &[Bank] = if n % 4 == 0 { &[Bank::AB, Bank::CD] } else { &[Bank::AB] };
            for &bank in banks {
                let counts = detector_counts::Repr {
                    node,
                    counter: counters.next(3, node),
                    bank,
                    degraded: rng.below(10) == 0,
                    tick: TickEcho::of(tick),
                    counts: [zone(&mut rng), zone(&mut rng)],
                };
                frames.push((tick, counts.into()));
            }
            let presence = loop_presence::Repr {
                node,
                counter: counters.next(4, node),
                presence: LoopBits(rng.next() as u16),
                loop_fault: LoopBits(if rng.below(8) == 0 { rng.next() as u16 } else { 0 }),
                card_fault: rng.below(20) == 0,
                tick: TickEcho::of(tick),
            };
            frames.push((tick, presence.into()));
            let site = (n % 5 == 0).then(|| Site::of_node(n));
            if let Some(site) = site {
                site.push_detectors(&mut site_rng, &mut counters, node, tick, &mut frames)?;
            }
            let aspect = |rng: &mut Rng| Aspect::from_bits(rng.next() as u8);
            let lamp = lamp_state::Repr {
                node,
                counter: counters.next(2, node),
                aspects: [aspect(&mut rng), aspect(&mut rng), Aspect::Red, Aspect::Red],
                tick: TickEcho::of(tick),
                kappa: U12::saturating(rng.below(5000) as u32),
                phase: U12::saturating(rng.below(5000) as u32),
                fail_safe: rng.below(30) == 0,
                local: rng.below(30) == 0,
            };
            frames.push((tick, lamp.into()));
            if let Some(site) = site {
                site.push_lamps(&mut site_rng, &mut counters, node, tick, &mut frames)?;
            }
            if n % 3 == 1 && event_rng.below(4) == 0 {
                let sequence = &mut event_sequence[usize::from(node.get())];
                let record = event_record::Repr {
                    node,
                    code: event_rng.next() as u8,
                    parameter: event_rng.next() as u8,
                    reason: event_record::Reason::new(event_rng.below(7) as u8).ok_or("reason")?,
                    sequence: *sequence,
                    time: event_record::Tenths::new(event_rng.next() >> 24).ok_or("time")?,
                };
                *sequence = (*sequence + 1) % 32;
                frames.push((tick, record.into()));
            }
            if tick % 10 == 0 {
                let st = status::Repr {
                    node,
                    method: MethodCode::new(rng.below(7) as u8).ok_or("method")?,
                    mode: Mode::from_code(rng.below(5) as u8).ok_or("mode")?,
                    faults: FaultFlags::from_bits(rng.below(128) as u8).ok_or("flags")?,
                    uptime: U24::wrapping(tick),
                    crc_errors: rng.next() as u8,
                    sequence_errors: rng.next() as u8,
                    malformed: rng.next() as u8,
                };
                frames.push((tick, st.into()));
            }
            if rng.below(25) == 0 {
                let code = FaultCode::ALL[rng.below(FaultCode::ALL.len() as u64) as usize];
                let fault = fault_report::Repr {
                    node,
                    counter: counters.next(1, node),
                    code,
                    detail: rng.next() as u8,
                    active: rng.flag(),
                    latched: rng.flag(),
                    tick,
                };
                frames.push((tick, fault.into()));
            }
        }
    }

    let mut log = String::new();
    let mut expect = String::new();
    for (i, (tick, m)) in frames.iter().enumerate() {
        let frame: CanFrame = m.emit();
        let micros = u64::from(*tick) * 100_000 + i as u64 % 1000;
        let data: String = frame.data().iter().map(|b| format!("{b:02X}")).collect();
        writeln!(
            log,
            "({}.{:06}) vcan0 {:03X}#{data}",
            1_700_000_000 + micros / 1_000_000,
            micros % 1_000_000,
            frame.raw_id()
        )?;
        write!(expect, "{:03X}#{data} {} node={}", frame.raw_id(), m.function().name(), m.node().get())?;
        m.for_each_signal(|name, v| {
            let _ = write!(expect, " {name}={v}");
        });
        expect.push('\n');
    }
    if args.out == "-" {
        std::io::stdout().write_all(log.as_bytes())?;
    } else {
        std::fs::write(&args.out, log)?;
    }
    if let Some(path) = args.expect {
        std::fs::write(path, expect)?;
    }
    eprintln!("{} frames, {} ticks, {} nodes", frames.len(), args.ticks, args.nodes);
    Ok(())
}
