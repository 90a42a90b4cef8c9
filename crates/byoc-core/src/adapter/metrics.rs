//! Honest figures for predicted blendshape coefficients against labels.
//!
//! Labels are sparse (most entries are 0), so "predict all zeros" is a much stronger
//! trivial predictor than "predict the mean". Every figure is reported beside both, and
//! the headline is the ratio to the *better* of the two: below 1 means the predictions
//! carry information; at or above 1 they are worth less than doing nothing.

use ndarray::{ArrayView1, ArrayView2};
use serde::{Deserialize, Serialize};

/// A label at or above this counts as an active entry (active MAE).
pub const ACTIVE: f32 = 0.1;

/// The channels people judge a face by (ARKit names); `key_r` averages over those present.
pub const KEY_CHANNELS: [&str; 11] = [
    "jawOpen", "eyeBlinkLeft", "eyeBlinkRight", "mouthSmileLeft", "mouthSmileRight", "browInnerUp", "mouthFunnel",
    "mouthPucker", "eyeWideLeft", "eyeWideRight", "mouthClose",
];

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Scores {
    pub samples: usize,
    /// Mean absolute error over all entries.
    pub mae: f64,
    /// MAE of predicting 0 everywhere.
    pub zero_mae: f64,
    /// MAE of predicting the reference mean (the training labels' mean) everywhere.
    pub mean_mae: f64,
    /// `mae / min(zero_mae, mean_mae)`: the headline.
    pub ratio: f64,
    /// MAE over entries whose label is >= [`ACTIVE`] (None when there are none).
    pub active_mae: Option<f64>,
    /// Mean prediction where the label is exactly 0 (None when there are none).
    pub false_activation: Option<f64>,
    /// Mean per-channel Pearson r over channels where it is defined (labels and
    /// predictions both vary).
    pub mean_r: Option<f64>,
    /// The same over the [`KEY_CHANNELS`] present.
    pub key_r: Option<f64>,
    /// Per channel, in topology order.
    pub per_channel_mae: Vec<f64>,
    pub per_channel_r: Vec<Option<f64>>,
}

/// Pearson correlation of two equally long series; None when either is constant.
pub fn pearson(a: impl Iterator<Item = f64> + Clone, b: impl Iterator<Item = f64> + Clone) -> Option<f64> {
    let n = a.clone().count();
    if n < 2 {
        return None;
    }
    let (ma, mb) = (a.clone().sum::<f64>() / n as f64, b.clone().sum::<f64>() / n as f64);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.zip(b) {
        let (dx, dy) = (x - ma, y - mb);
        sab += dx * dy;
        saa += dx * dx;
        sbb += dy * dy;
    }
    let d = (saa * sbb).sqrt();
    if !(d > 1e-12) {
        return None;
    }
    Some((sab / d).clamp(-1.0, 1.0))
}

fn mean_of(v: impl Iterator<Item = f64>) -> Option<f64> {
    let (mut s, mut n) = (0.0, 0usize);
    for x in v {
        s += x;
        n += 1;
    }
    if n == 0 { None } else { Some(s / n as f64) }
}

/// Scores `pred` (samples x channels) against `labels`; `reference_mean` is the mean
/// predictor's value per channel (the training labels' mean); `names` are the channels'.
pub fn score(pred: ArrayView2<f32>, labels: ArrayView2<f32>, reference_mean: ArrayView1<f32>, names: &[String]) -> Scores {
    assert_eq!(pred.dim(), labels.dim(), "predictions and labels differ in shape");
    assert_eq!(labels.ncols(), reference_mean.len());
    assert_eq!(labels.ncols(), names.len());
    let (n, c) = labels.dim();
    if n == 0 || c == 0 {
        let nan = f64::NAN;
        return Scores { samples: n, mae: nan, zero_mae: nan, mean_mae: nan, ratio: nan, per_channel_mae: vec![nan; c], per_channel_r: vec![None; c], ..Default::default() };
    }
    let entries = (n * c) as f64;
    let (mut err, mut zero, mut meanp) = (0.0, 0.0, 0.0);
    let (mut act_err, mut act_n, mut false_sum, mut false_n) = (0.0, 0usize, 0.0, 0usize);
    for ((p, y), m) in pred.iter().zip(labels.iter()).zip(reference_mean.iter().cycle()) {
        let (p, y, m) = (*p as f64, *y as f64, *m as f64);
        err += (p - y).abs();
        zero += y.abs();
        meanp += (m - y).abs();
        if y >= ACTIVE as f64 {
            act_err += (p - y).abs();
            act_n += 1;
        }
        if y == 0.0 {
            false_sum += p;
            false_n += 1;
        }
    }
    let per_channel_mae: Vec<f64> = (0..c).map(|j| pred.column(j).iter().zip(labels.column(j)).map(|(p, y)| (p - y).abs() as f64).sum::<f64>() / n as f64).collect();
    let per_channel_r: Vec<Option<f64>> = (0..c).map(|j| pearson(pred.column(j).iter().map(|&v| v as f64), labels.column(j).iter().map(|&v| v as f64))).collect();
    let (mae, zero_mae, mean_mae) = (err / entries, zero / entries, meanp / entries);
    let best = zero_mae.min(mean_mae);
    let key_r = mean_of(names.iter().zip(&per_channel_r).filter(|(name, _)| KEY_CHANNELS.contains(&name.as_str())).filter_map(|(_, r)| *r));
    Scores {
        samples: n,
        mae,
        zero_mae,
        mean_mae,
        ratio: if best > 0.0 { mae / best } else if mae == 0.0 { 0.0 } else { f64::INFINITY },
        active_mae: (act_n > 0).then(|| act_err / act_n as f64),
        false_activation: (false_n > 0).then(|| false_sum / false_n as f64),
        mean_r: mean_of(per_channel_r.iter().filter_map(|r| *r)),
        key_r,
        per_channel_mae,
        per_channel_r,
    }
}

