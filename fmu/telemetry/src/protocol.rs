//! The telemetry wire format, version 1: framed, little-endian, one TCP stream per producer.
//!
//! ```text
//! stream   = preamble hello frame* bye            (producer → sidecar)
//!            ack                                  (sidecar → producer, after bye)
//! preamble = "PUMATL" u16:version                 (8 bytes; version = 1)
//! message  = u32:body_length u8:kind body         (body_length ≤ 1 MiB)
//! str      = u16:byte_length UTF-8 bytes
//! hello    (kind 1) = str:model str:instance str:run
//!                     u16:n_channels { str:name str:unit u8:type }×n   (type 0 Real, 1 Boolean)
//!                     u16:n_params   { str:name str:value }×n
//! frame    (kind 2) = f64:time u64:seq f64:value×n_channels  (Booleans as 0.0 / 1.0)
//! bye      (kind 3) = u64:frames      (frames sent on this connection)
//! ack      (kind 0x81) = u64:frames   (frames the sidecar received and recorded)
//! ```
//!
//! A frame's `seq` counts the frames of the connection from 0 without gaps; its `time` is
//! the simulation time at the end of the step the values belong to (the initial frame carries
//! the start time). Anything else — a wrong magic or version, a message before the hello, a
//! second hello, a frame of the wrong length, a gap in `seq`, a non-finite time, an unknown
//! kind, bytes after the bye, a stream that ends before the bye — is a [`ProtocolError`].

use thiserror::Error;

/// The first six bytes of every stream.
pub const MAGIC: &[u8; 6] = b"PUMATL";
/// The protocol version this crate speaks.
pub const VERSION: u16 = 1;
/// Length of the preamble (magic and version).
pub const PREAMBLE_LEN: usize = 8;
/// Length of a message header (body length and kind).
pub const HEADER_LEN: usize = 5;
/// Largest accepted message body.
pub const MAX_BODY: usize = 1 << 20;
/// Largest number of channels of a hello.
pub const MAX_CHANNELS: usize = 4096;

/// Message kinds.
pub mod kind {
    /// Producer → sidecar: who is talking, which channels.
    pub const HELLO: u8 = 1;
    /// Producer → sidecar: one sample of every channel.
    pub const FRAME: u8 = 2;
    /// Producer → sidecar: the producer is done.
    pub const BYE: u8 = 3;
    /// Sidecar → producer: how many frames were received.
    pub const ACK: u8 = 0x81;
}

/// The type of a channel's values.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ChannelType {
    /// A real number.
    Real,
    /// A Boolean, sent as 0.0 or 1.0.
    Boolean,
}

/// One channel of a producer.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Channel {
    /// Name, e.g. `q[2]` (the FMU variable name).
    pub name: String,
    /// Unit, e.g. `rad` (empty: none).
    pub unit: String,
    /// Value type.
    pub ty: ChannelType,
}

/// The first message of a stream.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Hello {
    /// Model name, e.g. `PumaPlant`.
    pub model: String,
    /// Instance name given by the master, e.g. `plant`.
    pub instance: String,
    /// Name of the run (the same for every producer of one run).
    pub run: String,
    /// The channels, in frame order.
    pub channels: Vec<Channel>,
    /// Parameters of the run as (name, value) text, e.g. (`fault.kind`, `constant`).
    pub params: Vec<(String, String)>,
}

