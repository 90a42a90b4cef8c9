//! `byoc experiments`: the paper's adapter experiments, repeated on our sample
//! characters, written to `docs/experiments.md` with plots. Every figure in that file
//! comes from this command.

use std::path::{Path, PathBuf};
use std::time::Instant;

use byoc_core::adapter::train::{self, Loss, TrainConfig, Trainer};
use byoc_core::adapter::{Activation, Adapter, Inputs, Metrics, NormalizationKind};
use byoc_core::synth::character;
use byoc_core::synth::dataset::{self, Dataset, Spec};
use byoc_core::synth::sampling::Sampler;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Where the report and plots go
    #[arg(long, default_value = "docs")]
    out: PathBuf,
    /// Datasets are cached here between runs
    #[arg(long, default_value = "out/experiments")]
    work: PathBuf,
    #[arg(long, default_value_t = 10000)]
    n: usize,
    #[arg(long, default_value = ".cache/venv/bin/python")]
    python: PathBuf,
}

struct Row {
    label: String,
    m: Metrics,
    seconds: f64,
}

fn run_training(d: &Dataset, cfg: TrainConfig) -> crate::Result<(Adapter, f64)> {
    let t = Instant::now();
    let mut tr = Trainer::new(d, cfg)?;
    while !tr.step(5).done {}
    let a = tr.finish()?;
    Ok((a, t.elapsed().as_secs_f64()))
}

