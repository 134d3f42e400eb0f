//! [`SiteNode`]: one light's controller as a board would run it: the firmware's
//! [`PhaseController`] over the light's validated site, fed by its loops.
//!
//! Each tick it takes one presence bit per detector of the light (its loops in
//! [`SiteNode::detectors`] order, as a detector card or a SiteDetectors frame carries them), runs
//! one [`LoopApproach`] per incoming lane on that lane's four loops (entry, near, queue, stop
//! line), sums the lanes' zone counts into each group the lane serves (a shared lane calls each
//! of its groups), and steps the controller on that demand. It never sees SUMO's vehicles.
//!
//! For sotl-2012 and max-pressure it also reads beyond the junction (`src/exit_layout.rs`):
//! each exit loop's standing bit gives its groups' `exit_stopped` (spillback), and each group's
//! `downstream` is, per incoming lane, the mean of the queues on the lanes its movements enter
//! (equal turn ratios: the loops cannot tell them), a queue being the next light's approach
//! count on that lane ([`SiteNode::set_downstream`]) or, where no light measures it, the lane's
//! storage while a vehicle stands on its exit loop.

use sotl_firmware::detector::loop_approach::recall_for;
use sotl_firmware::detector::loop_detector::LoopConfig;
use sotl_firmware::detector::{ApproachSensor, LoopApproach, LoopApproachConfig, LoopSample};
use sotl_firmware::phase_control::PhaseLamps;
use sotl_firmware::site::GroupId;
use sotl_firmware::{ApproachDemand, Instant, Method, Params, PhaseController, SiteDemand, Ticks};

use crate::error::SumoError;
use crate::exit_layout::ExitLane;
use crate::loop_layout::{LoopKind, LoopSpec};
use crate::node_event_log::NodeEventLog;
use crate::program_error::ProgramError;
use crate::site_toml::SumoSite;
use crate::traci::step_presence::LoopRead;

/// What a light's controller runs: the method, its parameters, optim's position of the
/// junction, and the step length (the tick).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct NodeControl {
    /// The method.
    pub method: Method,
    /// Its parameters, at the step's tick.
    pub params: Params,
    /// optim's grid position of the junction.
    pub position: sotl_firmware::Site,
    /// The step length, ms.
    pub step_ms: u32,
}

/// One incoming lane: its approach, its four loops (indices into the light's detectors) and
/// the groups it serves.
#[derive(Clone, Debug)]
struct LaneLoops {
    lane: String,
    approach: LoopApproach,
    /// Entry, near, queue, stop line; `None` where the layout has no such loop.
    detectors: [Option<usize>; 4],
    groups: Vec<GroupId>,
}

/// One outgoing lane as the node reads it.
#[derive(Clone, Debug)]
struct ExitSensor {
    /// Its exit loop (an index into the light's detectors), where one is placed.
    detector: Option<usize>,
    /// A vehicle stood on the exit loop in the last step.
    standing: bool,
    /// The queue the next light's approach detection measures, where one does.
    measured: Option<u16>,
    /// Vehicles the lane holds.
    storage: u16,
}

impl ExitSensor {
    /// The queue on the lane: measured downstream, else the storage while a vehicle stands
    /// on the exit loop, else none.
    fn queue(&self) -> u16 {
        self.measured.unwrap_or(if self.standing { self.storage } else { 0 })
    }
}

/// One group's movements beyond the junction: the exits it feeds (for spillback) and, per
/// incoming lane, the exits that lane's movements enter (for the downstream queue).
#[derive(Clone, Debug, Default)]
struct GroupExits {
    exits: Vec<usize>,
    per_lane: Vec<Vec<usize>>,
}

/// One light's controller with its loops.
#[derive(Clone, Debug)]
pub struct SiteNode {
    controller: PhaseController,
    lanes: Vec<LaneLoops>,
    detectors: Vec<String>,
    reads: Vec<LoopRead>,
    /// Per detector: its kind and the groups (indices) it serves.
    functions: Vec<(LoopKind, Vec<usize>)>,
    exits: Vec<ExitSensor>,
    group_exits: Vec<GroupExits>,
    demand: SiteDemand,
    log: Option<Box<NodeEventLog>>,
}

