//! The loop-detector amplifiers' outputs on `embedded-hal` input pins, sampled once per tick.
//!
//! A detector card's output is an open collector (or relay contact) that pulls its line to
//! ground while a vehicle is over the loop, so the inputs use pull-ups and read active-low;
//! [`Polarity`] says otherwise for cards with an active-high output.

use embedded_hal::digital::InputPin;
use sotl_firmware::PerGroup;
use sotl_firmware::detector::LoopSample;

/// The level an input shows while a vehicle is present.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub enum Polarity {
    /// Low = vehicle present (open-collector output with a pull-up; the usual card).
    ActiveLow,
    /// High = vehicle present.
    ActiveHigh,
}

/// One approach's four loop inputs: entry, near, queue, stop line.
pub struct ApproachInputs<P> {
    /// Entry loop.
    pub entry: P,
    /// Near loop (`ω`).
    pub near: P,
    /// Queue loop (`λ`).
    pub queue: P,
    /// Stop-line loop.
    pub stop: P,
}

/// Both approaches' inputs.
pub struct LoopInputs<P> {
    approaches: PerGroup<ApproachInputs<P>>,
    polarity: Polarity,
}

impl<P: InputPin> LoopInputs<P> {
    /// The inputs of groups A and B.
    pub const fn new(a: ApproachInputs<P>, b: ApproachInputs<P>, polarity: Polarity) -> LoopInputs<P> {
        LoopInputs { approaches: PerGroup { a, b }, polarity }
    }

    /// Samples all eight inputs now.
    ///
    /// # Errors
    /// The pins' error when one cannot be read.
    pub fn sample(&mut self) -> Result<PerGroup<LoopSample>, P::Error> {
        let polarity = self.polarity;
        Ok(PerGroup::new(read(&mut self.approaches.a, polarity)?, read(&mut self.approaches.b, polarity)?))
    }
}

fn read<P: InputPin>(inputs: &mut ApproachInputs<P>, polarity: Polarity) -> Result<LoopSample, P::Error> {
    let present = |pin: &mut P| -> Result<bool, P::Error> {
        match polarity {
            Polarity::ActiveLow => pin.is_low(),
            Polarity::ActiveHigh => pin.is_high(),
        }
    };
    Ok(LoopSample {
        entry: present(&mut inputs.entry)?,
        near: present(&mut inputs.near)?,
        queue: present(&mut inputs.queue)?,
        stop: present(&mut inputs.stop)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use core::convert::Infallible;
    use embedded_hal::digital::ErrorType;

    struct Level(bool);

    impl ErrorType for Level {
        type Error = Infallible;
    }

    impl InputPin for Level {
        fn is_high(&mut self) -> Result<bool, Infallible> {
            Ok(self.0)
        }
        fn is_low(&mut self) -> Result<bool, Infallible> {
            Ok(!self.0)
        }
    }

    fn inputs(levels: [bool; 8], polarity: Polarity) -> LoopInputs<Level> {
        let [a0, a1, a2, a3, b0, b1, b2, b3] = levels.map(Level);
        LoopInputs::new(
            ApproachInputs { entry: a0, near: a1, queue: a2, stop: a3 },
            ApproachInputs { entry: b0, near: b1, queue: b2, stop: b3 },
            polarity,
        )
    }

    #[test]
    fn active_low_inputs_read_a_pulled_down_line_as_a_vehicle() {
        // Idle lines sit high (pull-ups); A's near loop and B's stop-line loop are pulled low.
        let mut i = inputs([true, false, true, true, true, true, true, false], Polarity::ActiveLow);
        let s = i.sample().unwrap();
        assert_eq!(s.a, LoopSample { entry: false, near: true, queue: false, stop: false });
        assert_eq!(s.b, LoopSample { entry: false, near: false, queue: false, stop: true });
        let mut i = inputs([true, false, false, false, false, false, false, false], Polarity::ActiveHigh);
        assert_eq!(i.sample().unwrap().a, LoopSample { entry: true, ..LoopSample::default() });
    }
}
