//! The scalar columns of one entity: a quantity's channels (one scalar per joint), batched
//! row by row and sent with `send_columns`.
//!
//! A row equal to both its neighbours is not kept: the first and the last row of every run
//! of equal rows are, so the viewer's latest-at query and the line it draws between kept
//! rows give the same value at every time as the full record. A channel that never changes
//! (the design poles, most flags) costs two rows per flush instead of one per frame.

use crate::rr::{self, RecordingStream, TimeColumn};

/// One entity's batched rows.
#[derive(Debug)]
pub struct Series {
    /// Entity path.
    pub path: String,
    /// The producer's channel index of each scalar, in instance order.
    pub channels: Vec<usize>,
    last: Vec<f64>,
    last_t: f64,
    seen: bool,
    /// The last row is not sent yet (it equals the one before).
    held: bool,
    times: Vec<f64>,
    values: Vec<f64>,
}

impl Series {
    /// An empty series of `channels` at `path`, with room for `batch` rows.
    pub fn new(path: String, channels: Vec<usize>, batch: usize) -> Series {
        let n = channels.len();
        Series {
            path,
            last: vec![0.0; n],
            last_t: 0.0,
            seen: false,
            held: false,
            times: Vec::with_capacity(batch),
            values: Vec::with_capacity(batch * n),
            channels,
        }
    }

    /// Rows waiting to be sent.
    pub fn pending(&self) -> usize {
        self.times.len()
    }

    /// Takes the frame `values` (all the producer's channels) at time `t`.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        let changed = !self.seen
            || self
                .channels
                .iter()
                .zip(&self.last)
                .any(|(&c, l)| values[c].to_bits() != l.to_bits());
        if changed {
            if self.held {
                // A run of equal rows ended at the frame before: keep its last row.
                self.times.push(self.last_t);
                self.values.extend_from_slice(&self.last);
                self.held = false;
            }
            for (l, &c) in self.last.iter_mut().zip(&self.channels) {
                *l = values[c];
            }
            self.times.push(t);
            self.values.extend_from_slice(&self.last);
        } else {
            self.held = true;
        }
        self.last_t = t;
        self.seen = true;
    }

    /// Sends the rows taken so far (and the held one: a live viewer sees the latest time).
    pub fn flush(&mut self, rec: &RecordingStream, timeline: &'static str) {
        if self.held {
            self.times.push(self.last_t);
            self.values.extend_from_slice(&self.last);
            self.held = false;
        }
        if self.times.is_empty() {
            return;
        }
        let n = self.channels.len();
        let rows = self.times.len();
        let time = TimeColumn::new_duration_secs(timeline, self.times.drain(..));
        match rr::Scalars::new(self.values.drain(..)).columns(std::iter::repeat_n(n, rows)) {
            Ok(c) => {
                let _ = rec.send_columns(self.path.as_str(), [time], c);
            }
            Err(e) => eprintln!("puma-logger: cannot encode {}: {e}", self.path),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_of_equal_rows_keep_their_first_and_last_row() {
        let mut s = Series::new("x".into(), vec![1], 16);
        // channel 1: 0 0 0 1 2 2 2 NaN NaN 3
        let v = [0.0, 0.0, 0.0, 1.0, 2.0, 2.0, 2.0, f64::NAN, f64::NAN, 3.0];
        for (i, x) in v.iter().enumerate() {
            s.push(i as f64, &[9.0, *x]);
        }
        assert_eq!(s.times, [0.0, 2.0, 3.0, 4.0, 6.0, 7.0, 8.0, 9.0]);
        let kept: Vec<u64> = s.values.iter().map(|x| x.to_bits()).collect();
        let want: Vec<u64> = [0.0, 0.0, 1.0, 2.0, 2.0, f64::NAN, f64::NAN, 3.0]
            .iter()
            .map(|x| x.to_bits())
            .collect();
        assert_eq!(kept, want);
        // A run still open at a flush is closed by its held row.
        s.push(10.0, &[9.0, 3.0]);
        s.push(11.0, &[9.0, 3.0]);
        assert_eq!(s.pending(), 8);
        assert!(s.held && s.last_t == 11.0);
    }
}
