//! [`ControllerLink`]: how the co-simulation reaches the lights' controllers each step, directly
//! in-process or over the project's in-process virtual CAN bus (`sotl-bus`), as the node
//! firmware would be reached in a cabinet.
//!
//! Over the bus each light is node `1 + its index` (at most 127 lights). Every step the
//! co-simulation, as the detector card, sends each node its loops' presence as SiteDetectors
//! pages (`0x380 + node`, sixteen detectors a page, at most 64); one delivery round; each node
//! assembles its pages, steps its [`SiteNode`] and answers with its groups' aspects as
//! SiteLampState pages (`0x300 + node`, eight groups a page, at most 32); a second round; the
//! co-simulation, as the lamp driver, decodes them. Every frame is E2E protected (CRC and alive
//! counter) and checked on receipt; the bus runs without loss or latency, so a missing,
//! duplicated or corrupt page is a hard error, never a silent default. The bus clock advances
//! one step length per step.

use sotl_bus::{BusConfig, EndpointConfig, EndpointId, Filter, VirtualBus};
use sotl_firmware::Instant;
use sotl_firmware::site::Indication;
use sotl_firmware_node::site_node::site_wire::{aspect_of, indication_of};
use sotl_protocol::frames::site_detectors::{self, DETECTORS_PER_PAGE, MAX_DETECTORS};
use sotl_protocol::frames::site_lamp_state::{self, GROUPS_PER_PAGE, MAX_GROUPS};
use sotl_protocol::{
    AliveCounter, CanFrame, E2eChecker, E2eConfig, Function, NodeId, Page, PageSet, SiteAspect, TickEcho,
};

use crate::error::SumoError;
use crate::link_error::{LinkError, Stream};
use crate::site_node::SiteNode;

/// Where the controllers run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BusChoice {
    /// Stepped directly, in-process.
    Direct,
    /// Over the in-process virtual CAN bus.
    Virtual,
}

impl BusChoice {
    /// `direct` or `virtual`.
    ///
    /// # Errors
    /// [`SumoError::UnknownBus`] naming the unknown choice.
    pub fn parse(name: &str) -> Result<BusChoice, SumoError> {
        match name {
            "direct" => Ok(BusChoice::Direct),
            "virtual" => Ok(BusChoice::Virtual),
            other => Err(SumoError::UnknownBus(other.to_owned())),
        }
    }
}

/// One light's place in the flat per-step buffers: its detectors and its groups.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Slots {
    /// First detector in the flat presence buffer.
    pub detectors: usize,
    /// Its number of detectors.
    pub detector_count: usize,
    /// First group in the flat indication buffer.
    pub groups: usize,
    /// Its number of groups.
    pub group_count: usize,
}

/// The lights' controllers and how they are reached.
pub enum ControllerLink {
    /// In-process calls.
    Direct(Vec<SiteNode>),
    /// The virtual CAN bus.
    Virtual(Box<VirtualLink>),
}

impl ControllerLink {
    /// The link of `choice` to `nodes`, with step length `step_ms` (the bus clock's tick).
    ///
    /// # Errors
    /// [`SumoError::Bus`] when a light does not fit the frames (more than 127 lights, 64
    /// detectors or 32 groups).
    pub fn new(
        choice: BusChoice,
        nodes: Vec<SiteNode>,
        lights: &[String],
        step_ms: u32,
    ) -> Result<ControllerLink, SumoError> {
        match choice {
            BusChoice::Direct => Ok(ControllerLink::Direct(nodes)),
            BusChoice::Virtual => {
                Ok(ControllerLink::Virtual(Box::new(VirtualLink::new(nodes, lights, step_ms)?)))
            }
        }
    }

    /// The controllers.
    #[must_use]
    pub fn nodes(&self) -> &[SiteNode] {
        match self {
            ControllerLink::Direct(nodes) => nodes,
            ControllerLink::Virtual(link) => &link.nodes,
        }
    }

    /// The controllers, to hand them what they read from outside their loops.
    pub fn nodes_mut(&mut self) -> &mut [SiteNode] {
        match self {
            ControllerLink::Direct(nodes) => nodes,
            ControllerLink::Virtual(link) => &mut link.nodes,
        }
    }

    /// One step at `now`: every light's controller reads its detectors' `presence` (flat, as
    /// `slots` place them) and its indications are written into `shown` (flat likewise).
    ///
    /// # Errors
    /// [`SumoError::Bus`] for a frame lost, duplicated or corrupt on the virtual bus.
    pub fn step(
        &mut self,
        now: Instant,
        slots: &[Slots],
        presence: &[bool],
        shown: &mut [Indication],
    ) -> Result<(), SumoError> {
        match self {
            ControllerLink::Direct(nodes) => {
                for (node, s) in nodes.iter_mut().zip(slots) {
                    let lamps = node.step(
                        now,
                        presence.get(s.detectors..s.detectors + s.detector_count).unwrap_or_default(),
                    );
                    copy_lamps(lamps.as_slice(), shown, s);
                }
                Ok(())
            }
            ControllerLink::Virtual(link) => Ok(link.step(now, slots, presence, shown)?),
        }
    }
}

