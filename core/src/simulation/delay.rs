//! The model's delay ([`Delay`]): the samples of the delayed inputs that the importer set
//! and of the delayed outputs that the model computed, each stamped with its communication
//! point and read back at `t − T` by linear interpolation (as Hopsan's
//! `HydraulicInterfaceTLM` does with the samples it receives), by linear extrapolation of
//! the last two beyond the last one. Before the first sample a history reads the steady
//! state the simulation started in.
//!
//! Memory: the samples of the last few delays, in ring buffers that grow to the number a
//! communication step needs and then stay (no allocation per step once they have).

// `!(a >= b)` is meant: NaN times must fail the checks.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use std::collections::VecDeque;

use super::{Delay, Signals};
use crate::codec::{Put, Reader};

/// Signals sampled at increasing times.
#[derive(Clone, Debug, PartialEq)]
pub(super) struct History {
    /// Values before the first sample, one per signal.
    before: Vec<f64>,
    times: VecDeque<f64>,
    /// `before.len()` values per sample.
    values: VecDeque<f64>,
}

impl History {
    fn new(before: Vec<f64>) -> Self {
        // Room for the samples of a catch-up's step (a long step of steady samples) and of 3
        // delays: no allocation per step once grown to what the run needs.
        let width = before.len();
        History { before, times: VecDeque::with_capacity(1024), values: VecDeque::with_capacity(1024 * width) }
    }

    fn width(&self) -> usize {
        self.before.len()
    }

    /// Start again: no samples, `before` before the first.
    fn reset(&mut self, before: impl Iterator<Item = f64>) {
        self.before.clear();
        self.before.extend(before);
        self.times.clear();
        self.values.clear();
    }

    /// The sample at `t` (replacing one at the same time), forgetting those that nothing
    /// at or after `keep_from` needs.
    fn push(&mut self, t: f64, sample: impl Iterator<Item = f64>) {
        let w = self.width();
        if self.times.back() == Some(&t) {
            self.times.pop_back();
            self.values.truncate(self.values.len() - w);
        }
        self.times.push_back(t);
        self.values.extend(sample);
    }

    /// Drop the samples before the last one at or before `keep_from`.
    fn forget_before(&mut self, keep_from: f64) {
        let w = self.width();
        while self.times.len() > 2 && self.times[1] <= keep_from {
            self.times.pop_front();
            self.values.drain(..w);
        }
    }

    fn at(&self, k: usize, i: usize) -> f64 {
        self.values[k * self.width() + i]
    }

    /// The segment that covers `tau`: samples `k` and `k + 1` (`None`: before the first
    /// sample, or one sample only), the last one extended beyond the last sample.
    fn segment(&self, tau: f64) -> Option<usize> {
        let n = self.times.len();
        if n < 2 || !(tau >= self.times[0]) {
            return None;
        }
        let mut k = n - 2;
        while k > 0 && self.times[k] > tau {
            k -= 1;
        }
        Some(k)
    }

    /// Signal `i` at `tau`.
    pub fn value(&self, tau: f64, i: usize) -> f64 {
        self.value_in(self.segment(tau), tau, i)
    }

    /// Signal `i` at `tau` in its segment `segment` (as [`History::segment`] finds it).
    fn value_in(&self, segment: Option<usize>, tau: f64, i: usize) -> f64 {
        match (segment, self.times.len()) {
            (Some(k), _) => {
                let (t0, t1) = (self.times[k], self.times[k + 1]);
                let (v0, v1) = (self.at(k, i), self.at(k + 1, i));
                v0 + (v1 - v0) * ((tau - t0) / (t1 - t0))
            }
            (None, 1) if tau >= self.times[0] => self.at(0, i),
            _ => self.before[i],
        }
    }

    /// Time derivative of signal `i` at `tau` (of the interpolant; 0 before the samples).
    pub fn slope(&self, tau: f64, i: usize) -> f64 {
        match self.segment(tau) {
            Some(k) => (self.at(k + 1, i) - self.at(k, i)) / (self.times[k + 1] - self.times[k]),
            None => 0.0,
        }
    }

    fn encode(&self, out: &mut Vec<u8>) {
        out.put_f64s(&self.before);
        out.put_u64(self.times.len() as u64);
        self.times.iter().for_each(|&t| out.put_f64(t));
        self.values.iter().for_each(|&v| out.put_f64(v));
    }

    fn decode(r: &mut Reader<'_>, width: usize) -> Result<Self, String> {
        let before = r.f64s(width, "values before the first sample")?;
        let n = r.u64()? as usize;
        let times = r.f64s(n, "sample times")?;
        let values = r.f64s(n.saturating_mul(width), "samples")?;
        let finite = before.iter().chain(&times).chain(&values).all(|v| v.is_finite());
        if !finite || times.windows(2).any(|w| !(w[0] < w[1])) {
            return Err("delay history: non-finite values or times not increasing".into());
        }
        Ok(History { before, times: times.into(), values: values.into() })
    }
}

/// The delay and its two histories: what the importer set and what the model sent.
#[derive(Clone, Debug, PartialEq)]
pub struct Delays {
    /// What the model declared.
    pub delay: Delay,
    /// The delayed inputs as the importer set them.
    received: History,
    /// The delayed outputs as the model computed them.
    sent: History,
}

impl Delays {
    pub(super) fn new(delay: Delay) -> Self {
        Delays {
            received: History::new(vec![0.0; delay.inputs.len()]),
            sent: History::new(vec![0.0; delay.outputs.len()]),
            delay,
        }
    }

    /// Start again in a steady state: `inputs` the delayed inputs' values before the first
    /// sample, `outputs` the model's outputs in that state.
    pub(super) fn restart<I: Signals, O: Signals>(&mut self, inputs: &I, outputs: &O) {
        self.received.reset(self.delay.inputs.iter().map(|&i| inputs.at(i)));
        self.sent.reset(self.delay.outputs.iter().map(|&i| outputs.at(i)));
    }