fn row(label: impl Into<String>, a: &Adapter, secs: f64) -> Row {
    Row { label: label.into(), m: a.meta.metrics.clone(), seconds: secs }
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

/// The honest columns, in the order of every table here.
const METRIC_HEADER: &str = "test MAE | zero MAE | mean MAE | ratio to better | active MAE | false act. | mean r | key r";

fn metric_cells(m: &Metrics) -> String {
    format!(
        "{:.4} | {:.4} | {:.4} | **{:.2}** | {} | {} | {} | {}",
        m.test_mae, m.zero_mae, m.baseline_mae, m.ratio, opt(m.active_mae, 3), opt(m.false_activation, 3), opt(m.mean_r, 2), opt(m.key_r, 2)
    )
}

fn table(rows: &[Row], first: &str) -> String {
    let columns = first.matches('|').count() + 11;
    let mut s = format!("| {first} | {METRIC_HEADER} | epochs | training s |\n|{}\n", "---|".repeat(columns));
    for r in rows {
        s.push_str(&format!("| {} | {} | {} | {:.1} |\n", r.label, metric_cells(&r.m), r.m.epochs, r.seconds));
    }
    s
}

/// The dataset `name` from the cache in `work`, or rendered; `log` gets its name and
/// whether it was rendered (the report says how much of the run's time that was).
fn dataset_for(common: &crate::Common, work: &Path, name: &str, glb: &Path, spec: &Spec, log: &mut Vec<(String, bool)>) -> crate::Result<Dataset> {
    let dir = work.join("datasets").join(name);
    let c = character::load(glb, None)?;
    if let Ok(d) = Dataset::load(&dir) {
        if d.manifest.made_like(spec, &c.topology()) {
            eprintln!("experiments: dataset {name} (cached)");
            log.push((name.to_string(), false));
            return Ok(d);
        }
    }
    eprintln!("experiments: dataset {name} ...");
    let mut trackers = common.dataset_trackers()?;
    let pb = crate::progress::bar(spec.n, name);
    let d = dataset::generate_with(&c, &mut trackers, spec, |i, _| pb.set_position(i as u64))?;
    pb.finish_and_clear();
    d.save(&dir)?;
    log.push((name.to_string(), true));
    Ok(d)
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let started = Instant::now();
    let chars = Path::new("Samples~/Characters");
    let spec = Spec::new(a.n, 1);
    let mut paper_spec = Spec::new(a.n, 2);
    paper_spec.sampler = Sampler::PaperMix;
    let topologies = [("astronaut_simple25", 25, 0.0805), ("astronaut_arkit52", 52, 0.07), ("astronaut_unity66", 66, 0.1063), ("astronaut_vroid113", 113, 0.1076)];
    let mut data = std::collections::BTreeMap::new();
    let mut datasets = Vec::new();
    for (name, ..) in topologies {
        data.insert(name, dataset_for(common, &a.work, name, &chars.join(format!("{name}.glb")), &spec, &mut datasets)?);
    }
    for name in ["obama_arkit52", "obama2_arkit52"] {
        data.insert(name, dataset_for(common, &a.work, name, &chars.join(format!("{name}.glb")), &spec, &mut datasets)?);
    }
    let paper = dataset_for(common, &a.work, "astronaut_arkit52_paper_mix", &chars.join("astronaut_arkit52.glb"), &paper_spec, &mut datasets)?;
    let mut sparse_spec = Spec::new(a.n, 3);
    sparse_spec.sampler = Sampler::Sparse { mean_active: 5.0 };
    let sparse = dataset_for(common, &a.work, "astronaut_arkit52_sparse", &chars.join("astronaut_arkit52.glb"), &sparse_spec, &mut datasets)?;
    let base = TrainConfig::default();
    let d52 = &data["astronaut_arkit52"];

    // Table 1: hidden size x activation x clamp (the paper's ablation), on ARKit-52
    eprintln!("experiments: table 1 ...");
    let mut t1 = Vec::new();
    for hidden in [100, 256, 384] {
        for (act_name, act) in [("ReLU", Activation::Relu), ("LeakyReLU", Activation::LeakyRelu { slope: 0.01 })] {
            for clamp in [true, false] {
                let cfg = TrainConfig { hidden, activation: act, clamp, ..base.clone() };
                let (ad, s) = run_training(d52, cfg)?;
                t1.push(row(format!("{hidden} | {act_name} | {}", if clamp { "yes" } else { "no" }), &ad, s));
            }
        }
    }
    let mut t1b = Vec::new();
    let (ad, s) = run_training(d52, TrainConfig { loss: Loss::Mse, ..base.clone() })?;
    t1b.push(row("MSE loss (the paper's)", &ad, s));
    let (ad, s) = run_training(d52, TrainConfig { normalization: NormalizationKind::Pca { components: 160, whiten: true }, ..base.clone() })?;
    t1b.push(row("whitened PCA", &ad, s));
    let (ad, s) = run_training(d52, TrainConfig { pose_inputs: false, ..base.clone() })?;
    t1b.push(row("no head-pose inputs", &ad, s));
    let (default_52, s) = run_training(d52, base.clone())?;
    t1b.push(row("our default (L1, PCA 160 shared scale, pose inputs)", &default_52, s));
    let ridge = train::ridge_test_mae(d52, base.normalization, base.inputs, true, 1)?;

    // Table 2: the four topologies
    eprintln!("experiments: table 2 ...");
    let mut t2 = Vec::new();
    let mut t2json = Vec::new();
    for (name, n, paper_mae) in topologies {
        let (ad, s) = run_training(&data[name], base.clone())?;
        let m = &ad.meta.metrics;
        t2.push(format!("| {n} | {name} | {} | {paper_mae} | {s:.1} |\n", metric_cells(m)));
        t2json.push(json!({"blendshapes": n, "character": name, "test_mae": m.test_mae, "zero_mae": m.zero_mae, "baseline_mae": m.baseline_mae, "ratio": m.ratio, "paper_mae": paper_mae, "per_blendshape": m.per_blendshape, "names": ad.meta.topology}));
    }

    // Sampler comparison: train on each sampler's data, test on both test sets
    eprintln!("experiments: samplers ...");
    let (paper_adapter, _) = run_training(&paper, base.clone())?;
    let (sparse_adapter, _) = run_training(&sparse, base.clone())?;
    let cross = |ad: &Adapter, d: &Dataset| train::evaluate(ad, d);
    let cell = |m: &Metrics| format!("{:.4}: {:.2} of {}, r {}", m.test_mae, m.ratio, if m.zero_mae <= m.baseline_mae { "zero" } else { "mean" }, opt(m.mean_r, 2));
    let s_rows = [("paper mix", &paper_adapter), ("sparse (layout 1's default, 5 active on average)", &sparse_adapter), ("expressions (the default)", &default_52)];
    let mut samplers = String::from("| trained on | test: paper mix | test: sparse | test: expressions |\n|---|---|---|---|\n");
    for (label, ad) in s_rows {
        samplers.push_str(&format!("| {label} | {} | {} | {} |\n", cell(&cross(ad, &paper)?), cell(&cross(ad, &sparse)?), cell(&cross(ad, d52)?)));
    }

    // Same topology, different appearance: train on one face, test on the others, for
    // each choice of inputs (what transfers across faces)
    eprintln!("experiments: appearances ...");
    let faces = ["astronaut_arkit52", "obama_arkit52", "obama2_arkit52"];
    let mut app = String::new();
    let mut matrices = Vec::new();
    // real photos of one person, calibrated on the smiling portrait: the speaking one must
    // open the jaw (jawOpen of the astronaut adapter, per choice of inputs)
    let photos = byoc_core::onnx::runtime::find_home(common.home.as_deref())?.join("samples/photos");
    let mut still = byoc_core::face::tracker::FaceTracker::open(common.home.as_deref(), common.tracker_options(byoc_core::face::tracker::Mode::Still, 1))?;
    let mut read = |name: &str| -> crate::Result<byoc_core::face::tracker::TrackedFace> {
        let img = byoc_core::face::frame::RgbImage::load(&photos.join(name))?;
        still.process(&img.frame())?.into_iter().next().ok_or_else(|| crate::Error::invalid(format!("no face in {name}")))
    };
    let (smiling, speaking) = (read("obama.jpg")?, read("obama2.jpg")?);
    let calm = byoc_core::face::features::Neutral::calibrated((&smiling).into())?;
    let mut real = String::from("\n### Real photos: jawOpen of the astronaut adapter\n\nobama2.jpg (speaking) with obama.jpg (smiling, mouth closed) as the calibration frame; the last row is MediaPipe's own jawOpen score on each photo.\n\n| adapter | jawOpen, calibration frame | jawOpen, speaking |\n|---|---|---|\n");
    let alone = TrainConfig { mediapipe_prior: 0.0, score_gain_jitter: 0.0, ..base.clone() };
    let default_label = format!("{}, gain jitter {}, MediaPipe prior {}", base.inputs.name(), base.score_gain_jitter, base.mediapipe_prior);
    let variants = [
        (TrainConfig { inputs: Inputs::Offsets, ..alone.clone() }, "landmark offsets only (layout 1's input; no prior, no jitter)".to_string()),
        (TrainConfig { inputs: Inputs::Scores, ..alone.clone() }, "MediaPipe's scores, the adapter alone (no prior, no gain jitter)".to_string()),
        (TrainConfig { inputs: Inputs::All, ..alone.clone() }, "offsets and scores (no prior, no jitter)".to_string()),
        (base.clone(), format!("{default_label} (the default without the face library)")),
    ];
    let mut default_faces = Vec::new();
    for (cfg, label) in variants {
        app.push_str(&format!("\n### {label}\n\n| trained on | test: astronaut | test: obama | test: obama2 |\n|---|---|---|---|\n"));
        let (mut off, mut off_r, mut cells_n) = (0.0, 0.0, 0);
        let mut matrix = Vec::new();
        for train_on in faces {
            let (ad, _) = if cfg == base && train_on == "astronaut_arkit52" { (default_52.clone(), 0.0) } else { run_training(&data[train_on], cfg.clone())? };
            if train_on == "astronaut_arkit52" {
                let jaw = ad.meta.topology.iter().position(|n| n == "jawOpen").expect("ARKit");
                let at = |f: &byoc_core::face::tracker::TrackedFace| -> crate::Result<f32> { Ok(ad.predict(&calm.features(f.into())?, [f.pose.yaw, f.pose.pitch, f.pose.roll])?[jaw]) };
                real.push_str(&format!("| {label} | {:.2} | {:.2} |\n", at(&smiling)?, at(&speaking)?));
            }
            let mut row = Vec::new();
            let mut cells = Vec::new();
            for test_on in faces {
                let m = cross(&ad, &data[test_on])?;
                row.push(m.ratio);
                if test_on != train_on {
                    off += m.ratio;
                    off_r += m.mean_r.unwrap_or(0.0);
                    cells_n += 1;
                }
                cells.push(cell(&m));
            }
            app.push_str(&format!("| {train_on} | {} |\n", cells.join(" | ")));
            matrix.push(row);
            if cfg == base {
                default_faces.push(ad);
            }
        }
        matrices.push(json!({"inputs": label, "faces": faces, "ratio": matrix}));
        if cfg == base {
            let peer: Vec<String> = faces.iter().map(|f| cell(&train::mediapipe_peer(&data[f]))).collect();
            app.push_str(&format!("| MediaPipe's scores, no adapter | {} |\n", peer.join(" | ")));
        }
        app.push_str(&format!("\nOff-diagonal mean: ratio {:.2}, r {:.2}.\n", off / cells_n as f64, off_r / cells_n as f64));
    }
    // the default as `byoc adapt` makes it: beside its character's renders, the face
    // library's (`byoc faces`, built by `make demo`); every cell leaves out its two faces
    eprintln!("experiments: the face library ...");
    let library_dir = byoc_core::onnx::runtime::find_home(common.home.as_deref())?.join("faces");
    if !library_dir.is_dir() {
        return Err(crate::Error::invalid(format!("no face library in {}: build it with `make library` (or `byoc faces`)", library_dir.display())));
    }
    let sets: Vec<Dataset> = faces.iter().map(|f| data[f].clone()).collect();
    let names: Vec<String> = sets.iter().map(|d| d.manifest.character.clone()).collect();
    let library = crate::transfer::library_matrix(&library_dir, &sets, &sets, &names, &base, &[])?;
    let library_label = format!("the default: {default_label} and the face library ({})", library.faces.join(", "));
    app.push_str(&format!(
        "\n### {library_label}\n\nEach cell's adapter is trained on its character's renders and the library's, never on the two faces of the cell (`byoc transfer --faces`).\n\n| trained on | test: astronaut | test: obama | test: obama2 |\n|---|---|---|---|\n"
    ));
    let off_diagonal = |m: &[Vec<Metrics>]| -> (f64, f64, f64) {
        let cells: Vec<&Metrics> = m.iter().enumerate().flat_map(|(i, row)| row.iter().enumerate().filter(move |(j, _)| *j != i).map(|(_, c)| c)).collect();
        let own = m.iter().enumerate().map(|(i, row)| row[i].ratio).sum::<f64>() / m.len() as f64;
        let n = cells.len() as f64;
        (cells.iter().map(|c| c.ratio).sum::<f64>() / n, cells.iter().map(|c| c.mean_r.unwrap_or(0.0)).sum::<f64>() / n, own)
    };
    for (i, f) in faces.iter().enumerate() {
        app.push_str(&format!("| {f} | {} |\n", library.matrix[i].iter().map(|m| cell(m)).collect::<Vec<_>>().join(" | ")));
    }
    let (off, r, own) = off_diagonal(&library.matrix);
    app.push_str(&format!("\nOff-diagonal mean: ratio {off:.2}, r {r:.2}; own face {own:.2}."));
    if let Some(bare) = &library.without_prior {
        let (off_bare, r_bare, own_bare) = off_diagonal(bare);
        app.push_str(&format!(" The same adapters without the MediaPipe prior: ratio {off_bare:.2}, r {r_bare:.2}; own face {own_bare:.2}."));
    }
    app.push('\n');
    matrices.push(json!({"inputs": "the face library (default)", "faces": faces, "ratio": library.matrix.iter().map(|row| row.iter().map(|m| m.ratio).collect::<Vec<_>>()).collect::<Vec<_>>()}));
    {
        let ad = &library.own_adapters[0];
        let jaw = ad.meta.topology.iter().position(|n| n == "jawOpen").expect("ARKit");
        let at = |f: &byoc_core::face::tracker::TrackedFace| -> crate::Result<f32> { Ok(ad.predict(&calm.features(f.into())?, [f.pose.yaw, f.pose.pitch, f.pose.roll])?[jaw]) };
        real.push_str(&format!("| the default with the face library | {:.2} | {:.2} |\n", at(&smiling)?, at(&speaking)?));
    }
    real.push_str(&format!(
        "| MediaPipe's own score (no adapter) | {:.2} | {:.2} |\n",
        smiling.scores[25],
        speaking.scores[25]
    ));
    app.push_str(&real);

    // a real person's captured take, played on each face and on the take's own head
    eprintln!("experiments: the captured take ...");
    let take = byoc_core::onnx::runtime::find_home(common.home.as_deref())?.join("samples/performance/facecap.glb");
    let face_paths: Vec<PathBuf> = faces.iter().map(|f| chars.join(format!("{f}.glb"))).collect();
    let perf = crate::transfer::performance_sections(common, &take, &face_paths, None, &[&library.own_adapters, &default_faces], &[], None, true)?.0;
    app.push_str(&format!(
        "\n## A real person's performance\n\nA take captured from a real person with a face-capture app ({} frames at 30 fps, {} ARKit channels with their weights; provisioned from PyPI, never committed: `samples/performance/facecap.glb`). \
         It is played on each sample face (the performance rendered on the character itself) and on the take's own head, an artist-made head no adapter saw (the performance coming from another face), \
         read by each face's adapter and, on the same frames, by MediaPipe's own scores with no adapter: the peer a user would otherwise pick. \
         Scored against the captured weights; frames without a face count as predicting 0. \
         Rows marked *2nd half* score the take's second half only; *+ range* applies a performer's range (`byoc range`) calibrated on its first half: the face at rest as the neutral, and for each named expression the first-half frame where the captured weights of its blendshapes are highest, meant at that weight. \
         The same figures: `byoc transfer Samples~/Characters/{{astronaut,obama,obama2}}_arkit52.glb --faces $BYOC_HOME/faces --performance $BYOC_HOME/samples/performance/facecap.glb`.\n",
        perf[0].frames,
        perf[0].channels.len()
    ));
    for (section, title) in perf.iter().zip(["The default adapters (with the face library)", "The adapters trained on their character alone (`--no-faces`)"]) {
        app.push_str(&format!("\n### {title}\n\n| reader | frames | faces found | MAE | zero MAE | ratio to better | mean r | key r |\n|---|---|---|---|---|---|---|---|\n"));
        for r in &section.rows {
            let m = &r.metrics;
            app.push_str(&format!("| {} | {} | {}/{} | {:.4} | {:.4} | **{:.2}** | {} | {} |\n", r.reader, r.frames, r.found, r.scored, m.test_mae, m.zero_mae, m.ratio, opt(m.mean_r, 2), opt(m.key_r, 2)));
        }
        if let Some(line) = crate::transfer::beat_peer_line(section) {
            let mut line = line;
            line[..1].make_ascii_uppercase();
            app.push_str(&format!("\n{line}.\n"));
        }
    }

    // report
    let results = json!({"table2": t2json, "default_52_per_blendshape": default_52.meta.metrics.per_blendshape, "names_52": default_52.meta.topology, "transfer": matrices});
    let plots = a.out.join("experiments");
    std::fs::create_dir_all(&plots).map_err(|e| crate::Error::io(&plots, e))?;
    let results_path = plots.join("results.json");
    byoc_core::util::fsutil::write_atomic(&results_path, serde_json::to_string_pretty(&results).expect("json").as_bytes())?;
    let plotted = std::process::Command::new(&a.python).arg("tools/plot_experiments.py").arg(&results_path).arg(&plots).status().map(|s| s.success()).unwrap_or(false);
    let mut md = String::new();
    md.push_str("# Adapter experiments\n\n");
    md.push_str(&format!(
        "Made by `byoc experiments` (`make experiments`) in {:.0} s on this 2-core machine, {}. Every dataset: {} samples of the sample character, \
         split 80/10/10, our default sampler unless stated, head/light/background augmentation, tracked by the base model. \
         MAE is over all blendshapes of the test split. Beside it, the two trivial predictors: always 0 (zero MAE) and always the \
         training labels' mean (mean MAE); **ratio to better** is test MAE over the better of the two (below 1 the adapter \
         carries information; labels are sparse, so 0 is usually the one to beat). Active MAE: entries whose label is >= 0.1; \
         false activation: mean output where the label is 0; mean r: per-channel Pearson r averaged; key r: over jawOpen, \
         blinks, smiles, browInnerUp, funnel, pucker, eyeWide and mouthClose. Features: layout {} (FaceLandmarker v2 landmark offsets and \
         MediaPipe's blendshape scores, both relative to the rest pose).\n\n",
        started.elapsed().as_secs_f64(),
        {
            let rendered: Vec<&str> = datasets.iter().filter(|(_, r)| *r).map(|(n, _)| n.as_str()).collect();
            match rendered.len() {
                0 => "every dataset cached from an earlier run".to_string(),
                n if n == datasets.len() => "every dataset rendered in this run".to_string(),
                n => format!("{n} of the {} datasets rendered in this run ({}), the others cached", datasets.len(), rendered.join(", ")),
            }
        },
        a.n,
        byoc_core::face::features::FEATURE_VERSION
    ));
    md.push_str("## Table 1: model variants (ARKit-52 character)\n\nThe paper's ablation: hidden size, activation, clamp. Our default otherwise (L1 loss, PCA 160 with one shared scale, head-pose inputs), trained on the character's renders alone here and in the next two sections: the face library's part is measured with the cross-face tables below.\n\n");
    md.push_str(&table(&t1, "hidden | activation | clamp"));
    md.push_str("\nAnd the choices we made, each changed alone from our default:\n\n");
    md.push_str(&table(&t1b, "variant"));
    md.push_str(&format!("\nRidge regression on the same inputs (λ picked on validation): test MAE {ridge:.4}.\n\n"));
    md.push_str("## Table 2: topologies\n\nThe paper reports MAE 0.0805 / 0.07 / 0.1063 / 0.1076 for 25 / 50 / 66 / 113 blendshapes on its own characters and data; ours are other characters, samplers and base model, so compare ratios to the trivial predictors rather than raw MAE. (The paper reports no trivial predictor.)\n\n| blendshapes | character | test MAE | zero MAE | mean MAE | ratio to better | active MAE | false act. | mean r | key r | paper MAE | training s |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &t2 {
        md.push_str(r);
    }
    if plotted {
        md.push_str("\n![test MAE per topology beside the trivial predictors](experiments/topologies.png)\n\n![per-blendshape test MAE, ARKit-52](experiments/per_blendshape_52.png)\n");
    }
    md.push_str("\n## Samplers: the paper's mix against ours\n\nThe paper's mix; layout 1's sparse sampler; the expressions sampler (mixes of expression atoms such as a smile, a viseme or a blink over a dense low-level base, crates/byoc-core/src/synth/expressions.rs), the default. Each adapter tested on every test set (same character): test MAE, its ratio to the better trivial predictor of that test set, mean r.\n\n");
    md.push_str(&samplers);
    md.push_str(&format!("\n## Same topology, different appearance: what transfers\n\nARKit-52 on three faces; an adapter trained on one face is tested on the others' renders. Each cell: test MAE, its ratio to the better trivial predictor of that test set, mean r. Features are relative to each character's own rest pose. The rest poses are neutral (`shapes::neutralize` closes the photos' lips and brings the mouth corners to the lip line); cheeks and eyes keep the photos' expressions. The first three tables are the adapter alone with each choice of inputs; the fourth adds identity augmentation in score space (each training sample's scores scaled by random per-channel gains in [e^-{g}, e^{g}]) and mixes MediaPipe's own score into every output of the same name (`(1 - {a}) * adapter + {a} * score`); the last, the default, trains it with the face library as well.\n", g = TrainConfig::default().score_gain_jitter, a = TrainConfig::default().mediapipe_prior));
    md.push_str(&app);
    if plotted {
        md.push_str("\n![cross-face ratio to the better trivial predictor, per choice of inputs](experiments/transfer.png)\n");
    }
    byoc_core::util::fsutil::write_atomic(&a.out.join("experiments.md"), md.as_bytes())?;
    println!("wrote {} ({:.0} s)", a.out.join("experiments.md").display(), started.elapsed().as_secs_f64());
    Ok(())
}