fn copy_lamps(lamps: &[Indication], shown: &mut [Indication], s: &Slots) {
    if let Some(out) = shown.get_mut(s.groups..s.groups + s.group_count) {
        for (o, l) in out.iter_mut().zip(lamps) {
            *o = *l;
        }
    }
}

/// One node on the bus: its controller, endpoint, and receive state.
struct BusNode {
    node: NodeId,
    endpoint: EndpointId,
    pages: PageSet,
    presence: [bool; MAX_DETECTORS],
    e2e: E2eChecker,
    counter: AliveCounter,
}

/// The virtual bus with the co-simulation's endpoint and one per light.
pub struct VirtualLink {
    bus: VirtualBus<CanFrame>,
    master: EndpointId,
    nodes: Vec<SiteNode>,
    on_bus: Vec<BusNode>,
    /// Alive counters of the detector frames the master sends, per node.
    detector_counters: Vec<AliveCounter>,
    /// Per node: lamp pages received this step, and the E2E check of its lamp frames.
    lamp_pages: Vec<PageSet>,
    lamp_e2e: Vec<E2eChecker>,
    step_ns: u64,
}

/// Each stream's E2E check: a frame lost on the lossless bus is already an error, so the alive
/// counter may step by one only.
const E2E_IN_STEP: E2eConfig = match E2eConfig::new(1) {
    Some(config) => config,
    None => panic!("a max_delta of 1 is in range"),
};

impl VirtualLink {
    fn new(nodes: Vec<SiteNode>, lights: &[String], step_ms: u32) -> Result<VirtualLink, LinkError> {
        let mut bus = VirtualBus::new(BusConfig::DEFAULT);
        let frames_per_step = nodes.len().saturating_mul(8).max(64);
        let lamp_ids = Filter::masked(Function::SiteLampState.id(NodeId::MASTER), 0x780);
        let master = bus
            .add_endpoint(
                EndpointConfig::new()
                    .with_filters(&[lamp_ids])
                    .with_rx_capacity(frames_per_step)
                    .with_tx_capacity(frames_per_step),
            )
            .ok_or_else(|| LinkError::NoEndpoint { owner: "the co-simulation".to_owned() })?;
        let e2e = E2eChecker::new(E2E_IN_STEP);
        let mut on_bus = Vec::with_capacity(nodes.len());
        for (i, (n, light)) in nodes.iter().zip(lights).enumerate() {
            let node = u8::try_from(i + 1)
                .ok()
                .and_then(NodeId::new)
                .ok_or_else(|| LinkError::TooManyLights { light: light.clone(), count: nodes.len() })?;
            if n.detectors().len() > MAX_DETECTORS {
                return Err(LinkError::TooManyLoops {
                    light: light.clone(),
                    loops: n.detectors().len(),
                    max: MAX_DETECTORS,
                });
            }
            if n.groups() > MAX_GROUPS {
                return Err(LinkError::TooManyGroups {
                    light: light.clone(),
                    groups: n.groups(),
                    max: MAX_GROUPS,
                });
            }
            let endpoint = bus
                .add_endpoint(
                    EndpointConfig::new()
                        .with_filters(&[Filter::exact(Function::SiteDetectors.id(node))])
                        .with_rx_capacity(8)
                        .with_tx_capacity(8),
                )
                .ok_or_else(|| LinkError::NoEndpoint { owner: format!("light `{light}`") })?;
            on_bus.push(BusNode {
                node,
                endpoint,
                pages: PageSet::new(),
                presence: [false; MAX_DETECTORS],
                e2e,
                counter: AliveCounter::ZERO,
            });
        }
        let count = nodes.len();
        Ok(VirtualLink {
            bus,
            master,
            nodes,
            on_bus,
            detector_counters: vec![AliveCounter::ZERO; count],
            lamp_pages: vec![PageSet::new(); count],
            lamp_e2e: vec![e2e; count],
            step_ns: u64::from(step_ms) * 1_000_000,
        })
    }