/// What can be wrong with a byte stream.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ProtocolError {
    /// The stream does not start with `PUMATL`.
    #[error("not a puma telemetry stream (the first bytes are not \"PUMATL\")")]
    BadMagic,
    /// Another protocol version.
    #[error("protocol version {0} is not supported (this sidecar speaks version {VERSION})")]
    UnsupportedVersion(u16),
    /// A body longer than [`MAX_BODY`].
    #[error("message of {0} bytes exceeds the limit of {MAX_BODY} bytes")]
    TooLong(usize),
    /// An unknown message kind.
    #[error("unknown message kind {0}")]
    UnknownKind(u8),
    /// A message out of order.
    #[error("{0}")]
    Order(&'static str),
    /// A malformed message body.
    #[error("malformed {what}: {why}")]
    Malformed {
        /// Which message.
        what: &'static str,
        /// What is wrong.
        why: String,
    },
    /// A frame whose sequence number is not the next one.
    #[error("frame {got} received where frame {expected} was due (frames lost or repeated)")]
    Sequence {
        /// The expected sequence number.
        expected: u64,
        /// The received one.
        got: u64,
    },
    /// The stream ended early.
    #[error("the stream ended {0} (truncated: no bye)")]
    Truncated(&'static str),
    /// The bye counts other frames than were received.
    #[error("the producer says it sent {sent} frames but {received} arrived")]
    Count {
        /// Frames the producer sent.
        sent: u64,
        /// Frames received.
        received: u64,
    },
}

fn malformed(what: &'static str, why: impl Into<String>) -> ProtocolError {
    ProtocolError::Malformed {
        what,
        why: why.into(),
    }
}

/// The 8-byte preamble of a stream.
pub fn preamble() -> [u8; PREAMBLE_LEN] {
    let mut p = [0u8; PREAMBLE_LEN];
    p[..6].copy_from_slice(MAGIC);
    p[6..].copy_from_slice(&VERSION.to_le_bytes());
    p
}

fn put_str(out: &mut Vec<u8>, s: &str) {
    // Strings longer than u16::MAX bytes are cut at a character boundary.
    let mut end = s.len().min(u16::MAX as usize);
    while !s.is_char_boundary(end) {
        end -= 1;
    }
    out.extend_from_slice(&(end as u16).to_le_bytes());
    out.extend_from_slice(&s.as_bytes()[..end]);
}

fn put_header(out: &mut Vec<u8>, kind: u8, body_len: usize) {
    out.extend_from_slice(&(body_len as u32).to_le_bytes());
    out.push(kind);
}

/// Encodes a hello message (header included).
pub fn encode_hello(h: &Hello) -> Vec<u8> {
    let mut body = Vec::new();
    put_str(&mut body, &h.model);
    put_str(&mut body, &h.instance);
    put_str(&mut body, &h.run);
    body.extend_from_slice(&(h.channels.len().min(MAX_CHANNELS) as u16).to_le_bytes());
    for c in h.channels.iter().take(MAX_CHANNELS) {
        put_str(&mut body, &c.name);
        put_str(&mut body, &c.unit);
        body.push(match c.ty {
            ChannelType::Real => 0,
            ChannelType::Boolean => 1,
        });
    }
    body.extend_from_slice(&(h.params.len().min(u16::MAX as usize) as u16).to_le_bytes());
    for (k, v) in h.params.iter().take(u16::MAX as usize) {
        put_str(&mut body, k);
        put_str(&mut body, v);
    }
    let mut out = Vec::with_capacity(HEADER_LEN + body.len());
    put_header(&mut out, kind::HELLO, body.len());
    out.extend_from_slice(&body);
    out
}

/// Length in bytes of an encoded frame (header included) with `n` channels.
pub const fn frame_len(n: usize) -> usize {
    HEADER_LEN + 16 + 8 * n
}

/// Writes a frame into `buf` (exactly [`frame_len`] bytes): header, time, seq and values.
/// `values` yields the channel values; missing values are written as NaN, extra ones are
/// ignored.
pub fn write_frame(buf: &mut [u8], t: f64, seq: u64, values: impl IntoIterator<Item = f64>) {
    let n = (buf.len() - HEADER_LEN - 16) / 8;
    buf[..4].copy_from_slice(&((16 + 8 * n) as u32).to_le_bytes());
    buf[4] = kind::FRAME;
    buf[5..13].copy_from_slice(&t.to_le_bytes());
    buf[13..21].copy_from_slice(&seq.to_le_bytes());
    let mut it = values.into_iter();
    for slot in buf[21..].chunks_exact_mut(8) {
        slot.copy_from_slice(&it.next().unwrap_or(f64::NAN).to_le_bytes());
    }
}

/// A writer of one frame's values into a preallocated buffer (see [`write_frame`]).
pub struct FrameWriter<'a> {
    values: &'a mut [u8],
    at: usize,
}

