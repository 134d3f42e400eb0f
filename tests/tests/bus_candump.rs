//! A run's traffic as a candump -L log (`--candump`), decoded with the DBC: every frame is
//! known, has the DBC's length and a valid CRC, and the DBC decoder and the protocol's own
//! decoder agree on every value.

use sotl_firmware::Method;
use sotl_node::candump_decode::{DbcDecoder, decode_log};
use sotl_sim::bus_run::{BusArgs, run_virtual};
use sotl_sim::{Detectors, Experiment, RunConfig};

#[test]
fn the_candump_of_a_run_decodes_with_the_dbc_and_agrees_with_the_protocol() {
    let dir = std::env::temp_dir().join(format!("sotl-tests-candump-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (name, detectors, loss) in [("counts", Detectors::Ideal, 0.0), ("loops", Detectors::Loop, 0.05)] {
        let path = dir.join(format!("{name}.log"));
        let cfg = RunConfig { detectors, ..RunConfig::paper(Experiment::B, Method::CutOff, 400, 60, 2) };
        let args = BusArgs { candump: Some(path.clone()), frame_loss: loss, ..BusArgs::default() };
        let (_, report) = run_virtual(&cfg, &args, false).unwrap();
        let text = std::fs::read_to_string(&path).unwrap();
        let wire = report.wire.unwrap();
        assert_eq!(text.lines().count() as u64, wire.on_wire, "one line per frame on the wire");
        let dbc = DbcDecoder::sotl().unwrap();
        let (mut out, mut err, mut expect) = (Vec::new(), Vec::new(), Vec::new());
        let sum = decode_log(&dbc, text.as_bytes(), Some(&mut out), &mut err, Some(&mut expect)).unwrap();
        assert!(sum.clean(), "{sum}\n{}", String::from_utf8_lossy(&err));
        assert_eq!(sum.frames, wire.on_wire);
        let out = String::from_utf8(out).unwrap();
        // Ticks 0..59: 60 syncs; the first frame is tick 0's sync.
        assert!(out.lines().next().unwrap().contains(" 000 Sync node=0 "), "{}", &out[..200]);
        assert_eq!(out.matches(" Sync node=0 ").count(), 60 - lost_syncs(&text, 60));
        assert!(out.contains(" LampState node=100 "));
        assert_eq!(String::from_utf8(expect).unwrap().lines().count() as u64, sum.frames);
        // Same seed, same log, byte for byte (the virtual bus stamps bus time on a fixed epoch).
        let again = dir.join(format!("{name}-again.log"));
        let args = BusArgs { candump: Some(again.clone()), ..args };
        run_virtual(&cfg, &args, false).unwrap();
        assert_eq!(std::fs::read(&again).unwrap(), text.as_bytes());
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Syncs missing from the log (lost by injection): ticks whose sync line is absent.
fn lost_syncs(log: &str, ticks: usize) -> usize {
    ticks - log.lines().filter(|l| l.contains(" 000#")).count()
}
