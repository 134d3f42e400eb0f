//! The co-simulation's step, encoded and decoded in place: one message with the changed lights'
//! red-yellow-green states and one simulation step, and a second with one get per loop, written
//! together; the loop bits of the second reply read into a caller's buffer, with no allocation
//! per step.
//!
//! The loops are read by gets, not subscriptions: SUMO answers a get in a fraction of what it
//! spends on a subscription result (a subscription's answer goes through a set of ids and three
//! temporary buffers per object and step, copied byte by byte; `sim-host/sumo/README.md`,
//! Speed). The gets are a message of their own because SUMO runs every command of a message
//! before the step it holds: in the step's message they would read the step before. SUMO reads
//! the second message once the step has run, so the gets read the step just run, as a
//! subscription's results would; both messages go out in one write, so a step still waits for
//! one round trip. The gets are encoded once ([`LoopGets`]); SUMO answers them in order, and
//! [`read_loop_bits`] checks it: the `k`-th answer must name the `k`-th loop and the one
//! variable its [`LoopRead`] reads, or the reply is refused.

use crate::traci::control::CMD_SIMULATION_STEP;
use crate::traci::error::TraciError;
use crate::traci::framing::{Request, read_command, read_status};
use crate::traci::induction_loop::{CMD_GET, VAR_LAST_STEP_MEAN_SPEED, VAR_LAST_STEP_VEHICLE_NUMBER};
use crate::traci::lane::CMD_GET_LANE;
use crate::traci::reader::Reader;
use crate::traci::traffic_light::{CMD_SET, VAR_STATE};
use crate::traci::value::{emit_string, type_byte as types};

/// What one loop's bit of a step says, and the one variable read for it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LoopRead {
    /// A vehicle was over the loop during the step (its vehicle number is not 0): presence, as
    /// a loop card reports it.
    Presence,
    /// A vehicle stood on the loop: over it, at a mean speed under [`STANDING_SPEED`] (an exit
    /// loop's spillback reading; a loop card estimates the speed from the occupancy time and a
    /// vehicle length).
    Standing,
}

/// Metres a second under which a vehicle over an exit loop counts as standing.
pub const STANDING_SPEED: f64 = 1.0;

impl LoopRead {
    /// The induction-loop variable read for this reading.
    #[must_use]
    pub const fn variable(self) -> u8 {
        match self {
            LoopRead::Presence => VAR_LAST_STEP_VEHICLE_NUMBER,
            LoopRead::Standing => VAR_LAST_STEP_MEAN_SPEED,
        }
    }

    /// The type of that variable's value.
    #[must_use]
    pub const fn value_type(self) -> u8 {
        match self {
            LoopRead::Presence => types::INTEGER,
            LoopRead::Standing => types::DOUBLE,
        }
    }

    /// The bytes of that value.
    const fn value_len(self) -> usize {
        match self {
            LoopRead::Presence => 4,
            LoopRead::Standing => 8,
        }
    }

    /// The variable's name, for errors.
    #[must_use]
    pub const fn what(self) -> &'static str {
        match self {
            LoopRead::Presence => "loop vehicle number",
            LoopRead::Standing => "loop mean speed",
        }
    }

    /// The bit of `value`, this reading's variable (a vehicle number as a float), whichever
    /// way it was read; `None` for a negative vehicle number, which no loop or lane has.
    #[must_use]
    pub fn bit_of(self, value: f64) -> Option<bool> {
        match self {
            LoopRead::Presence if value < 0.0 => None,
            LoopRead::Presence => Some(value > 0.0),
            LoopRead::Standing => Some((0.0..STANDING_SPEED).contains(&value)),
        }
    }

    /// The bit of a value of this reading's variable, read from a TraCI answer.
    fn bit(self, value: &mut Reader<'_>) -> Result<bool, TraciError> {
        match self {
            LoopRead::Presence => {
                let vehicles = value.i32(self.what())?;
                self.bit_of(f64::from(vehicles))
                    .ok_or(TraciError::NegativeLength { what: self.what(), value: vehicles })
            }
            LoopRead::Standing => Ok(self.bit_of(value.f64(self.what())?).unwrap_or(false)),
        }
    }
}

