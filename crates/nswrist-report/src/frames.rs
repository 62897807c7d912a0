//! The animation's frames, kept as a run streams: every `stride`-th sample, with the
//! stride doubling (and every other kept frame dropped) whenever the buffer fills, so a run
//! of any length keeps between [`MAX_FRAMES`]/2 and [`MAX_FRAMES`] evenly spaced frames.

/// Most frames a report animates.
pub const MAX_FRAMES: usize = 2048;

/// One instant of the animation.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Frame {
    /// Time, s.
    pub t: f64,
    /// The true (α, β, γ), rad.
    pub euler: [f64; 3],
    /// Robot plant: the estimate (α, β, γ) the controller read, rad (drawn as a ghost).
    pub estimate: Option<[f64; 3]>,
    /// Robot plant: the true limb lengths, m (else the page computes |R·B_i − A_i|).
    pub lengths: Option<[f64; 2]>,
    /// The controller's stage (0 when it has none).
    pub stage: u8,
}

/// A bounded, evenly decimated record of frames; all memory is taken at creation.
#[derive(Clone, Debug)]
pub struct FrameBuffer {
    frames: Vec<Frame>,
    stride: u64,
    seen: u64,
    last: Option<Frame>,
}

impl Default for FrameBuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl FrameBuffer {
    /// An empty buffer.
    pub fn new() -> Self {
        Self {
            frames: Vec::with_capacity(MAX_FRAMES),
            stride: 1,
            seen: 0,
            last: None,
        }
    }

    /// Offer the next sample. Never allocates.
    pub fn push(&mut self, frame: Frame) {
        if self.seen % self.stride == 0 {
            if self.frames.len() == MAX_FRAMES {
                let mut keep = 0;
                for i in (0..MAX_FRAMES).step_by(2) {
                    self.frames[keep] = self.frames[i];
                    keep += 1;
                }
                self.frames.truncate(keep);
                self.stride *= 2;
            }
            if self.seen % self.stride == 0 {
                self.frames.push(frame);
            }
        }
        self.seen += 1;
        self.last = Some(frame);
    }

    /// The kept frames in time order, ending with the last sample offered.
    pub fn frames(&self) -> Vec<Frame> {
        let mut out = self.frames.clone();
        if let Some(last) = self.last {
            if out.last().is_none_or(|f| f.t != last.t) {
                out.push(last);
            }
        }
        out
    }

    /// Samples between two kept frames.
    pub fn stride(&self) -> u64 {
        self.stride
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(k: u64) -> Frame {
        Frame {
            t: k as f64 * 1e-3,
            ..Frame::default()
        }
    }

    #[test]
    fn a_short_run_keeps_every_sample() {
        let mut b = FrameBuffer::new();
        for k in 0..100 {
            b.push(frame(k));
        }
        let f = b.frames();
        assert_eq!(f.len(), 100);
        assert!(f.iter().enumerate().all(|(k, f)| f.t == k as f64 * 1e-3));
    }

    #[test]
    fn a_long_run_is_evenly_decimated_and_bounded() {
        for n in [20_001u64, 1_000_000, 3_333_333] {
            let mut b = FrameBuffer::new();
            let capacity = b.frames.capacity();
            for k in 0..n {
                b.push(frame(k));
            }
            assert_eq!(b.frames.capacity(), capacity, "no reallocation");
            let f = b.frames();
            assert!(
                f.len() > MAX_FRAMES / 2 && f.len() <= MAX_FRAMES + 1,
                "{n}: {}",
                f.len()
            );
            let s = b.stride();
            // Every kept frame but the final one sits on a multiple of the stride.
            for (i, fr) in f[..f.len() - 1].iter().enumerate() {
                assert_eq!(fr.t, (i as u64 * s) as f64 * 1e-3, "{n}");
            }
            assert_eq!(f.last().map(|f| f.t), Some((n - 1) as f64 * 1e-3));
        }
    }
}