impl SiteNode {
    /// The controller of `site` (its file read back), running `control`, fed by `loops` (the
    /// layout the site file lists; `group_names` are the site's groups as built, by index) and
    /// by what it reads beyond the junction, `exits` (empty for the methods that read nothing
    /// there).
    ///
    /// # Errors
    /// [`SumoError::Controller`] when the firmware refuses the site or parameters,
    /// [`SumoError::Program`] for a loop whose group the site file lacks.
    pub fn new(
        light: &str,
        site: &SumoSite,
        group_names: &[String],
        loops: &[LoopSpec],
        exits: &[ExitLane],
        control: &NodeControl,
        rng: &mut impl rand_core::Rng,
    ) -> Result<SiteNode, SumoError> {
        let controller = PhaseController::new(
            control.method,
            control.params,
            &site.intersection,
            control.position,
            Instant::ZERO,
            rng,
        )
        .map_err(|source| SumoError::Controller { light: light.to_owned(), source })?;
        let step_ms = control.step_ms;
        let approach = LoopApproach::new(loop_config(step_ms, controller.params()));
        let mut detectors: Vec<String> = Vec::new();
        let mut functions: Vec<(LoopKind, Vec<usize>)> = Vec::new();
        let mut lanes: Vec<(String, LaneLoops)> = Vec::new();
        for l in loops.iter().filter(|l| l.kind != LoopKind::Exit) {
            let name = group_names.get(l.group).map(String::as_str).unwrap_or_default();
            let group = site.group(name).ok_or_else(|| SumoError::Program {
                light: light.to_owned(),
                source: ProgramError::UnknownLoopGroup { loop_id: l.id.clone(), group: name.to_owned() },
            })?;
            let d = match detectors.iter().position(|id| *id == l.id) {
                Some(d) => d,
                None => {
                    detectors.push(l.id.clone());
                    functions.push((l.kind, Vec::new()));
                    detectors.len() - 1
                }
            };
            if let Some((_, served)) = functions.get_mut(d)
                && !served.contains(&l.group)
            {
                served.push(l.group);
            }
            let lane = match lanes.iter().position(|(id, _)| *id == l.lane) {
                Some(i) => i,
                None => {
                    lanes.push((
                        l.lane.clone(),
                        LaneLoops {
                            lane: l.lane.clone(),
                            approach,
                            detectors: [None; 4],
                            groups: Vec::new(),
                        },
                    ));
                    lanes.len() - 1
                }
            };
            if let Some((_, lane)) = lanes.get_mut(lane) {
                let kind = LoopKind::ALL.iter().position(|k| *k == l.kind).unwrap_or(0);
                if let Some(slot) = lane.detectors.get_mut(kind) {
                    *slot = Some(d);
                }
                if !lane.groups.contains(&group) {
                    lane.groups.push(group);
                }
            }
        }
        let lanes: Vec<LaneLoops> = lanes.into_iter().map(|(_, l)| l).collect();
        let mut reads = vec![LoopRead::Presence; detectors.len()];
        let mut sensors = Vec::with_capacity(exits.len());
        let mut group_exits = vec![GroupExits::default(); group_names.len()];
        for (k, exit) in exits.iter().enumerate() {
            let detector = exit.loop_id.as_ref().map(|id| {
                detectors.push(id.clone());
                reads.push(LoopRead::Standing);
                let mut served: Vec<usize> = exit.movements.iter().map(|(g, _)| *g).collect();
                served.sort_unstable();
                served.dedup();
                functions.push((LoopKind::Exit, served));
                detectors.len() - 1
            });
            let measured = exit.downstream_light.as_ref().map(|_| 0);
            sensors.push(ExitSensor { detector, standing: false, measured, storage: exit.storage });
            for (g, incoming) in &exit.movements {
                let (Some(ge), Some(lane)) =
                    (group_exits.get_mut(*g), lanes.iter().position(|l| l.lane == *incoming))
                else {
                    continue;
                };
                if !ge.exits.contains(&k) {
                    ge.exits.push(k);
                }
                if ge.per_lane.len() <= lane {
                    ge.per_lane.resize(lane + 1, Vec::new());
                }
                if let Some(to) = ge.per_lane.get_mut(lane)
                    && !to.contains(&k)
                {
                    to.push(k);
                }
            }
        }
        Ok(SiteNode {
            controller,
            lanes,
            detectors,
            reads,
            functions,
            exits: sensors,
            group_exits,
            demand: SiteDemand::NONE,
            log: None,
        })
    }

    /// Starts the node's hi-resolution event log (`src/node_event_log.rs`): tick 0 at `start`,
    /// each tick `step_ms` long. Call before the first step.
    pub fn start_event_log(&mut self, step_ms: u32, start: sotl_firmware::event_log::LogTime) {
        self.log = Some(Box::new(NodeEventLog::new(&self.controller, self.detectors.len(), step_ms, start)));
    }

    /// The event log, once started.
    #[must_use]
    pub fn event_log(&self) -> Option<&NodeEventLog> {
        self.log.as_deref()
    }

    /// Per detector (in [`detectors`](Self::detectors) order): its kind and the group indices
    /// it serves, for the log's detector configuration.
    #[must_use]
    pub fn detector_functions(&self) -> &[(LoopKind, Vec<usize>)] {
        &self.functions
    }

    /// What each detector's bit says ([`SiteNode::detectors`] order): presence for the approach
    /// loops, a standing vehicle for the exit loops.
    #[must_use]
    pub fn detector_reads(&self) -> &[LoopRead] {
        &self.reads
    }

    /// The index of incoming lane `lane` among this light's approaches.
    #[must_use]
    pub fn lane_index(&self, lane: &str) -> Option<usize> {
        self.lanes.iter().position(|l| l.lane == lane)
    }

    /// The approach count its loops derived on approach `lane` (an index of
    /// [`lane_index`](Self::lane_index)) in the last step: the queue a light upstream reads
    /// as its downstream queue.
    #[must_use]
    pub fn lane_approaching(&self, lane: usize) -> u16 {
        self.lanes.get(lane).map_or(0, |l| l.approach.demand().approaching)
    }

