//! The safety rules of a lamp timeline, checked from the lamps alone.
#![allow(dead_code)]

use sotl_firmware::{Aspect, Group, Lamps, Method, Params};

/// Checks the safety rules on a lamp timeline; returns a description of the first violation.
///
/// The runs the timeline opens with may be partial (a fixed-time plan joined mid-cycle), so the
/// first green, yellow and all-red are not held to their durations. Leading all-flashing-red
/// ticks are the start-up sequence. Any later flashing red is the fail-safe: it may cut any
/// aspect (a fault transition), and it must then last to the end (latched).
pub fn check(lamps: &[Lamps], params: &Params, min_green: u32) -> Result<(), String> {
    let flashing = |l: &Lamps| l.a == Aspect::FlashingRed || l.b == Aspect::FlashingRed;
    let lead = lamps.iter().take_while(|l| **l == Lamps::splat(Aspect::FlashingRed)).count();
    let lamps = lamps.get(lead..).unwrap_or(&[]);
    if let Some(trip) = lamps.iter().position(flashing) {
        if let Some(late) = lamps[trip..].iter().position(|l| *l != Lamps::splat(Aspect::FlashingRed)) {
            return Err(format!(
                "tick {}: fail-safe not latched ({:?})",
                lead + trip + late,
                lamps[trip + late]
            ));
        }
        return check_running(&lamps[..trip], params, min_green)
            .map_err(|e| format!("after {lead} flashing: {e}"));
    }
    check_running(lamps, params, min_green).map_err(|e| format!("after {lead} flashing: {e}"))
}

fn check_running(lamps: &[Lamps], params: &Params, min_green: u32) -> Result<(), String> {
    let first = lamps.first().copied().unwrap_or(Lamps::splat(Aspect::Red));
    let run_of = |a: Aspect, want: Aspect| u32::from(a == want);
    let mut green_run = [run_of(first.a, Aspect::Green), run_of(first.b, Aspect::Green)];
    let mut yellow_run = [run_of(first.a, Aspect::Yellow), run_of(first.b, Aspect::Yellow)];
    let mut partial_green = [first.a == Aspect::Green, first.b == Aspect::Green];
    let mut partial_yellow = [first.a == Aspect::Yellow, first.b == Aspect::Yellow];
    // Ticks of all-red since the last yellow ended; "unknown" (MAX) at the start.
    let mut all_red_run = u32::MAX;
    for (t, pair) in lamps.windows(2).enumerate() {
        let (prev, now) = (pair[0], pair[1]);
        let t = t + 1;
        if now.a.is_permissive() && now.b.is_permissive() {
            return Err(format!("tick {t}: both groups permissive {now:?}"));
        }
        let yellow_ended =
            Group::ALL.iter().any(|&g| *prev.get(g) == Aspect::Yellow && *now.get(g) == Aspect::Red);
        let all_red = now.a == Aspect::Red && now.b == Aspect::Red;
        if yellow_ended {
            all_red_run = u32::from(all_red);
        } else if all_red && all_red_run != u32::MAX {
            all_red_run += 1;
        }
        for (i, g) in Group::ALL.into_iter().enumerate() {
            let (p, n) = (*prev.get(g), *now.get(g));
            match (p, n) {
                (Aspect::Green, Aspect::Red) => return Err(format!("tick {t}: {g:?} green straight to red")),
                (Aspect::Yellow, Aspect::Green) => {
                    return Err(format!("tick {t}: {g:?} yellow back to green"));
                }
                (Aspect::Red, Aspect::Yellow) => return Err(format!("tick {t}: {g:?} red to yellow")),
                (Aspect::Green, Aspect::Yellow) => {
                    if !partial_green[i] && green_run[i] < min_green {
                        return Err(format!("tick {t}: {g:?} green lasted {} < {min_green}", green_run[i]));
                    }
                    partial_green[i] = false;
                }
                (Aspect::Yellow, Aspect::Red) => {
                    if !partial_yellow[i] && yellow_run[i] != params.yellow.get() {
                        return Err(format!(
                            "tick {t}: {g:?} yellow lasted {} != {}",
                            yellow_run[i],
                            params.yellow.get()
                        ));
                    }
                    partial_yellow[i] = false;
                }
                (Aspect::Red, Aspect::Green)
                    if all_red_run != u32::MAX && all_red_run < params.all_red.get() =>
                {
                    return Err(format!("tick {t}: all-red {all_red_run} < {}", params.all_red.get()));
                }
                _ => {}
            }
            green_run[i] = if n == Aspect::Green { green_run[i] + 1 } else { 0 };
            yellow_run[i] = if n == Aspect::Yellow { yellow_run[i] + 1 } else { 0 };
        }
    }
    Ok(())
}

pub fn min_green_of(method: Method, params: &Params) -> u32 {
    match method {
        Method::SotlPhase | Method::SotlPlatoon => params.phi_min.get().max(1),
        Method::CutOff => params.cutoff_min_green.get().max(1),
        // Fixed-time greens last p - yellow - all-red, except the partial first one.
        Method::Marching | Method::Optim | Method::NoCorr => params.fixed_green().get(),
        Method::SotlRequest => 1,
    }
}
