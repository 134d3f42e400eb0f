//! The board's wiring, as code (the README's wiring table is this file).
//!
//! | function | group A | group B |
//! |---|---|---|
//! | red lamp | PC0 | PC3 |
//! | yellow lamp | PC1 | PC4 |
//! | green lamp | PC2 | PC5 |
//! | entry loop | PB12 | PC6 |
//! | near loop (`ω`) | PB13 | PC7 |
//! | queue loop (`λ`) | PB14 | PC8 |
//! | stop-line loop | PB15 | PC9 |
//! | lamp read-back (red, yellow, green; feature `lamp-readback`) | PA0, PA1, PA4 | PA5, PA6, PA7 |
//!
//! CAN1: PB8 = CAN_RX, PB9 = CAN_TX (AF9), to a 3.3 V transceiver (SN65HVD230). Lamp outputs are
//! push-pull, high = lamp on, to the lamp drivers. Loop inputs have pull-ups and read active-low
//! (a detector card's open-collector output pulls the line low while a vehicle is present).
//! Read-back inputs have pull-ups and read active-low too (an optocoupler across the lamp
//! conducts while the lamp is energized).

use sotl_firmware_node::loop_inputs::{ApproachInputs, LoopInputs, Polarity};
use sotl_firmware_node::signal_head::SignalHead;
use stm32f4xx_hal::gpio::{self, AnyPin, Input, Output, PushPull};
use stm32f4xx_hal::pac::{GPIOA, GPIOB, GPIOC};
use stm32f4xx_hal::prelude::*;
use stm32f4xx_hal::rcc::Rcc;

/// A lamp output.
pub type LampPin = AnyPin<Output<PushPull>>;
/// A loop or read-back input.
pub type SensePin = AnyPin<Input>;

/// The lamp read-back inputs of one head: red, yellow, green.
pub struct ReadbackInputs {
    /// Red, yellow, green sense inputs.
    pub pins: [SensePin; 3],
}

/// Everything the control loop drives and reads.
pub struct Board {
    /// Group A's and group B's signal heads.
    pub heads: (SignalHead<LampPin>, SignalHead<LampPin>),
    /// The eight loop-detector inputs.
    pub loops: LoopInputs<SensePin>,
    /// Lamp read-back inputs of groups A and B.
    pub readback: (ReadbackInputs, ReadbackInputs),
    /// CAN1's pins: (TX, RX).
    pub can: (gpio::PB9, gpio::PB8),
}

impl Board {
    /// Configures every pin; lamps start dark (the start-up sequence lights them).
    pub fn new(gpioa: GPIOA, gpiob: GPIOB, gpioc: GPIOC, rcc: &mut Rcc) -> Board {
        let a = gpioa.split(rcc);
        let b = gpiob.split(rcc);
        let c = gpioc.split(rcc);
        let head = |r: LampPin, y: LampPin, g: LampPin| match SignalHead::new(r, y, g) {
            Ok(h) => h,
            Err(e) => match e {},
        };
        let heads = (
            head(
                c.pc0.into_push_pull_output().erase(),
                c.pc1.into_push_pull_output().erase(),
                c.pc2.into_push_pull_output().erase(),
            ),
            head(
                c.pc3.into_push_pull_output().erase(),
                c.pc4.into_push_pull_output().erase(),
                c.pc5.into_push_pull_output().erase(),
            ),
        );
        let loops = LoopInputs::new(
            ApproachInputs {
                entry: b.pb12.into_pull_up_input().erase(),
                near: b.pb13.into_pull_up_input().erase(),
                queue: b.pb14.into_pull_up_input().erase(),
                stop: b.pb15.into_pull_up_input().erase(),
            },
            ApproachInputs {
                entry: c.pc6.into_pull_up_input().erase(),
                near: c.pc7.into_pull_up_input().erase(),
                queue: c.pc8.into_pull_up_input().erase(),
                stop: c.pc9.into_pull_up_input().erase(),
            },
            Polarity::ActiveLow,
        );
        let readback = (
            ReadbackInputs {
                pins: [
                    a.pa0.into_pull_up_input().erase(),
                    a.pa1.into_pull_up_input().erase(),
                    a.pa4.into_pull_up_input().erase(),
                ],
            },
            ReadbackInputs {
                pins: [
                    a.pa5.into_pull_up_input().erase(),
                    a.pa6.into_pull_up_input().erase(),
                    a.pa7.into_pull_up_input().erase(),
                ],
            },
        );
        Board { heads, loops, readback, can: (b.pb9, b.pb8) }
    }
}

impl ReadbackInputs {
    /// The lamps that are lit now, as the drivers report them.
    pub fn read(&mut self) -> sotl_firmware::safety::LampReading {
        let [r, y, g] = &mut self.pins;
        let lit = |p: &mut SensePin| match embedded_hal::digital::InputPin::is_low(p) {
            Ok(l) => l,
            Err(e) => match e {},
        };
        sotl_firmware::safety::LampReading { red: lit(r), yellow: lit(y), green: lit(g) }
    }
}
