//! The background sender: a ring of frame slots between the simulation thread and one
//! sender thread.
//!
//! ```text
//!   simulation thread                          sender thread
//!   fill the next free slot ──► publish ──► write every published slot to the socket
//!        ▲                                   (straight from the ring) ──► release them
//!        └──────────────────── the same slots ◄──────────────────────────────┘
//! ```
//!
//! The ring ([`crate::ring`]) is allocated once in [`Producer::start`]; a frame is written
//! in place, never allocated nor copied on the simulation thread, and handed over with one
//! atomic store. The sender thread wakes every [`Options::poll`] (early only when the ring
//! is three-quarters full) and writes everything published in one or two socket writes:
//! per frame, nothing but the frame's own bytes crosses between the cores.
//! When the ring is full the simulation thread waits for room (back-pressure) up to
//! [`Options::stall_timeout`]; a frame that still finds none is counted, reported, and the
//! producer goes on without waiting until room comes back.
//! A connection that cannot be made or breaks is reported once ([`Producer::frame`] returns
//! the warning); frames are then discarded by the sender thread and counted. At
//! [`Producer::finish`] the sender writes the bye, waits for the sidecar's ack (how many
//! frames it recorded) and the [`Report`] says how many frames were not delivered.

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crate::protocol::{self, FrameWriter, Hello};
use crate::ring::{self, Reader, Writer};

/// Tuning of a [`Producer`].
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Frame slots in the ring (the most frames in flight).
    pub capacity: usize,
    /// How long a frame waits for room in the ring before it is counted as lost.
    pub stall_timeout: Duration,
    /// How long connecting may take.
    pub connect_timeout: Duration,
    /// How long [`Producer::finish`] waits for the sidecar's ack.
    pub ack_timeout: Duration,
    /// How long the sender thread sleeps between looks at the ring (also the longest time a
    /// frame waits before it is written); the simulation thread wakes it early when the
    /// ring is three-quarters full, when it waits for room and at the bye. The ring should
    /// hold more frames than the simulation makes in this time.
    pub poll: Duration,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            capacity: 1024,
            stall_timeout: Duration::from_secs(5),
            connect_timeout: Duration::from_secs(2),
            ack_timeout: Duration::from_secs(10),
            poll: Duration::from_millis(1),
        }
    }
}

/// What the two threads share besides the ring. The sender thread writes the counters once
/// per batch, not per frame.
#[derive(Debug)]
struct Shared {
    broken: AtomicBool,
    error: Mutex<Option<String>>,
    /// The producer is done: the sender writes what is left, then the bye.
    bye: AtomicBool,
    /// The sender thread runs (false once it has returned or panicked).
    running: AtomicBool,
    /// Frames written to the socket.
    written: AtomicU64,
    /// Frames the sidecar acknowledged (`u64::MAX`: no ack).
    acked: AtomicU64,
}

impl Shared {
    fn fail(&self, message: String) {
        let mut e = self.error.lock().unwrap_or_else(|p| p.into_inner());
        if e.is_none() {
            *e = Some(message);
        }
        self.broken.store(true, Ordering::Release);
    }
    fn error(&self) -> Option<String> {
        self.error.lock().unwrap_or_else(|p| p.into_inner()).clone()
    }
}

/// What happened to the frames of a producer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Report {
    /// Frames the simulation offered.
    pub produced: u64,
    /// Frames the sidecar acknowledged.
    pub delivered: u64,
    /// Frames dropped because the ring had no room within the stall timeout.
    pub stalled: u64,
    /// Frames written to the socket but not acknowledged (they may have arrived).
    pub unconfirmed: u64,
    /// The first connection error, if any.
    pub error: Option<String>,
}

impl Report {
    /// Frames that were not (confirmed) delivered.
    pub fn not_delivered(&self) -> u64 {
        self.produced - self.delivered
    }
}

/// One producer's connection to the sidecar.
pub struct Producer {
    addr: String,
    frame_len: usize,
    ring: Writer,
    /// The sender thread is woken early when this many frames are in flight (it lags).
    wake_at: u64,
    thread: Option<JoinHandle<()>>,
    shared: Arc<Shared>,
    opts: Options,
    produced: u64,
    seq: u64,
    stalled: u64,
    stalling: bool,
    warned: bool,
    report: Option<Report>,
}