/// The gets of every loop's one variable, encoded once as the message sent after each step's.
#[derive(Clone, Debug)]
pub struct LoopGets {
    /// The get command: induction loops' ([`CMD_GET`]) or lanes' ([`CMD_GET_LANE`]).
    command: u8,
    gets: Request,
    /// Every get's content (variable and id), one after the other; `content_ends[k]` ends the
    /// `k`-th: a step's subset of the gets is copied from it ([`LoopGets::push_selected`]).
    contents: Vec<u8>,
    content_ends: Vec<usize>,
    ids: Vec<String>,
    reads: Vec<LoopRead>,
    /// Every loop's expected answer up to its value (the get's status, then the response
    /// command's header, variable, id and type), one after the other; `answer_ends[k]` ends
    /// the `k`-th.
    answers: Vec<u8>,
    answer_ends: Vec<usize>,
}

impl LoopGets {
    /// The gets of loops `ids`, each of the variable of its entry of `reads`, in that order.
    ///
    /// # Errors
    /// [`TraciError::Shape`] when `ids` and `reads` differ in length, [`TraciError::TooLarge`]
    /// for an oversized id.
    pub fn new(ids: &[String], reads: &[LoopRead]) -> Result<LoopGets, TraciError> {
        LoopGets::of(CMD_GET, ids, reads)
    }

    /// The gets of the vehicle number of each lane of `lanes` (its bit: a vehicle's front is on
    /// the lane after the step), in that order.
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] for an oversized id.
    pub fn lane_vehicles(lanes: &[String]) -> Result<LoopGets, TraciError> {
        LoopGets::of(CMD_GET_LANE, lanes, &vec![LoopRead::Presence; lanes.len()])
    }

    fn of(command: u8, ids: &[String], reads: &[LoopRead]) -> Result<LoopGets, TraciError> {
        if ids.len() != reads.len() {
            return Err(TraciError::Shape {
                what: "loop gets",
                detail: format!("{} loops with {} readings", ids.len(), reads.len()),
            });
        }
        let (mut gets, mut content) = (Request::new(), Vec::new());
        let (mut contents, mut content_ends) = (Vec::new(), Vec::with_capacity(ids.len()));
        let (mut answers, mut answer_ends) = (Vec::new(), Vec::with_capacity(ids.len()));
        for (id, read) in ids.iter().zip(reads) {
            content.clear();
            content.push(read.variable());
            emit_string(id, &mut content)?;
            gets.push(command, &content)?;
            contents.extend_from_slice(&content);
            content_ends.push(contents.len());
            expected_answer(command, id, *read, &mut answers)?;
            answer_ends.push(answers.len());
        }
        Ok(LoopGets {
            command,
            gets,
            contents,
            content_ends,
            ids: ids.to_vec(),
            reads: reads.to_vec(),
            answers,
            answer_ends,
        })
    }

    /// Queues in `req` the gets of the loops whose entry of `wanted` is true, in order.
    ///
    /// # Errors
    /// [`TraciError::Shape`] when `wanted` does not have one entry per loop.
    pub fn push_selected(&self, wanted: &[bool], req: &mut Request) -> Result<(), TraciError> {
        self.check_len("wanted loops", wanted.len())?;
        let mut start = 0;
        for (&end, &want) in self.content_ends.iter().zip(wanted) {
            if want {
                req.push(self.command, self.contents.get(start..end).unwrap_or_default())?;
            }
            start = end;
        }
        Ok(())
    }

    fn check_len(&self, what: &'static str, n: usize) -> Result<(), TraciError> {
        if n == self.ids.len() {
            return Ok(());
        }
        Err(TraciError::Shape { what, detail: format!("{n} entries for {} loops", self.ids.len()) })
    }

    /// The `k`-th loop's expected answer up to its value.
    fn answer(&self, k: usize) -> &[u8] {
        let start = k.checked_sub(1).and_then(|j| self.answer_ends.get(j)).copied().unwrap_or(0);
        let end = self.answer_ends.get(k).copied().unwrap_or(start);
        self.answers.get(start..end).unwrap_or_default()
    }

    /// The loops, in the order their bits are read.
    #[must_use]
    pub fn ids(&self) -> &[String] {
        &self.ids
    }

    /// The message of the gets (empty without a loop).
    #[must_use]
    pub fn request(&self) -> &Request {
        &self.gets
    }
}

