//! Jitter smoothing per channel: the One Euro filter (adaptive low-pass: smooth when
//! still, quick when moving) and the paper code's exponential moving average, kept for
//! comparison. Both run on real timestamps; head rotation is smoothed as a quaternion.

use glam::Quat;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Defaults for blendshape coefficients (values in [0, 1], speeds up to a few per second):
/// min cutoff 1.0 Hz keeps a held expression steady, beta 0.5 lets a quick blink through.
pub const ONE_EURO_MIN_CUTOFF: f32 = 1.0;
pub const ONE_EURO_BETA: f32 = 0.5;
pub const ONE_EURO_D_CUTOFF: f32 = 1.0;
/// The paper code's EMA weights of the previous value (expression, head).
pub const EMA_EXPRESSION: f32 = 0.6;
pub const EMA_HEAD: f32 = 0.8;

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Smoothing {
    None,
    /// One Euro on every coefficient and on the head quaternion's components (the head
    /// uses its own cutoffs, in the same units: Hz and per-second speed).
    OneEuro { min_cutoff: f32, beta: f32, d_cutoff: f32, head_min_cutoff: f32, head_beta: f32 },
    /// `y = a * y_prev + (1 - a) * x`, per frame (not per second), as the paper's code does.
    Ema { expression: f32, head: f32 },
}

impl Smoothing {
    pub fn one_euro() -> Smoothing {
        Smoothing::OneEuro {
            min_cutoff: ONE_EURO_MIN_CUTOFF,
            beta: ONE_EURO_BETA,
            d_cutoff: ONE_EURO_D_CUTOFF,
            head_min_cutoff: ONE_EURO_MIN_CUTOFF,
            head_beta: ONE_EURO_BETA,
        }
    }
    pub fn paper_ema() -> Smoothing {
        Smoothing::Ema { expression: EMA_EXPRESSION, head: EMA_HEAD }
    }

    pub fn validate(&self) -> Result<()> {
        let ok = match *self {
            Smoothing::None => true,
            Smoothing::OneEuro { min_cutoff, beta, d_cutoff, head_min_cutoff, head_beta } => {
                [min_cutoff, d_cutoff, head_min_cutoff].iter().all(|v| v.is_finite() && *v > 0.0)
                    && [beta, head_beta].iter().all(|v| v.is_finite() && *v >= 0.0)
            }
            Smoothing::Ema { expression, head } => [expression, head].iter().all(|v| (0.0..1.0).contains(v)),
        };
        if ok {
            Ok(())
        } else {
            Err(Error::invalid(format!("smoothing parameters out of range: {self:?}")))
        }
    }
}

/// One scalar One Euro filter (Casiez, Roussel and Vogel, CHI 2012). It computes in
/// f64 with the derivative and the cutoff kept finite, so that any time step (from a
/// subnormal fraction of a second to centuries, with any cutoff the settings accept)
/// gives a finite output between the last output and the new value.
#[derive(Clone, Debug)]
pub struct OneEuro {
    min_cutoff: f32,
    beta: f32,
    d_cutoff: f32,
    last: Option<(f64, f32, f64)>,
}

/// The largest derivative and cutoff the filter carries: beyond f32's range, so no
/// real signal is affected, and small enough that sums of them stay finite in f64.
const ONE_EURO_LIMIT: f64 = 1e300;

/// The smoothing factor for a cutoff (Hz) over `dt` seconds, in [0, 1] for any positive
/// `cutoff` and `dt` (neither NaN).
fn alpha(cutoff: f64, dt: f64) -> f64 {
    let tau = 1.0 / (2.0 * std::f64::consts::PI * cutoff);
    // tau / dt may be 0 or infinite: the factor is then 1 or 0, never NaN
    1.0 / (1.0 + tau / dt)
}

impl OneEuro {
    pub fn new(min_cutoff: f32, beta: f32, d_cutoff: f32) -> OneEuro {
        OneEuro { min_cutoff, beta, d_cutoff, last: None }
    }

    pub fn filter(&mut self, t: f64, x: f32) -> f32 {
        let Some((t0, x0, dx0)) = self.last else {
            self.last = Some((t, x, 0.0));
            return x;
        };
        // Equal or backward timestamps (a repeated frame), or no difference at all: keep
        // the last output.
        let dt = t - t0;
        if !(dt > 0.0) || !x.is_finite() {
            return x0;
        }
        let dt = dt.min(f64::MAX);
        let (xf, x0f) = (x as f64, x0 as f64);
        let dx = ((xf - x0f) / dt).clamp(-ONE_EURO_LIMIT, ONE_EURO_LIMIT);
        let dx_hat = (dx0 + alpha(self.d_cutoff as f64, dt) * (dx - dx0)).clamp(-ONE_EURO_LIMIT, ONE_EURO_LIMIT);
        let cutoff = (self.min_cutoff as f64 + self.beta as f64 * dx_hat.abs()).min(ONE_EURO_LIMIT);
        let y = (x0f + alpha(cutoff, dt) * (xf - x0f)).clamp(xf.min(x0f), xf.max(x0f)) as f32;
        self.last = Some((t, y, dx_hat));
        y
    }
}

