//! The output of a run: every step, or the requested times through the method's interpolant,
//! ended at a terminal event's crossing, and the partial solution of a run that stopped, with
//! the history of the state's size over every step for the diagnosis of a failure.

use super::config::Config;
use super::events::EventHit;
use super::options::Solution;
use crate::stats::Stats;

/// Collects the output of a run: every step, or the requested times through an interpolant.
pub(crate) struct Output {
    times: Option<Vec<f64>>,
    next: usize,
    t: Vec<f64>,
    y: Vec<Vec<f64>>,
    buf: Vec<f64>,
    /// The last accepted step (for the partial solution of a failed run).
    last_t: f64,
    last_y: Vec<f64>,
    /// The state's size over every accepted step, whatever the output times.
    sizes: SizeHistory,
}

/// The size of the state (its largest component in magnitude) over the steps of a run, in at
/// most [`SizeHistory::CAPACITY`] buckets of consecutive steps, each kept as its last time and
/// its largest size. When the buckets are full, consecutive ones are merged while their joint
/// time span stays within 2.5 times the average span, so that the buckets stay spread over the
/// time reached rather than over the steps: a run that crawls at tiny steps before it fails
/// (most of its steps in the last instant) keeps the history before the crawl at its time
/// resolution. Memory stays bounded however long the run, the time per step is bounded on
/// average, and the largest size up to a time is known to within one bucket: about 2.5 / 1024
/// of the time reached, or a single step where one step is longer.
pub(crate) struct SizeHistory {
    buckets: Vec<(f64, f64)>,
    /// The first time recorded.
    t0: f64,
    /// The size at the last record.
    last: f64,
}

impl SizeHistory {
    /// The most buckets kept.
    pub(crate) const CAPACITY: usize = 1024;

    fn new() -> Self {
        SizeHistory {
            buckets: Vec::with_capacity(Self::CAPACITY),
            t0: 0.0,
            last: 0.0,
        }
    }

    /// Records the state `y` at `t`.
    fn record(&mut self, t: f64, y: &[f64]) {
        let size = y.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        self.last = size;
        if self.buckets.is_empty() {
            self.t0 = t;
        }
        self.buckets.push((t, size));
        if self.buckets.len() == Self::CAPACITY {
            self.merge();
        }
    }

    /// Merges consecutive buckets while their joint span stays within 2.5 times the average
    /// span (evenly spread steps merge in pairs, crowded ones into few buckets), pairwise where
    /// that leaves more than three quarters, keeping the last bucket's time as the time
    /// reached.
    fn merge(&mut self) {
        let n = self.buckets.len();
        let span = self.buckets[n - 1].0 - self.t0;
        let width = 2.5 * span / n as f64;
        let mut kept = 0;
        let mut start = self.t0;
        for i in 0..n {
            let (t, size) = self.buckets[i];
            // A bucket spans (its predecessor's time, its time]: merge into the open one while
            // the joint span fits.
            if kept > 0 && t - start <= width {
                let last = &mut self.buckets[kept - 1];
                *last = (t, last.1.max(size));
            } else {
                if kept > 0 {
                    start = self.buckets[kept - 1].0;
                }
                self.buckets[kept] = (t, size);
                kept += 1;
            }
        }
        // Times the spans cannot sort (not finite), or single steps longer than the width:
        // pairwise then, so that memory stays bounded whatever the times.
        if kept > 3 * n / 4 {
            let mut pairs = 0;
            for i in (0..kept).step_by(2) {
                let b = self.buckets[(i + 1).min(kept - 1)];
                let a = self.buckets[i];
                self.buckets[pairs] = (b.0, a.1.max(b.1));
                pairs += 1;
            }
            kept = pairs;
        }
        self.buckets.truncate(kept);
    }

    /// The size at the last record.
    pub(crate) fn last_size(&self) -> f64 {
        self.last
    }

    /// The time of the last record.
    pub(crate) fn last_time(&self) -> Option<f64> {
        self.buckets.last().map(|b| b.0)
    }

    /// The largest size over the buckets that end at or before `t`, and the time the last of
    /// them ends (`None` if none does).
    pub(crate) fn largest_up_to(&self, t: f64) -> Option<(f64, f64)> {
        self.buckets
            .iter()
            .take_while(|b| b.0 <= t)
            .fold(None, |m, b| Some((m.map_or(b.1, |(s, _)| b.1.max(s)), b.0)))
    }
}

impl Output {
    pub(crate) fn new(cfg: &Config, y0: &[f64]) -> Self {
        let mut out = Output {
            times: cfg.output_times.clone(),
            next: 0,
            t: Vec::new(),
            y: Vec::new(),
            buf: vec![0.0; y0.len()],
            last_t: cfg.t0,
            last_y: y0.to_vec(),
            sizes: SizeHistory::new(),
        };
        out.sizes.record(cfg.t0, y0);
        match &out.times {
            None => {
                out.t.push(cfg.t0);
                out.y.push(y0.to_vec());
            }
            Some(ts) => {
                out.t.reserve(ts.len());
                out.y.reserve(ts.len());
                if ts[0] == cfg.t0 {
                    out.t.push(cfg.t0);
                    out.y.push(y0.to_vec());
                    out.next = 1;
                }
            }
        }
        out
    }

