//! `byoc adapt`, `byoc eval`, `byoc predict`: train, test and use adapters.

use std::path::{Path, PathBuf};
use std::time::Instant;

use byoc_core::adapter::{file, train, Activation, Adapter, Inputs, NormalizationKind};
use byoc_core::synth::{character, library};
use byoc_core::synth::dataset::{self, Dataset};
use byoc_core::face::features::NeutralChoice;
use crate::input::FrameSource;
use byoc_core::face::tracker::{FaceTracker, Mode};
use serde_json::json;

#[derive(clap::Args, Clone)]
pub struct ModelArgs {
    /// Hidden units
    #[arg(long, default_value_t = train::TrainConfig::default().hidden)]
    pub hidden: usize,
    /// Hidden layers of that many units each
    #[arg(long, default_value_t = train::TrainConfig::default().hidden_layers)]
    pub hidden_layers: usize,
    /// relu | leaky | leaky:SLOPE
    #[arg(long, default_value_t = activation_arg(train::TrainConfig::default().activation))]
    pub activation: String,
    /// No clamp to [0, 1] after the last layer
    #[arg(long)]
    pub no_clamp: bool,
    /// pca:K (whitened) | pcaraw:K (one shared scale) | standardize
    #[arg(long, default_value_t = normalization_arg(train::TrainConfig::default().normalization))]
    pub normalization: String,
    #[arg(long, default_value_t = train::TrainConfig::default().max_epochs)]
    pub max_epochs: usize,
    #[arg(long, default_value_t = train::TrainConfig::default().seed)]
    pub train_seed: u64,
    /// l1 | mse
    #[arg(long, default_value_t = loss_arg(train::TrainConfig::default().loss))]
    pub loss: String,
    /// Learning rate
    #[arg(long, default_value_t = train::TrainConfig::default().learning_rate)]
    pub lr: f32,
    /// Decoupled weight decay
    #[arg(long, default_value_t = train::TrainConfig::default().weight_decay)]
    pub weight_decay: f32,
    /// Do not give the head pose to the model as inputs
    #[arg(long)]
    pub no_pose_inputs: bool,
    /// Feature blocks the model reads: scores (MediaPipe's blendshapes) | offsets (landmarks) | all
    #[arg(long, default_value_t = train::TrainConfig::default().inputs.name().to_string())]
    pub inputs: String,
    /// Identity augmentation: scale each sample's scores by random per-channel gains in
    /// [e^-G, e^G] while training (0: off)
    #[arg(long, default_value_t = train::TrainConfig::default().score_gain_jitter)]
    pub score_gain_jitter: f32,
    /// Weight of MediaPipe's own scores in the outputs with their ARKit names (0: the
    /// adapter alone, 1: MediaPipe alone)
    #[arg(long, default_value_t = train::TrainConfig::default().mediapipe_prior)]
    pub mediapipe_prior: f32,
    /// Train through the prior: the loss is taken on the mixed output, so the network learns
    /// what MediaPipe's score misses (with the face library and --mediapipe-prior 0.75 it
    /// reads real faces better and renders of other faces worse: README)
    #[arg(long)]
    pub prior_in_loss: bool,
    /// Do not train on the left-right mirror images of the renders (by default each render
    /// is also shown as the mirrored character making the mirrored expression)
    #[arg(long)]
    pub no_mirror: bool,
}

// The command line's spelling of each training choice; the defaults are the library's
// (`TrainConfig::default()`), written out by these, so that they live in one place.
fn activation_arg(a: Activation) -> String {
    match a {
        Activation::Relu => "relu".into(),
        Activation::LeakyRelu { slope } if slope == LEAKY_SLOPE => "leaky".into(),
        Activation::LeakyRelu { slope } => format!("leaky:{slope}"),
    }
}

fn normalization_arg(n: NormalizationKind) -> String {
    match n {
        NormalizationKind::Standardize => "standardize".into(),
        NormalizationKind::Pca { components, whiten: true } => format!("pca:{components}"),
        NormalizationKind::Pca { components, whiten: false } => format!("pcaraw:{components}"),
    }
}

fn loss_arg(l: train::Loss) -> String {
    match l {
        train::Loss::L1 => "l1".into(),
        train::Loss::Mse => "mse".into(),
    }
}

/// What `--activation leaky` means.
const LEAKY_SLOPE: f32 = 0.01;

