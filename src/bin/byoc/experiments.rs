//! `byoc experiments`: the paper's adapter experiments, repeated on our sample
//! characters, written to `docs/experiments.md` with plots. Every figure in that file
//! comes from this command.

use std::path::{Path, PathBuf};
use std::time::Instant;

use byoc::adapter::train::{self, Loss, TrainConfig, Trainer};
use byoc::adapter::{Activation, Adapter, NormalizationKind};
use byoc::character;
use byoc::dataset::{self, Dataset, Spec};
use byoc::sampling::Sampler;
use byoc::tracker::{FaceTracker, Mode};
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
    test_mae: f64,
    baseline_mae: f64,
    seconds: f64,
    epochs: usize,
}

fn run_training(d: &Dataset, cfg: TrainConfig) -> byoc::Result<(Adapter, f64)> {
    let t = Instant::now();
    let mut tr = Trainer::new(d, cfg)?;
    while !tr.step(5).done {}
    let a = tr.finish(d)?;
    Ok((a, t.elapsed().as_secs_f64()))
}

fn row(label: impl Into<String>, a: &Adapter, secs: f64) -> Row {
    let m = &a.meta.metrics;
    Row { label: label.into(), test_mae: m.test_mae, baseline_mae: m.baseline_mae, seconds: secs, epochs: m.epochs }
}

fn table(rows: &[Row], first: &str) -> String {
    let columns = first.matches('|').count() + 6;
    let mut s = format!("| {first} | test MAE | constant-mean MAE | ratio | epochs | training s |\n|{}\n", "---|".repeat(columns));
    for r in rows {
        s.push_str(&format!(
            "| {} | {:.4} | {:.4} | {:.3} | {} | {:.1} |\n",
            r.label,
            r.test_mae,
            r.baseline_mae,
            r.test_mae / r.baseline_mae,
            r.epochs,
            r.seconds
        ));
    }
    s
}

fn dataset_for(common: &crate::Common, work: &Path, name: &str, glb: &Path, spec: &Spec) -> byoc::Result<Dataset> {
    let dir = work.join("datasets").join(name);
    if let Ok(d) = Dataset::load(&dir) {
        if d.manifest.n == spec.n && d.manifest.spec.sampler == spec.sampler && d.manifest.spec.seed == spec.seed {
            eprintln!("experiments: dataset {name} (cached)");
            return Ok(d);
        }
    }
    eprintln!("experiments: dataset {name} ...");
    let c = character::load(glb, None)?;
    let mut t = FaceTracker::open(common.home.as_deref(), common.tracker_options(Mode::Video, 1))?;
    let pb = crate::progress::bar(spec.n, name);
    let d = dataset::generate(&c, &mut t, spec, |i, _| pb.set_position(i as u64))?;
    pb.finish_and_clear();
    d.save(&dir)?;
    Ok(d)
}