    /// Sets the queue the next light measured on exit `exit` (an index into the `exits` this
    /// node was built with), for the next step; an exit no light measures ignores it.
    pub fn set_downstream(&mut self, exit: usize, queue: u16) {
        if let Some(m) = self.exits.get_mut(exit).and_then(|e| e.measured.as_mut()) {
            *m = queue;
        }
    }

    /// The light's detectors (SUMO loop ids), in the order [`step`](Self::step) reads them.
    #[must_use]
    pub fn detectors(&self) -> &[String] {
        &self.detectors
    }

    /// The number of signal groups.
    #[must_use]
    pub fn groups(&self) -> usize {
        self.controller.timing().program().groups().len()
    }

    /// One control tick at `now`: `presence[d]` is detector `d`'s presence over the last step
    /// (missing entries read as free). Returns each group's indication.
    pub fn step(&mut self, now: Instant, presence: &[bool]) -> PhaseLamps {
        let on = |d: Option<usize>| d.is_some_and(|d| presence.get(d).copied().unwrap_or(false));
        self.demand = SiteDemand::NONE;
        for lane in &mut self.lanes {
            let [entry, near, queue, stop] = lane.detectors;
            lane.approach.sample(LoopSample {
                entry: on(entry),
                near: on(near),
                queue: on(queue),
                stop: on(stop),
            });
            let counts = lane.approach.demand();
            for &g in &lane.groups {
                if let Some(cell) = self.demand.groups.get_mut(g.index()) {
                    *cell = add(*cell, counts);
                }
            }
        }
        if !self.exits.is_empty() {
            self.sense_beyond(presence);
        }
        match self.log.as_deref_mut() {
            None => self.controller.step(now, &self.demand),
            Some(log) => {
                let at = log.at(now);
                log.observe_detectors(at, presence);
                let (lamps, events) = log.split();
                self.controller.step_logged(now, &self.demand, at, lamps, &mut |e| events.push(e))
            }
        }
    }

    /// Fills each group's `exit_stopped` (its exits with a vehicle standing on the exit loop)
    /// and `downstream` (per incoming lane, the mean queue of the exits it enters, rounded).
    fn sense_beyond(&mut self, presence: &[bool]) {
        for exit in &mut self.exits {
            exit.standing = exit.detector.is_some_and(|d| presence.get(d).copied().unwrap_or(false));
        }
        for (g, ge) in (0u8..).zip(&self.group_exits) {
            let id = GroupId(g);
            let stopped = ge.exits.iter().filter(|&&k| self.exits.get(k).is_some_and(|e| e.standing)).count();
            let mut downstream = 0u32;
            for to in ge.per_lane.iter().filter(|to| !to.is_empty()) {
                let sum: u32 =
                    to.iter().filter_map(|&k| self.exits.get(k)).map(|e| u32::from(e.queue())).sum();
                let n = u32::try_from(to.len()).unwrap_or(u32::MAX);
                downstream += (sum + n / 2) / n;
            }
            if let Some(cell) = self.demand.groups.get_mut(id.index()) {
                cell.exit_stopped = u16::try_from(stopped).unwrap_or(u16::MAX);
                cell.downstream = u16::try_from(downstream).unwrap_or(u16::MAX);
            }
        }
    }

    /// The demand the controller stepped on last, per group.
    #[must_use]
    pub const fn demand(&self) -> &SiteDemand {
        &self.demand
    }

    /// The indications shown since the last step.
    #[must_use]
    pub fn lamps(&self) -> PhaseLamps {
        self.controller.lamps()
    }
}

fn add(a: ApproachDemand, b: ApproachDemand) -> ApproachDemand {
    ApproachDemand {
        approaching: a.approaching.saturating_add(b.approaching),
        near: a.near.saturating_add(b.near),
        stopped: a.stopped.saturating_add(b.stopped),
        exit_stopped: a.exit_stopped.saturating_add(b.exit_stopped),
        downstream: a.downstream.saturating_add(b.downstream),
    }
}

/// The loops' debouncing and zone clearances in ticks of `step_ms`: presence longer than
/// 1000 s is a stuck loop, chatter within 20 s is counted; a car stands after 2 s on a loop;
/// the near zone clears after 10 s and the approach zone after 25 s without traffic.
fn loop_config(step_ms: u32, params: &Params) -> LoopApproachConfig {
    let t = |s: u32| Ticks(s.saturating_mul(1000) / step_ms.max(1));
    LoopApproachConfig {
        loops: LoopConfig { max_presence: Some(t(1000)), chatter_window: t(20), ..LoopConfig::SIMULATION },
        lambda: params.lambda,
        standing: t(2),
        recall: recall_for(params),
        near_clearance: t(10),
        zone_clearance: t(25),
        // The near zone's re-anchoring and the near/queue plausibility check assume one
        // vehicle per loop spacing; not measured in SUMO yet, so both stay off here.
        omega: 0,
        patch_clearance: t(6),
        pair_check: None,
    }
}

#[cfg(test)]
mod tests;