impl std::fmt::Debug for Producer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Producer")
            .field("addr", &self.addr)
            .field("produced", &self.produced)
            .finish_non_exhaustive()
    }
}

fn connect(addr: &str, timeout: Duration) -> Result<TcpStream, String> {
    let addrs: Vec<SocketAddr> = addr
        .to_socket_addrs()
        .map_err(|e| {
            format!("cannot resolve telemetry address {addr:?} (expected host:port): {e}")
        })?
        .collect();
    let mut last = format!("{addr:?} resolves to no address");
    for a in addrs {
        match TcpStream::connect_timeout(&a, timeout) {
            Ok(s) => return Ok(s),
            Err(e) => {
                last = format!(
                    "cannot connect to the puma-logger sidecar at {a}: {e} (start `puma-logger serve --listen {addr} --save run.rrd` first, or leave the parameter `telemetry` empty)"
                )
            }
        }
    }
    Err(last)
}

/// Marks the sender thread as gone when it returns or unwinds, so that a producer waiting
/// for room stops waiting.
struct Running<'a>(&'a Shared);

impl Drop for Running<'_> {
    fn drop(&mut self) {
        self.0.running.store(false, Ordering::Release);
    }
}

fn sender(addr: String, hello: Vec<u8>, mut ring: Reader, shared: Arc<Shared>, opts: Options) {
    let _running = Running(&shared);
    let mut out = match connect(&addr, opts.connect_timeout).and_then(|mut s| {
        let _ = s.set_nodelay(true);
        s.write_all(&protocol::preamble())
            .and_then(|_| s.write_all(&hello))
            .map_err(|e| format!("telemetry to {addr}: sending the hello failed: {e}"))?;
        Ok(s)
    }) {
        Ok(s) => Some(s),
        Err(e) => {
            shared.fail(e);
            None
        }
    };
    let mut written = 0u64;
    loop {
        // Read before the ring: once the bye is seen, every frame is published.
        let bye = shared.bye.load(Ordering::Acquire);
        let (n, first, second) = ring.published();
        if n > 0 {
            if let Some(s) = &mut out {
                match s.write_all(first).and_then(|_| s.write_all(second)) {
                    Ok(()) => {
                        written += n;
                        shared.written.store(written, Ordering::Relaxed);
                    }
                    Err(e) => {
                        shared.fail(format!(
                            "telemetry to {addr}: the connection broke after {written} frames: {e}"
                        ));
                        out = None;
                    }
                }
            }
            ring.release(n);
        } else if bye {
            break;
        }
        if !bye {
            // Woken early by the simulation thread (a ring 3/4 full, waiting for room, bye).
            std::thread::park_timeout(opts.poll);
        }
    }
    let Some(mut s) = out else { return };
    if let Err(e) = s.write_all(&protocol::encode_bye(written)) {
        shared.fail(format!(
            "telemetry to {addr}: sending the bye after {written} frames failed: {e}"
        ));
        return;
    }
    let mut ack = [0u8; protocol::HEADER_LEN + 8];
    let _ = s.set_read_timeout(Some(opts.ack_timeout));
    match s.read_exact(&mut ack) {
        Ok(()) => match protocol::decode_ack(&ack) {
            Ok(n) => shared.acked.store(n, Ordering::Release),
            Err(e) => shared.fail(format!(
                "telemetry to {addr}: bad ack from the sidecar: {e}"
            )),
        },
        Err(e) => shared.fail(format!(
            "telemetry to {addr}: the sidecar did not acknowledge the {written} frames sent: {e}"
        )),
    }
}

impl Producer {
    /// Starts the sender thread, which connects to `addr` and sends the hello; the ring of
    /// `opts.capacity` frame slots for `hello.channels.len()` channels is allocated here.
    pub fn start(addr: &str, hello: &Hello, opts: Options) -> Producer {
        let capacity = opts.capacity.max(1);
        let frame_len = protocol::frame_len(hello.channels.len());
        let (writer, reader) = ring::ring(capacity, frame_len);
        let shared = Arc::new(Shared {
            broken: AtomicBool::new(false),
            error: Mutex::new(None),
            bye: AtomicBool::new(false),
            running: AtomicBool::new(true),
            written: AtomicU64::new(0),
            acked: AtomicU64::new(u64::MAX),
        });
        let bytes = protocol::encode_hello(hello);
        let thread = {
            let (addr, shared) = (addr.to_string(), shared.clone());
            std::thread::Builder::new()
                .name("puma-telemetry".into())
                .spawn(move || sender(addr, bytes, reader, shared, opts))
        };
        let mut p = Producer {
            addr: addr.to_string(),
            frame_len,
            wake_at: (capacity as u64 * 3 / 4).max(1),
            ring: writer,
            thread: None,
            shared,
            opts,
            produced: 0,
            seq: 0,
            stalled: 0,
            stalling: false,
            warned: false,
            report: None,
        };
        match thread {
            Ok(t) => p.thread = Some(t),
            Err(e) => p
                .shared
                .fail(format!("telemetry: cannot start the sender thread: {e}")),
        }
        p
    }

