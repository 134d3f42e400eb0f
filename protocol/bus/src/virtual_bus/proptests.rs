//! Property tests of the virtual bus: arbitration order, exactly-once broadcast, determinism.

use super::*;
use crate::CanFrame;
use embedded_can::{ExtendedId, StandardId};
use proptest::prelude::*;

/// A frame from a compact description: id, extended?, remote?, length.
fn make(id: u32, ext: bool, remote: bool, len: usize) -> CanFrame {
    let id: embedded_can::Id = if ext {
        ExtendedId::new(id & 0x1FFF_FFFF).unwrap().into()
    } else {
        StandardId::new((id & 0x7FF) as u16).unwrap().into()
    };
    if remote {
        CanFrame::new_remote(id, len).unwrap()
    } else {
        CanFrame::new(id, &[id_byte(id); 8][..len]).unwrap()
    }
}

fn id_byte(id: embedded_can::Id) -> u8 {
    match id {
        embedded_can::Id::Standard(s) => s.as_raw() as u8,
        embedded_can::Id::Extended(e) => e.as_raw() as u8,
    }
}

fn frame_strategy() -> impl Strategy<Value = CanFrame> {
    (any::<u32>(), any::<bool>(), prop::bool::weighted(0.2), 0usize..=8)
        .prop_map(|(id, ext, remote, len)| make(id, ext, remote, len))
}

/// Per-endpoint filters as raw (id, mask) pairs.
type Filters = Vec<Vec<(u32, u32)>>;
/// (sender index, frame) transmissions.
type Transmissions = Vec<(usize, CanFrame)>;

/// Per-endpoint filters (masked on the low id bits) and transmissions from those endpoints.
fn scenario() -> impl Strategy<Value = (Filters, Transmissions)> {
    let filters = prop::collection::vec(
        prop::collection::vec((0u32..0x800, prop::sample::select(vec![0u32, 0x700, 0x7F0, 0x7FF])), 0..3),
        2..6,
    );
    filters.prop_flat_map(|f| {
        let n = f.len();
        let tx = prop::collection::vec((0..n, frame_strategy()), 0..60);
        (Just(f), tx)
    })
}

proptest! {
    #[test]
    fn prop_round_is_arbitration_order_and_exactly_once((filters, tx) in scenario()) {
        let mut bus = VirtualBus::<CanFrame>::new(BusConfig::DEFAULT);
        let eps: Vec<_> = filters
            .iter()
            .map(|f| {
                let fs: Vec<Filter> = f.iter().map(|&(id, mask)| Filter::new(id, mask)).collect();
                bus.add_endpoint(EndpointConfig::new().with_filters(&fs)).unwrap()
            })
            .collect();
        for &(src, f) in &tx {
            bus.transmit(eps[src], &f).unwrap();
        }
        prop_assert_eq!(bus.deliver(), tx.len());
        // the wire order: stable sort of the transmissions by arbitration key
        let mut order: Vec<usize> = (0..tx.len()).collect();
        order.sort_by_key(|&i| arbitration_key(tx[i].1.id(), tx[i].1.is_remote_frame()));
        for (e, ep) in eps.iter().enumerate() {
            let fs: Vec<Filter> = filters[e].iter().map(|&(id, mask)| Filter::new(id, mask)).collect();
            let want: Vec<CanFrame> = order
                .iter()
                .map(|&i| tx[i])
                .filter(|&(src, f)| src != e && (fs.is_empty() || fs.iter().any(|x| x.accepts(raw_id(&f)))))
                .map(|(_, f)| f)
                .collect();
            let mut got = Vec::new();
            while let Ok(f) = bus.receive(*ep) {
                got.push(f);
            }
            prop_assert_eq!(got, want);
        }
        prop_assert_eq!(bus.stats().on_wire, tx.len() as u64);
        prop_assert_eq!(bus.pending(), 0);
    }

    #[test]
    fn prop_faults_are_deterministic_and_never_duplicate(
        seed in any::<u64>(),
        loss in 0.0f64..0.5,
        jitter in 0u64..2_000_000,
        tx in prop::collection::vec((0usize..3, frame_strategy()), 1..80),
    ) {
        let run = || {
            let config = BusConfig::DEFAULT
                .with_seed(seed)
                .with_loss(Probability::new(loss).unwrap())
                .with_latency(Latency::uniform(0, jitter));
            let mut bus = VirtualBus::<CanFrame>::new(config);
            let eps: Vec<_> = (0..4).map(|_| bus.add_endpoint(EndpointConfig::new()).unwrap()).collect();
            let mut got = Vec::new();
            for (k, &(src, f)) in tx.iter().enumerate() {
                bus.advance_to(BusTime::from_micros(100 * k as u64));
                bus.transmit(eps[src], &f).unwrap();
                bus.deliver();
                while let Ok(x) = bus.receive_timestamped(eps[3]) {
                    got.push(x);
                }
            }
            bus.advance_to(BusTime::from_millis(1_000));
            bus.deliver();
            while let Ok(x) = bus.receive_timestamped(eps[3]) {
                got.push(x);
            }
            (got, bus.stats(), bus.pending())
        };
        let (a, stats, pending) = run();
        let (b, _, _) = run();
        prop_assert_eq!(&a, &b);
        prop_assert_eq!(pending, 0);
        prop_assert_eq!(stats.lost + stats.on_wire, tx.len() as u64);
        prop_assert_eq!(a.len() as u64, stats.on_wire);
        prop_assert!(a.windows(2).all(|w| w[0].1 < w[1].1), "delivery times strictly increase");
        // every delivered frame was sent: a multiset check
        let mut sent: Vec<CanFrame> = tx.iter().map(|&(_, f)| f).collect();
        for (f, _) in &a {
            let pos = sent.iter().position(|s| s == f);
            prop_assert!(pos.is_some(), "frame delivered more often than sent");
            sent.swap_remove(pos.unwrap());
        }
    }
}