impl<'a> FrameWriter<'a> {
    /// Starts a frame in `buf` (exactly [`frame_len`] bytes).
    pub fn new(buf: &'a mut [u8], t: f64, seq: u64) -> FrameWriter<'a> {
        let n = (buf.len() - HEADER_LEN - 16) / 8;
        buf[..4].copy_from_slice(&((16 + 8 * n) as u32).to_le_bytes());
        buf[4] = kind::FRAME;
        buf[5..13].copy_from_slice(&t.to_le_bytes());
        buf[13..21].copy_from_slice(&seq.to_le_bytes());
        FrameWriter {
            values: &mut buf[21..],
            at: 0,
        }
    }
    /// Appends the next channel's value (beyond the channel count: ignored).
    #[inline]
    pub fn push(&mut self, v: f64) {
        if let Some(slot) = self.values.get_mut(self.at..self.at + 8) {
            slot.copy_from_slice(&v.to_le_bytes());
            self.at += 8;
        }
    }
    /// Appends several values (one bounds check; beyond the channel count: cut).
    #[inline]
    pub fn push_all(&mut self, vs: &[f64]) {
        let room = (self.values.len() - self.at) / 8;
        let n = vs.len().min(room);
        let dst = &mut self.values[self.at..self.at + 8 * n];
        for (slot, v) in dst.chunks_exact_mut(8).zip(&vs[..n]) {
            slot.copy_from_slice(&v.to_le_bytes());
        }
        self.at += 8 * n;
    }
    /// Appends several Booleans as 0.0 / 1.0.
    #[inline]
    pub fn push_bools(&mut self, bs: &[bool]) {
        let room = (self.values.len() - self.at) / 8;
        let n = bs.len().min(room);
        let dst = &mut self.values[self.at..self.at + 8 * n];
        for (slot, b) in dst.chunks_exact_mut(8).zip(&bs[..n]) {
            slot.copy_from_slice(&(if *b { 1.0f64 } else { 0.0 }).to_le_bytes());
        }
        self.at += 8 * n;
    }
    /// Appends a Boolean as 0.0 or 1.0.
    #[inline]
    pub fn push_bool(&mut self, b: bool) {
        self.push(if b { 1.0 } else { 0.0 });
    }
    /// Fills the channels not written with NaN; returns how many values were written.
    pub fn finish(self) -> usize {
        let written = self.at / 8;
        for slot in self.values[self.at..].chunks_exact_mut(8) {
            slot.copy_from_slice(&f64::NAN.to_le_bytes());
        }
        written
    }
}

/// Encodes a bye message.
pub fn encode_bye(frames: u64) -> [u8; HEADER_LEN + 8] {
    let mut out = [0u8; HEADER_LEN + 8];
    out[..4].copy_from_slice(&8u32.to_le_bytes());
    out[4] = kind::BYE;
    out[5..].copy_from_slice(&frames.to_le_bytes());
    out
}

/// Encodes an ack message.
pub fn encode_ack(frames: u64) -> [u8; HEADER_LEN + 8] {
    let mut out = encode_bye(frames);
    out[4] = kind::ACK;
    out
}

/// Decodes an ack message (exactly 13 bytes).
pub fn decode_ack(bytes: &[u8]) -> Result<u64, ProtocolError> {
    if bytes.len() != HEADER_LEN + 8 || bytes[..4] != 8u32.to_le_bytes() || bytes[4] != kind::ACK {
        return Err(malformed("ack", "not an ack message"));
    }
    Ok(u64::from_le_bytes(
        bytes[5..13].try_into().expect("8 bytes"),
    ))
}

/// What a [`Decoder`] yields.
#[derive(Debug, Clone, PartialEq)]
pub enum Event {
    /// The hello.
    Hello(Hello),
    /// A frame; its values were written into the caller's buffer.
    Frame {
        /// Simulation time, s.
        t: f64,
        /// Sequence number.
        seq: u64,
    },
    /// The producer said bye after this many frames (checked against the received count).
    Bye {
        /// Frames sent.
        frames: u64,
    },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Stage {
    Preamble,
    Hello,
    Frames,
    Done,
    Failed,
}

/// An incremental decoder of a producer's stream: feed it bytes as they arrive
/// ([`Decoder::push`]) and take the messages ([`Decoder::next`]). After an error it stays
/// failed.
#[derive(Debug)]
pub struct Decoder {
    buf: Vec<u8>,
    start: usize,
    stage: Stage,
    channels: usize,
    frames: u64,
}

impl Default for Decoder {
    fn default() -> Self {
        Decoder::new()
    }
}

struct Cursor<'a> {
    b: &'a [u8],
    what: &'static str,
}

impl<'a> Cursor<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], ProtocolError> {
        if self.b.len() < n {
            return Err(malformed(self.what, "body too short"));
        }
        let (a, rest) = self.b.split_at(n);
        self.b = rest;
        Ok(a)
    }
    fn u8(&mut self) -> Result<u8, ProtocolError> {
        Ok(self.take(1)?[0])
    }
    fn u16(&mut self) -> Result<u16, ProtocolError> {
        Ok(u16::from_le_bytes(self.take(2)?.try_into().expect("2")))
    }
    fn str(&mut self, field: &str) -> Result<String, ProtocolError> {
        let n = self.u16()? as usize;
        let bytes = self.take(n)?;
        String::from_utf8(bytes.to_vec())
            .map_err(|_| malformed(self.what, format!("{field} is not UTF-8")))
    }
}