    fn step(
        &mut self,
        now: Instant,
        slots: &[Slots],
        presence: &[bool],
        shown: &mut [Indication],
    ) -> Result<(), LinkError> {
        let tick = TickEcho::of(now.0);
        // The detector card's samples.
        for ((bus_node, counter), s) in self.on_bus.iter().zip(&mut self.detector_counters).zip(slots) {
            let bits = presence.get(s.detectors..s.detectors + s.detector_count).unwrap_or_default();
            let pages = Page::count_for(bits.len().max(1), DETECTORS_PER_PAGE).unwrap_or(1);
            for index in 0..pages {
                let first = usize::from(index) * DETECTORS_PER_PAGE;
                let presence = bits
                    .iter()
                    .skip(first)
                    .take(DETECTORS_PER_PAGE)
                    .enumerate()
                    .fold(0u16, |b, (k, on)| if *on { b | (1 << k) } else { b });
                let page = site_detectors::Repr {
                    node: bus_node.node,
                    counter: *counter,
                    page: Page::new(index).unwrap_or_default(),
                    last: index + 1 == pages,
                    card_fault: false,
                    presence,
                    fault: 0,
                    tick,
                };
                *counter = counter.next();
                transmit(&mut self.bus, self.master, &page.emit())?;
            }
        }
        self.bus.deliver();
        // The nodes: assemble, step, answer.
        for ((bus_node, site), s) in self.on_bus.iter_mut().zip(&mut self.nodes).zip(slots) {
            bus_node.pages = PageSet::new();
            bus_node.presence = [false; MAX_DETECTORS];
            while let Ok(frame) = self.bus.receive(bus_node.endpoint) {
                let node = bus_node.node.get();
                let page = site_detectors::Repr::parse(&frame)
                    .map_err(|source| LinkError::DetectorFrame { node, source })?;
                bus_node.e2e.check(page.counter).map_err(|source| LinkError::Sequence {
                    node,
                    stream: Stream::Detector,
                    source,
                })?;
                bus_node.pages.insert(page.tick, page.page, page.last).map_err(|source| LinkError::Page {
                    node,
                    stream: Stream::Detector,
                    source,
                })?;
                for k in 0..DETECTORS_PER_PAGE {
                    let d = page.detector_of_slot(k);
                    if let (Some(cell), Some(on)) = (bus_node.presence.get_mut(d), page.present(d)) {
                        *cell = on;
                    }
                }
            }
            if !bus_node.pages.is_complete() || bus_node.pages.tick() != Some(tick) {
                return Err(LinkError::Incomplete {
                    node: usize::from(bus_node.node.get()),
                    stream: Stream::Detector,
                    tick: now.0,
                });
            }
            let lamps = site.step(now, bus_node.presence.get(..s.detector_count).unwrap_or_default());
            let lamps = lamps.as_slice();
            let pages = Page::count_for(lamps.len().max(1), GROUPS_PER_PAGE).unwrap_or(1);
            for index in 0..pages {
                let mut aspects = [SiteAspect::Dark; GROUPS_PER_PAGE];
                let first = usize::from(index) * GROUPS_PER_PAGE;
                for (a, l) in aspects.iter_mut().zip(lamps.iter().skip(first)) {
                    *a = aspect_of(*l);
                }
                let page = site_lamp_state::Repr {
                    node: bus_node.node,
                    counter: bus_node.counter,
                    page: Page::new(index).unwrap_or_default(),
                    last: index + 1 == pages,
                    fail_safe: false,
                    aspects,
                    tick,
                };
                bus_node.counter = bus_node.counter.next();
                transmit(&mut self.bus, bus_node.endpoint, &page.emit())?;
            }
        }
        self.bus.deliver();
        // The lamp driver.
        for pages in &mut self.lamp_pages {
            *pages = PageSet::new();
        }
        while let Ok(frame) = self.bus.receive(self.master) {
            let page =
                site_lamp_state::Repr::parse(&frame).map_err(|source| LinkError::LampFrame { source })?;
            let node = page.node.get();
            let i = usize::from(page.node.get()).wrapping_sub(1);
            let (Some(s), Some(pages), Some(e2e)) =
                (slots.get(i), self.lamp_pages.get_mut(i), self.lamp_e2e.get_mut(i))
            else {
                return Err(LinkError::UnknownNode { node });
            };
            e2e.check(page.counter).map_err(|source| LinkError::Sequence {
                node,
                stream: Stream::Lamp,
                source,
            })?;
            pages.insert(page.tick, page.page, page.last).map_err(|source| LinkError::Page {
                node,
                stream: Stream::Lamp,
                source,
            })?;
            for (k, aspect) in page.aspects.iter().enumerate() {
                let g = page.group_of_slot(k);
                if g < s.group_count
                    && let Some(cell) = shown.get_mut(s.groups + g)
                {
                    *cell = indication_of(*aspect);
                }
            }
        }
        if let Some(i) = self.lamp_pages.iter().position(|p| !p.is_complete() || p.tick() != Some(tick)) {
            return Err(LinkError::Incomplete { node: i + 1, stream: Stream::Lamp, tick: now.0 });
        }
        self.bus.advance_by(self.step_ns);
        Ok(())
    }
}

fn transmit(bus: &mut VirtualBus<CanFrame>, endpoint: EndpointId, frame: &CanFrame) -> Result<(), LinkError> {
    bus.transmit(endpoint, frame).map_err(|e| match e {
        nb::Error::WouldBlock => LinkError::QueueFull { endpoint },
        nb::Error::Other(source) => LinkError::Transmit { endpoint, source },
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bus_choices_parse_and_an_unknown_one_is_named() {
        assert_eq!(BusChoice::parse("virtual").ok(), Some(BusChoice::Virtual));
        assert_eq!(BusChoice::parse("direct").ok(), Some(BusChoice::Direct));
        assert!(BusChoice::parse("can0").is_err_and(|e| e.to_string().contains("can0")));
    }
}
