//! Shared helpers: an in-process sidecar writing to a temporary file, and test streams.
#![allow(dead_code)]

use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::thread::JoinHandle;

use puma_logger::record::{RecordOptions, Recorder, Sinks};
use puma_logger::serve::{Summary, serve};
use puma_telemetry::protocol::{self, Channel, ChannelType, Hello};

/// A fresh path in the temporary directory.
pub fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("puma-logger-tests-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// A running in-process sidecar.
pub struct Sidecar {
    pub addr: String,
    pub path: PathBuf,
    pub stop: Arc<AtomicBool>,
    thread: JoinHandle<Summary>,
}

impl Sidecar {
    pub fn start(name: &str, stay: bool) -> Sidecar {
        let path = temp(name);
        let sinks = Sinks {
            save: Some(path.clone()),
            connect: None,
        };
        let rec = Arc::new(Recorder::new(&sinks, Some(name), RecordOptions::default()).unwrap());
        let l = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = l.local_addr().unwrap().to_string();
        let stop = Arc::new(AtomicBool::new(false));
        let s = stop.clone();
        let thread = std::thread::spawn(move || {
            let summary = serve(l, rec.clone(), s, stay).unwrap();
            Arc::try_unwrap(rec).ok().unwrap().close().unwrap();
            summary
        });
        Sidecar {
            addr,
            path,
            stop,
            thread,
        }
    }

    /// Waits for the end (all producers closed, or `stop`).
    pub fn join(self) -> Summary {
        let s = self.thread.join().unwrap();
        assert!(std::fs::metadata(&self.path).unwrap().len() > 0);
        s
    }
}

pub fn hello(instance: &str, n: usize) -> Hello {
    Hello {
        model: "Fuzz".into(),
        instance: instance.into(),
        run: "fuzz".into(),
        channels: (0..n)
            .map(|k| Channel {
                name: format!("x[{}]", k + 1),
                unit: "m".into(),
                ty: if k == 0 {
                    ChannelType::Boolean
                } else {
                    ChannelType::Real
                },
            })
            .collect(),
        params: vec![("p".into(), "1".into())],
    }
}

/// A complete valid stream of `frames` frames.
pub fn stream(instance: &str, n: usize, frames: u64) -> Vec<u8> {
    let mut s = protocol::preamble().to_vec();
    s.extend(protocol::encode_hello(&hello(instance, n)));
    let mut buf = vec![0u8; protocol::frame_len(n)];
    for k in 0..frames {
        protocol::write_frame(
            &mut buf,
            k as f64 * 1e-3,
            k,
            (0..n).map(|c| (c as u64 * k % 7) as f64),
        );
        s.extend_from_slice(&buf);
    }
    s.extend_from_slice(&protocol::encode_bye(frames));
    s
}

/// xorshift64*: reproducible pseudo-random numbers without a dependency.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_F491_4F6C_DD1D)
    }
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// A malformed variant of `good`: random bytes, bit flips, truncation, another version,
/// a huge length, bytes spliced from elsewhere (case `k % 6`).
pub fn mutate(rng: &mut Rng, good: &[u8], k: usize) -> Vec<u8> {
    match k % 6 {
        0 => (0..1 + rng.below(600)).map(|_| rng.next() as u8).collect(),
        1 => {
            let mut b = good.to_vec();
            for _ in 0..1 + rng.below(8) {
                let i = rng.below(b.len());
                b[i] ^= 1 << rng.below(8);
            }
            b
        }
        2 => good[..rng.below(good.len())].to_vec(),
        3 => {
            let mut b = good.to_vec();
            let v = [0u16, 2, 3, 255, 65535][rng.below(5)];
            b[6..8].copy_from_slice(&v.to_le_bytes());
            b
        }
        4 => {
            let mut b = good[..protocol::PREAMBLE_LEN].to_vec();
            b.extend_from_slice(&(rng.next() as u32 | 0x8000_0000).to_le_bytes());
            b.push(rng.next() as u8);
            b.extend((0..rng.below(100)).map(|_| rng.next() as u8));
            b
        }
        _ => {
            // Splice: a random slice of the good stream moved elsewhere.
            let mut b = good.to_vec();
            let a = rng.below(b.len());
            let len = rng.below(64).min(b.len() - a);
            let piece: Vec<u8> = b.drain(a..a + len).collect();
            let at = rng.below(b.len());
            for (i, x) in piece.into_iter().enumerate() {
                b.insert(at + i, x);
            }
            b
        }
    }
}