/// Appends SUMO's answer to the get of `read`'s variable of loop `id`, up to the value: the
/// status (0, no message), then the response command's length (one byte, or 0 and four when
/// longer than 255 bytes), id, variable, loop id and value type.
fn expected_answer(command: u8, id: &str, read: LoopRead, out: &mut Vec<u8>) -> Result<(), TraciError> {
    out.extend_from_slice(&[7, command, 0, 0, 0, 0, 0]);
    let mut content = vec![read.variable()];
    emit_string(id, &mut content)?;
    content.push(read.value_type());
    let len = content.len() + read.value_len() + 2;
    match u8::try_from(len) {
        Ok(short) => out.push(short),
        Err(_) => {
            let long = i32::try_from(len + 4).map_err(|_| TraciError::TooLarge(len))?;
            out.push(0);
            out.extend_from_slice(&long.to_be_bytes());
        }
    }
    out.push(command.wrapping_add(0x10));
    out.extend_from_slice(&content);
    Ok(())
}

/// Queues set red-yellow-green state `state` of light `light`, building its content in
/// `scratch`.
///
/// # Errors
/// [`TraciError::TooLarge`] for an oversized id or state.
pub fn push_set_state(
    req: &mut Request,
    scratch: &mut Vec<u8>,
    light: &str,
    state: &[u8],
) -> Result<(), TraciError> {
    scratch.clear();
    scratch.push(VAR_STATE);
    emit_string(light, scratch)?;
    scratch.push(types::STRING);
    let n = i32::try_from(state.len()).map_err(|_| TraciError::TooLarge(state.len()))?;
    scratch.extend_from_slice(&n.to_be_bytes());
    scratch.extend_from_slice(state);
    req.push(CMD_SET, scratch)
}

/// Reads the reply to the step's message: the statuses of `sets` state sets and of the step.
///
/// # Errors
/// A refusal, a subscription result (this client makes none during a run), or a malformed
/// reply.
pub fn read_step(r: &mut Reader<'_>, sets: usize) -> Result<(), TraciError> {
    for _ in 0..sets {
        read_status(r, CMD_SET)?;
    }
    read_status(r, CMD_SIMULATION_STEP)?;
    let n = r.count("subscription result count")?;
    if n != 0 {
        return Err(TraciError::Shape {
            what: "step reply",
            detail: format!("{n} subscription results; this client subscribes to none during a run"),
        });
    }
    Ok(())
}

/// Reads the reply to `gets`: the bit of each loop into `presence` (in [`LoopGets::ids`]
/// order).
///
/// # Errors
/// A refusal, an answer out of order or for another variable, a negative count, or a malformed
/// reply.
pub fn read_loop_bits(r: &mut Reader<'_>, gets: &LoopGets, presence: &mut [bool]) -> Result<(), TraciError> {
    gets.check_len("loop bits", presence.len())?;
    for (k, cell) in presence.iter_mut().enumerate() {
        *cell = read_answer(r, gets, k)?;
    }
    Ok(())
}

/// Reads the reply to the gets [`LoopGets::push_selected`] queued for `wanted`: the bit of
/// each wanted loop into `presence`, and no vehicle for the others.
///
/// # Errors
/// As [`read_loop_bits`].
pub fn read_selected_bits(
    r: &mut Reader<'_>,
    gets: &LoopGets,
    wanted: &[bool],
    presence: &mut [bool],
) -> Result<(), TraciError> {
    gets.check_len("wanted loops", wanted.len())?;
    gets.check_len("loop bits", presence.len())?;
    for (k, (cell, &want)) in presence.iter_mut().zip(wanted).enumerate() {
        *cell = want && read_answer(r, gets, k)?;
    }
    Ok(())
}

