//! One broken site file per error class: each checks the typed error and that its message names
//! the line of the value at fault.

use sotl_firmware::site::{Capacity, GroupId, LoopId, PhaseId, SiteError, TimeItem};
use sotl_site_file::{SiteFileError, read_str, read_str_sized};

/// A valid site: vehicle groups A and B in forbidden conflict, pedestrian group P crossing B's
/// path and permissive with A, one phase each, a loop per vehicle group and a push button.
const BASE: &str = r#"
[site]
name = "test"
tick = 0.1
min_intergreen = 4.0
intergreen = "matrix"

[[group]]
name = "A"
kind = "vehicle"
yellow = 3.0
red_clearance = 2.0
forbidden = ["B"]
permissive = ["P"]

[[group]]
name = "B"
kind = "vehicle"
yellow = 3.5
red_clearance = 1.5
forbidden = ["A", "P"]

[[group]]
name = "P"
kind = "pedestrian"
walk = 7.0
flashing_dont_walk = 10.0
red_clearance = 2.0
crossing_length = 10.0
forbidden = ["B"]
permissive = ["A"]

[intergreen]
A = { B = 5.0 }
B = { A = 5.0, P = 5.0 }
P = { B = 12.0 }

[[phase]]
name = "one"
groups = ["A", "P"]
min_green = 5.0
max_green = 40.0

[[phase]]
name = "two"
groups = ["B"]
min_green = 5.0

[[loop]]
name = "A-stop"
kind = "stop-line"
group = "A"

[[loop]]
name = "B-advance"
kind = "advance"
group = "B"
distance = 40.0

[[loop]]
name = "P-button"
kind = "push-button"
group = "P"
"#;

const A: GroupId = GroupId(0);
const B: GroupId = GroupId(1);
const P: GroupId = GroupId(2);

/// `BASE` with `old` (which must occur exactly once) replaced by `new`.
fn broken(old: &str, new: &str) -> String {
    assert_eq!(BASE.matches(old).count(), 1, "`{old}` must occur once in BASE");
    BASE.replace(old, new)
}

/// The line of the first line holding `needle` after the first line holding `after`.
fn line_after(text: &str, after: &str, needle: &str) -> usize {
    let start = text.lines().position(|l| l.contains(after)).unwrap_or_else(|| panic!("no `{after}`"));
    let offset =
        text.lines().skip(start).position(|l| l.contains(needle)).unwrap_or_else(|| panic!("no `{needle}`"));
    start + offset + 1
}

/// The line of the first line holding `needle`.
fn line_of(text: &str, needle: &str) -> usize {
    line_after(text, needle, needle)
}

/// Reads `text`, expecting the site-model error `expected` reported at `line`.
fn refused(text: &str, expected: SiteError, line: usize) -> SiteFileError {
    let err = read_str(text).expect_err("the broken site must be refused");
    assert_eq!(err.site_error(), Some(expected), "{err}");
    assert_eq!(err.line(), Some(line), "{err}");
    assert!(err.to_string().starts_with(&format!("line {line}: ")), "{err}");
    err
}

#[test]
fn the_base_site_is_valid() {
    let site = read_str(BASE).unwrap();
    assert_eq!(site.group_names, ["A", "B", "P"]);
    assert_eq!(site.intersection.validate(), Ok(()));
}

