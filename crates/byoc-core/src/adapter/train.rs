//! Training, evaluation and fine-tuning of adapters.
//!
//! Training is a stepping API: [`Trainer::step`] runs a few epochs and returns progress,
//! so an editor can drive it from its own loop and nothing ever calls back into it.
//! MSE loss, Adam with decoupled weight decay, minibatches, cosine learning-rate decay,
//! early stopping on validation MAE (the best epoch's weights are kept).

use std::time::Instant;

use ndarray::{Array1, Array2, ArrayView2, Axis};
use serde::{Deserialize, Serialize};

use super::{Activation, Adapter, AdapterMeta, Inputs, Metrics, Mlp, NormalizationKind, Normalizer, BASE_MODEL};
use crate::synth::dataset::{Dataset, Split};
use crate::synth::retarget::MotionError;
use crate::error::{Error, Result};
use crate::face::features::{FEATURE_LEN, MAX_FEATURE_MAGNITUDE};
use crate::util::rng::Rng;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Loss {
    /// Mean squared error (the paper's).
    Mse,
    /// Mean absolute error: the evaluation metric itself; on sparse labels it learns
    /// to output exact zeros where MSE hedges (compared in docs/experiments.md, made by
    /// `byoc experiments`).
    #[default]
    L1,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainConfig {
    #[serde(default)]
    pub loss: Loss,
    pub hidden: usize,
    /// Hidden layers of `hidden` units (1: the paper's model). Files that predate the field
    /// have one.
    #[serde(default = "one_layer")]
    pub hidden_layers: usize,
    pub activation: Activation,
    pub clamp: bool,
    pub normalization: NormalizationKind,
    /// Which feature blocks the model reads.
    #[serde(default)]
    pub inputs: Inputs,
    /// Head pose as three more inputs (see `Normalizer`).
    #[serde(default)]
    pub pose_inputs: bool,
    pub learning_rate: f32,
    pub weight_decay: f32,
    pub batch: usize,
    pub max_epochs: usize,
    /// Stop after this many epochs without a better validation MAE.
    pub patience: usize,
    pub seed: u64,
    /// Identity augmentation in score space: every training sample's blendshape scores are
    /// multiplied, channel by channel, by a fresh random gain in [e^-g, e^g] (the two
    /// sides of a pair share one), so the adapter cannot lean on how strongly MediaPipe
    /// happens to read this one character's shapes. 0 turns it off. Only where the scores are
    /// inputs (`Inputs::Scores`, `All`): with the default offsets there is nothing to scale.
    #[serde(default)]
    pub score_gain_jitter: f32,
    /// Weight of MediaPipe's own scores in the outputs that carry their ARKit names (see
    /// `Adapter::mix_prior`); 0 for the adapter alone. Applied when predicting, not learnt.
    /// Default 0.5: at run time the face is a real person's, whom MediaPipe reads as it
    /// was trained to, while the adapter's gains are learnt from renders. Measured with
    /// `make transfer` (eight ARKit faces, adapters trained with the face library, the
    /// prior swept with `--priors`), weights 0 / 0.25 / 0.5 / 0.75: rendered faces, own
    /// 0.62 / 0.68 / 0.78 / 0.90 and other 0.89 / 0.89 / 0.92 / 0.96 of the better trivial
    /// predictor; the captured take on its own head 0.96 / 0.89 / 0.86 / 0.87 (mean r
    /// 0.44 / 0.50 / 0.51 / 0.51), played on each character 0.78 / 0.82 / 0.90 / 1.01.
    /// Below 0.5 the real head reads worse; above it everything does.
    #[serde(default)]
    pub mediapipe_prior: f32,
    /// Train through the prior: the loss is taken on the mixed output, `(1 - w) * network +
    /// w * score`, so that the network learns what MediaPipe's score misses rather than the
    /// whole coefficient (the weight then means what it was trained at: other weights in
    /// `byoc eval --mediapipe-prior` read the network as it was not trained). Off by
    /// default; measured in the README ("Training through the prior"): with the face
    /// library and weight 0.75 it reads the captured take on its own head better (0.82,
    /// mean r 0.54, against 0.86 and 0.51 by default) and rendered faces worse (other
    /// 0.96 against 0.92).
    #[serde(default)]
    pub prior_in_loss: bool,
    /// Show each training sample, at random half of the time, as its left-right mirror
    /// image (`adapter::mirror`): the mirrored character making the mirrored expression.
    /// On by default; measured in the README ("Mirror images"). Files that predate the
    /// field were trained without.
    #[serde(default)]
    pub mirror: bool,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            loss: Loss::L1,
            hidden: 256,
            hidden_layers: 1,
            activation: Activation::LeakyRelu { slope: 0.01 },
            clamp: true,
            normalization: NormalizationKind::Pca { components: 160, whiten: false },
            inputs: Inputs::Offsets,
            pose_inputs: true,
            learning_rate: 2e-3,
            weight_decay: 1e-4,
            batch: 128,
            max_epochs: 120,
            patience: 15,
            seed: 1,
            score_gain_jitter: 0.7,
            mediapipe_prior: 0.5,
            prior_in_loss: false,
            mirror: true,
        }
    }
}

fn one_layer() -> usize {
    1
}

/// The most hidden layers an adapter may have.
pub const MAX_HIDDEN_LAYERS: usize = 4;

/// The widest hidden layer an adapter may have: far above what helps (256 is the
/// default), and small enough that the model's allocation can never take down a host
/// (4096 units x ~1500 inputs, about 25 MB).
pub const MAX_HIDDEN: usize = 4096;

