//! Programs for SUMO's own `actuated` controller on any network: netconvert's and netgenerate's
//! static programs carry no `minDur`/`maxDur` that differ from the duration, so SUMO would run
//! them as fixed time. This writes, as an additional file, each light's program again with
//! `type="actuated"` and every green phase given a minimum and maximum green (the same as the
//! project's methods use), the yellow and red phases unchanged. SUMO places its own detectors
//! for an actuated program.

use std::fmt::Write as _;

use crate::loop_layout::xml_escape;
use crate::traci::traffic_light::Program;

/// The program id of the generated programs.
pub const PROGRAM_ID: &str = "sotl-sumo-actuated";

/// The additional file for `lights` (`(light id, its static program)`), with green phases
/// lasting `min_green`..=`max_green` seconds.
#[must_use]
pub fn additional_file(lights: &[(String, Program)], min_green: f64, max_green: f64) -> String {
    let mut s = String::from("<additional>\n");
    for (light, program) in lights {
        let _ = writeln!(
            s,
            "    <tlLogic id=\"{}\" type=\"actuated\" programID=\"{PROGRAM_ID}\" offset=\"0\">",
            xml_escape(light)
        );
        for phase in &program.phases {
            let bytes = phase.state.as_bytes();
            let green = bytes.iter().any(|c| matches!(c, b'G' | b'g'))
                && !bytes.iter().any(|c| matches!(c, b'y' | b'Y' | b'u'));
            if green {
                let _ = writeln!(
                    s,
                    "        <phase duration=\"{:?}\" minDur=\"{min_green:?}\" maxDur=\"{max_green:?}\" state=\"{}\"/>",
                    phase.duration.clamp(min_green, max_green),
                    xml_escape(&phase.state)
                );
            } else {
                let _ = writeln!(
                    s,
                    "        <phase duration=\"{:?}\" state=\"{}\"/>",
                    phase.duration,
                    xml_escape(&phase.state)
                );
            }
        }
        s.push_str("    </tlLogic>\n");
    }
    s.push_str("</additional>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::traci::traffic_light::ProgramPhase;

    #[test]
    fn green_phases_get_min_and_max_and_clearances_stay_fixed() {
        let phase = |d: f64, s: &str| ProgramPhase { duration: d, state: s.into(), min_dur: d, max_dur: d };
        let program = Program {
            id: "0".into(),
            phases: vec![phase(39.0, "GGrr"), phase(4.0, "yyrr"), phase(2.0, "rrrr")],
        };
        let xml = additional_file(&[("B1".into(), program)], 7.0, 60.0);
        assert!(xml.contains(r#"<tlLogic id="B1" type="actuated" programID="sotl-sumo-actuated""#));
        assert!(xml.contains(r#"<phase duration="39.0" minDur="7.0" maxDur="60.0" state="GGrr"/>"#));
        assert!(xml.contains(r#"<phase duration="4.0" state="yyrr"/>"#));
        assert!(xml.contains(r#"<phase duration="2.0" state="rrrr"/>"#));
    }
}
