//! The background sender: a ring of preallocated frame buffers between the simulation thread
//! and one sender thread.
//!
//! ```text
//!   simulation thread                      sender thread
//!   free.recv() ──► fill ──► queue.send() ─► write to the socket ─► free.send()
//!        ▲                                                               │
//!        └───────────────────────── the same buffers ◄───────────────────┘
//! ```
//!
//! The buffers are allocated once in [`Producer::start`]; a frame is never allocated nor
//! dropped afterwards. When every buffer is in flight the simulation thread waits for one
//! (back-pressure) up to [`Options::stall_timeout`]; a frame that still finds no buffer is
//! counted, reported and the producer goes on without waiting until buffers come back.
//! A connection that cannot be made or breaks is reported once ([`Producer::frame`] returns
//! the warning); frames are then discarded by the sender thread and counted. At
//! [`Producer::finish`] the sender writes the bye, waits for the sidecar's ack (how many
//! frames it recorded) and the [`Report`] says how many frames were not delivered.

use std::io::{BufWriter, Read, Write};
use std::net::{SocketAddr, TcpStream, ToSocketAddrs};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError, SyncSender, TryRecvError};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::Duration;

use crate::protocol::{self, FrameWriter, Hello};

/// Tuning of a [`Producer`].
#[derive(Debug, Clone, Copy)]
pub struct Options {
    /// Frame buffers in the ring (the queue length).
    pub capacity: usize,
    /// How long a frame waits for a free buffer before it is counted as lost.
    pub stall_timeout: Duration,
    /// How long connecting may take.
    pub connect_timeout: Duration,
    /// How long [`Producer::finish`] waits for the sidecar's ack.
    pub ack_timeout: Duration,
    /// How long the sender thread sleeps when the queue is empty (also the longest time a
    /// frame waits in the socket buffer before it is flushed); the simulation thread wakes
    /// it early when it waits for a buffer and at the bye.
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

enum Msg {
    Frame(Box<[u8]>),
    Bye,
}

#[derive(Debug, Default)]
struct Shared {
    broken: AtomicBool,
    error: Mutex<Option<String>>,
    /// Frames written to the socket.
    written: AtomicU64,
    /// Frames discarded by the sender thread (no connection).
    discarded: AtomicU64,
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
    /// Frames dropped because no buffer came free within the stall timeout.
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
    free: Receiver<Box<[u8]>>,
    queue: Option<SyncSender<Msg>>,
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

fn sender(
    addr: String,
    hello: Vec<u8>,
    queue: Receiver<Msg>,
    free: SyncSender<Box<[u8]>>,
    shared: Arc<Shared>,
    opts: Options,
) {
    let mut out = match connect(&addr, opts.connect_timeout).and_then(|s| {
        let _ = s.set_nodelay(true);
        let mut w = BufWriter::with_capacity(1 << 16, s);
        w.write_all(&protocol::preamble())
            .and_then(|_| w.write_all(&hello))
            .map_err(|e| format!("telemetry to {addr}: sending the hello failed: {e}"))?;
        Ok(w)
    }) {
        Ok(w) => Some(w),
        Err(e) => {
            shared.fail(e);
            None
        }
    };
    let mut written = 0u64;
    let mut pending = false;
    loop {
        match queue.try_recv() {
            Ok(Msg::Frame(buf)) => {
                if let Some(w) = &mut out {
                    match w.write_all(&buf) {
                        Ok(()) => {
                            written += 1;
                            shared.written.store(written, Ordering::Relaxed);
                            pending = true;
                        }
                        Err(e) => {
                            shared.fail(format!(
                                "telemetry to {addr}: the connection broke after {written} frames: {e}"
                            ));
                            out = None;
                            shared.discarded.fetch_add(1, Ordering::Relaxed);
                        }
                    }
                } else {
                    shared.discarded.fetch_add(1, Ordering::Relaxed);
                }
                // The simulation thread keeps the receiving end while it may send frames.
                let _ = free.send(buf);
            }
            Ok(Msg::Bye) | Err(TryRecvError::Disconnected) => break,
            Err(TryRecvError::Empty) => {
                if pending {
                    pending = false;
                    if let Some(w) = &mut out
                        && let Err(e) = w.flush()
                    {
                        shared.fail(format!(
                            "telemetry to {addr}: the connection broke after {written} frames: {e}"
                        ));
                        out = None;
                    }
                }
                // Woken early by the simulation thread when it waits for a buffer or says bye.
                std::thread::park_timeout(opts.poll);
            }
        }
    }
    let Some(mut w) = out else { return };
    let bye = w
        .write_all(&protocol::encode_bye(written))
        .and_then(|_| w.flush());
    let stream = match (bye, w.into_inner()) {
        (Ok(()), Ok(s)) => s,
        (Err(e), _) => {
            shared.fail(format!(
                "telemetry to {addr}: sending the bye after {written} frames failed: {e}"
            ));
            return;
        }
        (_, Err(e)) => {
            shared.fail(format!(
                "telemetry to {addr}: flushing failed: {}",
                e.error()
            ));
            return;
        }
    };
    let mut ack = [0u8; protocol::HEADER_LEN + 8];
    let _ = stream.set_read_timeout(Some(opts.ack_timeout));
    match (&stream).read_exact(&mut ack) {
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
    /// `opts.capacity` frame buffers for `hello.channels.len()` channels is allocated here.
    pub fn start(addr: &str, hello: &Hello, opts: Options) -> Producer {
        let capacity = opts.capacity.max(1);
        let frame_len = protocol::frame_len(hello.channels.len());
        let (free_tx, free_rx) = mpsc::sync_channel::<Box<[u8]>>(capacity);
        // Wait once on the empty ring: the first blocking wait of a thread allocates its
        // parking context and the channel's waiter list; do it here, not in a later step.
        let _ = free_rx.recv_timeout(Duration::from_micros(50));
        for _ in 0..capacity {
            free_tx
                .send(vec![0u8; frame_len].into_boxed_slice())
                .expect("the receiver is here");
        }
        let (queue_tx, queue_rx) = mpsc::sync_channel(capacity + 1);
        let shared = Arc::new(Shared {
            acked: AtomicU64::new(u64::MAX),
            ..Shared::default()
        });
        let bytes = protocol::encode_hello(hello);
        let thread = {
            let (addr, shared) = (addr.to_string(), shared.clone());
            std::thread::Builder::new()
                .name("puma-telemetry".into())
                .spawn(move || sender(addr, bytes, queue_rx, free_tx, shared, opts))
        };
        let mut p = Producer {
            addr: addr.to_string(),
            frame_len,
            free: free_rx,
            queue: Some(queue_tx),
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
            Err(e) => {
                p.shared
                    .fail(format!("telemetry: cannot start the sender thread: {e}"));
                p.queue = None;
            }
        }
        p
    }

    /// Back-pressure: every buffer is in flight; wake the sender and wait for one.
    fn wait_for_buffer(&mut self) -> Option<Box<[u8]>> {
        self.wake();
        match self.free.recv_timeout(self.opts.stall_timeout) {
            Ok(b) => Some(b),
            Err(RecvTimeoutError::Timeout) | Err(RecvTimeoutError::Disconnected) => {
                self.stalling = true;
                self.shared.fail(format!(
                    "telemetry to {}: the sidecar took no frame for {:?} (all {} buffers in flight); frames are dropped until it catches up",
                    self.addr, self.opts.stall_timeout, self.opts.capacity
                ));
                None
            }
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

    /// Queues one frame stamped `t`; `fill` writes the channel values. Waits for a free
    /// buffer when all are in flight (back-pressure). Allocation-free. Returns a warning
    /// the first time something went wrong (no connection, broken connection, stall).
    pub fn frame(&mut self, t: f64, fill: impl FnOnce(&mut FrameWriter<'_>)) -> Option<String> {
        if self.report.is_some() {
            return None;
        }
        self.produced += 1;
        let buf = match self.free.try_recv() {
            Ok(b) => Some(b),
            Err(_) if self.stalling || self.queue.is_none() => None,
            Err(_) => self.wait_for_buffer(),
        };
        let Some(mut buf) = buf else {
            self.stalled += 1;
            return self.warning_once();
        };
        self.stalling = false;
        debug_assert_eq!(buf.len(), self.frame_len);
        let mut w = FrameWriter::new(&mut buf, t, self.seq);
        fill(&mut w);
        w.finish();
        match &self.queue {
            Some(q) => {
                // The queue holds every buffer and the bye: this never blocks for long.
                if q.send(Msg::Frame(buf)).is_ok() {
                    self.seq += 1;
                } else {
                    self.stalled += 1;
                }
            }
            None => self.stalled += 1,
        }
        self.warning_once()
    }

    /// Flushes every queued frame, says bye, waits for the ack and stops the sender thread.
    /// Idempotent: later calls return the same report.
    pub fn finish(&mut self) -> Report {
        if let Some(r) = &self.report {
            return r.clone();
        }
        if let Some(q) = self.queue.take() {
            let _ = q.send(Msg::Bye);
            self.wake();
        }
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
