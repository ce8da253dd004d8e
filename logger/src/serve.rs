//! The TCP server: one thread per producer, all into one [`Recorder`].
//!
//! A producer's stream is decoded incrementally; a protocol error closes that connection
//! with one error line on stderr (and an error event in the recording), the frames received
//! before it stay recorded, and the other producers go on. [`serve`] returns when every
//! producer has closed (unless `stay`) or when `stop` is set (SIGINT/SIGTERM); the frames
//! received until then are recorded.

use std::io::{ErrorKind, Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use puma_telemetry::protocol::{self, Decoder, Event};

use crate::record::{Recorder, Session};

/// The default listening address.
pub const DEFAULT_ADDR: &str = "127.0.0.1:9870";

/// How a server run ended.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Summary {
    /// Connections accepted.
    pub connections: usize,
    /// Connections closed with an error.
    pub failed: usize,
    /// Frames recorded.
    pub frames: u64,
}

#[derive(Debug, Default)]
struct Counters {
    active: AtomicUsize,
    failed: AtomicUsize,
    frames: AtomicU64,
}

/// Serves `listener` until every producer has closed (after the first one came; with
/// `stay`, until `stop`) or until `stop` is set.
pub fn serve(
    listener: TcpListener,
    recorder: Arc<Recorder>,
    stop: Arc<AtomicBool>,
    stay: bool,
) -> std::io::Result<Summary> {
    listener.set_nonblocking(true)?;
    let counters = Arc::new(Counters::default());
    let mut threads: Vec<JoinHandle<()>> = Vec::new();
    let mut connections = 0;
    loop {
        if stop.load(Ordering::Acquire) {
            break;
        }
        match listener.accept() {
            Ok((stream, peer)) => {
                connections += 1;
                counters.active.fetch_add(1, Ordering::AcqRel);
                let (rec, stop, c) = (recorder.clone(), stop.clone(), counters.clone());
                let t = std::thread::Builder::new()
                    .name(format!("producer {peer}"))
                    .spawn(move || {
                        connection(stream, peer, rec, &stop, &c);
                        c.active.fetch_sub(1, Ordering::AcqRel);
                    })?;
                threads.push(t);
                continue;
            }
            Err(e) if e.kind() == ErrorKind::WouldBlock => {}
            Err(e) if e.kind() == ErrorKind::Interrupted => continue,
            Err(e) => eprintln!("puma-logger: accepting a connection failed: {e}"),
        }
        threads.retain(|t| !t.is_finished());
        if !stay && connections > 0 && counters.active.load(Ordering::Acquire) == 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    stop.store(true, Ordering::Release);
    for t in threads {
        let _ = t.join();
    }
    Ok(Summary {
        connections,
        failed: counters.failed.load(Ordering::Acquire),
        frames: counters.frames.load(Ordering::Acquire),
    })
}

/// The state of one connection.
struct Conn {
    decoder: Decoder,
    session: Option<Session>,
    values: Vec<f64>,
}

impl Conn {
    /// Handles the buffered messages; `Ok(true)` after the bye.
    fn drain(
        &mut self,
        rec: &Arc<Recorder>,
        peer: &SocketAddr,
        stream: &mut TcpStream,
    ) -> Result<bool, protocol::ProtocolError> {
        while let Some(ev) = self.decoder.next(&mut self.values)? {
            match ev {
                Event::Hello(h) => {
                    eprintln!(
                        "puma-logger: {} '{}' (run '{}', {} channels) connected from {peer}",
                        h.model,
                        h.instance,
                        h.run,
                        h.channels.len()
                    );
                    self.session = Some(rec.session(&peer.to_string(), h));
                }
                Event::Frame { t, .. } => {
                    if let Some(s) = &mut self.session {
                        s.frame(t, &self.values);
                    }
                }
                Event::Bye { frames } => {
                    if let Some(s) = &mut self.session {
                        s.close(None);
                        eprintln!("puma-logger: {} closed after {frames} frames", s.who());
                    }
                    let _ = stream.write_all(&protocol::encode_ack(frames));
                    let _ = stream.flush();
                    return Ok(true);
                }
            }
        }
        Ok(false)
    }
}

fn connection(
    mut stream: TcpStream,
    peer: SocketAddr,
    rec: Arc<Recorder>,
    stop: &AtomicBool,
    counters: &Counters,
) {
    let _ = stream.set_nonblocking(false);
    let _ = stream.set_read_timeout(Some(Duration::from_millis(50)));
    let mut conn = Conn {
        decoder: Decoder::new(),
        session: None,
        values: Vec::new(),
    };
    let mut buf = vec![0u8; 1 << 16];
    let result: Result<(), String> = loop {
        if stop.load(Ordering::Acquire) {
            // Stopping: take what already arrived, then close.
            let _ = stream.set_nonblocking(true);
            let mut taken = 0usize;
            while taken < (256 << 20) {
                match stream.read(&mut buf) {
                    Ok(0) | Err(_) => break,
                    Ok(n) => {
                        taken += n;
                        conn.decoder.push(&buf[..n]);
                    }
                }
            }
            break match conn.drain(&rec, &peer, &mut stream) {
                Ok(true) => Ok(()),
                Ok(false) => Err("the sidecar is stopping (signal); the connection is closed before the producer's bye".into()),
                Err(e) => Err(e.to_string()),
            };
        }
        match stream.read(&mut buf) {
            Ok(0) => {
                break match conn.decoder.finish() {
                    Ok(()) => Ok(()),
                    Err(e) => Err(e.to_string()),
                };
            }
            Ok(n) => {
                conn.decoder.push(&buf[..n]);
                match conn.drain(&rec, &peer, &mut stream) {
                    Ok(true) => break Ok(()),
                    Ok(false) => {}
                    Err(e) => break Err(e.to_string()),
                }
            }
            Err(e) if matches!(e.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut) => {
                if let Some(s) = &mut conn.session {
                    s.tick();
                }
            }
            Err(e) if e.kind() == ErrorKind::Interrupted => {}
            Err(e) => break Err(format!("reading failed: {e}")),
        }
    };
    let frames = conn.decoder.frames();
    counters.frames.fetch_add(frames, Ordering::AcqRel);
    if let Err(e) = result {
        counters.failed.fetch_add(1, Ordering::AcqRel);
        let who = match &conn.session {
            Some(s) => s.who(),
            None => format!("producer from {peer}"),
        };
        eprintln!(
            "puma-logger: error: {who}: {e}; connection closed after {frames} frames (they are recorded; other producers are not affected)"
        );
        match &mut conn.session {
            Some(s) => s.close(Some(&e)),
            None => rec.event(None, "ERROR", &format!("{who}: {e}; connection closed")),
        }
    }
    let _ = stream.shutdown(std::net::Shutdown::Both);
}
