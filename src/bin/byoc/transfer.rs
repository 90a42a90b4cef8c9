//! `byoc transfer`: the cross-face matrix. For characters of one topology, an adapter is
//! trained on each one's renders and tested on every other one's (a performance seen on a
//! different face), beside MediaPipe's own blendshape scores mapped by name (no adapter at
//! all: the peer a user would otherwise pick, `train::mediapipe_peer`) and the trivial
//! predictors. Figures are
//! printed, never asserted; `--json` prints them as one object.

use std::path::{Path, PathBuf};

use byoc::adapter::train::{self, TrainConfig, Trainer};
use byoc::adapter::Metrics;
use byoc::character;
use byoc::dataset::{self, Dataset, Spec};
use byoc::sampling::Sampler;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Characters of one topology (at least two)
    #[arg(required = true, num_args = 2..)]
    characters: Vec<PathBuf>,
    /// Samples per character dataset
    #[arg(long, default_value_t = 2000)]
    n: usize,
    #[arg(long, default_value = "default")]
    sampler: String,
    #[command(flatten)]
    model: crate::adapt::ModelArgs,
    /// Datasets are cached here between runs
    #[arg(long, default_value = "out/transfer")]
    work: PathBuf,
    #[arg(long)]
    json: bool,
}

fn dataset_for(common: &crate::Common, work: &Path, glb: &Path, spec: &Spec) -> byoc::Result<Dataset> {
    let stem = glb.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    let sampler: String = serde_json::to_string(&spec.sampler).unwrap_or_default().chars().filter(|c| c.is_alphanumeric() || *c == '.').collect();
    let dir = work.join(format!("{stem}_{}_{sampler}", spec.n));
    if let Ok(d) = Dataset::load(&dir) {
        if d.manifest.n == spec.n && d.manifest.spec.sampler == spec.sampler && d.manifest.spec.seed == spec.seed {
            eprintln!("transfer: dataset {stem} (cached in {})", dir.display());
            return Ok(d);
        }
    }
    let c = character::load(glb, None)?;
    let mut trackers = common.dataset_trackers()?;
    let pb = crate::progress::bar(spec.n, &stem);
    let d = dataset::generate_with(&c, &mut trackers, spec, |i, _| pb.set_position(i as u64))?;
    pb.finish_and_clear();
    d.save(&dir)?;
    Ok(d)
}

fn cell(m: &Metrics) -> String {
    format!("{:.2} r {}", m.ratio, m.mean_r.map_or("-".into(), |r| format!("{r:.2}")))
}

pub fn run(common: &crate::Common, a: Args) -> byoc::Result<()> {
    let mut spec = Spec::new(a.n, 1);
    spec.sampler = Sampler::parse(&a.sampler)?;
    let cfg: TrainConfig = a.model.config()?;
    let data: Vec<Dataset> = a.characters.iter().map(|c| dataset_for(common, &a.work, c, &spec)).collect::<byoc::Result<_>>()?;
    if data.iter().any(|d| d.manifest.topology != data[0].manifest.topology) {
        return Err(byoc::Error::invalid("the characters must share one topology (names and order)"));
    }
    let names: Vec<String> = data.iter().map(|d| d.manifest.character.clone()).collect();
    let mut matrix = vec![vec![Metrics::default(); data.len()]; data.len()];
    for (i, d) in data.iter().enumerate() {
        eprintln!("transfer: training on {} ...", names[i]);
        let mut t = Trainer::new(d, cfg.clone())?;
        while !t.step(5).done {}
        let adapter = t.finish(d)?;
        for (j, e) in data.iter().enumerate() {
            matrix[i][j] = train::evaluate(&adapter, e)?;
        }
    }
    let peer: Vec<Metrics> = data.iter().map(train::mediapipe_peer).collect();
    println!("cross-face transfer ({} samples per character, sampler {}, inputs {:?}); each cell: ratio to the better trivial predictor, mean r", a.n, a.sampler, cfg.inputs);
    println!("{:<28} {}", "trained on \\ tested on", names.iter().map(|n| format!("{n:>22}")).collect::<String>());
    for (i, row) in matrix.iter().enumerate() {
        println!("{:<28} {}", names[i], row.iter().map(|s| format!("{:>22}", cell(s))).collect::<String>());
    }
    println!("{:<28} {}", "MediaPipe's scores (none)", peer.iter().map(|s| format!("{:>22}", cell(s))).collect::<String>());
    let off: Vec<&Metrics> = matrix.iter().enumerate().flat_map(|(i, r)| r.iter().enumerate().filter(move |(j, _)| *j != i).map(|(_, s)| s)).collect();
    let diag: Vec<&Metrics> = matrix.iter().enumerate().map(|(i, r)| &r[i]).collect();
    let avg = |v: &[&Metrics], f: &dyn Fn(&Metrics) -> Option<f64>| v.iter().filter_map(|s| f(s)).sum::<f64>() / v.len().max(1) as f64;
    println!(
        "own face: mean ratio {:.2}, key r {:.2}; other faces: mean ratio {:.2} (worst {:.2}), key r {:.2}; MediaPipe alone: mean ratio {:.2}, key r {:.2}",
        avg(&diag, &|s| Some(s.ratio)),
        avg(&diag, &|s| s.key_r),
        avg(&off, &|s| Some(s.ratio)),
        off.iter().map(|s| s.ratio).fold(0.0, f64::max),
        avg(&off, &|s| s.key_r),
        avg(&peer.iter().collect::<Vec<_>>(), &|s| Some(s.ratio)),
        avg(&peer.iter().collect::<Vec<_>>(), &|s| s.key_r),
    );
    if a.json {
        println!(
            "{}",
            json!({
                "characters": names, "n": a.n, "sampler": a.sampler, "training": cfg,
                "matrix": matrix.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "mediapipe": peer.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>(),
            })
        );
    }
    Ok(())
}