    /// Whether the next frame has a slot: at once, or after waiting for the sender thread
    /// to release some (back-pressure), up to the stall timeout.
    fn room(&mut self) -> bool {
        if self.ring.has_room() {
            self.stalling = false;
            return true;
        }
        if self.stalling || self.thread.is_none() {
            return false;
        }
        let t0 = Instant::now();
        loop {
            self.wake();
            if self.ring.has_room() {
                return true;
            }
            if !self.shared.running.load(Ordering::Acquire)
                || t0.elapsed() >= self.opts.stall_timeout
            {
                self.stalling = true;
                self.shared.fail(format!(
                    "telemetry to {}: the sidecar took no frame for {:?} (all {} slots of the ring in flight); frames are dropped until it catches up",
                    self.addr,
                    t0.elapsed(),
                    self.ring.slots()
                ));
                return false;
            }
            std::thread::sleep(Duration::from_micros(20));
        }
    }

    fn wake(&self) {
        if let Some(t) = &self.thread {
            t.thread().unpark();
        }
    }

    /// The sidecar address.
    pub fn addr(&self) -> &str {
        &self.addr
    }

    /// Frames offered so far.
    pub fn produced(&self) -> u64 {
        self.produced
    }

    fn warning_once(&mut self) -> Option<String> {
        if self.warned || !self.shared.broken.load(Ordering::Acquire) {
            return None;
        }
        self.warned = true;
        let e = self.shared.error().unwrap_or_default();
        Some(format!(
            "{e}; the simulation goes on without telemetry, the frames not delivered are counted and reported at fmi2Terminate"
        ))
    }

    /// Queues one frame stamped `t`; `fill` writes the channel values. Waits for room when
    /// the ring is full (back-pressure). Allocation-free. Returns a warning the first time
    /// something went wrong (no connection, broken connection, stall).
    pub fn frame(&mut self, t: f64, fill: impl FnOnce(&mut FrameWriter<'_>)) -> Option<String> {
        if self.report.is_some() {
            return None;
        }
        self.produced += 1;
        if !self.room() {
            self.stalled += 1;
            return self.warning_once();
        }
        let slot = self.ring.slot().expect("room() found a free slot");
        debug_assert_eq!(slot.len(), self.frame_len);
        let mut w = FrameWriter::new(slot, t, self.seq);
        fill(&mut w);
        w.finish();
        self.seq += 1;
        self.ring.publish();
        // The sender wakes on its own timer: waking it from here would move it (the
        // scheduler's wake-affine placement) onto this thread's core and preempt the
        // simulation. Only a ring three-quarters full, a sender that lags, is worth that.
        if self.ring.in_flight_at_least(self.wake_at) {
            self.wake();
        }
        self.warning_once()
    }

    /// Writes every queued frame, says bye, waits for the ack and stops the sender thread.
    /// Idempotent: later calls return the same report.
    pub fn finish(&mut self) -> Report {
        if let Some(r) = &self.report {
            return r.clone();
        }
        self.shared.bye.store(true, Ordering::Release);
        self.wake();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
        let acked = self.shared.acked.load(Ordering::Acquire);
        let delivered = if acked == u64::MAX { 0 } else { acked };
        let written = self.shared.written.load(Ordering::Relaxed);
        let r = Report {
            produced: self.produced,
            delivered,
            stalled: self.stalled,
            unconfirmed: written.saturating_sub(delivered),
            error: self.shared.error(),
        };
        self.report = Some(r.clone());
        r
    }
}

impl Drop for Producer {
    fn drop(&mut self) {
        self.finish();
    }
}