fn parse_hello(body: &[u8]) -> Result<Hello, ProtocolError> {
    let mut c = Cursor {
        b: body,
        what: "hello",
    };
    let model = c.str("the model name")?;
    let instance = c.str("the instance name")?;
    let run = c.str("the run name")?;
    let n = c.u16()? as usize;
    if n == 0 || n > MAX_CHANNELS {
        return Err(malformed(
            "hello",
            format!("{n} channels (1 to {MAX_CHANNELS} allowed)"),
        ));
    }
    let mut channels = Vec::with_capacity(n);
    for _ in 0..n {
        let name = c.str("a channel name")?;
        let unit = c.str("a channel unit")?;
        let ty = match c.u8()? {
            0 => ChannelType::Real,
            1 => ChannelType::Boolean,
            t => {
                return Err(malformed(
                    "hello",
                    format!("channel {name}: unknown type {t}"),
                ));
            }
        };
        if name.is_empty() {
            return Err(malformed("hello", "empty channel name"));
        }
        channels.push(Channel { name, unit, ty });
    }
    let np = c.u16()? as usize;
    let mut params = Vec::with_capacity(np.min(1024));
    for _ in 0..np {
        let k = c.str("a parameter name")?;
        let v = c.str("a parameter value")?;
        params.push((k, v));
    }
    if !c.b.is_empty() {
        return Err(malformed(
            "hello",
            format!("{} bytes after the parameters", c.b.len()),
        ));
    }
    let mut names: Vec<&str> = channels.iter().map(|c| c.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(malformed(
            "hello",
            format!("channel {} appears twice", w[0]),
        ));
    }
    Ok(Hello {
        model,
        instance,
        run,
        channels,
        params,
    })
}

impl Decoder {
    /// A decoder waiting for the preamble.
    pub fn new() -> Decoder {
        Decoder {
            buf: Vec::with_capacity(1 << 16),
            start: 0,
            stage: Stage::Preamble,
            channels: 0,
            frames: 0,
        }
    }

    /// Appends received bytes.
    pub fn push(&mut self, bytes: &[u8]) {
        if self.start > 0 && self.start == self.buf.len() {
            self.buf.clear();
            self.start = 0;
        } else if self.start > (1 << 16) {
            self.buf.drain(..self.start);
            self.start = 0;
        }
        self.buf.extend_from_slice(bytes);
    }

    /// Frames decoded so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Number of channels (after the hello).
    pub fn channels(&self) -> usize {
        self.channels
    }

    /// Whether the bye was received.
    pub fn done(&self) -> bool {
        self.stage == Stage::Done
    }

    fn fail(&mut self, e: ProtocolError) -> Result<Option<Event>, ProtocolError> {
        self.stage = Stage::Failed;
        Err(e)
    }