impl ModelArgs {
    pub fn config(&self) -> crate::Result<train::TrainConfig> {
        let activation = match self.activation.as_str() {
            "relu" => Activation::Relu,
            "leaky" => Activation::LeakyRelu { slope: LEAKY_SLOPE },
            s => match s.strip_prefix("leaky:").and_then(|v| v.parse::<f32>().ok()) {
                Some(slope) => Activation::LeakyRelu { slope },
                None => return Err(crate::Error::invalid("--activation takes relu, leaky or leaky:SLOPE")),
            },
        };
        let normalization = match self.normalization.as_str() {
            "standardize" => NormalizationKind::Standardize,
            s => match (s.strip_prefix("pca:"), s.strip_prefix("pcaraw:")) {
                (Some(k), _) | (_, Some(k)) if k.parse::<usize>().is_ok() => {
                    NormalizationKind::Pca { components: k.parse().expect("checked"), whiten: s.starts_with("pca:") }
                }
                _ => return Err(crate::Error::invalid("--normalization takes pca:K, pcaraw:K or standardize")),
            },
        };
        let loss = match self.loss.as_str() {
            "mse" => train::Loss::Mse,
            "l1" => train::Loss::L1,
            _ => return Err(crate::Error::invalid("--loss takes mse or l1")),
        };
        let config = train::TrainConfig {
            loss,
            learning_rate: self.lr,
            weight_decay: self.weight_decay,
            hidden: self.hidden,
            hidden_layers: self.hidden_layers,
            activation,
            clamp: !self.no_clamp,
            normalization,
            inputs: match self.inputs.as_str() {
                "all" => Inputs::All,
                "offsets" => Inputs::Offsets,
                "scores" => Inputs::Scores,
                _ => return Err(crate::Error::invalid("--inputs takes all, offsets or scores")),
            },
            pose_inputs: !self.no_pose_inputs,
            max_epochs: self.max_epochs,
            seed: self.train_seed,
            score_gain_jitter: self.score_gain_jitter,
            mediapipe_prior: self.mediapipe_prior,
            prior_in_loss: self.prior_in_loss,
            mirror: !self.no_mirror,
            ..Default::default()
        };
        // checked here, before a dataset is rendered for settings that cannot train
        config.validate()?;
        Ok(config)
    }
}

#[derive(clap::Args)]
pub struct AdaptArgs {
    #[command(flatten)]
    data: crate::dataset::DataArgs,
    #[command(flatten)]
    model: ModelArgs,
    /// Also keep the generated dataset here
    #[arg(long)]
    dataset_out: Option<PathBuf>,
    /// Other characters with the same blendshape names (e.g. the sample faces in
    /// Samples~/Characters) whose renders are added to the training set, so that the
    /// adapter has seen more than one face; it is still tested on the character's own
    #[arg(long, num_args = 1..)]
    companions: Vec<PathBuf>,
    /// Samples rendered of each companion
    #[arg(long, default_value_t = 2000)]
    companion_n: usize,
    /// The face library to train with (see `byoc faces`; default: <home>/faces when it
    /// exists). Faces whose names do not cover the character's blendshapes are read under
    /// them by what each blendshape does to the face (measured on both meshes, or see
    /// --retarget-by),
    /// and the library never adds more renders than the character's own
    #[arg(long, conflicts_with = "no_faces")]
    faces: Option<PathBuf>,
    /// Train on the character's own renders (and --companions) only
    #[arg(long)]
    no_faces: bool,
    /// For a character of other names read with the face library: let the MediaPipe prior
    /// reach its blendshapes through what they do to the face, as the library's faces are
    /// read (off: it cost the character's own renders more than it gave a real take; README,
    /// "Characters of other names")
    #[arg(long, conflicts_with = "no_faces")]
    prior_by_motion: bool,
    /// What a library face of other names and the character are compared by: mesh (each
    /// pinned landmark's motion at full weight) | renders (the same as the base model reads
    /// it, estimated from the renders)
    #[arg(long, default_value = "mesh", value_parser = parse_basis)]
    retarget_by: library::Basis,
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    json: bool,
}

pub fn parse_basis(s: &str) -> std::result::Result<library::Basis, String> {
    match s {
        "mesh" => Ok(library::Basis::Mesh),
        "renders" => Ok(library::Basis::Renders),
        _ => Err(format!("{s:?}: mesh | renders")),
    }
}

/// Trains with a progress bar; returns the adapter.
pub fn train_with_progress(d: &Dataset, cfg: train::TrainConfig) -> crate::Result<Adapter> {
    run_with_progress(train::Trainer::new(d, cfg.clone())?, cfg.max_epochs)
}

/// Runs a trainer to the end with a progress bar.
pub fn run_with_progress(mut t: train::Trainer, max_epochs: usize) -> crate::Result<Adapter> {
    let pb = crate::progress::bar(max_epochs, "training");
    loop {
        let p = t.step(1);
        pb.set_position(p.epoch as u64);
        pb.set_message(format!("val {:.4}", p.val_mae));
        if p.done {
            break;
        }
    }
    pb.finish_and_clear();
    Ok(t.finish()?)
}

