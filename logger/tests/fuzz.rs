//! Malformed, truncated and wrong-version byte streams: the decoder never panics, and the
//! sidecar closes each bad connection with an error while it keeps recording the others.

mod common;

use std::io::{Read, Write};
use std::net::TcpStream;
use std::sync::atomic::Ordering;
use std::time::Duration;

use common::{Rng, Sidecar, mutate, stream};
use puma_telemetry::protocol::{self, Decoder, Event, ProtocolError};

/// Decodes `bytes` in random chunks; returns the frames and the first error.
fn decode(bytes: &[u8], rng: &mut Rng) -> (u64, Result<(), ProtocolError>) {
    let mut d = Decoder::new();
    let mut v = Vec::new();
    let mut at = 0;
    while at < bytes.len() {
        let n = (1 + rng.below(300)).min(bytes.len() - at);
        d.push(&bytes[at..at + n]);
        at += n;
        loop {
            match d.next(&mut v) {
                Ok(Some(Event::Frame { .. })) => assert_eq!(v.len(), d.channels()),
                Ok(Some(_)) => {}
                Ok(None) => break,
                Err(e) => return (d.frames(), Err(e)),
            }
        }
    }
    (d.frames(), d.finish())
}

#[test]
fn the_decoder_survives_twenty_thousand_mutated_streams() {
    let mut rng = Rng(0x5EED_1234_ABCD_0001);
    let good = stream("a", 5, 30);
    assert_eq!(decode(&good, &mut rng), (30, Ok(())));
    let mut errors = [0usize; 6];
    for k in 0..20_000 {
        let bad = mutate(&mut rng, &good, k);
        let (frames, r) = decode(&bad, &mut rng);
        assert!(frames <= 30 || r.is_err());
        if r.is_err() {
            errors[k % 6] += 1;
        }
    }
    // Random bytes, truncations, other versions and huge lengths are always rejected.
    for case in [0, 2, 3, 4] {
        assert_eq!(
            errors[case],
            20_000 / 6 + (case < 20_000 % 6) as usize,
            "case {case}"
        );
    }
    // Bit flips in frame values are undetectable by design; most others are caught.
    assert!(errors[1] > 20_000 / 6 / 10, "{errors:?}");
}

#[test]
fn wrong_versions_are_named() {
    let mut good = stream("a", 2, 1);
    good[6..8].copy_from_slice(&2u16.to_le_bytes());
    let (_, r) = decode(&good, &mut Rng(1));
    let e = r.unwrap_err();
    assert_eq!(e, ProtocolError::UnsupportedVersion(2));
    assert!(e.to_string().contains("version 2 is not supported"));
}

fn send(addr: &str, bytes: &[u8]) -> Option<u64> {
    let mut s = TcpStream::connect(addr).unwrap();
    s.set_read_timeout(Some(Duration::from_secs(10))).unwrap();
    let _ = s.write_all(bytes);
    let _ = s.shutdown(std::net::Shutdown::Write);
    let mut back = Vec::new();
    let _ = s.read_to_end(&mut back);
    protocol::decode_ack(&back).ok()
}

#[test]
fn the_sidecar_survives_hundreds_of_bad_producers_and_records_the_good_ones() {
    let sc = Sidecar::start("fuzz.rrd", true);
    let mut rng = Rng(0xFEED_0000_0000_0042);
    let good = stream("good", 4, 50);
    // Bad producers, some concurrently with good ones.
    let mut acked_good = 0;
    for round in 0..30 {
        let addr = sc.addr.clone();
        let g = good.clone();
        let t = std::thread::spawn(move || send(&addr, &g));
        for k in 0..10 {
            let bad = mutate(&mut rng, &good, round * 10 + k);
            if let Some(n) = send(&sc.addr, &bad) {
                // A mutation that is still a valid stream is acknowledged with its count.
                assert!(n <= 50);
            }
        }
        if t.join().unwrap() == Some(50) {
            acked_good += 1;
        }
    }
    sc.stop.store(true, Ordering::Release);
    let summary = sc.join();
    assert_eq!(
        acked_good, 30,
        "every good producer was recorded and acknowledged"
    );
    assert_eq!(summary.connections, 330);
    assert!(summary.failed >= 200, "{summary:?}");
    assert!(summary.frames >= 30 * 50);
}