    /// The next complete message, if any: a frame's values go into `values` (resized to the
    /// channel count). `Ok(None)`: more bytes are needed.
    pub fn next(&mut self, values: &mut Vec<f64>) -> Result<Option<Event>, ProtocolError> {
        let avail = &self.buf[self.start..];
        match self.stage {
            Stage::Failed => Err(ProtocolError::Order("the stream already failed")),
            Stage::Preamble => {
                // Check the magic byte by byte, so a wrong stream fails at once.
                let n = avail.len().min(6);
                if avail[..n] != MAGIC[..n] {
                    return self.fail(ProtocolError::BadMagic);
                }
                if avail.len() < PREAMBLE_LEN {
                    return Ok(None);
                }
                let v = u16::from_le_bytes([avail[6], avail[7]]);
                if v != VERSION {
                    return self.fail(ProtocolError::UnsupportedVersion(v));
                }
                self.start += PREAMBLE_LEN;
                self.stage = Stage::Hello;
                self.next(values)
            }
            Stage::Done => {
                if avail.is_empty() {
                    Ok(None)
                } else {
                    self.fail(ProtocolError::Order("bytes after the bye"))
                }
            }
            Stage::Hello | Stage::Frames => {
                if avail.len() < HEADER_LEN {
                    return Ok(None);
                }
                let len = u32::from_le_bytes(avail[..4].try_into().expect("4")) as usize;
                let k = avail[4];
                if len > MAX_BODY {
                    return self.fail(ProtocolError::TooLong(len));
                }
                if !matches!(k, kind::HELLO | kind::FRAME | kind::BYE) {
                    return self.fail(ProtocolError::UnknownKind(k));
                }
                if avail.len() < HEADER_LEN + len {
                    return Ok(None);
                }
                let body = &avail[HEADER_LEN..HEADER_LEN + len];
                let consumed = HEADER_LEN + len;
                let ev = match (self.stage, k) {
                    (Stage::Hello, kind::HELLO) => match parse_hello(body) {
                        Ok(h) => {
                            self.channels = h.channels.len();
                            self.stage = Stage::Frames;
                            Event::Hello(h)
                        }
                        Err(e) => return self.fail(e),
                    },
                    (Stage::Hello, _) => {
                        return self.fail(ProtocolError::Order("a message before the hello"));
                    }
                    (_, kind::HELLO) => return self.fail(ProtocolError::Order("a second hello")),
                    (_, kind::FRAME) => {
                        if len != 16 + 8 * self.channels {
                            return self.fail(malformed(
                                "frame",
                                format!(
                                    "{len} bytes where {} channels need {}",
                                    self.channels,
                                    16 + 8 * self.channels
                                ),
                            ));
                        }
                        let t = f64::from_le_bytes(body[..8].try_into().expect("8"));
                        let seq = u64::from_le_bytes(body[8..16].try_into().expect("8"));
                        if !t.is_finite() {
                            return self.fail(malformed("frame", format!("time {t}")));
                        }
                        if seq != self.frames {
                            return self.fail(ProtocolError::Sequence {
                                expected: self.frames,
                                got: seq,
                            });
                        }
                        values.clear();
                        values.extend(
                            body[16..]
                                .chunks_exact(8)
                                .map(|b| f64::from_le_bytes(b.try_into().expect("8"))),
                        );
                        self.frames += 1;
                        Event::Frame { t, seq }
                    }
                    (_, _) => {
                        if len != 8 {
                            return self.fail(malformed("bye", format!("{len} bytes, expected 8")));
                        }
                        let frames = u64::from_le_bytes(body.try_into().expect("8"));
                        if frames != self.frames {
                            return self.fail(ProtocolError::Count {
                                sent: frames,
                                received: self.frames,
                            });
                        }
                        self.stage = Stage::Done;
                        Event::Bye { frames }
                    }
                };
                self.start += consumed;
                Ok(Some(ev))
            }
        }
    }