    /// Records the step that ended at `t_new` with `y_new`; requested times up to `t_new` are
    /// served by `interp(t, y)`. With `terminal`, a terminal event ended the integration
    /// inside the step at `t_new` (its crossing, with `y_new` the state there): the requested
    /// times before it are served and the solution ends at the crossing.
    pub(crate) fn step(
        &mut self,
        t_new: f64,
        y_new: &[f64],
        terminal: bool,
        mut interp: impl FnMut(f64, &mut [f64]),
    ) {
        self.last_t = t_new;
        self.last_y.copy_from_slice(y_new);
        self.sizes.record(t_new, y_new);
        match &self.times {
            None => {
                self.t.push(t_new);
                self.y.push(y_new.to_vec());
            }
            Some(ts) => {
                while self.next < ts.len() && ts[self.next] <= t_new {
                    let t = ts[self.next];
                    if t == t_new {
                        if terminal {
                            break;
                        }
                        self.y.push(y_new.to_vec());
                    } else {
                        interp(t, &mut self.buf);
                        self.y.push(self.buf.clone());
                    }
                    self.t.push(t);
                    self.next += 1;
                }
                if terminal {
                    self.t.push(t_new);
                    self.y.push(y_new.to_vec());
                }
            }
        }
    }

    /// The solution of a run that reached its end (`tf` or a terminal event), with the
    /// events' crossings.
    pub(crate) fn finish(&mut self, stats: Stats, events: Vec<EventHit>) -> Solution {
        Solution {
            t: std::mem::take(&mut self.t),
            y: std::mem::take(&mut self.y),
            events,
            stats,
        }
    }

    /// The state's size over every step so far.
    pub(crate) fn sizes(&self) -> &SizeHistory {
        &self.sizes
    }

    /// The solution of a run that stopped: the output so far, then the last accepted step when
    /// it lies beyond the last output time.
    pub(crate) fn partial(&mut self, stats: Stats, events: Vec<EventHit>) -> Solution {
        let beyond = self.t.last().is_none_or(|&t| self.last_t > t);
        if beyond {
            self.t.push(self.last_t);
            self.y.push(self.last_y.clone());
        }
        self.finish(stats, events)
    }
}

#[cfg(test)]
mod tests {
    use super::SizeHistory;

    #[test]
    fn the_size_history_keeps_the_largest_size_up_to_a_time_in_bounded_memory() {
        // Sizes 1, 2, ..., n at t = 1, 2, ..., n, then a final 1e9.
        let n = 10 * SizeHistory::CAPACITY + 7;
        let mut h = SizeHistory::new();
        for k in 1..=n {
            h.record(k as f64, &[-(k as f64), 0.5]);
        }
        h.record(n as f64 + 1.0, &[1e9]);
        assert!(h.buckets.len() < SizeHistory::CAPACITY);
        assert_eq!(h.last_time(), Some(n as f64 + 1.0));
        // Up to a time, the largest size of the buckets ending by then: within one bucket
        // (at most 2.5 times the average span at the last merge, 2.5 n / CAPACITY here) of the
        // exact running maximum, never above it, and up to a time within that of the one
        // asked. Evenly spread steps merge in pairs by their spans, not by the fallback.
        let width = 2.5 * n as f64 / SizeHistory::CAPACITY as f64;
        for t in [100.0, 5000.0, n as f64] {
            let (got, until) = h.largest_up_to(t).unwrap();
            assert!(got <= t && got > t - width, "{t}: {got}");
            assert!(
                until <= t && until > t - width && got == until,
                "{t}: {until}"
            );
        }
        assert_eq!(h.largest_up_to(n as f64 + 1.0).unwrap().0, 1e9);
        assert_eq!(h.largest_up_to(0.5), None);
    }

    #[test]
    fn a_crawl_before_the_end_keeps_the_history_before_it() {
        // 300 steps of size 1 over [0, 9], then 100,000 steps crawling over [9, 9.001] while
        // the size grows to 1e6: up to t = 8.1 (nine tenths of the time reached) the history
        // still says 1, up to nearly that time.
        let mut h = SizeHistory::new();
        for k in 0..=300 {
            h.record(9.0 * k as f64 / 300.0, &[1.0]);
        }
        for k in 1..=100_000 {
            let f = k as f64 / 100_000.0;
            h.record(9.0 + 1e-3 * f, &[1.0 + 1e6 * f]);
        }
        assert!(h.buckets.len() < SizeHistory::CAPACITY);
        let (before, until) = h.largest_up_to(0.9 * 9.001).unwrap();
        assert_eq!(before, 1.0);
        assert!(until > 8.0, "{until}");
        assert_eq!(h.last_size(), 1.0 + 1e6);
        // Repeated times (zero spans) merge into one bucket; times that are not finite, which
        // no span sorts, pairwise: memory stays bounded either way.
        for t in [1.0, f64::NAN] {
            let mut h = SizeHistory::new();
            for k in 0..5 * SizeHistory::CAPACITY {
                h.record(t, &[k as f64]);
            }
            assert!(h.buckets.len() < SizeHistory::CAPACITY, "{t}");
            let top = h.buckets.iter().fold(0.0_f64, |m, b| m.max(b.1));
            assert_eq!(top, (5 * SizeHistory::CAPACITY - 1) as f64, "{t}");
        }
    }
}
