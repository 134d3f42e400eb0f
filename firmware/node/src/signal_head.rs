//! A signal head's three lamps on `embedded-hal` output pins.
//!
//! Each lamp is one output (high = lit), driving a lamp driver (solid-state relay, or a
//! ULN2003-type sink for a low-voltage demonstrator). Flashing red lights the red lamp on the
//! "on" half of the flash cycle, which the caller supplies.

use embedded_hal::digital::OutputPin;
use sotl_firmware::Aspect;
use sotl_firmware::safety::LampReading;

/// The red, yellow and green lamps of one signal group.
pub struct SignalHead<P> {
    red: P,
    yellow: P,
    green: P,
}

impl<P: OutputPin> SignalHead<P> {
    /// A head on three pins; all lamps are switched off.
    ///
    /// # Errors
    /// The pins' error when one cannot be set.
    pub fn new(red: P, yellow: P, green: P) -> Result<SignalHead<P>, P::Error> {
        let mut head = SignalHead { red, yellow, green };
        head.drive(LampReading { red: false, yellow: false, green: false })?;
        Ok(head)
    }

    /// Lights the lamps of `aspect`; `flash_on` is the flash cycle's half (flashing red only).
    /// Returns the lamps now driven (for a monitor that watches commanded lamps).
    ///
    /// # Errors
    /// The pins' error when one cannot be set.
    pub fn show(&mut self, aspect: Aspect, flash_on: bool) -> Result<LampReading, P::Error> {
        let lit = match aspect {
            Aspect::FlashingRed => LampReading { red: flash_on, yellow: false, green: false },
            steady => LampReading::of(steady),
        };
        self.drive(lit)?;
        Ok(lit)
    }

    fn drive(&mut self, lit: LampReading) -> Result<(), P::Error> {
        // Green off first and red on first: a change never shows two lamps lit at once.
        set(&mut self.green, lit.green)?;
        set(&mut self.yellow, lit.yellow)?;
        set(&mut self.red, lit.red)
    }
}

fn set<P: OutputPin>(pin: &mut P, on: bool) -> Result<(), P::Error> {
    if on { pin.set_high() } else { pin.set_low() }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use core::cell::Cell;
    use core::convert::Infallible;
    use embedded_hal::digital::ErrorType;

    /// An output pin that records its level in a shared cell.
    pub struct Probe<'a>(pub &'a Cell<bool>);

    impl ErrorType for Probe<'_> {
        type Error = Infallible;
    }

    impl OutputPin for Probe<'_> {
        fn set_low(&mut self) -> Result<(), Infallible> {
            self.0.set(false);
            Ok(())
        }
        fn set_high(&mut self) -> Result<(), Infallible> {
            self.0.set(true);
            Ok(())
        }
    }

    #[test]
    fn each_aspect_lights_its_lamp_and_flashing_red_follows_the_flash_phase() {
        let (r, y, g) = (Cell::new(true), Cell::new(true), Cell::new(true));
        let mut head = SignalHead::new(Probe(&r), Probe(&y), Probe(&g)).unwrap();
        assert_eq!((r.get(), y.get(), g.get()), (false, false, false));
        let lit = |h: &mut SignalHead<Probe>, a, f| {
            h.show(a, f).unwrap();
            (r.get(), y.get(), g.get())
        };
        assert_eq!(lit(&mut head, Aspect::Green, true), (false, false, true));
        assert_eq!(lit(&mut head, Aspect::Yellow, true), (false, true, false));
        assert_eq!(lit(&mut head, Aspect::Red, false), (true, false, false));
        assert_eq!(lit(&mut head, Aspect::FlashingRed, true), (true, false, false));
        assert_eq!(lit(&mut head, Aspect::FlashingRed, false), (false, false, false));
    }
}