    /// The stream ended: an error unless the bye was received and nothing is left over.
    pub fn finish(&self) -> Result<(), ProtocolError> {
        let left = self.buf.len() - self.start;
        match self.stage {
            Stage::Done if left == 0 => Ok(()),
            Stage::Done => Err(ProtocolError::Order("bytes after the bye")),
            Stage::Failed => Err(ProtocolError::Order("the stream already failed")),
            Stage::Preamble => Err(ProtocolError::Truncated("before the preamble")),
            Stage::Hello => Err(ProtocolError::Truncated("before the hello")),
            Stage::Frames if left > 0 => Err(ProtocolError::Truncated("inside a message")),
            Stage::Frames => Err(ProtocolError::Truncated("after the last frame")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn hello(n: usize) -> Hello {
        Hello {
            model: "M".into(),
            instance: "i".into(),
            run: "r".into(),
            channels: (0..n)
                .map(|k| Channel {
                    name: format!("c[{k}]"),
                    unit: "rad".into(),
                    ty: if k % 2 == 0 {
                        ChannelType::Real
                    } else {
                        ChannelType::Boolean
                    },
                })
                .collect(),
            params: vec![("a".into(), "1".into())],
        }
    }

    fn stream(n: usize, frames: u64) -> Vec<u8> {
        let mut s = preamble().to_vec();
        s.extend(encode_hello(&hello(n)));
        let mut buf = vec![0u8; frame_len(n)];
        for k in 0..frames {
            write_frame(
                &mut buf,
                k as f64 * 0.001,
                k,
                (0..n).map(|c| c as f64 + k as f64),
            );
            s.extend_from_slice(&buf);
        }
        s.extend_from_slice(&encode_bye(frames));
        s
    }

    fn decode_all(bytes: &[u8], chunk: usize) -> Result<(Option<Hello>, u64), ProtocolError> {
        let mut d = Decoder::new();
        let mut v = Vec::new();
        let mut hello = None;
        let mut frames = 0;
        for c in bytes.chunks(chunk.max(1)) {
            d.push(c);
            while let Some(ev) = d.next(&mut v)? {
                match ev {
                    Event::Hello(h) => hello = Some(h),
                    Event::Frame { seq, .. } => {
                        assert_eq!(v[1], 1.0 + seq as f64);
                        frames += 1
                    }
                    Event::Bye { .. } => {}
                }
            }
        }
        d.finish()?;
        Ok((hello, frames))
    }

    #[test]
    fn round_trip_in_any_chunking() {
        let s = stream(7, 50);
        for chunk in [1, 3, 8, 13, 1000, s.len()] {
            let (h, n) = decode_all(&s, chunk).unwrap();
            assert_eq!(h.unwrap(), hello(7));
            assert_eq!(n, 50);
        }
    }

    #[test]
    fn frame_writer_matches_write_frame() {
        let mut a = vec![0u8; frame_len(3)];
        let mut b = vec![0u8; frame_len(3)];
        write_frame(&mut a, 1.5, 9, [1.0, 0.0, 2.0]);
        let mut w = FrameWriter::new(&mut b, 1.5, 9);
        w.push(1.0);
        w.push_bool(false);
        w.push(2.0);
        w.push(99.0);
        assert_eq!(w.finish(), 3);
        assert_eq!(a, b);
        let mut c = vec![0u8; frame_len(3)];
        let mut w = FrameWriter::new(&mut c, 1.5, 9);
        w.push_all(&[1.0]);
        w.push_bools(&[false]);
        w.push_all(&[2.0, 99.0, 98.0]);
        assert_eq!(w.finish(), 3);
        assert_eq!(a, c);
        let mut d = vec![0u8; frame_len(3)];
        let mut w = FrameWriter::new(&mut d, 1.5, 9);
        w.push_all(&[1.0]);
        assert_eq!(w.finish(), 1);
        write_frame(&mut a, 1.5, 9, [1.0]);
        assert_eq!(a, d, "missing values are NaN");
    }

    #[test]
    fn errors_are_typed() {
        let s = stream(2, 3);
        let mut bad = s.clone();
        bad[0] = b'X';
        assert_eq!(decode_all(&bad, 100), Err(ProtocolError::BadMagic));
        let mut v2 = s.clone();
        v2[6] = 2;
        assert_eq!(
            decode_all(&v2, 100),
            Err(ProtocolError::UnsupportedVersion(2))
        );
        assert!(matches!(
            decode_all(&s[..s.len() - 1], 100),
            Err(ProtocolError::Truncated(_))
        ));
        let mut extra = s.clone();
        extra.push(0);
        assert!(matches!(
            decode_all(&extra, 100),
            Err(ProtocolError::Order(_))
        ));
        // A frame with a skipped sequence number.
        let mut gap = preamble().to_vec();
        gap.extend(encode_hello(&hello(2)));
        let mut buf = vec![0u8; frame_len(2)];
        write_frame(&mut buf, 0.0, 1, [0.0, 0.0]);
        gap.extend_from_slice(&buf);
        assert_eq!(
            decode_all(&gap, 100),
            Err(ProtocolError::Sequence {
                expected: 0,
                got: 1
            })
        );
        // A bye that counts differently.
        let mut count = preamble().to_vec();
        count.extend(encode_hello(&hello(2)));
        count.extend_from_slice(&encode_bye(5));
        assert_eq!(
            decode_all(&count, 100),
            Err(ProtocolError::Count {
                sent: 5,
                received: 0
            })
        );
    }

    #[test]
    fn ack_round_trip() {
        assert_eq!(decode_ack(&encode_ack(42)), Ok(42));
        assert!(decode_ack(&encode_bye(42)).is_err());
    }
}