/// Reads the `k`-th get's answer: compared with its expected bytes in one go, else field by
/// field.
fn read_answer(r: &mut Reader<'_>, gets: &LoopGets, k: usize) -> Result<bool, TraciError> {
    let (Some(id), Some(read)) = (gets.ids.get(k), gets.reads.get(k)) else {
        return Err(TraciError::Shape { what: "loop bits", detail: format!("no loop {k}") });
    };
    let expected = gets.answer(k);
    if r.starts_with(expected) {
        r.take(expected.len(), "loop get answer")?;
        read.bit(&mut Reader::new(r.take(read.value_len(), "loop value")?))
    } else {
        read_loop_bit(r, gets.command, id, *read)
    }
}

/// Reads the status and the answer of one loop's get field by field: its bit, or the error
/// naming what differs from the answer expected.
fn read_loop_bit(r: &mut Reader<'_>, command: u8, id: &str, read: LoopRead) -> Result<bool, TraciError> {
    read_status(r, command)?;
    let mut cmd = read_command(r)?;
    let expected = command.wrapping_add(0x10);
    if cmd.id != expected {
        return Err(TraciError::WrongCommand { expected, got: cmd.id });
    }
    let var = cmd.content.u8("loop variable")?;
    let object = cmd.content.string_bytes("loop id")?;
    if object != id.as_bytes() {
        return Err(TraciError::WrongObject {
            expected: id.to_owned(),
            got: String::from_utf8_lossy(object).into_owned(),
        });
    }
    let kind = cmd.content.u8("loop value type")?;
    let (want_var, want_kind) = (read.variable(), read.value_type());
    if var != want_var || kind != want_kind {
        return Err(TraciError::Shape {
            what: "loop get answer",
            detail: format!(
                "`{id}`: variable 0x{var:02x} of type 0x{kind:02x}; expected 0x{want_var:02x} of type 0x{want_kind:02x}"
            ),
        });
    }
    let bit = read.bit(&mut cmd.content)?;
    if cmd.content.remaining() != 0 {
        return Err(TraciError::LengthMismatch {
            what: "loop get answer",
            declared: cmd.content.position() + cmd.content.remaining(),
            actual: cmd.content.position(),
        });
    }
    Ok(bit)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(id: u8) -> Vec<u8> {
        vec![7, id, 0, 0, 0, 0, 0]
    }

    /// SUMO's answer to a get of `var` of loop `object`: its status, then the response command.
    fn answer(object: &str, var: u8, kind: u8, value: &[u8]) -> Vec<u8> {
        let mut content = vec![var];
        let _ = emit_string(object, &mut content);
        content.push(kind);
        content.extend_from_slice(value);
        let mut bytes = status(CMD_GET);
        bytes.extend([u8::try_from(content.len() + 2).unwrap_or(0), CMD_GET + 0x10]);
        bytes.extend_from_slice(&content);
        bytes
    }

    fn vehicles(object: &str, n: i32) -> Vec<u8> {
        answer(object, VAR_LAST_STEP_VEHICLE_NUMBER, types::INTEGER, &n.to_be_bytes())
    }

    fn speed(object: &str, v: f64) -> Vec<u8> {
        answer(object, VAR_LAST_STEP_MEAN_SPEED, types::DOUBLE, &v.to_be_bytes())
    }

    /// The reply to the step's message: `sets` state sets and the step, `results` subscription
    /// results (none).
    fn step_reply(sets: usize, results: i32) -> Vec<u8> {
        let mut bytes = Vec::new();
        for _ in 0..sets {
            bytes.extend(status(CMD_SET));
        }
        bytes.extend(status(CMD_SIMULATION_STEP));
        bytes.extend_from_slice(&results.to_be_bytes());
        bytes
    }

    /// The reply to the gets.
    fn reply(answers: &[Vec<u8>]) -> Vec<u8> {
        answers.concat()
    }

    fn gets(ids: &[&str], reads: &[LoopRead]) -> LoopGets {
        let ids: Vec<String> = ids.iter().map(|&i| i.to_owned()).collect();
        LoopGets::new(&ids, reads).unwrap_or_else(|e| panic!("{e}"))
    }

    #[test]
    fn a_bit_is_a_vehicle_over_the_loop_or_one_standing_and_a_negative_count_is_refused() {
        assert_eq!(LoopRead::Presence.bit_of(0.0), Some(false));
        assert_eq!(LoopRead::Presence.bit_of(2.0), Some(true));
        assert_eq!(LoopRead::Presence.bit_of(-1.0), None);
        assert_eq!(LoopRead::Standing.bit_of(-1.0), Some(false), "SUMO's answer without a vehicle");
        assert_eq!(LoopRead::Standing.bit_of(0.4), Some(true));
        assert_eq!(LoopRead::Standing.bit_of(STANDING_SPEED), Some(false));
    }

    #[test]
    fn every_loop_is_one_get_of_its_one_variable() {
        let gets = gets(&["a", "exit"], &[LoopRead::Presence, LoopRead::Standing]);
        assert_eq!(gets.request().ids(), &[CMD_GET, CMD_GET]);
        let bytes = gets.request().to_bytes().unwrap_or_default();
        assert_eq!(
            &bytes[4..],
            &[
                8,
                CMD_GET,
                VAR_LAST_STEP_VEHICLE_NUMBER,
                0,
                0,
                0,
                1,
                b'a', //
                11,
                CMD_GET,
                VAR_LAST_STEP_MEAN_SPEED,
                0,
                0,
                0,
                4,
                b'e',
                b'x',
                b'i',
                b't'
            ]
        );
    }

    #[test]
    fn loops_without_a_reading_each_are_refused() {
        let ids = vec!["a".to_owned(), "b".to_owned()];
        assert!(matches!(LoopGets::new(&ids, &[LoopRead::Presence]), Err(TraciError::Shape { .. })));
    }

    #[test]
    fn presence_is_read_in_the_order_of_the_gets() {
        let gets = gets(&["a", "b"], &[LoopRead::Presence; 2]);
        let mut presence = [false, true];
        let bytes = reply(&[vehicles("a", 2), vehicles("b", 0)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut presence);
        assert!(read.is_ok(), "{read:?}");
        assert_eq!(presence, [true, false]);
    }

    #[test]
    fn the_expected_answer_is_what_sumo_sends_up_to_the_value() {
        let gets = gets(&["a", "exit"], &[LoopRead::Presence, LoopRead::Standing]);
        let sent = vehicles("a", 3);
        assert_eq!(gets.answer(0), &sent[..sent.len() - 4]);
        let sent = speed("exit", 2.0);
        assert_eq!(gets.answer(1), &sent[..sent.len() - 8]);
        assert!(gets.answer(2).is_empty());
    }

    #[test]
    fn an_answer_in_another_valid_form_is_read_field_by_field() {
        let gets = gets(&["a", "b"], &[LoopRead::Presence; 2]);
        // A status with a message, and a response in the long length form.
        let mut first = vec![9, CMD_GET, 0, 0, 0, 0, 2, b'o', b'k'];
        first.extend_from_slice(&vehicles("a", 1)[7..]);
        let short = vehicles("b", 1);
        let mut second = short[..7].to_vec();
        second.extend_from_slice(&[0, 0, 0, 0, short[7] + 4]);
        second.extend_from_slice(&short[8..]);
        let mut bits = [false; 2];
        let read = read_loop_bits(&mut Reader::new(&reply(&[first, second])), &gets, &mut bits);
        assert!(read.is_ok(), "{read:?}");
        assert_eq!(bits, [true, true]);
    }

    #[test]
    fn an_answer_out_of_order_is_refused() {
        let gets = gets(&["a", "b"], &[LoopRead::Presence; 2]);
        let bytes = reply(&[vehicles("b", 0), vehicles("a", 0)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false; 2]);
        assert!(matches!(read, Err(TraciError::WrongObject { .. })), "{read:?}");
    }

    #[test]
    fn a_missing_answer_is_a_short_read() {
        let gets = gets(&["a", "b"], &[LoopRead::Presence; 2]);
        let bytes = reply(&[vehicles("a", 0)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false; 2]);
        assert!(matches!(read, Err(TraciError::ShortRead { .. })), "{read:?}");
    }

    #[test]
    fn the_step_reply_holds_the_statuses_of_the_sets_and_the_step() {
        let bytes = step_reply(2, 0);
        let mut r = Reader::new(&bytes);
        assert!(read_step(&mut r, 2).is_ok());
        assert_eq!(r.remaining(), 0);
        assert!(matches!(
            read_step(&mut Reader::new(&bytes), 1),
            Err(TraciError::WrongCommand { expected: CMD_SIMULATION_STEP, got: CMD_SET })
        ));
    }

    #[test]
    fn a_subscription_result_in_the_step_reply_is_refused() {
        let read = read_step(&mut Reader::new(&step_reply(0, 1)), 0);
        assert!(matches!(read, Err(TraciError::Shape { .. })), "{read:?}");
    }

    #[test]
    fn a_refused_get_keeps_sumos_message() {
        let gets = gets(&["a"], &[LoopRead::Presence]);
        let mut refusal = vec![0, CMD_GET, 0xFF, 0, 0, 0, 7];
        refusal.extend_from_slice(b"no loop");
        refusal[0] = u8::try_from(refusal.len()).unwrap_or(0);
        let bytes = reply(&[refusal]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false]);
        assert!(
            matches!(read, Err(TraciError::Refused { command: CMD_GET, ref message, .. }) if message == "no loop"),
            "{read:?}"
        );
    }

    #[test]
    fn a_negative_vehicle_number_is_refused() {
        let gets = gets(&["a"], &[LoopRead::Presence]);
        let bytes = reply(&[vehicles("a", -1)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false]);
        assert!(matches!(read, Err(TraciError::NegativeLength { .. })), "{read:?}");
    }

    #[test]
    fn an_exit_loop_reads_standing_from_its_mean_speed() {
        let reads = [LoopRead::Presence, LoopRead::Standing, LoopRead::Standing, LoopRead::Standing];
        let gets = gets(&["in", "exit-empty", "exit-moving", "exit-standing"], &reads);
        let bytes = reply(&[
            vehicles("in", 1),
            speed("exit-empty", -1.0),
            speed("exit-moving", 8.5),
            speed("exit-standing", 0.2),
        ]);
        let mut bits = [false; 4];
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut bits);
        assert!(read.is_ok(), "{read:?}");
        assert_eq!(bits, [true, false, false, true]);
    }

    #[test]
    fn a_vehicle_number_where_a_speed_was_asked_is_refused() {
        let gets = gets(&["a"], &[LoopRead::Standing]);
        let bytes = reply(&[vehicles("a", 1)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false]);
        assert!(matches!(read, Err(TraciError::Shape { .. })), "{read:?}");
    }

    #[test]
    fn trailing_bytes_in_an_answer_are_a_length_mismatch() {
        let gets = gets(&["a"], &[LoopRead::Presence]);
        let mut value = 1i32.to_be_bytes().to_vec();
        value.push(0);
        let bytes = reply(&[answer("a", VAR_LAST_STEP_VEHICLE_NUMBER, types::INTEGER, &value)]);
        let read = read_loop_bits(&mut Reader::new(&bytes), &gets, &mut [false]);
        assert!(matches!(read, Err(TraciError::LengthMismatch { .. })), "{read:?}");
    }

    #[test]
    fn a_state_set_is_the_variable_the_light_and_a_typed_string() {
        let (mut req, mut scratch) = (Request::new(), Vec::new());
        assert!(push_set_state(&mut req, &mut scratch, "B1", b"Gr").is_ok());
        let bytes = req.to_bytes().unwrap_or_default();
        assert_eq!(
            &bytes[4..],
            &[16, CMD_SET, VAR_STATE, 0, 0, 0, 2, b'B', b'1', types::STRING, 0, 0, 0, 2, b'G', b'r']
        );
    }
}