#[test]
fn a_phase_holding_a_forbidden_pair_is_refused_at_the_entry() {
    let text = broken(r#"groups = ["A", "P"]"#, r#"groups = ["A", "P", "B"]"#);
    let e = refused(
        &text,
        SiteError::PhaseHoldsForbiddenPair { phase: PhaseId(0), a: A, b: B },
        line_of(&text, r#""A", "P", "B""#),
    );
    assert!(e.to_string().contains("phase `one` with groups `A` and `B`"), "{e}");
}

#[test]
fn an_asymmetric_conflict_matrix_is_refused_at_the_one_sided_entry() {
    let text = broken(r#"forbidden = ["A", "P"]"#, r#"forbidden = ["P"]"#);
    let e = refused(
        &text,
        SiteError::AsymmetricConflict { a: A, b: B },
        line_after(&text, r#"name = "A""#, "forbidden"),
    );
    assert!(e.to_string().contains("listed under `A` only"), "{e}");
}

#[test]
fn a_group_in_conflict_with_itself_is_refused() {
    let text = broken(
        "red_clearance = 1.5\nforbidden = [\"A\", \"P\"]",
        "red_clearance = 1.5\nforbidden = [\"A\", \"P\", \"B\"]",
    );
    refused(&text, SiteError::SelfConflict(B), line_of(&text, r#"["A", "P", "B"]"#));
}

#[test]
fn a_missing_intergreen_for_a_forbidden_pair_is_refused_at_the_conflict() {
    let text = broken("A = { B = 5.0 }", "A = {}");
    refused(
        &text,
        SiteError::IntergreenMissing { from: A, to: B },
        line_after(&text, r#"name = "A""#, "forbidden"),
    );
}

#[test]
fn an_intergreen_below_the_configured_minimum_is_refused_at_its_value() {
    let text = broken("A = { B = 5.0 }", "A = { B = 3.5 }");
    refused(&text, SiteError::IntergreenBelowMinimum { from: A, to: B }, line_of(&text, "A = { B = 3.5 }"));
}

#[test]
fn an_intergreen_shorter_than_the_yellow_is_refused() {
    let text = broken("B = { A = 5.0, P = 5.0 }", "B = { A = 3.0, P = 5.0 }");
    refused(&text, SiteError::IntergreenBelowClearance { from: B, to: A }, line_of(&text, "B = { A = 3.0"));
}

#[test]
fn an_intergreen_for_a_pair_that_does_not_conflict_is_refused() {
    let text = broken("forbidden = [\"B\"]\npermissive = [\"P\"]", "forbidden = [\"B\"]");
    let text = text.replace("forbidden = [\"B\"]\npermissive = [\"A\"]", "forbidden = [\"B\"]");
    let text = text.replace("A = { B = 5.0 }", "A = { B = 5.0, P = 4.0 }");
    refused(&text, SiteError::IntergreenWithoutConflict { from: A, to: P }, line_of(&text, "P = 4.0"));
}

#[test]
fn a_group_in_no_phase_is_refused_at_the_group() {
    let text = broken(r#"groups = ["A", "P"]"#, r#"groups = ["A"]"#);
    refused(&text, SiteError::GroupInNoPhase(P), line_of(&text, r#"name = "P""#));
}

#[test]
fn an_empty_phase_is_refused() {
    let text = broken(r#"groups = ["B"]"#, "groups = []");
    refused(&text, SiteError::EmptyPhase(PhaseId(1)), line_of(&text, "groups = []"));
}

#[test]
fn phase_greens_are_checked() {
    let text = broken("min_green = 5.0\nmax_green = 40.0", "min_green = 5.0\nmax_green = 4.0");
    refused(&text, SiteError::MaxGreenBelowMinGreen(PhaseId(0)), line_of(&text, "max_green = 4.0"));
    let text = broken("groups = [\"B\"]\nmin_green = 5.0", "groups = [\"B\"]\nmin_green = 0.0");
    refused(&text, SiteError::ZeroMinGreen(PhaseId(1)), line_of(&text, "min_green = 0.0"));
}

#[test]
fn a_loop_pointing_at_no_group_is_refused_by_name() {
    let text = broken("group = \"B\"\ndistance", "group = \"C\"\ndistance");
    let err = read_str(&text).unwrap_err();
    assert!(matches!(&err, SiteFileError::UnknownName { what: "group", name, .. } if name == "C"), "{err}");
    let line = line_of(&text, "group = \"C\"");
    assert_eq!(err.line(), Some(line));
    assert_eq!(
        err.to_string(),
        format!("line {line}: loop `B-advance` names group `C`, which the file does not define")
    );
}

#[test]
fn a_phase_naming_no_group_is_refused_by_name() {
    let text = broken(r#"groups = ["B"]"#, r#"groups = ["B", "Q"]"#);
    let err = read_str(&text).unwrap_err();
    assert!(matches!(&err, SiteFileError::UnknownName { name, .. } if name == "Q"), "{err}");
    assert_eq!(err.line(), Some(line_of(&text, r#""Q""#)));
}

#[test]
fn loops_of_the_wrong_kind_for_their_group_are_refused() {
    let text = broken("group = \"P\"", "group = \"A\"");
    refused(
        &text,
        SiteError::PushButtonOnVehicleGroup(LoopId(2)),
        line_after(&text, "P-button", "group = \"A\""),
    );
    let text = broken("group = \"B\"\ndistance", "group = \"P\"\ndistance");
    refused(
        &text,
        SiteError::VehicleLoopOnPedestrianGroup(LoopId(1)),
        line_after(&text, "B-advance", "group"),
    );
}

#[test]
fn each_capacity_exceeded_is_refused_at_the_first_item_that_does_not_fit() {
    let err = read_str_sized::<2, 2, 3>(BASE).unwrap_err();
    assert_eq!(err.site_error(), Some(SiteError::CapacityExceeded(Capacity::Groups)));
    assert_eq!(err.line(), Some(line_of(BASE, r#"name = "P""#)));
    let err = read_str_sized::<3, 1, 3>(BASE).unwrap_err();
    assert_eq!(err.site_error(), Some(SiteError::CapacityExceeded(Capacity::Phases)));
    assert_eq!(err.line(), Some(line_of(BASE, r#"name = "two""#)));
    let err = read_str_sized::<3, 2, 2>(BASE).unwrap_err();
    assert_eq!(err.site_error(), Some(SiteError::CapacityExceeded(Capacity::Loops)));
    assert!(
        err.to_string()
            .starts_with(&format!("line {}: loop `P-button`", line_of(BASE, "name = \"P-button\""))),
        "{err}"
    );
}

#[test]
fn a_time_that_does_not_fit_the_tick_is_refused_at_its_value() {
    let text = broken("yellow = 3.0", "yellow = 3.05");
    refused(&text, SiteError::TimeNotOnTick(TimeItem::Yellow(A)), line_of(&text, "yellow = 3.05"));
    // The same site at the paper profile's one-second tick: B's 3.5 s yellow does not fit.
    let text = broken("tick = 0.1", "tick = \"paper\"");
    let e = refused(&text, SiteError::TimeNotOnTick(TimeItem::Yellow(B)), line_of(&text, "yellow = 3.5"));
    assert!(e.to_string().contains("group `B`"), "{e}");
    let text = broken("P = { B = 12.0 }", "P = { B = 12.05 }");
    refused(&text, SiteError::TimeNotOnTick(TimeItem::Intergreen(P, B)), line_of(&text, "12.05"));
    let text = broken("min_intergreen = 4.0", "min_intergreen = 4.01");
    refused(&text, SiteError::TimeNotOnTick(TimeItem::MinIntergreen), line_of(&text, "min_intergreen"));
}

#[test]
fn an_intergreen_too_long_to_store_is_refused() {
    let text = broken("P = { B = 12.0 }", "P = { B = 70.0 }");
    refused(&text, SiteError::TimeOutOfRange(TimeItem::Intergreen(P, B)), line_of(&text, "70.0"));
}

#[test]
fn pedestrian_times_too_short_are_refused() {
    let text = broken("walk = 7.0", "walk = 6.0");
    refused(&text, SiteError::WalkTooShort(P), line_of(&text, "walk = 6.0"));
    // 11 m at 1.07 m/s takes 10.28 s: a 10 s flashing don't-walk is too short.
    let text = broken("crossing_length = 10.0", "crossing_length = 11.0");
    refused(&text, SiteError::PedestrianClearanceTooShort(P), line_of(&text, "flashing_dont_walk"));
}

#[test]
fn a_zero_yellow_is_refused() {
    let text = broken("yellow = 3.0", "yellow = 0.0");
    refused(&text, SiteError::ZeroYellow(A), line_of(&text, "yellow = 0.0"));
}

#[test]
fn a_flash_mode_that_does_not_suit_the_group_is_refused() {
    let text = broken("crossing_length = 10.0", "crossing_length = 10.0\nflash = \"red\"");
    refused(&text, SiteError::FlashModeUnsuited(P), line_of(&text, "flash = \"red\""));
}

#[test]
fn a_site_without_groups_is_refused() {
    let text = "[site]\nname = \"empty\"\ntick = 0.1\n";
    let err = read_str(text).unwrap_err();
    assert_eq!(err.site_error(), Some(SiteError::NoGroups));
    assert_eq!(err.line(), Some(1));
}

#[test]
fn a_typo_in_a_field_name_is_a_syntax_error_at_its_line() {
    let text = broken("yellow = 3.5", "yelow = 3.5");
    let err = read_str(&text).unwrap_err();
    assert!(matches!(err, SiteFileError::Syntax { .. }), "{err}");
    let line = line_of(&text, "yelow");
    assert_eq!(err.line(), Some(line));
    assert!(err.to_string().contains(&format!("line {line}")), "{err}");
    assert!(err.to_string().contains("yelow"), "{err}");
}

#[test]
fn a_name_defined_twice_is_refused_with_both_lines() {
    let text = broken("name = \"B\"\nkind", "name = \"A\"\nkind");
    let err = read_str(&text).unwrap_err();
    let first = line_of(&text, "name = \"A\"");
    let second = line_after(&text, "red_clearance = 2.0", "name = \"A\"");
    assert!(matches!(err, SiteFileError::DuplicateName { what: "group", .. }), "{err}");
    assert_eq!(err.to_string(), format!("line {second}: group `A` is defined twice (first on line {first})"));
    let text = broken("name = \"B-advance\"", "name = \"A-stop\"");
    let err = read_str(&text).unwrap_err();
    let (first, second) =
        (line_of(&text, "name = \"A-stop\""), line_after(&text, "group = \"A\"", "name = \"A-stop\""));
    assert_eq!(
        err.to_string(),
        format!("line {second}: loop `A-stop` is defined twice (first on line {first})")
    );
}

#[test]
fn a_zero_pedestrian_clearance_is_refused_even_for_a_zero_length_crossing() {
    let text = broken("flashing_dont_walk = 10.0", "flashing_dont_walk = 0.0")
        .replace("crossing_length = 10.0", "crossing_length = 0.0");
    refused(&text, SiteError::PedestrianClearanceTooShort(P), line_of(&text, "flashing_dont_walk"));
}

#[test]
fn bad_field_values_are_refused_with_the_field_and_line() {
    let cases = [
        ("yellow = 3.0", "yellow = -3.0", "yellow = -3.0", "`yellow` must be a number, zero or more"),
        (
            "yellow = 3.0",
            "yellow = 3.0001",
            "yellow = 3.0001",
            "`yellow` must be a whole number of milliseconds",
        ),
        ("walk = 7.0", "walk = 7.0\nyellow = 3.25", "yellow = 3.25", "`yellow` is only for vehicle groups"),
        ("kind = \"stop-line\"", "kind = \"stopline\"", "stopline", "`kind` must be one of"),
        (
            "kind = \"stop-line\"",
            "kind = \"stop-line\"\ndistance = 2.0",
            "distance = 2.0",
            "`distance` is only for advance",
        ),
        ("distance = 40.0\n", "\n", "name = \"B-advance\"", "`distance` is missing"),
        ("tick = 0.1", "tick = 0", "tick = 0", "`tick` must be longer than zero"),
        (
            "intergreen = \"matrix\"",
            "intergreen = \"nema\"",
            "intergreen = \"nema\"",
            "must be one of \"matrix\", \"clearance\"",
        ),
    ];
    for (old, new, at, message) in cases {
        let text = broken(old, new);
        let err = read_str(&text).unwrap_err();
        assert!(matches!(err, SiteFileError::BadField { .. }), "{new}: {err}");
        let needle = at.lines().next().unwrap();
        let line = line_of(&text, needle);
        assert_eq!(err.line(), Some(line), "{new}: {err}");
        assert!(err.to_string().contains(message), "{new}: {err}");
    }
}

#[test]
fn a_missing_time_for_the_groups_kind_is_refused_at_the_group() {
    let text = broken("yellow = 3.5\n", "");
    let err = read_str(&text).unwrap_err();
    assert_eq!(err.line(), Some(line_of(&text, "name = \"B\"")));
    assert!(err.to_string().ends_with("group `B`: `yellow` is missing"), "{err}");
}

#[test]
fn clearance_mode_fills_the_intergreens_and_refuses_them_below_the_minimum() {
    // Without the [intergreen] table, clearance mode gives A -> B = 3 s + 2 s and B -> A = 5 s.
    let table = "[intergreen]\nA = { B = 5.0 }\nB = { A = 5.0, P = 5.0 }\nP = { B = 12.0 }\n";
    let text = broken(table, "").replace("intergreen = \"matrix\"", "intergreen = \"clearance\"");
    let site = read_str(&text).unwrap();
    assert_eq!(site.intersection.intergreen(A, B), Some(sotl_firmware::site::Millis(5000)));
    assert_eq!(site.intersection.intergreen(P, B), Some(sotl_firmware::site::Millis(12_000)));
    // With a minimum of 6 s, A's 5 s clearance is refused at A's yellow, which made it.
    let text = text.replace("min_intergreen = 4.0", "min_intergreen = 6.0");
    refused(&text, SiteError::IntergreenBelowMinimum { from: A, to: B }, line_of(&text, "yellow = 3.0"));
}