pub fn run(common: &crate::Common, a: Args) -> byoc::Result<()> {
    let started = Instant::now();
    let chars = Path::new("Samples~/Characters");
    let spec = Spec::new(a.n, 1);
    let mut paper_spec = Spec::new(a.n, 2);
    paper_spec.sampler = Sampler::PaperMix;
    let topologies = [("astronaut_simple25", 25, 0.0805), ("astronaut_arkit52", 52, 0.07), ("astronaut_unity66", 66, 0.1063), ("astronaut_vroid113", 113, 0.1076)];
    let mut data = std::collections::BTreeMap::new();
    for (name, ..) in topologies {
        data.insert(name, dataset_for(common, &a.work, name, &chars.join(format!("{name}.glb")), &spec)?);
    }
    for name in ["obama_arkit52", "obama2_arkit52"] {
        data.insert(name, dataset_for(common, &a.work, name, &chars.join(format!("{name}.glb")), &spec)?);
    }
    let paper = dataset_for(common, &a.work, "astronaut_arkit52_paper_mix", &chars.join("astronaut_arkit52.glb"), &paper_spec)?;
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
    let ridge = train::ridge_test_mae(d52, base.normalization, true, 1)?;

    // Table 2: the four topologies
    eprintln!("experiments: table 2 ...");
    let mut t2 = Vec::new();
    let mut t2json = Vec::new();
    for (name, n, paper_mae) in topologies {
        let (ad, s) = run_training(&data[name], base.clone())?;
        let m = &ad.meta.metrics;
        t2.push(format!("| {n} | {name} | {:.4} | {:.4} | {:.3} | {paper_mae} | {:.1} |\n", m.test_mae, m.baseline_mae, m.test_mae / m.baseline_mae, s));
        t2json.push(json!({"blendshapes": n, "character": name, "test_mae": m.test_mae, "baseline_mae": m.baseline_mae, "paper_mae": paper_mae, "per_blendshape": m.per_blendshape, "names": ad.meta.topology}));
    }

    // Sampler comparison: train on each sampler's data, test on both test sets
    eprintln!("experiments: samplers ...");
    let (paper_adapter, _) = run_training(&paper, base.clone())?;
    let cross = |ad: &Adapter, d: &Dataset| train::evaluate(ad, d).map(|m| (m.test_mae, m.baseline_mae));
    let s_rows = [("paper mix", &paper_adapter), ("ours (sparse, 5 active on average)", &default_52)];
    let mut samplers = String::from("| trained on | test: paper mix (MAE / const.) | test: ours (MAE / const.) |\n|---|---|---|\n");
    for (label, ad) in s_rows {
        let (p, pb) = cross(ad, &paper)?;
        let (o, ob) = cross(ad, d52)?;
        samplers.push_str(&format!("| {label} | {p:.4} / {pb:.4} | {o:.4} / {ob:.4} |\n"));
    }

    // Same topology, different appearance: train on one face, test on the others
    eprintln!("experiments: appearances ...");
    let mut app = String::from("| trained on | test: astronaut | test: obama | test: obama2 |\n|---|---|---|---|\n");
    for train_on in ["astronaut_arkit52", "obama_arkit52", "obama2_arkit52"] {
        let (ad, _) = if train_on == "astronaut_arkit52" { (default_52.clone(), 0.0) } else { run_training(&data[train_on], base.clone())? };
        let mut cells = Vec::new();
        for test_on in ["astronaut_arkit52", "obama_arkit52", "obama2_arkit52"] {
            let (m, b) = cross(&ad, &data[test_on])?;
            cells.push(format!("{m:.4} ({:.2})", m / b));
        }
        app.push_str(&format!("| {train_on} | {} |\n", cells.join(" | ")));
    }

    // report
    let results = json!({"table2": t2json, "default_52_per_blendshape": default_52.meta.metrics.per_blendshape, "names_52": default_52.meta.topology});
    let plots = a.out.join("experiments");
    std::fs::create_dir_all(&plots).map_err(|e| byoc::Error::io(&plots, e))?;
    let results_path = plots.join("results.json");
    byoc::fsutil::write_atomic(&results_path, serde_json::to_string_pretty(&results).expect("json").as_bytes())?;
    let plotted = std::process::Command::new(&a.python).arg("tools/plot_experiments.py").arg(&results_path).arg(&plots).status().map(|s| s.success()).unwrap_or(false);
    let mut md = String::new();
    md.push_str("# Adapter experiments\n\n");
    md.push_str(&format!(
        "Made by `byoc experiments` (`make experiments`) in {:.0} s on this 2-core machine. Every dataset: {} samples of the sample character, \
         split 80/10/10, our default sampler unless stated, head/light/background augmentation, tracked by the base model. \
         MAE is over all blendshapes of the test split; beside it the MAE of always predicting the training labels' mean, \
         and their ratio (lower is better; 1 means nothing learned).\n\n",
        started.elapsed().as_secs_f64(),
        a.n
    ));
    md.push_str("## Table 1: model variants (ARKit-52 character)\n\nThe paper's ablation: hidden size, activation, clamp. Our default otherwise (L1 loss, PCA 160 with one shared scale, head-pose inputs).\n\n");
    md.push_str(&table(&t1, "hidden | activation | clamp"));
    md.push_str("\nAnd the choices we made, each changed alone from our default:\n\n");
    md.push_str(&table(&t1b, "variant"));
    md.push_str(&format!("\nRidge regression on the same inputs (λ picked on validation): test MAE {ridge:.4}.\n\n"));
    md.push_str("## Table 2: topologies\n\nThe paper reports MAE 0.0805 / 0.07 / 0.1063 / 0.1076 for 25 / 50 / 66 / 113 blendshapes on its own characters and data; ours are other characters, samplers and base model, so compare ratios to the constant predictor rather than raw MAE.\n\n| blendshapes | character | test MAE | constant-mean MAE | ratio | paper MAE | training s |\n|---|---|---|---|---|---|---|\n");
    for r in &t2 {
        md.push_str(r);
    }
    if plotted {
        md.push_str("\n![ratio to the constant predictor per topology](experiments/topologies.png)\n\n![per-blendshape test MAE, ARKit-52](experiments/per_blendshape_52.png)\n");
    }
    md.push_str("\n## Samplers: the paper's mix against ours\n\nEach adapter tested on both test sets (same character; MAE / constant-mean MAE of that test set).\n\n");
    md.push_str(&samplers);
    md.push_str("\n## Same topology, different appearance\n\nARKit-52 on three faces. Each cell: test MAE (ratio to that test set's constant predictor). Features are relative to each character's own rest pose.\n\n");
    md.push_str(&app);
    byoc::fsutil::write_atomic(&a.out.join("experiments.md"), md.as_bytes())?;
    println!("wrote {} ({:.0} s)", a.out.join("experiments.md").display(), started.elapsed().as_secs_f64());
    Ok(())
}