/// The figures of `m` as JSON (the same fields everywhere `--json` prints them).
pub fn metrics_json(m: &byoc_core::adapter::Metrics, topology: &[String]) -> serde_json::Value {
    json!({
        "test_mae": m.test_mae, "zero_mae": m.zero_mae, "baseline_mae": m.baseline_mae, "ratio": m.ratio,
        "active_mae": m.active_mae, "false_activation": m.false_activation, "mean_r": m.mean_r, "key_r": m.key_r,
        "test_samples": m.test_samples,
        "per_blendshape": topology.iter().enumerate().map(|(i, n)| (n.clone(), json!({"mae": m.per_blendshape.get(i), "r": m.per_blendshape_r.get(i).copied().flatten()}))).collect::<serde_json::Map<_, _>>(),
    })
}

fn print_metrics(m: &byoc_core::adapter::Metrics, topology: &[String]) {
    let o = |v: Option<f64>| v.map_or("-".to_string(), |x| format!("{x:.3}"));
    let best = if m.zero_mae <= m.baseline_mae { "predicting 0" } else { "predicting the mean" };
    println!("  test MAE         {:.4}  = {:.2} of {best}, the better trivial predictor ({} test samples)", m.test_mae, m.ratio, m.test_samples);
    println!("  trivial MAE      zero {:.4}, constant training mean {:.4}", m.zero_mae, m.baseline_mae);
    println!("  active MAE       {}  (entries whose label >= 0.1)", o(m.active_mae));
    println!("  false activation {}  (mean output where the label is 0)", o(m.false_activation));
    println!("  Pearson r        mean {}, key channels {}", o(m.mean_r), o(m.key_r));
    let mut worst: Vec<(usize, f64)> = m.per_blendshape.iter().copied().enumerate().collect();
    worst.sort_by(|a, b| b.1.total_cmp(&a.1));
    let list: Vec<String> = worst.iter().take(5).map(|(i, v)| format!("{} {:.3}", topology[*i], v)).collect();
    println!("  weakest          {}", list.join(", "));
}