impl Scores {
    /// Which trivial predictor the ratio is taken against.
    pub fn best_trivial(&self) -> &'static str {
        if self.zero_mae <= self.mean_mae { "zero" } else { "mean" }
    }

    /// One line a person can read: the headline first, then the rest.
    pub fn summary(&self) -> String {
        let o = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
        format!(
            "MAE {:.4} = {:.2} of {} (zero {:.4}, mean {:.4}); active MAE {}, false activation {}, mean r {}, key r {} ({} samples)",
            self.mae,
            self.ratio,
            self.best_trivial(),
            self.zero_mae,
            self.mean_mae,
            o(self.active_mae),
            o(self.false_activation),
            o(self.mean_r),
            o(self.key_r),
            self.samples
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::{array, Array1};

    fn names(n: usize) -> Vec<String> {
        ["jawOpen", "eyeBlinkLeft", "other"].iter().take(n).map(|s| s.to_string()).collect()
    }

    #[test]
    fn known_answers_on_a_tiny_dataset() {
        // 4 samples x 3 channels, sparse labels
        let y = array![[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.5, 0.0], [0.0, 0.0, 0.2]];
        let mean = Array1::from(vec![0.25f32, 0.125, 0.05]);
        // perfect predictions
        let s = score(y.view(), y.view(), mean.view(), &names(3));
        assert_eq!(s.mae, 0.0);
        assert!((s.zero_mae - 1.7 / 12.0).abs() < 1e-7, "zero {}", s.zero_mae);
        // mean predictor: |0.25-y| over jaw = 0.25*3 + 0.75; blink 0.125*3 + 0.375; other 0.05*3 + 0.15
        assert!((s.mean_mae - (1.5 + 0.75 + 0.3) / 12.0).abs() < 1e-7, "mean {}", s.mean_mae);
        assert_eq!(s.best_trivial(), "zero");
        assert_eq!(s.ratio, 0.0);
        assert_eq!(s.active_mae, Some(0.0));
        assert_eq!(s.false_activation, Some(0.0));
        assert!((s.mean_r.unwrap() - 1.0).abs() < 1e-9 && (s.key_r.unwrap() - 1.0).abs() < 1e-9);

        // the zero predictor scores exactly its own MAE: ratio 1, r undefined
        let z = ndarray::Array2::<f32>::zeros((4, 3));
        let s0 = score(z.view(), y.view(), mean.view(), &names(3));
        assert!((s0.ratio - 1.0).abs() < 1e-12);
        assert_eq!(s0.mean_r, None);
        assert!((s0.active_mae.unwrap() - (1.0 + 0.5 + 0.2) / 3.0).abs() < 1e-7);

        // a constant 0.1 everywhere: false activation 0.1, worse than zero
        let c = ndarray::Array2::<f32>::from_elem((4, 3), 0.1);
        let sc = score(c.view(), y.view(), mean.view(), &names(3));
        assert!((sc.false_activation.unwrap() - 0.1).abs() < 1e-7);
        assert!(sc.ratio > 1.0);

        // anti-correlated predictions on the jaw give r = -1 there
        let mut p = y.clone();
        p.column_mut(0).assign(&array![1.0f32, 0.0, 1.0, 1.0]);
        let sp = score(p.view(), y.view(), mean.view(), &names(3));
        assert!((sp.per_channel_r[0].unwrap() + 1.0).abs() < 1e-9);
        assert!((sp.key_r.unwrap() - 0.0).abs() < 1e-9, "key channels: jaw -1, blink +1");
        assert!(sp.summary().contains("of zero"));
    }

    #[test]
    fn empty_input_gives_nan_not_a_panic() {
        let y = ndarray::Array2::<f32>::zeros((0, 3));
        let s = score(y.view(), y.view(), Array1::zeros(3).view(), &names(3));
        assert!(s.mae.is_nan() && s.ratio.is_nan() && s.active_mae.is_none());
    }

    #[test]
    fn pearson_of_constant_series_is_undefined() {
        assert_eq!(pearson([1.0, 1.0, 1.0].into_iter(), [0.0, 1.0, 2.0].into_iter()), None);
        assert!((pearson([0.0, 1.0, 2.0].into_iter(), [0.0, 2.0, 4.0].into_iter()).unwrap() - 1.0).abs() < 1e-12);
    }
}