    /// The importer's values of the delayed inputs at `t` (a communication point). Returns
    /// the time from which on the model saw other values than it now sees: infinite where
    /// the new sample is the one the history extrapolated to, else the last sample's time
    /// plus the delay (up to there the model saw samples only). The samples from `keep_from`
    /// on are kept (a catch-up integrates again from there), and those of the last 3 delays.
    pub(super) fn receive<I: Signals>(&mut self, t: f64, inputs: &I, keep_from: f64) -> f64 {
        let predicted = self.delay.inputs.iter().enumerate().all(|(j, &i)| {
            let (new, old) = (inputs.at(i), self.received.value(t, j));
            (new - old).abs() <= 1e-12 * new.abs().max(old.abs())
        });
        let last = self.received.times.back().copied().unwrap_or(f64::NEG_INFINITY);
        self.received.push(t, self.delay.inputs.iter().map(|&i| inputs.at(i)));
        self.received.forget_before((t - 3.0 * self.delay.time).min(keep_from - self.delay.time));
        if predicted {
            f64::INFINITY
        } else {
            last + self.delay.time
        }
    }

    /// Whether the last two samples are the same: the history extrapolates a constant, and
    /// the integrator may step on beyond `t + T` (a new sample that differs brings it back).
    pub(super) fn steady(&self) -> bool {
        let (h, n) = (&self.received, self.received.times.len());
        n >= 2 && (0..h.width()).all(|i| h.at(n - 1, i) == h.at(n - 2, i))
    }

    /// The model's values of the delayed outputs at `t` (a communication point).
    pub(super) fn send<O: Signals>(&mut self, t: f64, outputs: &O) {
        self.sent.push(t, self.delay.outputs.iter().map(|&i| outputs.at(i)));
        self.sent.forget_before(t - 3.0 * self.delay.time);
    }

    /// `inputs` with the delayed ones as the model sees them at `t`.
    pub(super) fn seen<I: Signals>(&self, t: f64, inputs: &mut I) {
        let tau = t - self.delay.time;
        // The right-hand side's every evaluation: the segment is found once for all inputs.
        let segment = self.received.segment(tau);
        for (j, &i) in self.delay.inputs.iter().enumerate() {
            *inputs.at_mut(i) = self.received.value_in(segment, tau, j);
        }
    }

    /// `outputs` with the delayed ones as the importer sees them at `t`.
    pub(super) fn deliver<O: Signals>(&self, t: f64, outputs: &mut O) {
        for (j, &i) in self.delay.outputs.iter().enumerate() {
            *outputs.at_mut(i) = self.sent.value(t - self.delay.time, j);
        }
    }

    /// `derivatives` of the outputs with the delayed ones' as the importer sees them at `t`.
    pub(super) fn deliver_slopes<O: Signals>(&self, t: f64, derivatives: &mut O) {
        for (j, &i) in self.delay.outputs.iter().enumerate() {
            *derivatives.at_mut(i) = self.sent.slope(t - self.delay.time, j);
        }
    }

    /// Whether input `i` is delayed.
    pub(super) fn delays_input(&self, i: usize) -> bool {
        self.delay.inputs.contains(&i)
    }

    pub(super) fn encode(&self, out: &mut Vec<u8>) {
        self.received.encode(out);
        self.sent.encode(out);
    }

    pub(super) fn decode(&mut self, r: &mut Reader<'_>) -> Result<(), String> {
        self.received = History::decode(r, self.delay.inputs.len())?;
        self.sent = History::decode(r, self.delay.outputs.len())?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn history(samples: &[(f64, f64)]) -> History {
        let mut h = History::new(vec![7.0]);
        for &(t, v) in samples {
            h.push(t, [v].into_iter());
        }
        h
    }

    #[test]
    fn interpolates_between_samples_and_extrapolates_the_last_segment() {
        let h = history(&[(1.0, 10.0), (2.0, 20.0), (4.0, 0.0)]);
        assert_eq!(h.value(0.5, 0), 7.0, "before the first sample: the steady state");
        assert_eq!(h.value(1.0, 0), 10.0);
        assert_eq!(h.value(1.5, 0), 15.0);
        assert_eq!(h.value(3.0, 0), 10.0);
        assert_eq!(h.value(4.0, 0), 0.0);
        assert_eq!(h.value(5.0, 0), -10.0, "beyond the last sample: its segment extended");
        assert_eq!(h.slope(1.5, 0), 10.0);
        assert_eq!(h.slope(3.0, 0), -10.0);
        assert_eq!(h.slope(0.0, 0), 0.0);
        let one = history(&[(1.0, 10.0)]);
        assert_eq!((one.value(0.9, 0), one.value(1.0, 0), one.value(3.0, 0)), (7.0, 10.0, 10.0));
    }

    #[test]
    fn a_sample_at_the_same_time_replaces_the_last_and_old_ones_are_forgotten() {
        let mut h = history(&[(1.0, 10.0), (2.0, 20.0)]);
        h.push(2.0, [30.0].into_iter());
        assert_eq!((h.times.len(), h.value(2.0, 0)), (2, 30.0));
        for k in 3..100 {
            h.push(k as f64, [k as f64].into_iter());
            h.forget_before(k as f64 - 3.0);
        }
        assert_eq!(h.times.len(), 4, "{:?}", h.times);
        assert_eq!(h.value(96.5, 0), 96.5);
        let mut bytes = Vec::new();
        h.encode(&mut bytes);
        assert_eq!(History::decode(&mut Reader::new(&bytes), 1).unwrap(), h);
    }
}