pub fn adapt(common: &crate::Common, a: AdaptArgs) -> crate::Result<()> {
    let t0 = Instant::now();
    let c = a.data.character()?;
    let spec = a.data.spec_for(&c)?;
    let cfg = a.model.config()?;
    // loaded first, so that a companion that is not right fails before anything is rendered
    let companions: Vec<character::Character> = a.companions.iter().map(|p| character::load_with(p, Some(&character::TopologyChoice::Names(c.topology())))).collect::<byoc_core::Result<_>>()?;
    // the library is read before anything is rendered too: a corrupt entry fails first
    let mut library = match (&a.faces, a.no_faces) {
        (_, true) => None,
        (Some(dir), false) => Some(library::load_for(dir, &c.topology(), &[c.name.clone()], spec.n)?),
        (None, false) => {
            let dir = crate::faces::default_dir(common)?;
            if dir.is_dir() {
                Some(library::load_for(&dir, &c.topology(), &[c.name.clone()], spec.n)?)
            } else {
                eprintln!("no face library in {}: trained on {} alone (`byoc faces` builds one; `make demo` does)", dir.display(), c.name);
                None
            }
        }
    };
    let mut trackers = common.dataset_trackers()?;
    let t_load = t0.elapsed().as_secs_f64();
    let pb = crate::progress::bar(spec.n, "dataset");
    let d = dataset::generate_with(&c, &mut trackers, &spec, |done, _| pb.set_position(done as u64))?;
    pb.finish_and_clear();
    if let Some(dir) = &a.dataset_out {
        d.save(dir)?;
    }
    // faces without the character's names, read under its blendshapes by what they do
    // a character whose landmarks could not be pinned to its mesh is read by its renders
    let basis = match (a.retarget_by, &d.motions, &library) {
        (library::Basis::Mesh, None, Some(l)) if !l.unmatched.is_empty() => {
            eprintln!("{}'s landmarks could not be pinned to its mesh: the library's faces of other names are read by what its renders show its blendshapes do", c.name);
            library::Basis::Renders
        }
        (b, _, _) => b,
    };
    let retargeted = library.as_mut().map_or(0, |l| l.add_retargeted(&d, spec.n, basis));
    // the companions, read as the character's names, each drawn from its own seed
    let mut parts = Vec::new();
    for (k, companion) in companions.iter().enumerate() {
        let sized = dataset::Spec::new(a.companion_n, spec.seed + 1 + k as u64);
        let spec = dataset::Spec { n: sized.n, split: sized.split, seed: sized.seed, ..spec.clone() };
        let pb = crate::progress::bar(spec.n, &companion.name);
        parts.push(dataset::generate_with(companion, &mut trackers, &spec, |done, _| pb.set_position(done as u64))?);
        pb.finish_and_clear();
    }
    let t_data = t0.elapsed().as_secs_f64() - t_load;
    // scored on the character's own test renders, not on the other faces'
    let others: Vec<Dataset> = parts.iter().chain(library.iter().flat_map(|l| &l.sets)).cloned().collect();
    let mut adapter = run_with_progress(train::Trainer::with_companions(&d, &others, cfg.clone())?, cfg.max_epochs)?;
    // a character of other names: MediaPipe's scores reach its blendshapes the same way
    let prior_terms = match (&library, retargeted > 0 && a.prior_by_motion) {
        (Some(l), true) => library::prior_terms(&l.unmatched, &d),
        _ => None,
    };
    if a.prior_by_motion && prior_terms.is_none() {
        eprintln!("--prior-by-motion: no library face was read by what its blendshapes do, so the prior reaches {}'s blendshapes by name only", c.name);
    }
    if let Some(terms) = prior_terms {
        adapter.set_prior_terms(terms)?;
        let m = train::evaluate(&adapter, &d)?;
        adapter.meta.metrics = byoc_core::adapter::Metrics { val_mae: adapter.meta.metrics.val_mae, epochs: adapter.meta.metrics.epochs, train_seconds: adapter.meta.metrics.train_seconds, ..m };
    }
    let t_train = t0.elapsed().as_secs_f64() - t_load - t_data;
    file::save(&adapter, &a.out)?;
    let total = t0.elapsed().as_secs_f64();
    let m = &adapter.meta.metrics;
    println!("adapter for {} ({} blendshapes) -> {}", c.name, c.blendshapes.len(), a.out.display());
    println!(
        "  dataset          {} samples, read {:.2}% (presence), detector alone {:.2}% (of {} checked)",
        d.manifest.n,
        d.manifest.presence_rate * 100.0,
        d.manifest.detection_rate * 100.0,
        d.manifest.detector_checked.unwrap_or(d.manifest.n)
    );
    println!("  {}", d.manifest.sides().summary(&d.manifest.topology));
    if let Some(e) = d.manifest.expressions_summary() {
        println!("  {e}");
    }
    for p in &parts {
        println!("  companion        {}: {} samples, read {:.2}% (presence)", p.manifest.character, p.manifest.n, p.manifest.presence_rate * 100.0);
    }
    if let Some(l) = &library {
        let names: Vec<&str> = l.sets.iter().map(|d| d.manifest.character.as_str()).collect();
        let renders: usize = l.sets.iter().map(|d| d.manifest.n).sum();
        println!("  face library     {} faces, {renders} renders ({})", names.len(), if names.is_empty() { "none usable".to_string() } else { names.join(", ") });
        if retargeted > 0 {
            let by = match basis { library::Basis::Mesh => "as their meshes say", library::Basis::Renders => "as the base model reads their renders" };
            println!("                   {retargeted} of them read under {}'s blendshapes by what they do to the face ({by}), not by name", c.name);
        }
        for s in &l.skipped {
            println!("                   skipped {s}");
        }
    }
    print_metrics(m, &adapter.meta.topology);
    println!("  epochs           {} (best validation MAE {:.4})", m.epochs, m.val_mae);
    println!("  time             load {:.1} s, dataset {:.1} s, training + test {:.1} s, total {:.1} s", t_load, t_data, t_train, total);
    if a.json {
        println!(
            "{}",
            json!({
                "metrics": metrics_json(m, &adapter.meta.topology),
                "detection_rate": d.manifest.detection_rate, "presence_rate": d.manifest.presence_rate, "epochs": m.epochs,
                "companions": parts.iter().map(|p| json!({"character": p.manifest.character, "samples": p.manifest.n, "presence_rate": p.manifest.presence_rate})).collect::<Vec<_>>(),
                "face_library": library.iter().flat_map(|l| &l.sets).map(|p| json!({"character": p.manifest.character, "samples": p.manifest.n})).collect::<Vec<_>>(),
                "face_library_retargeted": retargeted,
                "seconds": {"load": t_load, "dataset": t_data, "train": t_train, "total": total}
            })
        );
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct EvalArgs {
    #[arg(long)]
    adapter: PathBuf,
    /// A dataset (`byoc dataset`, `byoc adapt --dataset-out`) to test on
    #[arg(long, required_unless_present = "performance")]
    dataset: Option<PathBuf>,
    /// A dataset of the adapter's character: --dataset may then be another face's, of any
    /// blendshape names, whose labels are read under the character's by what each does to
    /// the face; also says how far the character's landmarks are from that face's motion.
    /// With --performance, the take is read that way too, on its own head
    #[arg(long)]
    character_dataset: Option<PathBuf>,
    /// A real person's captured take (a glTF head whose ARKit morph weights are animated,
    /// e.g. provisioned `samples/performance/facecap.glb`), played on its own head and read
    /// by the adapter, scored against the captured weights beside MediaPipe FaceLandmarker
    #[arg(long)]
    performance: Option<PathBuf>,
    /// Also play the take on this character (the adapter's own, read with the adapter's
    /// blendshape names)
    #[arg(long, requires = "performance")]
    character: Option<PathBuf>,
    /// Score the adapter as if its MediaPipe prior had each of these weights (a list:
    /// 0,0.5,0.75,1), replacing the weights fine-tuning set per blendshape: the trade-off
    /// between reading the character's renders and reading real people (an adapter trained
    /// with --prior-in-loss is meant to be read at the weight it was trained at)
    #[arg(long, value_delimiter = ',', value_name = "W,...", allow_negative_numbers = true)]
    mediapipe_prior: Vec<f32>,
    /// Write the test split's labels and the adapter's predictions, one row per sample,
    /// to this CSV file (columns `sample`, `label:NAME`..., `predicted:NAME`...), for a
    /// look at what the figures average over; needs --dataset of the adapter's own
    /// topology and at most one --mediapipe-prior weight
    #[arg(long, requires = "dataset", conflicts_with = "character_dataset", value_name = "FILE.csv")]
    predictions_out: Option<PathBuf>,
    #[arg(long)]
    json: bool,
}

/// The adapter as given, or one copy per prior weight asked for (with its label).
fn prior_variants(adapter: &Adapter, weights: &[f32]) -> crate::Result<Vec<(Option<f32>, Adapter)>> {
    if weights.is_empty() {
        return Ok(vec![(None, adapter.clone())]);
    }
    crate::transfer::check_prior_weights(weights, "--mediapipe-prior")?;
    let trained = &adapter.meta.training;
    if trained.prior_in_loss && weights.iter().any(|&w| w != trained.mediapipe_prior) {
        eprintln!("note: this adapter was trained through the prior at {} (--prior-in-loss): at any other weight its network is read as it was not trained", trained.mediapipe_prior);
    }
    Ok(weights.iter().map(|&w| (Some(w), crate::transfer::with_prior(adapter, w))).collect())
}

/// Labels and predictions side by side, one row per test sample, written atomically.
fn write_predictions_csv(path: &Path, names: &[String], labels: &ndarray::Array2<f32>, pred: &ndarray::Array2<f32>) -> crate::Result<()> {
    use std::fmt::Write as _;
    let quote = |n: &str| if n.contains([',', '"', '\n']) { format!("\"{}\"", n.replace('"', "\"\"")) } else { n.to_string() };
    let mut out = String::from("sample");
    for kind in ["label", "predicted"] {
        for n in names {
            let _ = write!(out, ",{}", quote(&format!("{kind}:{n}")));
        }
    }
    out.push('\n');
    for (i, (y, p)) in labels.rows().into_iter().zip(pred.rows()).enumerate() {
        let _ = write!(out, "{i}");
        for v in y.iter().chain(p.iter()) {
            let _ = write!(out, ",{v:.5}");
        }
        out.push('\n');
    }
    Ok(byoc_core::util::fsutil::write_atomic(path, out.as_bytes())?)
}

pub fn eval(common: &crate::Common, a: EvalArgs) -> crate::Result<()> {
    let t0 = Instant::now();
    let adapter = file::load(&a.adapter)?;
    let variants = prior_variants(&adapter, &a.mediapipe_prior)?;
    let label = |w: Option<f32>| w.map_or(String::new(), |w| format!(" with the MediaPipe prior at {w}"));
    // one JSON object per variant; without --mediapipe-prior the one is the whole summary
    let mut parts: Vec<serde_json::Map<String, serde_json::Value>> = variants.iter().map(|(w, _)| {
        let mut m = serde_json::Map::new();
        if let Some(w) = w {
            m.insert("mediapipe_prior".into(), json!(w));
        }
        m
    }).collect();
    let own = a.character_dataset.as_ref().map(|p| Dataset::load(p)).transpose()?;
    if a.predictions_out.is_some() && variants.len() > 1 {
        return Err(crate::Error::invalid("--predictions-out writes one adapter's predictions: give at most one --mediapipe-prior weight"));
    }
    if let Some(dir) = &a.dataset {
        let d = Dataset::load(dir)?;
        if let (Some(path), Some((_, ad))) = (&a.predictions_out, variants.first()) {
            let (labels, pred) = train::test_predictions(ad, &d)?;
            write_predictions_csv(path, &ad.meta.topology, &labels, &pred)?;
            eprintln!("wrote {} ({} test samples)", path.display(), labels.nrows());
        }
        for ((w, ad), part) in variants.iter().zip(&mut parts) {
            let (m, motion) = match &own {
                Some(own) => train::evaluate_across(ad, &d, own).map(|(m, e)| (m, Some(e)))?,
                None => (train::evaluate(ad, &d)?, None),
            };
            println!("{} on {}{}:", a.adapter.display(), dir.display(), label(*w));
            print_metrics(&m, &ad.meta.topology);
            part.insert("metrics".into(), metrics_json(&m, &ad.meta.topology));
            if let Some(e) = motion {
                println!("  face motion      {:.4} of the eye-corner distance from the face's = {:.2} of staying at rest ({:.4}); the retargeted labels {:.4} = {:.2}", e.read, e.ratio(), e.rest, e.retargeted, e.retargeted / e.rest);
                part.insert("motion".into(), json!({"read": e.read, "rest": e.rest, "retargeted": e.retargeted, "ratio": e.ratio()}));
            }
        }
    }
    // a character of other names: the take is read under its blendshapes by what they do
    if let (Some(take), Some(own)) = (&a.performance, &own) {
        // the peer reaches the character's blendshapes as the prior does: through the
        // adapter's terms, else through the face library's
        let terms = match &adapter.meta.prior_terms {
            Some(t) => Some(t.clone()),
            None => {
                let dir = crate::faces::default_dir(common)?;
                if dir.is_dir() { library::prior_terms(&library::load_for(&dir, &own.manifest.topology, &[], usize::MAX)?.unmatched, own) } else { None }
            }
        };
        let adapters: Vec<&Adapter> = variants.iter().map(|(_, ad)| ad).collect();
        let (frames, all) = crate::transfer::take_on_any_character(common, take, &adapters, own, terms.as_deref())?;
        for (((w, ad), part), rows) in variants.iter().zip(&mut parts).zip(&all) {
            println!("{}{}, the take ({frames} frames) on its own head, read under {}'s blendshapes:", a.adapter.display(), label(*w), own.manifest.character);
            for r in rows {
                println!("  {:<56} found {}/{frames}: {:.2} of predicting 0, mean r {}; face motion {:.2} of staying at rest (the take read under the character's blendshapes: {:.2})", r.reader, r.found, r.metrics.ratio, r.metrics.mean_r.map_or("-".to_string(), |x| format!("{x:.2}")), r.motion.ratio(), r.motion.retargeted / r.motion.rest);
            }
            part.insert("performance_any_names".into(), json!(rows.iter().map(|r| json!({"reader": r.reader, "found": r.found, "frames": frames, "metrics": metrics_json(&r.metrics, &ad.meta.topology), "motion": {"read": r.motion.read, "rest": r.motion.rest, "retargeted": r.motion.retargeted, "ratio": r.motion.ratio()}})).collect::<Vec<_>>()));
        }
    }
    let arkit_names = adapter.meta.topology.iter().any(|n| byoc_core::face::blendshapes::arkit_channel(n).is_some());
    if let Some(take) = a.performance.as_ref().filter(|_| own.is_none() || arkit_names) {
        let characters: Vec<PathBuf> = a.character.iter().cloned().collect();
        let names = character::TopologyChoice::Names(adapter.meta.topology.clone());
        let sets: Vec<&[Adapter]> = variants.iter().map(|(_, ad)| std::slice::from_ref(ad)).collect();
        let results = crate::transfer::performance_sections(common, take, &characters, Some(&names), &sets, &[], None, true)?.0;
        for (((w, _), r), part) in variants.iter().zip(&results).zip(&mut parts) {
            if w.is_some() {
                println!("\n{}{}:", a.adapter.display(), label(*w));
            }
            crate::transfer::print_performance(r);
            part.insert("performance".into(), crate::transfer::performance_json(r));
        }
    }
    let mut out = if a.mediapipe_prior.is_empty() {
        parts.remove(0)
    } else {
        let mut m = serde_json::Map::new();
        m.insert("mediapipe_prior".into(), serde_json::Value::Array(parts.into_iter().map(serde_json::Value::Object).collect()));
        m
    };
    if a.json {
        out.insert("seconds".into(), json!({"total": t0.elapsed().as_secs_f64()}));
        println!("{}", serde_json::Value::Object(out));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct PredictArgs {
    #[arg(long)]
    adapter: PathBuf,
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    /// auto (clip median), none (generic) or a frame number
    #[arg(long, default_value = "auto")]
    neutral: NeutralChoice,
    #[arg(long, value_name = "FIRST-LAST", help = crate::input::HEAD_TURNS_HELP)]
    head_turns: Option<crate::input::FrameSpan>,
    #[arg(long)]
    still: bool,
    #[arg(long, default_value_t = 30.0)]
    fps: f64,
}

pub fn predict(common: &crate::Common, a: PredictArgs) -> crate::Result<()> {
    let adapter = file::load(&a.adapter)?;
    let mode = if a.still { Mode::Still } else { Mode::Video };
    let mut tracker = FaceTracker::open(common.home.as_deref(), common.tracker_options(mode, 1))?;
    let mut recording = byoc_core::anim::recording::Recording::new(&adapter, a.neutral, Default::default())?;
    recording.set_head_turns(a.head_turns.clone().map(|f| f.0));
    let mut sources = Vec::new();
    for (i, f) in FrameSource::open(&a.inputs, a.fps)?.enumerate() {
        let f = f?;
        let face = tracker.process(&f.image.frame())?.into_iter().next();
        // the inputs' own times are printed; the recording only needs them in order (a
        // second video starts again at 0)
        recording.push(i as f64, face.as_ref().map(Into::into))?;
        sources.push((f.name, f.time, face.map(|x| x.pose)));
    }
    for (i, ((name, time, pose), (_, e))) in sources.iter().zip(recording.estimates(&adapter)?).enumerate() {
        let face = match (pose, e) {
            (Some(pose), Some(e)) => {
                let by_name: serde_json::Map<String, serde_json::Value> = adapter.meta.topology.iter().zip(&e.coefficients).map(|(n, v)| (n.clone(), json!((*v as f64 * 1e4).round() / 1e4))).collect();
                json!({"coefficients": by_name, "pose": {"yaw": pose.yaw, "pitch": pose.pitch, "roll": pose.roll}})
            }
            _ => serde_json::Value::Null,
        };
        println!("{}", json!({"frame": i, "time": time, "source": name, "face": face}));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct TrainArgs {
    /// A dataset folder made by `byoc dataset`
    #[arg(long)]
    dataset: PathBuf,
    #[command(flatten)]
    model: ModelArgs,
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    json: bool,
}

pub fn train_cmd(a: TrainArgs) -> crate::Result<()> {
    let d = Dataset::load(&a.dataset)?;
    let t0 = Instant::now();
    let adapter = train_with_progress(&d, a.model.config()?)?;
    let secs = t0.elapsed().as_secs_f64();
    file::save(&adapter, &a.out)?;
    let m = &adapter.meta.metrics;
    println!("adapter -> {} ({} epochs, {:.1} s)", a.out.display(), m.epochs, secs);
    print_metrics(m, &adapter.meta.topology);
    if a.json {
        println!("{}", json!({"metrics": metrics_json(m, &adapter.meta.topology), "epochs": m.epochs, "seconds": {"train": secs}}));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct BenchAdapterArgs {
    #[arg(long)]
    adapter: PathBuf,
    /// Timed calls
    #[arg(long, default_value_t = 20000)]
    calls: usize,
    #[arg(long)]
    json: bool,
}

/// Per-frame adapter inference time: one `predict` call per frame, as the plugin does.
pub fn bench_adapter(a: BenchAdapterArgs) -> crate::Result<()> {
    let adapter = file::load(&a.adapter)?;
    let mut rng = byoc_core::util::rng::Rng::new(3);
    let inputs: Vec<Vec<f32>> = (0..64).map(|_| (0..adapter.meta.feature_len).map(|_| rng.normal() * 0.02).collect()).collect();
    for x in inputs.iter().take(200) {
        adapter.predict(x, [0.0; 3])?;
    }
    let mut us = Vec::with_capacity(a.calls);
    let mut sink = 0.0f32;
    for i in 0..a.calls {
        let t = Instant::now();
        let y = adapter.predict(&inputs[i % inputs.len()], [2.0, -1.0, 0.5])?;
        us.push(t.elapsed().as_secs_f64() * 1e6);
        sink += y[0];
    }
    let (p50, p95, mean) = (byoc_core::util::stats::median(&us), byoc_core::util::stats::quantile(&us, 0.95), byoc_core::util::stats::mean(&us));
    println!("adapter inference ({} inputs -> {} outputs, {} hidden x {}): p50 {:.1} µs, p95 {:.1} µs, mean {:.1} µs over {} calls", adapter.normalizer.output_len(), adapter.outputs(), adapter.mlp.b1.len(), adapter.mlp.hidden_layers(), p50, p95, mean, a.calls);
    if a.json {
        println!("{}", json!({"p50_us": p50, "p95_us": p95, "mean_us": mean, "calls": a.calls, "check": sink.is_finite()}));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct SimulateArgs {
    #[arg(long)]
    adapter: PathBuf,
    /// The adapter's dataset (feedback frames and unseen frames come from its test split)
    #[arg(long)]
    dataset: PathBuf,
    /// Blendshapes the simulated user always raises
    #[arg(long, default_value = "mouthSmileLeft,mouthSmileRight")]
    blendshapes: String,
    #[arg(long, default_value_t = 0.2)]
    delta: f32,
    /// Frames the user adjusts
    #[arg(long, default_value_t = 30)]
    frames: usize,
    #[arg(long)]
    json: bool,
}

/// The paper's offline human in the loop, simulated (see `train::simulate_preference`).
pub fn simulate(a: SimulateArgs) -> crate::Result<()> {
    let base = file::load(&a.adapter)?;
    let d = Dataset::load(&a.dataset)?;
    let chosen: Vec<usize> = a
        .blendshapes
        .split(',')
        .map(|n| base.meta.topology.iter().position(|x| x == n.trim()).ok_or_else(|| crate::Error::invalid(format!("the adapter has no blendshape {n}"))))
        .collect::<crate::Result<_>>()?;
    let t0 = Instant::now();
    let sim = train::simulate_preference(&base, &d, &chosen, a.delta, a.frames, &train::FinetuneConfig::default())?;
    let secs = t0.elapsed().as_secs_f64();
    let (p0, p1, o0, o1) = (sim.preferred_before, sim.preferred_after, sim.other_before, sim.other_after);
    println!("simulated user: +{} on {} over {} frames; fine-tuned in {:.1} s ({} rehearsal samples)", a.delta, a.blendshapes, a.frames, secs, sim.report.rehearsal_samples);
    println!("  MAE to the preferred targets, unseen frames: {p0:.4} -> {p1:.4} ({:+.0}%)", (p1 / p0 - 1.0) * 100.0);
    println!("  MAE of the other blendshapes, unseen frames: {o0:.4} -> {o1:.4} ({:+.1}%)", (o1 / o0 - 1.0) * 100.0);
    if a.json {
        println!("{}", json!({"preferred_mae_before": p0, "preferred_mae_after": p1, "other_mae_before": o0, "other_mae_after": o1, "seconds": {"finetune": secs}}));
    }
    Ok(())
}

#[derive(clap::Args)]
pub struct FinetuneArgs {
    #[arg(long)]
    adapter: PathBuf,
    /// A feedback log (JSON lines) written by the toolkit or the C ABI's adjustments
    #[arg(long)]
    feedback: PathBuf,
    /// The adapter's dataset, rehearsed so that it does not forget (recommended)
    #[arg(long)]
    dataset: Option<PathBuf>,
    #[arg(long, default_value_t = train::FinetuneConfig::default().epochs)]
    epochs: usize,
    /// Where to write the fine-tuned adapter (may be the input: written atomically)
    #[arg(long)]
    out: PathBuf,
    #[arg(long)]
    json: bool,
}

/// The offline human in the loop: an adapter fine-tuned on the user's logged adjustments.
pub fn finetune(a: FinetuneArgs) -> crate::Result<()> {
    let mut adapter = file::load(&a.adapter)?;
    let log = byoc_core::anim::feedback::read(&a.feedback)?;
    let d = a.dataset.as_deref().map(Dataset::load).transpose()?;
    let cfg = train::FinetuneConfig { epochs: a.epochs, ..Default::default() };
    let t0 = Instant::now();
    let r = log.finetune(&mut adapter, d.as_ref(), &cfg)?;
    file::save(&adapter, &a.out)?;
    if a.json {
        println!("{}", json!({"report": r, "torn_tail": log.torn_tail, "retracted": log.retracted, "seconds": t0.elapsed().as_secs_f64()}));
    } else {
        eprintln!(
            "fine-tuned on {} feedback samples ({} retracted{}), {} rehearsal samples, {} epochs in {:.1} s: wrote {}",
            r.feedback_samples,
            log.retracted,
            if log.torn_tail { ", a torn last line skipped" } else { "" },
            r.rehearsal_samples,
            r.epochs,
            t0.elapsed().as_secs_f64(),
            a.out.display()
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        model: super::ModelArgs,
    }

    #[test]
    fn the_command_line_defaults_are_the_librarys() {
        let cli = Cli::parse_from(["byoc"]);
        assert_eq!(cli.model.config().unwrap(), byoc_core::adapter::train::TrainConfig::default());
        let other = Cli::parse_from(["byoc", "--activation", "leaky:0.2", "--normalization", "pca:20", "--loss", "mse"]).model.config().unwrap();
        assert_eq!(super::activation_arg(other.activation), "leaky:0.2");
        assert_eq!(super::normalization_arg(other.normalization), "pca:20");
        assert_eq!(super::loss_arg(other.loss), "mse");
    }
}