impl TrainConfig {
    /// Refuses settings that are out of range, before anything is allocated for them.
    pub fn validate(&self) -> Result<()> {
        if !(1..=MAX_HIDDEN).contains(&self.hidden) {
            return Err(Error::invalid(format!("a hidden layer of {} units: it must have 1 to {MAX_HIDDEN}", self.hidden)));
        }
        if !(1..=MAX_HIDDEN_LAYERS).contains(&self.hidden_layers) {
            return Err(Error::invalid(format!("{} hidden layers: there must be 1 to {MAX_HIDDEN_LAYERS}", self.hidden_layers)));
        }
        // the layers after the first are hidden x hidden: no more weights in all than the
        // widest one-layer model has, whatever the depth
        let weights = (FEATURE_LEN + 3) * self.hidden + (self.hidden_layers - 1) * self.hidden * self.hidden;
        if weights > (FEATURE_LEN + 3) * MAX_HIDDEN {
            return Err(Error::invalid(format!("{} hidden layers of {} units: {weights} weights, more than the {} an adapter may have", self.hidden_layers, self.hidden, (FEATURE_LEN + 3) * MAX_HIDDEN)));
        }
        if let NormalizationKind::Pca { components, .. } = self.normalization {
            if components == 0 || components > FEATURE_LEN {
                return Err(Error::invalid(format!("{components} PCA components: there must be 1 to {FEATURE_LEN}")));
            }
        }
        let ok = self.batch > 0
            && self.max_epochs > 0
            && self.learning_rate > 0.0
            && self.learning_rate.is_finite()
            && self.weight_decay >= 0.0
            && (0.0..=3.0).contains(&self.score_gain_jitter)
            && (0.0..=1.0).contains(&self.mediapipe_prior)
            && match self.activation {
                Activation::LeakyRelu { slope } => (0.0..1.0).contains(&slope),
                Activation::Relu => true,
            };
        if ok { Ok(()) } else { Err(Error::invalid(format!("training settings out of range: {self:?}"))) }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Progress {
    pub epoch: usize,
    pub max_epochs: usize,
    pub train_loss: f64,
    pub val_mae: f64,
    pub best_val_mae: f64,
    pub done: bool,
}

/// Adam state for one parameter tensor.
struct AdamSlot {
    m: Array2<f32>,
    v: Array2<f32>,
}

impl AdamSlot {
    fn new(shape: (usize, usize)) -> AdamSlot {
        AdamSlot { m: Array2::zeros(shape), v: Array2::zeros(shape) }
    }
    #[allow(clippy::too_many_arguments)]
    fn update(&mut self, p: &mut [f32], g: &[f32], lr: f32, wd: f32, t: i32) {
        let (b1, b2, eps) = (0.9f32, 0.999f32, 1e-8f32);
        let (c1, c2) = (1.0 - b1.powi(t), 1.0 - b2.powi(t));
        let m = self.m.as_slice_mut().expect("contiguous");
        let v = self.v.as_slice_mut().expect("contiguous");
        for i in 0..p.len() {
            m[i] = b1 * m[i] + (1.0 - b1) * g[i];
            v[i] = b2 * v[i] + (1.0 - b2) * g[i] * g[i];
            p[i] -= lr * ((m[i] / c1) / ((v[i] / c2).sqrt() + eps) + wd * p[i]);
        }
    }
}

struct Optimizer {
    w1: AdamSlot,
    b1: AdamSlot,
    /// Per `Mlp::mid` layer: its weights' and its biases'.
    mid: Vec<(AdamSlot, AdamSlot)>,
    w2: AdamSlot,
    b2: AdamSlot,
    t: i32,
}

impl Optimizer {
    fn new(m: &Mlp) -> Optimizer {
        Optimizer {
            w1: AdamSlot::new(m.w1.dim()),
            b1: AdamSlot::new((1, m.b1.len())),
            mid: m.mid.iter().map(|l| (AdamSlot::new(l.w.dim()), AdamSlot::new((1, l.b.len())))).collect(),
            w2: AdamSlot::new(m.w2.dim()),
            b2: AdamSlot::new((1, m.b2.len())),
            t: 0,
        }
    }
}

/// The gradients of a batch's loss with respect to each parameter of an [`Mlp`].
struct Gradients {
    w1: Array2<f32>,
    b1: Array1<f32>,
    /// Per `Mlp::mid` layer: (weights, biases).
    mid: Vec<(Array2<f32>, Array1<f32>)>,
    w2: Array2<f32>,
    b2: Array1<f32>,
}

/// A batch's loss (mean over its entries; entries where `mask` is 0 count as exact) and
/// its gradients. The clamp to [0, 1] is passed straight through: a clamped output still
/// learns toward its label. With `prior = (s per row and output, a per output)` the loss
/// is that of the output after the MediaPipe prior, `(1 - a) * network + a * s`.
fn loss_and_gradients(m: &Mlp, x: ArrayView2<f32>, y: ArrayView2<f32>, mask: Option<ArrayView2<f32>>, loss_kind: Loss, prior: Option<(ArrayView2<f32>, &[f32])>) -> (f64, Gradients) {
    let f = m.forward(x);
    let b = x.nrows() as f32;
    let n_out = y.ncols() as f32;
    let mut d = if m.clamp { f.out.mapv(|v| v.clamp(0.0, 1.0)) } else { f.out.clone() };
    if let Some((s, a)) = prior {
        for ((i, j), v) in d.indexed_iter_mut() {
            *v = (1.0 - a[j]) * *v + a[j] * s[[i, j]];
        }
    }
    d -= &y;
    if let Some(mk) = mask {
        d *= &mk;
    }
    let loss = match loss_kind {
        Loss::Mse => {
            let l = d.iter().map(|v| (*v as f64) * (*v as f64)).sum::<f64>() / (b * n_out) as f64;
            d.mapv_inplace(|v| 2.0 * v / (b * n_out));
            l
        }
        Loss::L1 => {
            let l = d.iter().map(|v| v.abs() as f64).sum::<f64>() / (b * n_out) as f64;
            d.mapv_inplace(|v| if v > 0.0 { 1.0 } else if v < 0.0 { -1.0 } else { 0.0 } / (b * n_out));
            l
        }
    };
    if let Some((_, a)) = prior {
        // the prior can make a label unreachable (the score alone exceeds it): no push
        // on a clamped output further out of [0, 1], or it runs away
        for ((i, j), v) in d.indexed_iter_mut() {
            let raw = f.out[[i, j]];
            *v = if m.clamp && ((raw < 0.0 && *v > 0.0) || (raw > 1.0 && *v < 0.0)) { 0.0 } else { *v * (1.0 - a[j]) };
        }
    }
    let last = f.hidden.len() - 1;
    let w2 = f.hidden[last].t().dot(&d);
    let b2 = d.sum_axis(Axis(0));
    let mut dh = d.dot(&m.w2.t());
    let act = m.activation;
    // back through the mid layers, last first: dh is the loss's gradient at hidden layer l
    let mut mid = Vec::with_capacity(m.mid.len());
    for l in (1..=last).rev() {
        ndarray::Zip::from(&mut dh).and(&f.pre[l]).for_each(|g, &p| *g *= act.derivative(p));
        mid.push((f.hidden[l - 1].t().dot(&dh), dh.sum_axis(Axis(0))));
        dh = dh.dot(&m.mid[l - 1].w.t());
    }
    mid.reverse();
    ndarray::Zip::from(&mut dh).and(&f.pre[0]).for_each(|g, &p| *g *= act.derivative(p));
    let w1 = x.t().dot(&dh);
    let b1 = dh.sum_axis(Axis(0));
    (loss, Gradients { w1, b1, mid, w2, b2 })
}

/// One minibatch step: forward, the loss's gradient (see [`loss_and_gradients`]),
/// backward, Adam. `mask` (per output) weights the loss; returns the batch loss.
#[allow(clippy::too_many_arguments)]
fn sgd_step(m: &mut Mlp, opt: &mut Optimizer, x: ArrayView2<f32>, y: ArrayView2<f32>, mask: Option<ArrayView2<f32>>, loss_kind: Loss, lr: f32, wd: f32, prior: Option<(ArrayView2<f32>, &[f32])>) -> f64 {
    let (loss, g) = loss_and_gradients(m, x, y, mask, loss_kind, prior);
    opt.t += 1;
    let t = opt.t;
    opt.w1.update(m.w1.as_slice_mut().expect("contiguous"), g.w1.as_slice().expect("contiguous"), lr, wd, t);
    opt.b1.update(m.b1.as_slice_mut().expect("contiguous"), g.b1.as_slice().expect("contiguous"), lr, 0.0, t);
    for ((layer, (sw, sb)), (gw, gb)) in m.mid.iter_mut().zip(&mut opt.mid).zip(&g.mid) {
        sw.update(layer.w.as_slice_mut().expect("contiguous"), gw.as_slice().expect("contiguous"), lr, wd, t);
        sb.update(layer.b.as_slice_mut().expect("contiguous"), gb.as_slice().expect("contiguous"), lr, 0.0, t);
    }
    opt.w2.update(m.w2.as_slice_mut().expect("contiguous"), g.w2.as_slice().expect("contiguous"), lr, wd, t);
    opt.b2.update(m.b2.as_slice_mut().expect("contiguous"), g.b2.as_slice().expect("contiguous"), lr, 0.0, t);
    loss
}

/// Rows of one split as matrices.
#[derive(Clone)]
pub struct SplitArrays {
    pub x: Array2<f32>,
    pub pose: Array2<f32>,
    pub y: Array2<f32>,
}

pub fn split_arrays(d: &Dataset, split: Split) -> SplitArrays {
    let rows = d.rows(split);
    let n_out = d.n_outputs();
    let mut x = Array2::<f32>::zeros((rows.len(), FEATURE_LEN));
    let mut pose = Array2::<f32>::zeros((rows.len(), 3));
    let mut y = Array2::<f32>::zeros((rows.len(), n_out));
    for (k, &i) in rows.iter().enumerate() {
        x.row_mut(k).assign(&ndarray::ArrayView1::from(d.feature_row(i)));
        pose.row_mut(k).assign(&ndarray::ArrayView1::from(&d.pose[i * 3..i * 3 + 3]));
        y.row_mut(k).assign(&ndarray::ArrayView1::from(d.label_row(i)));
    }
    SplitArrays { x, pose, y }
}

fn mae(pred: &Array2<f32>, y: &Array2<f32>) -> (f64, Vec<f64>) {
    if y.nrows() == 0 {
        return (f64::NAN, vec![f64::NAN; y.ncols()]);
    }
    let per: Vec<f64> = (0..y.ncols())
        .map(|j| pred.column(j).iter().zip(y.column(j)).map(|(a, b)| (a - b).abs() as f64).sum::<f64>() / y.nrows() as f64)
        .collect();
    (per.iter().sum::<f64>() / per.len() as f64, per)
}


pub struct Trainer {
    config: TrainConfig,
    meta: AdapterMeta,
    normalizer: Normalizer,
    mlp: Mlp,
    best: Mlp,
    opt: Optimizer,
    /// The training split as rendered and, with `mirror`, as its mirror image.
    train: Vec<TrainView>,
    x_val: Array2<f32>,
    y_val: Array2<f32>,
    /// The test split and the training labels' mean: what `finish` scores the adapter on
    /// (so that the trainer needs no copy of the dataset).
    test: SplitArrays,
    train_mean: Array1<f32>,
    epoch: usize,
    best_val: f64,
    since_best: usize,
    rng: Rng,
    started: Instant,
    last: Progress,
    /// With `prior_in_loss`: the prior's weight per output and its part of every validation
    /// output (the training views hold theirs).
    prior: Option<PriorPart>,
}

/// One view of the training split, as the network sees it: normalised inputs, labels, the
/// prior's part of each output (with `prior_in_loss`) and, for gain jitter, the features
/// and poses before normalisation.
struct TrainView {
    x: Array2<f32>,
    y: Array2<f32>,
    prior: Option<Array2<f32>>,
    raw: Option<(Array2<f32>, Array2<f32>)>,
    /// Per output, 0 where this view's labels are not known (`Mirror::mask`).
    known: Option<Array1<f32>>,
}

/// A minibatch (see `Trainer::batch`).
struct Batch {
    x: Array2<f32>,
    y: Array2<f32>,
    prior: Option<Array2<f32>>,
    /// 0 where a label is not known (`Mirror::mask`), when any is not.
    known: Option<Array2<f32>>,
}

/// The mirror image of the training split as a view, made a block of rows at a time so
/// that no mirrored copy of the whole split is held (but with `keep_raw`, for gain jitter).
fn mirrored_view(m: &super::mirror::Mirror, s: &SplitArrays, normalizer: &Normalizer, prior: Option<&PriorPart>, keep_raw: bool) -> TrainView {
    const ROWS: usize = 1024;
    let n = s.x.nrows();
    let parts: Vec<TrainView> = (0..n)
        .step_by(ROWS)
        .map(|start| {
            let rows = ndarray::s![start..(start + ROWS).min(n), ..];
            let part = m.split(&SplitArrays { x: s.x.slice(rows).to_owned(), pose: s.pose.slice(rows).to_owned(), y: s.y.slice(rows).to_owned() });
            TrainView { x: normalizer.apply(part.x.view(), part.pose.view()), prior: prior.map(|p| p.scores(&part.x)), raw: keep_raw.then_some((part.x, part.pose)), y: part.y, known: None }
        })
        .collect();
    let join = |pick: &dyn Fn(&TrainView) -> ArrayView2<f32>| ndarray::concatenate(Axis(0), &parts.iter().map(pick).collect::<Vec<_>>()).expect("blocks of one width");
    TrainView {
        x: join(&|t| t.x.view()),
        y: join(&|t| t.y.view()),
        prior: prior.map(|_| join(&|t| t.prior.as_ref().expect("with the prior").view())),
        raw: keep_raw.then(|| (join(&|t| t.raw.as_ref().expect("kept").0.view()), join(&|t| t.raw.as_ref().expect("kept").1.view()))),
        known: m.mask().map(Array1::from),
    }
}

/// What the MediaPipe prior mixes into the outputs of a split: `(1 - weight) * network +
/// weight * score`, per row and output (MediaPipe's score where one has the output's
/// name, else 0).
struct PriorPart {
    val: Array2<f32>,
    weight: Vec<f32>,
    /// Per output, the scores it mixes in (see `prior_map`).
    map: Vec<super::PriorTerms>,
}

impl PriorPart {
    fn new(topology: &[String], weight: f32, val: &Array2<f32>) -> PriorPart {
        let map = super::prior_map(topology, None);
        let mut p = PriorPart { val: Array2::zeros((0, 0)), weight: map.iter().map(|t| if t.is_empty() { 0.0 } else { weight }).collect(), map };
        p.val = p.scores(val);
        p
    }

    /// The prior's part of each row of these (raw) features.
    fn scores(&self, x: &Array2<f32>) -> Array2<f32> {
        Array2::from_shape_fn((x.nrows(), self.map.len()), |(i, j)| super::prior_score(x.row(i).as_slice().expect("contiguous"), &self.map[j]))
    }

    fn mix(&self, pred: &mut Array2<f32>, scores: &Array2<f32>) {
        for ((i, j), v) in pred.indexed_iter_mut() {
            *v = (1.0 - self.weight[j]) * *v + self.weight[j] * scores[[i, j]];
        }
    }
}

impl Trainer {
    /// Fits the normalisation on the training split and sets up the model.
    pub fn new(d: &Dataset, config: TrainConfig) -> Result<Trainer> {
        config.validate()?;
        let (tr, va) = (split_arrays(d, Split::Train), split_arrays(d, Split::Val));
        if tr.x.nrows() < 10 || va.x.nrows() == 0 {
            return Err(Error::invalid(format!("too little data: {} training and {} validation samples with a face", tr.x.nrows(), va.x.nrows())));
        }
        // the limit `Dataset::load` keeps: one absurd (even finite) value spoils the
        // normalisation and the gradients, and the adapter would predict nothing finite
        for (a, what) in [(&tr.x, "features"), (&tr.pose, "poses"), (&va.x, "features"), (&va.pose, "poses")] {
            if let Some(v) = a.iter().find(|v| !v.is_finite() || v.abs() > MAX_FEATURE_MAGNITUDE) {
                return Err(Error::invalid(format!("the dataset's {what} hold {v}: values must be finite and within ±{MAX_FEATURE_MAGNITUDE}")));
            }
        }
        if let Some(v) = tr.y.iter().chain(va.y.iter()).find(|v| !v.is_finite()) {
            return Err(Error::invalid(format!("the dataset's coefficients hold {v}: they must be finite")));
        }
        let started = Instant::now();
        let mut tr = tr;
        let mirror = config.mirror.then(|| super::mirror::Mirror::new(d.manifest.sides()));
        let normalizer = match &mirror {
            None => Normalizer::fit(tr.x.view(), config.normalization, config.inputs, config.pose_inputs, config.seed)?,
            Some(m) => {
                // fitted on the split as training shows it, each row as rendered or mirrored
                // (a PCA fitted on the renders alone keeps only the directions their sides
                // move in); mirrored in place and back, which is exact, so no copy is made
                let mut pick = Rng::new(config.seed ^ 0x3177);
                let flipped: Vec<usize> = (0..tr.x.nrows()).filter(|_| pick.f32() < 0.5).collect();
                let flip = |x: &mut Array2<f32>| flipped.iter().for_each(|&i| m.features(x.row_mut(i).as_slice_mut().expect("contiguous")));
                flip(&mut tr.x);
                let fitted = Normalizer::fit(tr.x.view(), config.normalization, config.inputs, config.pose_inputs, config.seed);
                flip(&mut tr.x);
                fitted?
            }
        };
        let x_val = normalizer.apply(va.x.view(), va.pose.view());
        let prior = (config.prior_in_loss && config.mediapipe_prior > 0.0).then(|| PriorPart::new(&d.manifest.topology, config.mediapipe_prior, &va.x));
        // the gains scale MediaPipe's scores: with the offsets alone as inputs there is
        // nothing for them to change, and normalising every batch again would double the time
        let jitter = config.score_gain_jitter > 0.0 && config.inputs != Inputs::Offsets;
        let train_mean = tr.y.mean_axis(Axis(0)).unwrap_or_else(|| Array1::zeros(d.n_outputs()));
        let mirrored = mirror.as_ref().map(|m| mirrored_view(m, &tr, &normalizer, prior.as_ref(), jitter));
        let rendered = TrainView {
            x: normalizer.apply(tr.x.view(), tr.pose.view()),
            prior: prior.as_ref().map(|p| p.scores(&tr.x)),
            raw: jitter.then_some((tr.x, tr.pose)),
            y: tr.y,
            known: None,
        };
        let train: Vec<TrainView> = std::iter::once(rendered).chain(mirrored).collect();
        let y_val = va.y;
        let test = split_arrays(d, Split::Test);
        let mlp = Mlp::new(normalizer.output_len(), config.hidden, config.hidden_layers, d.n_outputs(), config.activation, config.clamp, config.seed);
        let meta = AdapterMeta {
            character: d.manifest.character.clone(),
            topology: d.manifest.topology.clone(),
            feature_version: d.manifest.feature_version,
            feature_len: d.manifest.feature_len,
            reference: d.manifest.reference.clone(),
            base_model: BASE_MODEL.to_string(),
            training: config.clone(),
            metrics: Metrics::default(),
            finetunes: Vec::new(),
            prior_weights: Vec::new(),
            prior_terms: None,
        };
        let opt = Optimizer::new(&mlp);
        Ok(Trainer {
            rng: Rng::new(config.seed ^ 0xada),
            last: Progress { epoch: 0, max_epochs: config.max_epochs, train_loss: f64::NAN, val_mae: f64::NAN, best_val_mae: f64::INFINITY, done: false },
            best: mlp.clone(),
            config,
            meta,
            normalizer,
            mlp,
            opt,
            train,
            x_val,
            y_val,
            test,
            train_mean,
            epoch: 0,
            best_val: f64::INFINITY,
            since_best: 0,
            started,
            prior,
        })
    }

    /// Trains on `own` and the `companions` (other faces' renders of the same topology,
    /// e.g. from the face library) together, and scores on `own`'s test split beside
    /// `own`'s trivial predictors: the figures say how the adapter reads its character.
    pub fn with_companions(own: &Dataset, companions: &[Dataset], config: TrainConfig) -> Result<Trainer> {
        if companions.is_empty() {
            return Trainer::new(own, config);
        }
        let parts: Vec<&Dataset> = std::iter::once(own).chain(companions).collect();
        let mut t = Trainer::new(&crate::synth::dataset::pooled(&parts)?, config)?;
        t.test = split_arrays(own, Split::Test);
        t.train_mean = split_arrays(own, Split::Train).y.mean_axis(Axis(0)).unwrap_or_else(|| Array1::zeros(own.n_outputs()));
        Ok(t)
    }

    /// Runs up to `epochs` more epochs (fewer when training ends) and reports.
    pub fn step(&mut self, epochs: usize) -> Progress {
        for _ in 0..epochs {
            if self.last.done {
                break;
            }
            let n = self.train[0].x.nrows();
            let mut order: Vec<usize> = (0..n).collect();
            self.rng.shuffle(&mut order);
            // cosine decay to 5% of the initial rate over max_epochs
            let t = self.epoch as f32 / self.config.max_epochs as f32;
            let lr = self.config.learning_rate * (0.05 + 0.95 * 0.5 * (1.0 + (std::f32::consts::PI * t).cos()));
            let mut total = 0.0;
            let mut batches = 0;
            for chunk in order.chunks(self.config.batch) {
                let b = self.batch(chunk);
                let prior = self.prior.as_ref().zip(b.prior.as_ref()).map(|(p, s)| (s.view(), p.weight.as_slice()));
                total += sgd_step(&mut self.mlp, &mut self.opt, b.x.view(), b.y.view(), b.known.as_ref().map(|k| k.view()), self.config.loss, lr, self.config.weight_decay * lr / self.config.learning_rate, prior);
                batches += 1;
            }
            self.epoch += 1;
            let mut pred = self.mlp.predict(self.x_val.view());
            if let Some(p) = &self.prior {
                p.mix(&mut pred, &p.val);
            }
            let val = mae(&pred, &self.y_val).0;
            if !self.mlp.is_finite() || !val.is_finite() {
                // diverged: keep the best weights and stop
                self.last.done = true;
                break;
            }
            if val < self.best_val - 1e-6 {
                self.best_val = val;
                self.best = self.mlp.clone();
                self.since_best = 0;
            } else {
                self.since_best += 1;
            }
            self.last = Progress {
                epoch: self.epoch,
                max_epochs: self.config.max_epochs,
                train_loss: total / batches.max(1) as f64,
                val_mae: val,
                best_val_mae: self.best_val,
                done: self.epoch >= self.config.max_epochs || self.since_best >= self.config.patience,
            };
        }
        self.last.clone()
    }

    /// A minibatch: inputs, labels, the prior's part and which labels are known. With
    /// mirror images each row comes from either view at random; with gain jitter each
    /// row's scores are scaled by random per-channel gains (the two sides of a pair share
    /// one) before it is normalised.
    fn batch(&mut self, rows: &[usize]) -> Batch {
        use crate::face::features::SHAPE_LEN;
        let two = self.train.len() > 1;
        let views: Vec<usize> = rows.iter().map(|_| usize::from(two && self.rng.f32() < 0.5)).collect();
        let gather = |part: &dyn Fn(&TrainView) -> &Array2<f32>| -> Array2<f32> {
            let mut out = Array2::zeros((rows.len(), part(&self.train[0]).ncols()));
            for (i, (&r, &v)) in rows.iter().zip(&views).enumerate() {
                out.row_mut(i).assign(&part(&self.train[v]).row(r));
            }
            out
        };
        let y = gather(&|t| &t.y);
        let prior = self.prior.is_some().then(|| gather(&|t| t.prior.as_ref().expect("with the prior")));
        let known = self.train.iter().any(|t| t.known.is_some()).then(|| {
            let mut k = Array2::ones(y.raw_dim());
            for (mut row, &v) in k.rows_mut().into_iter().zip(&views) {
                if let Some(m) = &self.train[v].known {
                    row.assign(m);
                }
            }
            k
        });
        if self.train[0].raw.is_none() {
            return Batch { x: gather(&|t| &t.x), y, prior, known };
        }
        let mut x = gather(&|t| &t.raw.as_ref().expect("with jitter").0);
        let pose = gather(&|t| &t.raw.as_ref().expect("with jitter").1);
        let g = self.config.score_gain_jitter;
        let mirror = crate::face::blendshapes::mirror_channels();
        let mut gains = vec![1.0f32; crate::face::blendshapes::NUM_SCORES];
        for mut row in x.rows_mut() {
            for k in 0..gains.len() {
                if mirror[k] >= k {
                    gains[k] = self.rng.range(-g, g).exp();
                    gains[mirror[k]] = gains[k];
                }
            }
            for (k, gain) in gains.iter().enumerate() {
                row[SHAPE_LEN + k] *= gain;
            }
        }
        Batch { x: self.normalizer.apply(x.view(), pose.view()), y, prior, known }
    }

    /// The adapter with the best validation figure, scored on the dataset's test split.
    pub fn finish(self) -> Result<Adapter> {
        let seconds = self.started.elapsed().as_secs_f64();
        let prior_map = super::prior_map(&self.meta.topology, None);
        // never hand out an adapter that cannot predict: finite weights, and finite
        // network outputs on the samples it was trained on (the prior mixes in scores the
        // dataset's check already found finite)
        let finite = self.best.is_finite() && self.best.predict(self.train[0].x.view()).iter().all(|v| v.is_finite());
        let mut a = Adapter { meta: self.meta, normalizer: self.normalizer, mlp: self.best, prior_map };
        if !finite {
            return Err(Error::invalid("training gave an adapter whose predictions are not finite numbers (refused: check the dataset for extreme values)"));
        }
        let mut m = score_split(&a, &self.test, &self.train_mean);
        // before the first epoch there is no validation figure: unknown, not infinite
        m.val_mae = if self.best_val.is_finite() { self.best_val } else { f64::NAN };
        m.epochs = self.epoch;
        m.train_seconds = seconds;
        a.meta.metrics = m;
        Ok(a)
    }
}

/// Whether `a` can be tested on `d`: the same topology and feature layout.
fn check_testable(a: &Adapter, d: &Dataset) -> Result<()> {
    if d.manifest.topology != a.meta.topology {
        return Err(Error::invalid(format!("dataset topology ({} blendshapes of {}) differs from the adapter's ({} of {})", d.n_outputs(), d.manifest.character, a.outputs(), a.meta.character)));
    }
    a.check_features(d.manifest.feature_version, &d.manifest.reference)
}

/// Test-split figures of an adapter on a dataset of the same topology.
pub fn evaluate(a: &Adapter, d: &Dataset) -> Result<Metrics> {
    check_testable(a, d)?;
    let y_train = split_arrays(d, Split::Train).y;
    let mean = y_train.mean_axis(Axis(0)).unwrap_or_else(|| Array1::zeros(d.n_outputs()));
    Ok(score_split(a, &split_arrays(d, Split::Test), &mean))
}

/// What [`evaluate`] scores, sample by sample: the labels of the dataset's test split and
/// the adapter's predictions of them (rows: test samples in dataset order; columns: the
/// topology's blendshapes).
pub fn test_predictions(a: &Adapter, d: &Dataset) -> Result<(Array2<f32>, Array2<f32>)> {
    check_testable(a, d)?;
    let split = split_arrays(d, Split::Test);
    let pred = a.predict_batch(split.x.view(), split.pose.view());
    Ok((split.y, pred))
}

/// An adapter tested on another face's renders, whatever that face's blendshapes are
/// named: `face`'s labels are read under the adapter's character's blendshapes by what they
/// do to the face (`synth::retarget`, with the motions `own`, a dataset of that character,
/// records), scored like [`evaluate`]; and how far the character's landmarks are from the
/// face's motion under the weights read ([`MotionError`]), which needs no labels of the
/// character at all. Both datasets must record their motions (`byoc dataset` does).
pub fn evaluate_across(a: &Adapter, face: &Dataset, own: &Dataset) -> Result<(Metrics, MotionError)> {
    let unmeasured = |d: &Dataset| Error::invalid(format!("the dataset of {} records no blendshape motions: make it again with `byoc dataset`", d.manifest.character));
    let basis = crate::synth::library::Basis::Mesh;
    let (from, to) = (&basis.motions(face).ok_or_else(|| unmeasured(face))?, &basis.motions(own).ok_or_else(|| unmeasured(own))?);
    if own.manifest.topology != a.meta.topology {
        return Err(Error::invalid(format!("{} is not a dataset of the adapter's character ({})", own.manifest.character, a.meta.character)));
    }
    let map = crate::synth::retarget::Retarget::between(from, to);
    let read = crate::synth::library::retarget_with(face, own, &map);
    let metrics = evaluate(a, &read)?;
    let test = split_arrays(face, Split::Test);
    let pred = a.predict_batch(test.x.view(), test.pose.view());
    let rows = |m: &Array2<f32>| m.rows().into_iter().map(|r| r.to_vec()).collect::<Vec<_>>();
    Ok((metrics, MotionError::measure(&rows(&pred), &rows(&test.y), from, to, &map)))
}

/// The figures of an adapter on one split, beside the trivial predictors (0, and `mean`).
fn score_split(a: &Adapter, split: &SplitArrays, mean: &Array1<f32>) -> Metrics {
    let pred = a.predict_batch(split.x.view(), split.pose.view());
    Metrics::from_scores(&super::metrics::score(pred.view(), split.y.view(), mean.view(), &a.meta.topology))
}

/// The peer with no adapter at all, on a dataset's test split: MediaPipe's blendshape
/// scores (relative to the rest pose, clamped at 0) mapped onto the topology by ARKit name;
/// channels with no such name predict 0.
pub fn mediapipe_peer(d: &Dataset) -> Metrics {
    use crate::face::features::SHAPE_LEN;
    let te = split_arrays(d, Split::Test);
    let mean = split_arrays(d, Split::Train).y.mean_axis(Axis(0)).unwrap_or_else(|| Array1::zeros(d.n_outputs()));
    let map = super::prior_by_name(&d.manifest.topology);
    let pred = Array2::from_shape_fn(te.y.dim(), |(i, j)| map[j].map_or(0.0, |k| te.x[[i, SHAPE_LEN + k]].max(0.0)));
    Metrics::from_scores(&super::metrics::score(pred.view(), te.y.view(), mean.view(), &d.manifest.topology))
}

impl Metrics {
    pub fn from_scores(s: &super::metrics::Scores) -> Metrics {
        Metrics {
            test_mae: s.mae,
            baseline_mae: s.mean_mae,
            zero_mae: s.zero_mae,
            ratio: s.ratio,
            active_mae: s.active_mae,
            false_activation: s.false_activation,
            mean_r: s.mean_r,
            key_r: s.key_r,
            per_blendshape: s.per_channel_mae.clone(),
            per_blendshape_r: s.per_channel_r.clone(),
            test_samples: s.samples,
            ..Default::default()
        }
    }

    /// The figures as one line (headline first).
    pub fn summary(&self) -> String {
        let o = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
        let best = if self.zero_mae <= self.baseline_mae { "zero" } else { "mean" };
        format!(
            "MAE {:.4} = {:.2} of {best} (zero {:.4}, mean {:.4}); active MAE {}, false activation {}, mean r {}, key r {}",
            self.test_mae, self.ratio, self.zero_mae, self.baseline_mae, o(self.active_mae), o(self.false_activation), o(self.mean_r), o(self.key_r)
        )
    }
}

/// Ridge regression on the same normalised inputs, with λ picked on the validation
/// split: the linear baseline reported beside the MLP.
pub fn ridge_test_mae(d: &Dataset, normalization: NormalizationKind, inputs: Inputs, pose_inputs: bool, seed: u64) -> Result<f64> {
    let (tr, va, te) = (split_arrays(d, Split::Train), split_arrays(d, Split::Val), split_arrays(d, Split::Test));
    let norm = Normalizer::fit(tr.x.view(), normalization, inputs, pose_inputs, seed)?;
    let (z, zv, zt) = (norm.apply(tr.x.view(), tr.pose.view()), norm.apply(va.x.view(), va.pose.view()), norm.apply(te.x.view(), te.pose.view()));
    let (y, yv, yt) = (tr.y, va.y, te.y);
    let ym = y.mean_axis(Axis(0)).expect("rows");
    let yc = (&y - &ym).mapv(|v| v as f64);
    let zd = z.mapv(|v| v as f64);
    let gram = zd.t().dot(&zd);
    let rhs = zd.t().dot(&yc);
    let predict = |w: &Array2<f64>, zz: &Array2<f32>| -> Array2<f32> { (zz.mapv(|v| v as f64).dot(w).mapv(|v| v as f32) + &ym).mapv(|v| v.clamp(0.0, 1.0)) };
    let mut best = (f64::INFINITY, None);
    for lambda in [1e-1, 1.0, 10.0, 100.0, 1000.0] {
        let w = crate::util::linalg::cholesky_solve(&gram, lambda * z.nrows() as f64 / 1000.0, &rhs).ok_or_else(|| Error::invalid("ridge: singular system"))?;
        let v = mae(&predict(&w, &zv), &yv).0;
        if v < best.0 {
            best = (v, Some(w));
        }
    }
    Ok(mae(&predict(&best.1.expect("one lambda"), &zt), &yt).0)
}

/// One user correction: a frame's features and head pose, and the coefficients the user
/// wants there. `adjusted` marks the blendshapes the user actually changed (empty: all).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FeedbackSample {
    pub features: Vec<f32>,
    #[serde(default)]
    pub pose: [f32; 3],
    pub coefficients: Vec<f32>,
    #[serde(default)]
    pub adjusted: Vec<usize>,
}

impl FeedbackSample {
    /// Refuses a sample that cannot be for `outputs` blendshapes or holds non-finite values.
    pub fn check(&self, outputs: usize) -> Result<()> {
        if self.coefficients.len() != outputs {
            return Err(Error::invalid(format!("{} coefficients for {outputs} blendshapes", self.coefficients.len())));
        }
        if self.features.iter().chain(&self.coefficients).chain(&self.pose).any(|v| !v.is_finite()) {
            return Err(Error::invalid("feedback values must be finite numbers"));
        }
        if self.features.iter().chain(&self.pose).any(|v| v.abs() > MAX_FEATURE_MAGNITUDE) {
            return Err(Error::invalid(format!("feedback features and pose must lie within ±{MAX_FEATURE_MAGNITUDE}")));
        }
        if let Some(b) = self.adjusted.iter().find(|&&b| b >= outputs) {
            return Err(Error::invalid(format!("adjusted blendshape {b} is out of range")));
        }
        Ok(())
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FinetuneConfig {
    pub epochs: usize,
    pub learning_rate: f32,
    pub batch: usize,
    /// Rehearsal samples from the original training data per feedback sample.
    pub rehearsal_ratio: usize,
    pub seed: u64,
}

impl Default for FinetuneConfig {
    fn default() -> Self {
        FinetuneConfig { epochs: 40, learning_rate: 3e-4, batch: 32, rehearsal_ratio: 10, seed: 7 }
    }
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct FinetuneReport {
    pub feedback_samples: usize,
    pub adjusted_blendshapes: Vec<String>,
    pub rehearsal_samples: usize,
    pub epochs: usize,
    #[serde(with = "super::figure")]
    pub final_loss: f64,
}

/// Fine-tunes from user feedback, rehearsing on the original data so the adapter does
/// not forget: rehearsal rows keep their labels on every blendshape the user never
/// adjusted, and count for nothing on the adjusted ones (there the user's preference
/// wins). The normalisation stays as trained. All or nothing: on an error the adapter is
/// exactly as it was.
pub fn finetune(a: &mut Adapter, feedback: &[FeedbackSample], rehearsal: Option<&Dataset>, cfg: &FinetuneConfig) -> Result<FinetuneReport> {
    if feedback.is_empty() {
        return Err(Error::invalid("fine-tuning needs at least one feedback sample"));
    }
    if cfg.epochs == 0 || cfg.batch == 0 || !(cfg.learning_rate > 0.0) {
        return Err(Error::invalid("fine-tuning settings out of range"));
    }
    let n_out = a.outputs();
    for (i, f) in feedback.iter().enumerate() {
        if f.features.len() != a.meta.feature_len {
            return Err(Error::invalid(format!("feedback sample {i}: {} features, expected {}", f.features.len(), a.meta.feature_len)));
        }
        f.check(n_out).map_err(|e| Error::invalid(format!("feedback sample {i}: {e}")))?;
    }
    let mut adjusted = vec![false; n_out];
    for f in feedback {
        if f.adjusted.is_empty() {
            adjusted.iter_mut().for_each(|x| *x = true);
        }
        for &j in &f.adjusted {
            adjusted[j] = true;
        }
    }
    let k = a.normalizer.output_len();
    let mut rows_x: Vec<Array1<f32>> = Vec::new();
    let mut rows_y: Vec<Array1<f32>> = Vec::new();
    let mut rows_m: Vec<Array1<f32>> = Vec::new();
    let fx = Array2::from_shape_fn((feedback.len(), a.meta.feature_len), |(i, j)| feedback[i].features[j]);
    let fp = Array2::from_shape_fn((feedback.len(), 3), |(i, j)| feedback[i].pose[j]);
    let fz = a.normalizer.apply(fx.view(), fp.view());
    // where a preference lies beyond what the prior lets the network reach, the prior's
    // weight on that blendshape comes down (on a copy: kept only if fine-tuning succeeds)
    let mut reach = a.clone();
    for f in feedback {
        for j in 0..n_out {
            if adjusted[j] {
                reach.make_reachable(&f.features, j, f.coefficients[j]);
            }
        }
    }
    for (i, f) in feedback.iter().enumerate() {
        rows_x.push(fz.row(i).to_owned());
        // the user's coefficients are what the adapter must output after the MediaPipe prior
        let mut wanted = f.coefficients.clone();
        reach.unmix_prior(&f.features, &mut wanted);
        rows_y.push(Array1::from(wanted));
        rows_m.push(Array1::ones(n_out));
    }
    let mut rehearsal_n = 0;
    if let Some(d) = rehearsal {
        if d.manifest.topology != a.meta.topology {
            return Err(Error::invalid("rehearsal dataset has another topology"));
        }
        let tr = split_arrays(d, Split::Train);
        let y = tr.y;
        let want = (feedback.len() * cfg.rehearsal_ratio).min(tr.x.nrows());
        let mut rng = Rng::new(cfg.seed);
        let mut idx: Vec<usize> = (0..tr.x.nrows()).collect();
        rng.shuffle(&mut idx);
        let z = a.normalizer.apply(tr.x.select(Axis(0), &idx[..want]).view(), tr.pose.select(Axis(0), &idx[..want]).view());
        let mask = Array1::from_iter(adjusted.iter().map(|&adj| if adj { 0.0 } else { 1.0 }));
        for (r, &i) in idx[..want].iter().enumerate() {
            rows_x.push(z.row(r).to_owned());
            rows_y.push(y.row(i).to_owned());
            rows_m.push(mask.clone());
        }
        rehearsal_n = want;
    }
    let n = rows_x.len();
    let stack = |rows: &[Array1<f32>], w: usize| Array2::from_shape_fn((n, w), |(i, j)| rows[i][j]);
    let (x, y, m) = (stack(&rows_x, k), stack(&rows_y, n_out), stack(&rows_m, n_out));
    // trained on a copy, which replaces the adapter's model only when it came out finite:
    // a failed fine-tune leaves the adapter exactly as it was
    let mut mlp = a.mlp.clone();
    let mut opt = Optimizer::new(&mlp);
    let mut rng = Rng::new(cfg.seed ^ 0xf1);
    let mut last = 0.0;
    for _ in 0..cfg.epochs {
        let mut order: Vec<usize> = (0..n).collect();
        rng.shuffle(&mut order);
        let (mut total, mut batches) = (0.0, 0);
        for chunk in order.chunks(cfg.batch) {
            let (xb, yb, mb) = (x.select(Axis(0), chunk), y.select(Axis(0), chunk), m.select(Axis(0), chunk));
            total += sgd_step(&mut mlp, &mut opt, xb.view(), yb.view(), Some(mb.view()), a.meta.training.loss, cfg.learning_rate, 0.0, None);
            batches += 1;
        }
        last = total / batches.max(1) as f64;
    }
    if !mlp.is_finite() || !last.is_finite() {
        return Err(Error::invalid("fine-tuning diverged (the adapter is unchanged)"));
    }
    a.mlp = mlp;
    a.meta.prior_weights = reach.meta.prior_weights;
    let report = FinetuneReport {
        feedback_samples: feedback.len(),
        adjusted_blendshapes: adjusted.iter().enumerate().filter(|(_, &x)| x).map(|(j, _)| a.meta.topology[j].clone()).collect(),
        rehearsal_samples: rehearsal_n,
        epochs: cfg.epochs,
        final_loss: last,
    };
    a.meta.finetunes.push(report.clone());
    Ok(report)
}

/// Outcome of [`simulate_preference`]: errors on unseen frames before and after.
#[derive(Clone, Debug)]
pub struct PreferenceSimulation {
    pub tuned: Adapter,
    pub report: FinetuneReport,
    /// MAE to the preferred targets on the preferred blendshapes.
    pub preferred_before: f64,
    pub preferred_after: f64,
    /// MAE of all other blendshapes.
    pub other_before: f64,
    pub other_after: f64,
}

/// The paper's offline human in the loop, simulated: a user who consistently wants
/// `delta` more on the `chosen` blendshapes adjusts the first `frames` test frames of
/// `d`; the adapter is fine-tuned on them (rehearsing on `d`) and both errors are
/// measured on the remaining, unseen test frames before and after.
pub fn simulate_preference(base: &Adapter, d: &Dataset, chosen: &[usize], delta: f32, frames: usize, cfg: &FinetuneConfig) -> Result<PreferenceSimulation> {
    if chosen.is_empty() || chosen.iter().any(|&j| j >= base.outputs()) || !delta.is_finite() {
        return Err(Error::invalid("simulated preference needs existing blendshapes and a finite delta"));
    }
    let test = d.rows(Split::Test);
    if frames == 0 || test.len() <= frames + 10 {
        return Err(Error::invalid("the dataset's test split is too small for this many feedback frames"));
    }
    let prefer = |y: &[f32]| -> Vec<f32> {
        let mut v = y.to_vec();
        for &j in chosen {
            v[j] = (v[j] + delta).clamp(0.0, 1.0);
        }
        v
    };
    let (adjusted_rows, unseen) = test.split_at(frames);
    let feedback: Vec<FeedbackSample> = adjusted_rows
        .iter()
        .map(|&i| FeedbackSample { features: d.feature_row(i).to_vec(), pose: d.pose_row(i), coefficients: prefer(d.label_row(i)), adjusted: chosen.to_vec() })
        .collect();
    let score = |a: &Adapter| -> Result<(f64, f64)> {
        let (mut pref, mut other, mut np, mut no) = (0.0, 0.0, 0usize, 0usize);
        for &i in unseen {
            let y = a.predict(d.feature_row(i), d.pose_row(i))?;
            for (j, (p, w)) in y.iter().zip(prefer(d.label_row(i))).enumerate() {
                let e = (p - w).abs() as f64;
                if chosen.contains(&j) {
                    pref += e;
                    np += 1;
                } else {
                    other += e;
                    no += 1;
                }
            }
        }
        Ok((pref / np as f64, other / no.max(1) as f64))
    };
    let (preferred_before, other_before) = score(base)?;
    let mut tuned = base.clone();
    let report = finetune(&mut tuned, &feedback, Some(d), cfg)?;
    let (preferred_after, other_after) = score(&tuned)?;
    Ok(PreferenceSimulation { tuned, report, preferred_before, preferred_after, other_before, other_after })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::synth::dataset::synthetic;

    /// Small and plain: the synthetic datasets' features are no faces, so no mirror images.
    fn small() -> TrainConfig {
        TrainConfig { hidden: 32, normalization: NormalizationKind::Pca { components: 16, whiten: false }, max_epochs: 60, batch: 64, mediapipe_prior: 0.0, score_gain_jitter: 0.0, mirror: false, ..TrainConfig::default() }
    }

    fn trained(d: &Dataset, cfg: TrainConfig) -> Adapter {
        let mut t = Trainer::new(d, cfg).unwrap();
        while !t.step(5).done {}
        t.finish().unwrap()
    }

    /// Each parameter's gradient against a central difference of the loss, for both
    /// losses and one or two hidden layers (without the clamp, which the gradient passes
    /// straight through on purpose).
    #[test]
    fn gradients_match_finite_differences_for_both_losses() {
        let mut rng = crate::util::rng::Rng::new(3);
        let x = Array2::from_shape_fn((5, 4), |_| rng.normal());
        let y = Array2::from_shape_fn((5, 3), |_| rng.f32());
        let mask = Array2::from_shape_fn((5, 3), |(i, j)| if (i + j) % 4 == 0 { 0.0 } else { 1.0 });
        // and the loss taken after the MediaPipe prior's mix, one output without a score
        let scores = Array2::from_shape_fn((5, 3), |_| rng.f32());
        let weights = [0.5f32, 0.0, 0.75];
        let cases = [(Loss::Mse, None), (Loss::L1, None), (Loss::Mse, Some((scores.view(), &weights[..]))), (Loss::L1, Some((scores.view(), &weights[..])))];
        for ((loss, prior), layers) in cases.into_iter().flat_map(|c| [(c, 1), (c, 2)]) {
            let m = Mlp::new(4, 6, layers, 3, Activation::LeakyRelu { slope: 0.1 }, false, 11);
            assert_eq!(m.hidden_layers(), layers);
            let (_, g) = loss_and_gradients(&m, x.view(), y.view(), Some(mask.view()), loss, prior);
            let loss_of = |m: &Mlp| loss_and_gradients(m, x.view(), y.view(), Some(mask.view()), loss, prior).0;
            // small steps for L1: fewer of them cross a kink
            let eps = if loss == Loss::L1 { 1e-4f32 } else { 1e-3 };
            let mut checked = 0;
            let mut check = |name: &str, i: usize, get: &dyn Fn(&mut Mlp) -> &mut f32, analytic: f32| {
                let (mut a, mut b) = (m.clone(), m.clone());
                *get(&mut a) += eps;
                *get(&mut b) -= eps;
                let numeric = ((loss_of(&a) - loss_of(&b)) / (2.0 * eps as f64)) as f32;
                // L1 has kinks: a difference across one is not a derivative, skip those
                if loss == Loss::L1 && (loss_of(&a) + loss_of(&b) - 2.0 * loss_of(&m)).abs() > 1e-7 {
                    return;
                }
                assert!((numeric - analytic).abs() <= 2e-3 + 0.02 * analytic.abs(), "{loss:?} d/d{name}[{i}]: analytic {analytic}, numeric {numeric}");
                checked += 1;
            };
            for i in 0..m.w1.len() {
                check("w1", i, &|m: &mut Mlp| &mut m.w1.as_slice_mut().unwrap()[i], g.w1.as_slice().unwrap()[i]);
            }
            for i in 0..m.b1.len() {
                check("b1", i, &|m: &mut Mlp| &mut m.b1[i], g.b1[i]);
            }
            for i in 0..m.w2.len() {
                check("w2", i, &|m: &mut Mlp| &mut m.w2.as_slice_mut().unwrap()[i], g.w2.as_slice().unwrap()[i]);
            }
            for i in 0..m.b2.len() {
                check("b2", i, &|m: &mut Mlp| &mut m.b2[i], g.b2[i]);
            }
            for (l, (gw, gb)) in g.mid.iter().enumerate() {
                for i in 0..gw.len() {
                    check("mid.w", i, &|m: &mut Mlp| &mut m.mid[l].w.as_slice_mut().unwrap()[i], gw.as_slice().unwrap()[i]);
                }
                for i in 0..gb.len() {
                    check("mid.b", i, &|m: &mut Mlp| &mut m.mid[l].b[i], gb[i]);
                }
            }
            let total = m.w1.len() + m.b1.len() + m.w2.len() + m.b2.len() + m.mid.iter().map(|l| l.w.len() + l.b.len()).sum::<usize>();
            assert_eq!(g.mid.len(), layers - 1);
            assert!(checked * 10 > total * 8, "{loss:?}, {layers} layers: only {checked} of {total} parameters away from a kink");
            // a masked entry has no say: changing its label changes neither loss nor gradient
            let mut y2 = y.clone();
            y2[[0, 0]] += 0.5;
            let (l2, g2) = loss_and_gradients(&m, x.view(), y2.view(), Some(mask.view()), loss, prior);
            assert_eq!((l2, g2.w2.clone()), (loss_of(&m), g.w2.clone()));
        }
    }

    /// Where MediaPipe reads a face's blendshapes half again too strongly, mixing its score
    /// in only when predicting leaves the output too high by a quarter of the label; trained
    /// through the prior, the network makes up for the score.
    #[test]
    fn training_through_the_prior_makes_up_for_the_score() {
        use crate::face::features::SHAPE_LEN;
        let mut d = synthetic::linear(600, 5, 4);
        d.manifest.topology = ["jawOpen", "mouthSmileLeft", "browInnerUp", "s3", "s4"].map(String::from).to_vec();
        let map = crate::adapter::prior_by_name(&d.manifest.topology);
        for i in 0..d.manifest.n {
            for (j, k) in map.iter().enumerate() {
                if let Some(k) = k {
                    d.features[i * FEATURE_LEN + SHAPE_LEN + k] = (1.5 * d.coefficients[i * 5 + j]).min(1.0);
                }
            }
        }
        let mixed = TrainConfig { mediapipe_prior: 0.5, ..small() };
        let after = trained(&d, mixed.clone());
        let through = trained(&d, TrainConfig { prior_in_loss: true, ..mixed });
        let (a, t) = (evaluate(&after, &d).unwrap(), evaluate(&through, &d).unwrap());
        let on_scored = |m: &Metrics| m.per_blendshape.iter().take(3).sum::<f64>() / 3.0;
        assert!(on_scored(&t) < 0.75 * on_scored(&a), "the scored outputs: MAE {:.4} trained through the prior, {:.4} mixed when predicting", on_scored(&t), on_scored(&a));
        assert!(t.test_mae < a.test_mae, "overall: {:.4} against {:.4}", t.test_mae, a.test_mae);
        assert!(through.meta.training.prior_in_loss && !after.meta.training.prior_in_loss, "the adapter says how it was trained");
    }

    /// Synthetic renders of a face that opens its jaw and moves only its left eye (the
    /// outputs `topology` names: jawOpen, the left eye's shape, then any others at 0), and
    /// an input of that eye motion at weight 0.8 on each side: (dataset, left, right).
    fn left_eye_only(topology: &[&str]) -> (Dataset, Vec<f32>, Vec<f32>) {
        let reference = crate::face::reference::ReferenceFace::builtin();
        let by = |key: &dyn Fn(usize) -> f32| (0..468).max_by(|&a, &b| key(a).total_cmp(&key(b))).unwrap();
        let left_eye = by(&|i| reference.points[i][0]);
        let right_eye = reference.mirror[left_eye];
        let chin = by(&|i| if reference.mirror[i] == i { -reference.points[i][1] } else { f32::MIN });
        let k = topology.len();
        let mut d = synthetic::linear(800, k, 7);
        d.manifest.topology = topology.iter().map(|s| s.to_string()).collect();
        let mut rng = crate::util::rng::Rng::new(8);
        for i in 0..d.manifest.n {
            let x = &mut d.features[i * FEATURE_LEN..(i + 1) * FEATURE_LEN];
            x.iter_mut().for_each(|v| *v = rng.normal() * 0.002);
            let jaw = if rng.f32() < 0.5 { rng.f32() } else { 0.0 };
            let eye = if rng.f32() < 0.5 { rng.f32() } else { 0.0 };
            x[3 * chin + 1] -= 0.1 * jaw;
            x[3 * left_eye + 1] -= 0.05 * eye;
            let y = &mut d.coefficients[i * k..(i + 1) * k];
            y.fill(0.0);
            y[0] = jaw;
            y[1] = eye;
        }
        let at = |landmark: usize| {
            let mut x = vec![0.0f32; FEATURE_LEN];
            x[3 * landmark + 1] = -0.05 * 0.8;
            x
        };
        (d, at(left_eye), at(right_eye))
    }

    /// Renders that only ever wink the left eye: trained with mirror images, the adapter
    /// reads a right wink as one; without them it does not.
    #[test]
    fn mirror_images_teach_the_side_the_renders_never_showed() {
        let (d, _, right_wink) = left_eye_only(&["jawOpen", "eyeBlinkLeft", "eyeBlinkRight"]);
        let read = |mirror: bool| trained(&d, TrainConfig { mirror, ..small() }).predict(&right_wink, [0.0; 3]).unwrap();
        let (plain, mirrored) = (read(false), read(true));
        assert!(plain[2] < 0.1, "without mirror images no right wink was ever seen: {plain:?}");
        assert!(mirrored[2] > 0.5 && mirrored[1] < 0.15, "with them the right wink is read as one, on its side: {mirrored:?}");
    }

    /// A one-sided shape named without a side ("smirk", a left wink here): by name it is
    /// its own mirror image, so mirror images teach the other side's motion as it; with
    /// the partners the dataset measured on the geometry (none for it), they do not.
    #[test]
    fn a_one_sided_shape_without_a_partner_is_not_taught_on_the_other_side() {
        let (mut d, own_side, other_side) = left_eye_only(&["jawOpen", "smirk"]);
        let by_name = trained(&d, TrainConfig { mirror: true, ..small() });
        d.manifest.mirror = Some(vec![Some(0), None]);
        let measured = trained(&d, TrainConfig { mirror: true, ..small() });
        let read = |a: &Adapter, x: &[f32]| a.predict(x, [0.0; 3]).unwrap()[1];
        assert!(read(&by_name, &other_side) > 0.5, "by name the other side's motion is taught as the smirk: {}", read(&by_name, &other_side));
        assert!(read(&measured, &other_side) < 0.2, "with no partner it is not: {}", read(&measured, &other_side));
        assert!(read(&measured, &own_side) > 0.6, "and the smirk itself is still read: {}", read(&measured, &own_side));
    }

    /// Gain jitter scales the score inputs: with the offsets alone it changes nothing (and
    /// costs nothing), with the scores as inputs it does.
    #[test]
    fn gain_jitter_acts_only_where_the_scores_are_inputs() {
        let d = synthetic::linear(300, 4, 5);
        let weights = |inputs: Inputs, g: f32| trained(&d, TrainConfig { inputs, score_gain_jitter: g, max_epochs: 5, ..small() }).mlp.w1;
        assert_eq!(weights(Inputs::Offsets, 0.0), weights(Inputs::Offsets, 0.7));
        assert_ne!(weights(Inputs::Scores, 0.0), weights(Inputs::Scores, 0.7));
    }

    #[test]
    fn a_linear_dataset_is_learnt_far_better_than_predicting_zero() {
        let d = synthetic::linear(600, 5, 1);
        let a = trained(&d, small());
        let m = evaluate(&a, &d).unwrap();
        assert!(m.zero_mae < m.baseline_mae, "sparse labels: 0 is the trivial predictor to beat ({} vs {})", m.zero_mae, m.baseline_mae);
        assert!(m.ratio < 0.5, "test MAE {:.4} is {:.2} of predicting 0", m.test_mae, m.ratio);
        assert!(m.mean_r.unwrap() > 0.8, "mean r {:?}", m.mean_r);
        // and the same figures come with the adapter
        assert_eq!(a.meta.metrics.test_mae, m.test_mae);
    }

    /// Fine-tuning on corrections of one blendshape moves that blendshape toward them and
    /// leaves the others about where they were (the mask, and rehearsal of the original
    /// data for what the user did not touch).
    #[test]
    fn finetuning_moves_the_adjusted_blendshape_and_keeps_the_others() {
        let d = synthetic::linear(600, 5, 2);
        let base = trained(&d, small());
        let rows = d.rows(Split::Test);
        let predict = |a: &Adapter, i: usize| a.predict(d.feature_row(i), d.pose_row(i)).unwrap();
        let target = 2;
        let feedback: Vec<FeedbackSample> = rows[..20]
            .iter()
            .map(|&i| {
                let mut c = predict(&base, i);
                c[target] = (c[target] + 0.3).min(1.0);
                FeedbackSample { features: d.feature_row(i).to_vec(), pose: d.pose_row(i), coefficients: c, adjusted: vec![target] }
            })
            .collect();
        let mut tuned = base.clone();
        let report = finetune(&mut tuned, &feedback, Some(&d), &FinetuneConfig::default()).unwrap();
        assert_eq!(report.feedback_samples, 20);
        let (mut toward, mut before_gap, mut other_change) = (0.0, 0.0, 0.0f32);
        for (f, &i) in feedback.iter().zip(&rows[..20]) {
            let (b, t) = (predict(&base, i), predict(&tuned, i));
            before_gap += (f.coefficients[target] - b[target]).abs();
            toward += (f.coefficients[target] - t[target]).abs();
            for j in (0..5).filter(|&j| j != target) {
                other_change = other_change.max((t[j] - b[j]).abs());
            }
        }
        assert!(toward < 0.6 * before_gap, "the adjusted blendshape moved from {before_gap:.3} to {toward:.3} away from the corrections");
        assert!(other_change < 0.15, "an untouched blendshape moved by {other_change:.3}");
        // bad feedback changes nothing
        let mut same = base.clone();
        let bad = FeedbackSample { features: vec![0.0; 3], ..feedback[0].clone() };
        assert!(finetune(&mut same, &[bad], Some(&d), &FinetuneConfig::default()).is_err());
        assert_eq!(same.mlp.w1, base.mlp.w1);
    }
    #[test]
    fn companions_join_the_training_and_the_figures_are_the_characters_own() {
        let own = synthetic::linear(200, 3, 1);
        let other = synthetic::linear(300, 3, 2);
        let mut t = Trainer::with_companions(&own, &[other.clone()], small()).unwrap();
        assert_eq!(t.train[0].x.nrows(), 160 + 240, "both faces' training rows");
        while !t.step(5).done {}
        let a = t.finish().unwrap();
        let m = &a.meta.metrics;
        let on_own = evaluate(&a, &own).unwrap();
        assert_eq!(m.test_samples, 20, "the character's test split, not the pooled one");
        assert!((m.test_mae - on_own.test_mae).abs() < 1e-9 && (m.baseline_mae - on_own.baseline_mae).abs() < 1e-9);
        assert_eq!(a.meta.character, "synthetic+synthetic");
        // another topology cannot join
        assert!(Trainer::with_companions(&own, &[synthetic::linear(50, 4, 3)], small()).is_err());
    }
}
