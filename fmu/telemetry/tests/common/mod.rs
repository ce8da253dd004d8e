//! A minimal sidecar for the sender tests: decodes one stream, acks, returns what it got.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::thread::JoinHandle;
use std::time::Duration;

use puma_telemetry::protocol::{self, Channel, ChannelType, Decoder, Event, Hello};

pub fn hello(n: usize) -> Hello {
    Hello {
        model: "Test".into(),
        instance: "t".into(),
        run: "run".into(),
        channels: (0..n)
            .map(|k| Channel {
                name: format!("x[{}]", k + 1),
                unit: "m".into(),
                ty: ChannelType::Real,
            })
            .collect(),
        params: vec![],
    }
}

/// What the test sidecar received.
#[derive(Debug, Default)]
pub struct Got {
    pub hello: Option<Hello>,
    pub frames: Vec<(f64, Vec<f64>)>,
    pub error: Option<String>,
}

/// Listens on an ephemeral port; `per_frame` delays each frame (a slow sidecar);
/// `close_after` closes the connection after that many frames.
pub fn sidecar(per_frame: Duration, close_after: Option<usize>) -> (String, JoinHandle<Got>) {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = l.local_addr().unwrap().to_string();
    let h = std::thread::spawn(move || {
        let (mut s, _) = l.accept().unwrap();
        let mut d = Decoder::new();
        let mut got = Got::default();
        let mut buf = vec![0u8; 4096];
        let mut v = Vec::new();
        loop {
            let n = match s.read(&mut buf) {
                Ok(0) => break,
                Ok(n) => n,
                Err(e) => {
                    got.error = Some(e.to_string());
                    break;
                }
            };
            d.push(&buf[..n]);
            loop {
                match d.next(&mut v) {
                    Ok(Some(Event::Hello(h))) => got.hello = Some(h),
                    Ok(Some(Event::Frame { t, .. })) => {
                        got.frames.push((t, v.clone()));
                        std::thread::sleep(per_frame);
                        if Some(got.frames.len()) == close_after {
                            return got;
                        }
                    }
                    Ok(Some(Event::Bye { frames })) => {
                        s.write_all(&protocol::encode_ack(frames)).unwrap();
                        return got;
                    }
                    Ok(None) => break,
                    Err(e) => {
                        got.error = Some(e.to_string());
                        return got;
                    }
                }
            }
        }
        got
    });
    (addr, h)
}