/// Smooths a stream of (coefficients, head rotation) samples.
#[derive(Clone, Debug)]
pub struct Smoother {
    kind: Smoothing,
    channels: Vec<OneEuro>,
    head: [OneEuro; 4],
    previous: Option<(Vec<f32>, Quat)>,
}

impl Smoother {
    pub fn new(kind: Smoothing) -> Result<Smoother> {
        kind.validate()?;
        let (hc, hb, dc) = match kind {
            Smoothing::OneEuro { head_min_cutoff, head_beta, d_cutoff, .. } => (head_min_cutoff, head_beta, d_cutoff),
            _ => (1.0, 0.0, 1.0),
        };
        Ok(Smoother { kind, channels: Vec::new(), head: std::array::from_fn(|_| OneEuro::new(hc, hb, dc)), previous: None })
    }

    pub fn kind(&self) -> Smoothing {
        self.kind
    }

    /// Forgets the history (a cut in the video, a lost face).
    pub fn reset(&mut self) {
        let kind = self.kind;
        *self = Smoother::new(kind).expect("validated at construction");
    }

    /// Smooths in place; `coefficients` keeps its length from the first call on
    /// (a different length resets the history).
    pub fn apply(&mut self, t: f64, coefficients: &mut [f32], rotation: &mut Quat) {
        if self.previous.as_ref().is_some_and(|(p, _)| p.len() != coefficients.len()) {
            self.reset();
        }
        // Keep the quaternion in the previous one's hemisphere so that components
        // interpolate along the short way.
        if let Some((_, q)) = &self.previous {
            if q.dot(*rotation) < 0.0 {
                *rotation = -*rotation;
            }
        }
        match self.kind {
            Smoothing::None => {}
            Smoothing::OneEuro { min_cutoff, beta, d_cutoff, .. } => {
                if self.channels.len() != coefficients.len() {
                    self.channels = vec![OneEuro::new(min_cutoff, beta, d_cutoff); coefficients.len()];
                }
                for (c, f) in coefficients.iter_mut().zip(&mut self.channels) {
                    *c = f.filter(t, *c);
                }
                let mut q = rotation.to_array();
                for (v, f) in q.iter_mut().zip(&mut self.head) {
                    *v = f.filter(t, *v);
                }
                // channels smoothed apart can (over extreme time steps) meet near zero:
                // then the new rotation as it came, never a NaN quaternion
                let smoothed = Quat::from_array(q);
                if smoothed.length_squared() > 1e-12 && smoothed.is_finite() {
                    *rotation = smoothed.normalize();
                }
            }
            Smoothing::Ema { expression, head } => {
                if let Some((prev, q)) = &self.previous {
                    for (c, p) in coefficients.iter_mut().zip(prev) {
                        *c = expression * p + (1.0 - expression) * *c;
                    }
                    *rotation = q.slerp(*rotation, 1.0 - head);
                }
            }
        }
        self.previous = Some((coefficients.to_vec(), *rotation));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_euro_passes_a_constant_and_damps_jitter() {
        let mut f = OneEuro::new(ONE_EURO_MIN_CUTOFF, ONE_EURO_BETA, ONE_EURO_D_CUTOFF);
        let mut rng = crate::util::rng::Rng::new(3);
        let (mut raw_var, mut out_var) = (0.0, 0.0);
        for i in 0..300 {
            let noise = (rng.f32() - 0.5) * 0.1;
            let y = f.filter(i as f64 / 30.0, 0.5 + noise);
            if i > 30 {
                raw_var += noise * noise;
                out_var += (y - 0.5) * (y - 0.5);
            }
        }
        assert!(out_var < raw_var * 0.3, "jitter not damped: {out_var} vs {raw_var}");
    }

    #[test]
    fn one_euro_follows_a_fast_step() {
        let mut f = OneEuro::new(ONE_EURO_MIN_CUTOFF, ONE_EURO_BETA, ONE_EURO_D_CUTOFF);
        let mut y = 0.0;
        for i in 0..40 {
            y = f.filter(i as f64 / 30.0, if i < 10 { 0.0 } else { 1.0 });
        }
        assert!(y > 0.95, "a held step must be reached within a second: {y}");
    }

    #[test]
    fn ema_matches_the_paper_formula() {
        let mut s = Smoother::new(Smoothing::paper_ema()).unwrap();
        let mut q = Quat::IDENTITY;
        let mut a = [0.0f32];
        s.apply(0.0, &mut a, &mut q);
        let mut b = [1.0f32];
        s.apply(0.1, &mut b, &mut q);
        assert!((b[0] - 0.4).abs() < 1e-6);
    }

    #[test]
    fn bad_parameters_are_refused() {
        assert!(Smoother::new(Smoothing::Ema { expression: 1.0, head: 0.5 }).is_err());
        assert!(Smoother::new(Smoothing::OneEuro { min_cutoff: f32::NAN, beta: 0.0, d_cutoff: 1.0, head_min_cutoff: 1.0, head_beta: 0.0 }).is_err());
    }
}
