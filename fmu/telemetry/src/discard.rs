//! A receiver that decodes and acknowledges telemetry but records nothing: what the FMUs'
//! side of telemetry costs without a sidecar's recording work (benchmarks, tests).

use std::io::{self, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::thread::JoinHandle;

use crate::protocol::{self, Decoder, Event};

/// The receiver thread: its result is the number of frames received per producer, in the
/// order they connected, or what went wrong.
pub type Receiver = JoinHandle<Result<Vec<u64>, String>>;

/// Listens on a free loopback port, accepts `producers` connections, decodes each stream to
/// its bye and acknowledges it. Returns the address (`127.0.0.1:PORT`) and the receiver.
pub fn spawn(producers: usize) -> io::Result<(String, Receiver)> {
    let listener = TcpListener::bind("127.0.0.1:0")?;
    let addr = listener.local_addr()?.to_string();
    let handle = std::thread::spawn(move || {
        std::thread::scope(|s| {
            let mut streams = Vec::with_capacity(producers);
            for _ in 0..producers {
                let (c, _) = listener.accept().map_err(|e| format!("accept: {e}"))?;
                streams.push(s.spawn(move || receive(c)));
            }
            streams
                .into_iter()
                .map(|t| {
                    t.join()
                        .map_err(|_| "a receiver thread panicked".to_string())?
                })
                .collect()
        })
    });
    Ok((addr, handle))
}

/// Decodes one producer's stream up to its bye, answers with the ack, returns the frames.
fn receive(mut c: TcpStream) -> Result<u64, String> {
    let mut d = Decoder::new();
    let (mut buf, mut values) = (vec![0u8; 1 << 16], Vec::new());
    let mut frames = 0u64;
    loop {
        let n = c.read(&mut buf).map_err(|e| format!("read: {e}"))?;
        if n == 0 {
            return Err(format!(
                "the stream ended before the bye, after {frames} frames"
            ));
        }
        d.push(&buf[..n]);
        while let Some(ev) = d.next(&mut values).map_err(|e| e.to_string())? {
            match ev {
                Event::Frame { .. } => frames += 1,
                Event::Bye { frames: sent } => {
                    c.write_all(&protocol::encode_ack(sent))
                        .map_err(|e| format!("ack: {e}"))?;
                    return Ok(frames);
                }
                _ => {}
            }
        }
    }
}
