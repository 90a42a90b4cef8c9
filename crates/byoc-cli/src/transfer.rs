//! `byoc transfer`: the cross-face matrix. For characters of one topology, an adapter is
//! trained on each one's renders and tested on every other one's (a performance seen on a
//! different face), beside MediaPipe's own blendshape scores mapped by name (no adapter at
//! all: the peer a user would otherwise pick, `train::mediapipe_peer`) and the trivial
//! predictors. Figures are
//! printed, never asserted; `--json` prints them as one object.

use std::path::{Path, PathBuf};

use byoc_core::adapter::train::{self, TrainConfig, Trainer};
use byoc_core::adapter::Metrics;
use byoc_core::synth::character;
use byoc_core::synth::dataset::{self, Dataset, Spec};
use byoc_core::synth::performance::{play, Performance, Playback};
use byoc_core::face::blendshapes::NAMES;
use byoc_core::synth::sampling::Sampler;
use serde_json::json;

#[derive(clap::Args)]
pub struct Args {
    /// Characters with the blendshape names of the first (at least two); each is read by
    /// those names, whatever its own order (a VRoid's ARKit set beside the sample faces)
    #[arg(required = true, num_args = 2..)]
    characters: Vec<PathBuf>,
    /// Samples per character dataset
    #[arg(long, default_value_t = 2000)]
    n: usize,
    #[arg(long, default_value = "default")]
    sampler: String,
    /// Identity augmentation of every character's dataset (see `byoc dataset --help`)
    #[arg(long, default_value_t = Spec::new(1, 1).identity_warp)]
    identity_warp: f32,
    /// Which blendshapes of the first character: arkit | vrm | raw | a JSON list of names |
    /// a topology JSON file (e.g. `arkit` for a VRoid export that carries several sets);
    /// the others are read by the names it gives
    #[arg(long)]
    topology: Option<character::TopologyChoice>,
    #[command(flatten)]
    model: crate::adapt::ModelArgs,
    /// A captured performance (a glTF head whose ARKit morph weights are animated, e.g.
    /// provisioned `samples/performance/facecap.glb`): each adapter also reads the take
    /// played on its own character and on the take's own head, scored against the
    /// captured weights beside MediaPipe's raw scores
    #[arg(long)]
    performance: Option<PathBuf>,
    /// With --performance, also write what the base model read of the take on each face
    /// (and on its own head) here, one folder per face (`Playback::save`: features, pose,
    /// the take's weights), for `tools/adapter_probe.py` to score what-if adapters on
    #[arg(long, requires = "performance", value_name = "DIR")]
    save_playbacks: Option<PathBuf>,
    /// With --performance, read the take with its neutral frame alone, as a performer who
    /// skipped the head-turn calibration (by default each face's rest is also read turning
    /// its head, `face::pose_calibration`, as the datasets' renders are)
    #[arg(long, requires = "performance")]
    no_head_turns: bool,
    /// Also, for each character, an adapter trained on the renders of all the *other*
    /// characters at once (leave one out) and tested on that one: how much seeing many
    /// faces helps reading a new one
    #[arg(long)]
    pool: bool,
    /// Characters whose renders are added to every adapter's training set (the bundled
    /// sample faces, say), never tested on: a second matrix, each character's adapter
    /// trained on its own renders and theirs, tested on the characters as above
    #[arg(long, num_args = 1..)]
    companions: Vec<PathBuf>,
    /// A face library (`byoc faces`), as `byoc adapt` trains with it: a third matrix, each
    /// cell's adapter trained on its character's renders and the library's faces except
    /// the two faces of the cell, so that no adapter is tested on a face it has seen
    #[arg(long)]
    faces: Option<PathBuf>,
    /// Also score the adapters with the MediaPipe prior at each of these weights
    /// (0,0.5,0.75,1; it is mixed in when predicting, so these are the same adapters): those
    /// trained on their character alone on the matrix, and with --faces the face library's
    /// on its matrix and on the captured take
    #[arg(long, value_delimiter = ',', value_name = "W,...", allow_negative_numbers = true)]
    priors: Vec<f32>,
    /// Datasets are cached here between runs
    #[arg(long, default_value = "out/transfer")]
    work: PathBuf,
    #[arg(long)]
    json: bool,
}

fn dataset_for(common: &crate::Common, work: &Path, glb: &Path, topology: Option<&character::TopologyChoice>, spec: &Spec) -> crate::Result<Dataset> {
    let stem = glb.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    let sampler: String = serde_json::to_string(&spec.sampler).unwrap_or_default().chars().filter(|c| c.is_alphanumeric() || *c == '.').collect();
    let warp = if spec.identity_warp > 0.0 { format!("_warp{}", spec.identity_warp) } else { String::new() };
    let dir = work.join(format!("{stem}_{}_{sampler}{warp}", spec.n));
    // a dataset is kept only for the very file it was rendered from: a character made
    // again (or by a newer build) under the same name is rendered again
    let source = byoc_core::synth::library::source_fingerprint(glb)?;
    if let Ok(d) = Dataset::load(&dir) {
        let names = character::load_with(glb, topology)?.topology();
        if d.manifest.made_like(spec, &names) && d.manifest.source.as_ref() == Some(&source) {
            eprintln!("transfer: dataset {stem} (cached in {})", dir.display());
            return Ok(d);
        }
    }
    let c = character::load_with(glb, topology)?;
    let mut trackers = common.dataset_trackers()?;
    let pb = crate::progress::bar(spec.n, &stem);
    let mut d = dataset::generate_with(&c, &mut trackers, spec, |i, _| pb.set_position(i as u64))?;
    pb.finish_and_clear();
    d.manifest.source = Some(source);
    d.save(&dir)?;
    Ok(d)
}

/// One row of the real-performance table: who reads which frames.
pub struct PerformanceRow {
    pub reader: String,
    pub frames: String,
    /// Frames with a face found, of the frames scored.
    pub found: usize,
    pub scored: usize,
    pub metrics: Metrics,
}

pub struct PerformanceResult {
    pub take: String,
    pub frames: usize,
    pub channels: Vec<String>,
    pub rows: Vec<PerformanceRow>,
    /// How many of the adapters beat FaceLandmarker on the same frames on both figures:
    /// on the take played on each one's own character, and on the take's own head.
    pub beat_peer: BeatPeer,
}

/// Adapters that read a take better than FaceLandmarker on the same frames on both
/// figures (a lower ratio to the better trivial predictor and a higher mean r), of those
/// that could be compared; the issue's bar for a real performance, counted every run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct BeatPeer {
    pub own_character: (usize, usize),
    pub own_head: (usize, usize),
}

/// Better than `peer` on both figures: a lower ratio and a higher mean r.
fn beats(adapter: &Metrics, peer: &Metrics) -> bool {
    matches!((adapter.mean_r, peer.mean_r), (Some(a), Some(b)) if adapter.ratio < peer.ratio && a > b)
}

fn tally(count: &mut (usize, usize), adapter: &Metrics, peer: &Metrics) {
    count.0 += beats(adapter, peer) as usize;
    count.1 += 1;
}

/// The take played on every character and read by the adapters of the others: cell
/// (i, j) is adapter i on the take played on character j (None on the diagonal), the
/// cross-face matrix on a real performance; beside it FaceLandmarker on the same frames.
pub struct TakeMatrix {
    pub faces: Vec<String>,
    pub cells: Vec<Vec<Option<Metrics>>>,
    /// The same adapters with the MediaPipe prior off (None for adapters trained through it).
    pub without_prior: Option<Vec<Vec<Option<Metrics>>>>,
    /// Per character, FaceLandmarker's scores on the take played on it (None where it did not run).
    pub facelandmarker: Vec<Option<Metrics>>,
}

fn score_take(pred: &[Option<Vec<f32>>], topology: &[String], perf: &Performance) -> crate::Result<(Metrics, Vec<String>)> {
    let (s, names) = byoc_core::synth::performance::score(pred, topology, perf)?;
    Ok((Metrics::from_scores(&s), names))
}

/// A performer's range simulated on the take: its first half is the calibration take (the
/// neutral is the face at rest; each named expression is the first-half frame where the
/// take's weights of its blendshapes are highest, meant at that weight), its second half
/// is scored, with the outputs as they are and through the range. `rest`: the outputs at
/// the face's rest.
fn range_rows(topology: &[String], rest: &[f32], pred: &[Option<Vec<f32>>], perf: &Performance, reader: &str, frames: &str) -> crate::Result<Vec<PerformanceRow>> {
    use byoc_core::anim::range::{RangeBuilder, EXPRESSIONS};
    use byoc_core::face::blendshapes::arkit_channel;
    let half = perf.len() / 2;
    let mut b = RangeBuilder::new(topology)?;
    b.add_neutral(rest)?;
    for e in EXPRESSIONS {
        let ks: Vec<usize> = e.channels.iter().filter_map(|c| arkit_channel(c)).filter(|&k| perf.recorded[k]).collect();
        if ks.is_empty() {
            continue;
        }
        let strength = |i: usize| ks.iter().map(|&k| perf.weights[i][k]).sum::<f32>() / ks.len() as f32;
        let best = (0..half).filter(|&i| pred[i].is_some()).max_by(|&i, &j| strength(i).total_cmp(&strength(j)));
        if let Some(i) = best.filter(|&i| strength(i) >= 0.3) {
            b.add(e.name, strength(i).min(1.0), pred[i].as_ref().expect("filtered"))?;
        }
    }
    let (range, _) = b.finish()?;
    let second = Performance { times: perf.times[half..].to_vec(), weights: perf.weights[half..].to_vec(), recorded: perf.recorded, head: perf.head[half..].to_vec(), node: perf.node };
    let mapped: Vec<Option<Vec<f32>>> = pred[half..].iter().map(|p| p.as_ref().map(|v| {
        let mut v = v.clone();
        range.apply(&mut v);
        v
    })).collect();
    let found = pred[half..].iter().flatten().count();
    let frames = format!("{frames}, 2nd half");
    Ok(vec![
        PerformanceRow { reader: reader.to_string(), frames: frames.clone(), found, scored: perf.len() - half, metrics: score_take(&pred[half..], topology, &second)?.0 },
        PerformanceRow { reader: format!("{reader} + range (1st half)"), frames, found, scored: perf.len() - half, metrics: score_take(&mapped, topology, &second)?.0 },
    ])
}

/// "X adapter", X the character the adapter was made for (trained with companions or the
/// face library, its record lists them after a `+`).
fn adapter_label(a: &byoc_core::adapter::Adapter) -> String {
    format!("{} adapter", a.meta.character.split('+').next().unwrap_or_default())
}

/// The playback's frames read as a performer who also gave a head-turn calibration reads
/// (`head_turns`), else with the neutral frame alone; says so when a face's rest was read
/// turning too seldom to fit one.
fn calibrated(mut pb: Playback, face: &str, head_turns: bool) -> crate::Result<Playback> {
    if head_turns && !pb.calibrate()? {
        eprintln!("transfer: {face}'s rest had a face in too few of its head-turn frames: its take is read with the neutral frame alone");
    }
    Ok(pb)
}

/// An adapter's outputs at the neutral itself (features all 0, head straight).
fn adapter_rest(a: &byoc_core::adapter::Adapter) -> crate::Result<Vec<f32>> {
    Ok(a.predict(&vec![0.0; byoc_core::face::features::FEATURE_LEN], [0.0; 3])?)
}

/// The take played on each character and on its own head; every adapter reads both, and
/// MediaPipe's raw scores (mapped by name) read the same frames.
/// MediaPipe's own FaceLandmarker (the provisioned Python package and `.task`, VIDEO
/// mode) on the frames saved in `dir`: its 52 scores per frame, None where it found no
/// face. The peer as a user would run it, not our ONNX copy of its last stage.
fn facelandmarker_scores(home: &Path, dir: &Path, n: usize) -> crate::Result<Vec<Option<Vec<f32>>>> {
    let frames: Vec<PathBuf> = (0..n).map(|i| dir.join(format!("{i:04}.png"))).collect();
    let out = std::process::Command::new(".cache/venv/bin/python")
        .arg("tools/bench_mediapipe.py")
        .arg("--task")
        .arg(home.join("src/face_landmarker.task"))
        .arg("--frames")
        .args(&frames)
        .env("TF_CPP_MIN_LOG_LEVEL", "3")
        .output()
        .map_err(|e| crate::Error::Tool { tool: ".cache/venv/bin/python".into(), message: format!("{e} (run from the repository after `make models`)") })?;
    if !out.status.success() {
        return Err(crate::Error::Tool { tool: "bench_mediapipe.py".into(), message: String::from_utf8_lossy(&out.stderr).lines().rev().take(4).collect::<Vec<_>>().join(" | ") });
    }
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).map_err(|e| crate::Error::Tool { tool: "bench_mediapipe.py".into(), message: e.to_string() })?;
    let scores: Vec<Option<Vec<f32>>> = serde_json::from_value(v["landmarker_scores"].clone()).map_err(|e| crate::Error::Tool { tool: "bench_mediapipe.py".into(), message: e.to_string() })?;
    if scores.len() != n || scores.iter().flatten().any(|s| s.len() != NAMES.len()) {
        return Err(crate::Error::Tool { tool: "bench_mediapipe.py".into(), message: "unexpected output".into() });
    }
    Ok(scores)
}

/// A real person's captured take, played on each character (read by that character's
/// adapter in each set of adapters, one per character) and on the take's own head, beside
/// MediaPipe FaceLandmarker on the same frames, scored against the captured weights. The
/// take is played on each face once for all the sets: one result per set. With `cross`
/// (n × n: `cross[i][j]` the adapter of character i to read character j with), the same
/// plays also give the [`TakeMatrix`].
pub fn performance_sections(common: &crate::Common, path: &Path, characters: &[PathBuf], topology: Option<&character::TopologyChoice>, sets: &[&[byoc_core::adapter::Adapter]], cross: &[Vec<byoc_core::adapter::Adapter>], save: Option<&Path>, head_turns: bool) -> crate::Result<(Vec<PerformanceResult>, Option<TakeMatrix>)> {
    if !cross.is_empty() && (cross.len() != characters.len() || cross.iter().any(|r| r.len() != characters.len())) {
        return Err(crate::Error::invalid("the take's cross matrix needs one adapter per pair of characters"));
    }
    let perf = Performance::load(path)?;
    let take = path.file_stem().unwrap_or_default().to_string_lossy().into_owned();
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let mut tracker = byoc_core::face::tracker::FaceTracker::open(Some(&home), common.tracker_options(byoc_core::face::tracker::Mode::Video, 1))?;
    let mut rows: Vec<Vec<PerformanceRow>> = sets.iter().map(|_| Vec::new()).collect();
    let mut beat: Vec<BeatPeer> = vec![BeatPeer::default(); sets.len()];
    let mut channels = Vec::new();
    let n = characters.len();
    let through_prior = cross.iter().flatten().any(|a| a.meta.training.prior_in_loss);
    let mut matrix = (!cross.is_empty()).then(|| TakeMatrix {
        faces: Vec::new(),
        cells: vec![vec![None; n]; n],
        without_prior: (!through_prior).then(|| vec![vec![None; n]; n]),
        facelandmarker: vec![None; n],
    });
    let read_by = |a: &byoc_core::adapter::Adapter, pb: &Playback| -> crate::Result<Vec<Option<Vec<f32>>>> {
        pb.features.iter().map(|f| f.as_ref().map(|(x, pose)| a.predict(x, *pose)).transpose()).collect::<byoc_core::Result<_>>().map_err(Into::into)
    };
    let by_name = |topology: &[String], scores: &[Option<Vec<f32>>]| -> Vec<Option<Vec<f32>>> {
        let map = byoc_core::adapter::prior_by_name(topology);
        scores.iter().map(|s| s.as_ref().map(|s| map.iter().map(|k| k.map_or(0.0, |k| s[k])).collect())).collect()
    };
    // plays the take on a character; MediaPipe's own FaceLandmarker reads the same frames
    let mut play_and_peer = |c: &character::Character| -> crate::Result<(Playback, Option<Vec<Option<Vec<f32>>>>)> {
        let dir = std::env::temp_dir().join(format!("byoc-take-{}", std::process::id()));
        std::fs::create_dir_all(&dir).map_err(|e| crate::Error::io(&dir, e))?;
        let pb = play(c, &perf, &mut tracker, 256, Some(&dir));
        let peer = pb.as_ref().ok().map(|_| facelandmarker_scores(&home, &dir, perf.len()));
        let _ = std::fs::remove_dir_all(&dir);
        let pb = calibrated(pb?, &c.name, head_turns)?;
        let peer = match peer {
            Some(Ok(s)) => Some(s),
            Some(Err(e)) => {
                eprintln!("transfer: MediaPipe FaceLandmarker not run on the take ({e})");
                None
            }
            None => None,
        };
        Ok((pb, peer))
    };
    let head = character::load(path, None)?;
    eprintln!("transfer: playing {take} ({} frames) on its own head ...", perf.len());
    let (on_head, head_peer) = play_and_peer(&head)?;
    // one folder per face, named by the face (made safe as a file name, numbered if two
    // faces share a name)
    let mut used = std::collections::HashSet::new();
    let mut keep = |pb: &Playback, face: &str| -> crate::Result<()> {
        let Some(dir) = save else { return Ok(()) };
        let safe: String = face.chars().map(|ch| if ch.is_ascii_alphanumeric() || ch == '-' || ch == '_' { ch } else { '_' }).collect();
        let mut folder = if safe.is_empty() { "face".to_string() } else { safe };
        if !used.insert(folder.clone()) {
            folder = (2..).map(|k| format!("{folder}_{k}")).find(|f| used.insert(f.clone())).expect("an unused name");
        }
        pb.save(&dir.join(&folder), &perf, &take, face).map_err(Into::into)
    };
    keep(&on_head, &format!("{take}_head"))?;
    let found_head = on_head.features.iter().flatten().count();
    // an adapter reading the take on its own head, and the channels scored
    let head_rows = |a: &byoc_core::adapter::Adapter, reader: String, beat: &mut BeatPeer| -> crate::Result<(Vec<PerformanceRow>, Vec<String>)> {
        let pred = read_by(a, &on_head)?;
        let (m, ch) = score_take(&pred, &a.meta.topology, &perf)?;
        if let Some(p) = &head_peer {
            tally(&mut beat.own_head, &m, &score_take(&by_name(&a.meta.topology, p), &a.meta.topology, &perf)?.0);
        }
        let frames = format!("on {take}'s head");
        let mut rows = vec![PerformanceRow { reader: reader.clone(), frames: frames.clone(), found: found_head, scored: perf.len(), metrics: m }];
        rows.extend(range_rows(&a.meta.topology, &adapter_rest(a)?, &pred, &perf, &reader, &frames)?);
        Ok((rows, ch))
    };
    for (i, c_path) in characters.iter().enumerate() {
        let c = character::load_with(c_path, topology)?;
        eprintln!("transfer: playing {take} on {} ...", c.name);
        let (on_own, own_peer) = play_and_peer(&c)?;
        keep(&on_own, &c.name)?;
        let found_own = on_own.features.iter().flatten().count();
        let raw: Vec<Option<Vec<f32>>> = on_own.raw_scores.iter().map(|s| s.map(|s| s.to_vec())).collect();
        for ((rows, set), beat) in rows.iter_mut().zip(sets).zip(beat.iter_mut()) {
            let Some(a) = set.get(i) else { continue };
            let pred = read_by(a, &on_own)?;
            let (m, ch) = score_take(&pred, &a.meta.topology, &perf)?;
            channels = ch;
            let (reader, frames) = (adapter_label(a), format!("on {}", c.name));
            rows.push(PerformanceRow { reader: reader.clone(), frames: frames.clone(), found: found_own, scored: perf.len(), metrics: m.clone() });
            rows.extend(range_rows(&a.meta.topology, &adapter_rest(a)?, &pred, &perf, &reader, &frames)?);
            if let Some(p) = &own_peer {
                let fl = by_name(&a.meta.topology, p);
                let fl_metrics = score_take(&fl, &a.meta.topology, &perf)?.0;
                tally(&mut beat.own_character, &m, &fl_metrics);
                rows.push(PerformanceRow { reader: "MediaPipe FaceLandmarker".into(), frames: frames.clone(), found: p.iter().flatten().count(), scored: perf.len(), metrics: fl_metrics });
                rows.extend(range_rows(&a.meta.topology, &vec![0.0; a.outputs()], &fl, &perf, "MediaPipe FaceLandmarker", &frames)?);
            }
            rows.push(PerformanceRow { reader: "our copy of its scores (raw)".into(), frames: format!("on {}", c.name), found: found_own, scored: perf.len(), metrics: score_take(&by_name(&a.meta.topology, &raw), &a.meta.topology, &perf)?.0 });
            rows.extend(head_rows(a, adapter_label(a), beat)?.0);
        }
        if let Some(m) = matrix.as_mut() {
            m.faces.push(c.name.clone());
            for (r, row) in cross.iter().enumerate().filter(|(r, _)| *r != i) {
                let a = &row[i];
                m.cells[r][i] = Some(score_take(&read_by(a, &on_own)?, &a.meta.topology, &perf)?.0);
                if let Some(w) = m.without_prior.as_mut() {
                    let a0 = with_prior(a, 0.0);
                    w[r][i] = Some(score_take(&read_by(&a0, &on_own)?, &a0.meta.topology, &perf)?.0);
                }
            }
            let names = &cross[i][i].meta.topology;
            m.facelandmarker[i] = own_peer.as_ref().map(|p| score_take(&by_name(names, p), names, &perf)).transpose()?.map(|(m, _)| m);
        }
    }
    // with no character to play it on, every adapter reads the take's own head alone
    if characters.is_empty() {
        for ((rows, set), beat) in rows.iter_mut().zip(sets).zip(beat.iter_mut()) {
            for a in set.iter() {
                let (r, ch) = head_rows(a, "adapter".into(), beat)?;
                channels = ch;
                rows.extend(r);
            }
        }
    }
    let raw: Vec<Option<Vec<f32>>> = on_head.raw_scores.iter().map(|s| s.map(|s| s.to_vec())).collect();
    for (rows, set) in rows.iter_mut().zip(sets) {
        if let Some(a) = set.first() {
            if let Some(p) = &head_peer {
                let (fl, frames) = (by_name(&a.meta.topology, p), format!("on {take}'s head"));
                rows.push(PerformanceRow { reader: "MediaPipe FaceLandmarker".into(), frames: frames.clone(), found: p.iter().flatten().count(), scored: perf.len(), metrics: score_take(&fl, &a.meta.topology, &perf)?.0 });
                rows.extend(range_rows(&a.meta.topology, &vec![0.0; a.outputs()], &fl, &perf, "MediaPipe FaceLandmarker", &frames)?);
            }
            rows.push(PerformanceRow { reader: "our copy of its scores (raw)".into(), frames: format!("on {take}'s head"), found: found_head, scored: perf.len(), metrics: score_take(&by_name(&a.meta.topology, &raw), &a.meta.topology, &perf)?.0 });
        }
    }
    Ok((rows.into_iter().zip(beat).map(|(rows, beat_peer)| PerformanceResult { take: take.clone(), frames: perf.len(), channels: channels.clone(), rows, beat_peer }).collect(), matrix))
}

/// A matrix's (column, row-label) widths: columns as wide as the longest face name, with a gap.
fn column_widths(faces: &[String]) -> (usize, usize) {
    let wc = faces.iter().map(|n| n.len()).max().unwrap_or(0).max(12) + 2;
    (wc, wc.max(28))
}

/// Off-diagonal cells of a take matrix in one line: mean ratio (worst), mean r, key r.
fn take_cells_summary(cells: &[Vec<Option<Metrics>>]) -> String {
    let off: Vec<&Metrics> = cells.iter().flatten().flatten().collect();
    let avg = |f: &dyn Fn(&Metrics) -> Option<f64>| off.iter().filter_map(|s| f(s)).sum::<f64>() / off.len().max(1) as f64;
    format!(
        "mean ratio {:.2} (worst {:.2}), mean r {:.2}, key r {:.2}",
        avg(&|s| Some(s.ratio)),
        off.iter().map(|s| s.ratio).fold(0.0, f64::max),
        avg(&|s| s.mean_r),
        avg(&|s| s.key_r)
    )
}

pub fn print_take_matrix(m: &TakeMatrix, who: &str) {
    let (wc, wr) = column_widths(&m.faces);
    println!();
    println!("the take played on every other face, read by {who}; each cell: ratio to the better trivial predictor, mean r");
    println!("{:<wr$}{}", "adapter \\ take played on", m.faces.iter().map(|n| format!("{n:>wc$}")).collect::<String>());
    for (i, row) in m.cells.iter().enumerate() {
        println!("{:<wr$}{}", m.faces[i], row.iter().map(|c| format!("{:>wc$}", c.as_ref().map_or("-".into(), cell))).collect::<String>());
    }
    println!("{:<wr$}{}", "FaceLandmarker (no adapter)", m.facelandmarker.iter().map(|c| format!("{:>wc$}", c.as_ref().map_or("-".into(), cell))).collect::<String>());
    println!("the take on other faces: {}", take_cells_summary(&m.cells));
    if let Some((beat, of)) = take_matrix_beat(m) {
        println!("cells better than FaceLandmarker on the same frames on both figures: {beat} of {of}");
    }
    if let Some(w) = &m.without_prior {
        println!("the same adapters without the MediaPipe prior: {}", take_cells_summary(w));
    }
    let fl: Vec<Vec<Option<Metrics>>> = vec![m.facelandmarker.clone()];
    println!("FaceLandmarker on the same frames: {}", take_cells_summary(&fl));
}

/// Off-diagonal cells that beat FaceLandmarker on the take played on the same face, on
/// both figures, of the cells it could be compared with; None where it never ran.
fn take_matrix_beat(m: &TakeMatrix) -> Option<(usize, usize)> {
    let mut count = (0, 0);
    for row in &m.cells {
        for (cell, peer) in row.iter().zip(&m.facelandmarker) {
            if let (Some(c), Some(p)) = (cell, peer) {
                tally(&mut count, c, p);
            }
        }
    }
    (count.1 > 0).then_some(count)
}

pub fn take_matrix_json(m: &TakeMatrix, topology: &[String]) -> serde_json::Value {
    let cells = |c: &Vec<Vec<Option<Metrics>>>| c.iter().map(|r| r.iter().map(|m| m.as_ref().map(|m| crate::adapt::metrics_json(m, topology))).collect::<Vec<_>>()).collect::<Vec<_>>();
    json!({
        "faces": m.faces,
        "cells": cells(&m.cells),
        "without_prior": m.without_prior.as_ref().map(cells),
        "facelandmarker": m.facelandmarker.iter().map(|m| m.as_ref().map(|m| crate::adapt::metrics_json(m, topology))).collect::<Vec<_>>(),
        "beat_facelandmarker": take_matrix_beat(m).map(|(beat, of)| [beat, of]),
    })
}

pub fn print_performance(r: &PerformanceResult) {
    println!();
    println!("real performance {} ({} frames, {} channels scored against the captured weights); ratio to the better trivial predictor, key r", r.take, r.frames, r.channels.len());
    for row in &r.rows {
        let m = &row.metrics;
        println!(
            "  {:<46} {:<36} faces {:>4}/{:<4} ratio {:.2}  MAE {:.4} (zero {:.4})  mean r {}  key r {}",
            row.reader,
            row.frames,
            row.found,
            row.scored,
            m.ratio,
            m.test_mae,
            m.zero_mae,
            m.mean_r.map_or("-".into(), |v| format!("{v:.2}")),
            m.key_r.map_or("-".into(), |v| format!("{v:.2}"))
        );
    }
    if let Some(line) = beat_peer_line(r) {
        println!("  {line}");
    }
}

/// The count of adapters that beat FaceLandmarker, in words; None where nothing was compared.
pub fn beat_peer_line(r: &PerformanceResult) -> Option<String> {
    let b = r.beat_peer;
    let parts: Vec<String> = [(b.own_character, "on its own character".to_string()), (b.own_head, format!("on {}'s head", r.take))]
        .into_iter()
        .filter(|((_, of), _)| *of > 0)
        .map(|((beat, of), what)| format!("{what} {beat} of {of} adapters"))
        .collect();
    (!parts.is_empty()).then(|| format!("better than FaceLandmarker on the same frames on both figures (a lower ratio and a higher mean r): {}", parts.join(", ")))
}

pub fn performance_json(r: &PerformanceResult) -> serde_json::Value {
    json!({
        "take": r.take, "frames": r.frames, "channels": r.channels,
        "rows": r.rows.iter().map(|row| json!({"reader": row.reader, "frames": row.frames, "faces": row.found, "scored": row.scored, "metrics": crate::adapt::metrics_json(&row.metrics, &r.channels)})).collect::<Vec<_>>(),
        "beat_facelandmarker": {"own_character": [r.beat_peer.own_character.0, r.beat_peer.own_character.1], "own_head": [r.beat_peer.own_head.0, r.beat_peer.own_head.1]},
    })
}

/// A matrix's diagonal (own face) and off-diagonal cells (other faces) in one line.
fn matrix_summary(matrix: &[Vec<Metrics>]) -> String {
    let off: Vec<&Metrics> = matrix.iter().enumerate().flat_map(|(i, r)| r.iter().enumerate().filter(move |(j, _)| *j != i).map(|(_, s)| s)).collect();
    let diag: Vec<&Metrics> = matrix.iter().enumerate().map(|(i, r)| &r[i]).collect();
    let avg = |v: &[&Metrics], f: &dyn Fn(&Metrics) -> Option<f64>| v.iter().filter_map(|s| f(s)).sum::<f64>() / v.len().max(1) as f64;
    format!(
        "own face: mean ratio {:.2}, key r {:.2}; other faces: mean ratio {:.2} (worst {:.2}), key r {:.2}",
        avg(&diag, &|s| Some(s.ratio)),
        avg(&diag, &|s| s.key_r),
        avg(&off, &|s| Some(s.ratio)),
        off.iter().map(|s| s.ratio).fold(0.0, f64::max),
        avg(&off, &|s| s.key_r),
    )
}

fn cell(m: &Metrics) -> String {
    format!("{:.2} r {}", m.ratio, m.mean_r.map_or("-".into(), |r| format!("{r:.2}")))
}

/// The matrix of adapters trained with a face library.
pub(crate) struct LibraryMatrix {
    pub(crate) faces: Vec<String>,
    pub(crate) matrix: Vec<Vec<Metrics>>,
    /// The same adapters with the MediaPipe prior off (it is mixed in when predicting);
    /// None for adapters trained through it, whose network alone is only a residual.
    pub(crate) without_prior: Option<Vec<Vec<Metrics>>>,
    /// Per character, its adapter as `byoc adapt` makes it (the library minus its own face).
    pub(crate) own_adapters: Vec<byoc_core::adapter::Adapter>,
    /// Per weight asked for, the matrix with the prior at that weight.
    pub(crate) by_prior: Vec<(f32, Vec<Vec<Metrics>>)>,
    /// `cells[i][j]`: the adapter of cell (i, j), which saw neither face.
    pub(crate) cell_adapters: Vec<Vec<byoc_core::adapter::Adapter>>,
}

/// Refuses a prior weight outside [0, 1] (NaN included), naming the option it came from.
pub(crate) fn check_prior_weights(weights: &[f32], option: &str) -> crate::Result<()> {
    match weights.iter().find(|w| !(0.0..=1.0).contains(*w)) {
        Some(w) => Err(crate::Error::invalid(format!("{option} takes weights in [0, 1], got {w}"))),
        None => Ok(()),
    }
}

/// The adapter with its MediaPipe prior at `weight` everywhere (fine-tuned per-blendshape
/// weights dropped): the prior is mixed in when predicting, so nothing is retrained.
pub(crate) fn with_prior(a: &byoc_core::adapter::Adapter, weight: f32) -> byoc_core::adapter::Adapter {
    let mut a = a.clone();
    a.meta.training.mediapipe_prior = weight;
    a.meta.prior_weights.clear();
    a
}

/// Cell (i, j): character i's renders and the library's faces except i's and j's, tested
/// on j's renders. Cells that leave out the same faces share one adapter.
pub(crate) fn library_matrix(dir: &Path, train_data: &[Dataset], data: &[Dataset], names: &[String], cfg: &TrainConfig, priors: &[f32]) -> crate::Result<LibraryMatrix> {
    let topology = &data[0].manifest.topology;
    let all = byoc_core::synth::library::load_for(dir, topology, &[], usize::MAX)?;
    let faces: Vec<String> = all.sets.iter().map(|d| d.manifest.character.clone()).collect();
    if faces.is_empty() {
        return Err(crate::Error::invalid(format!("the face library in {} has no face with these characters' blendshape names", dir.display())));
    }
    let n = data.len();
    let mut matrix = vec![vec![Metrics::default(); n]; n];
    let mut without_prior = (!cfg.prior_in_loss).then(|| vec![vec![Metrics::default(); n]; n]);
    let mut own_adapters = Vec::new();
    let mut cell_adapters = Vec::new();
    let mut by_prior: Vec<(f32, Vec<Vec<Metrics>>)> = priors.iter().map(|&w| (w, vec![vec![Metrics::default(); n]; n])).collect();
    for (i, own) in train_data.iter().enumerate() {
        let mut trained: Vec<(Vec<String>, byoc_core::adapter::Adapter)> = Vec::new();
        let mut cells: Vec<Option<byoc_core::adapter::Adapter>> = vec![None; n];
        for j in std::iter::once(i).chain((0..n).filter(|&j| j != i)) {
            let mut left_out: Vec<String> = [&names[i], &names[j]].into_iter().filter(|x| faces.contains(x)).cloned().collect();
            left_out.sort();
            left_out.dedup();
            if !trained.iter().any(|(k, _)| *k == left_out) {
                let lib = byoc_core::synth::library::select(&all.sets, &left_out, own.manifest.n);
                eprintln!("transfer: training on {} and the library's {} ...", names[i], lib.iter().map(|d| d.manifest.character.as_str()).collect::<Vec<_>>().join(", "));
                let mut t = Trainer::with_companions(own, &lib, cfg.clone())?;
                while !t.step(5).done {}
                trained.push((left_out.clone(), t.finish()?));
            }
            let adapter = &trained.iter().find(|(k, _)| *k == left_out).expect("trained above").1;
            cells[j] = Some(adapter.clone());
            matrix[i][j] = train::evaluate(adapter, &data[j])?;
            if let Some(m) = without_prior.as_mut() {
                m[i][j] = train::evaluate(&with_prior(adapter, 0.0), &data[j])?;
            }
            for (w, m) in by_prior.iter_mut() {
                m[i][j] = train::evaluate(&with_prior(adapter, *w), &data[j])?;
            }
        }
        cell_adapters.push(cells.into_iter().map(|c| c.expect("every cell trained")).collect());
        // the first one trained leaves out only the character's own face
        own_adapters.push(trained.swap_remove(0).1);
    }
    Ok(LibraryMatrix { faces, matrix, without_prior, own_adapters, by_prior, cell_adapters })
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    // checked before anything is rendered or trained
    check_prior_weights(&a.priors, "--priors")?;
    let mut spec = Spec::new(a.n, 1);
    spec.sampler = Sampler::parse(&a.sampler)?;
    let cfg: TrainConfig = a.model.config()?;
    if cfg.prior_in_loss && !a.priors.is_empty() {
        return Err(crate::Error::invalid("--priors scores one set of adapters at several weights of a prior mixed in when predicting; adapters trained with --prior-in-loss learnt one weight (run once per --mediapipe-prior instead)"));
    }
    // the first character's blendshapes (as --topology picks them), by name for every one
    let first = character::load_with(&a.characters[0], a.topology.as_ref())?;
    let names_of_first = character::TopologyChoice::Names(first.topology());
    let topology = Some(&names_of_first);
    // adapters are tested on the characters as they are; with identity augmentation they
    // are trained on warped renders of them
    let data: Vec<Dataset> = a.characters.iter().map(|c| dataset_for(common, &a.work, c, topology, &spec)).collect::<crate::Result<_>>()?;
    let warped: Vec<Dataset> = if a.identity_warp > 0.0 {
        let spec = Spec { identity_warp: a.identity_warp, ..spec.clone() };
        a.characters.iter().map(|c| dataset_for(common, &a.work, c, topology, &spec)).collect::<crate::Result<_>>()?
    } else {
        Vec::new()
    };
    let train_data = if warped.is_empty() { &data } else { &warped };
    if data.iter().any(|d| d.manifest.topology != data[0].manifest.topology) {
        return Err(crate::Error::invalid("the characters must share one topology (names and order)"));
    }
    let names: Vec<String> = data.iter().map(|d| d.manifest.character.clone()).collect();
    let mut matrix = vec![vec![Metrics::default(); data.len()]; data.len()];
    let mut adapters = Vec::new();
    for (i, d) in train_data.iter().enumerate() {
        eprintln!("transfer: training on {} ...", names[i]);
        let mut t = Trainer::new(d, cfg.clone())?;
        while !t.step(5).done {}
        let adapter = t.finish()?;
        for (j, e) in data.iter().enumerate() {
            matrix[i][j] = train::evaluate(&adapter, e)?;
        }
        adapters.push(adapter);
    }
    // the same adapters at each --priors weight (the prior is mixed in when predicting)
    let alone_by_prior: Vec<(f32, Vec<Vec<Metrics>>)> = a
        .priors
        .iter()
        .map(|&w| Ok((w, adapters.iter().map(|ad| data.iter().map(|e| Ok(train::evaluate(&with_prior(ad, w), e)?)).collect::<crate::Result<Vec<_>>>()).collect::<crate::Result<Vec<_>>>()?)))
        .collect::<crate::Result<_>>()?;
    // leave one out: every other face's renders at once, tested on this one's
    let pooled: Vec<Metrics> = if a.pool {
        (0..data.len())
            .map(|i| {
                let others: Vec<&Dataset> = train_data.iter().enumerate().filter(|(j, _)| *j != i).map(|(_, d)| d).collect();
                let p = dataset::pooled(&others)?;
                eprintln!("transfer: training on every face but {} ...", names[i]);
                let mut t = Trainer::new(&p, cfg.clone())?;
                while !t.step(5).done {}
                Ok(train::evaluate(&t.finish()?, &data[i])?)
            })
            .collect::<crate::Result<_>>()?
    } else {
        Vec::new()
    };
    // own renders plus the companions' (warped like the rest when asked), tested as above
    let (with_companions, companion_adapters): (Vec<Vec<Metrics>>, Vec<byoc_core::adapter::Adapter>) = if a.companions.is_empty() {
        (Vec::new(), Vec::new())
    } else {
        let spec = Spec { identity_warp: a.identity_warp, ..spec.clone() };
        let companions: Vec<Dataset> = a.companions.iter().map(|c| dataset_for(common, &a.work, c, topology, &spec)).collect::<crate::Result<_>>()?;
        if companions.iter().any(|d| d.manifest.topology != data[0].manifest.topology) {
            return Err(crate::Error::invalid("the companions must share the characters' topology (names and order)"));
        }
        train_data
            .iter()
            .enumerate()
            .map(|(i, own)| {
                let sets: Vec<&Dataset> = std::iter::once(own).chain(&companions).collect();
                let p = dataset::pooled(&sets)?;
                eprintln!("transfer: training on {} and the {} companions ...", names[i], companions.len());
                let mut t = Trainer::new(&p, cfg.clone())?;
                while !t.step(5).done {}
                let adapter = t.finish()?;
                let row = data.iter().map(|e| Ok(train::evaluate(&adapter, e)?)).collect::<crate::Result<Vec<_>>>()?;
                Ok((row, adapter))
            })
            .collect::<crate::Result<Vec<_>>>()?
            .into_iter()
            .unzip()
    };
    let library = match &a.faces {
        Some(dir) => Some(library_matrix(dir, train_data, &data, &names, &cfg, &a.priors)?),
        None => None,
    };
    // the take is played on each character once, for every set of adapters
    let swept: Vec<Vec<byoc_core::adapter::Adapter>> = match &library {
        Some(l) => a.priors.iter().map(|&w| l.own_adapters.iter().map(|ad| with_prior(ad, w)).collect()).collect(),
        None => Vec::new(),
    };
    let mut take_matrix = None;
    let (real, real_with_companions, real_with_library, real_by_prior) = match &a.performance {
        Some(p) => {
            let mut sets: Vec<&[byoc_core::adapter::Adapter]> = vec![&adapters];
            if !companion_adapters.is_empty() {
                sets.push(&companion_adapters);
            }
            if let Some(l) = &library {
                sets.push(&l.own_adapters);
            }
            sets.extend(swept.iter().map(|v| v.as_slice()));
            // the take on other faces: with the library, each cell's adapter saw neither face
            let cross: Vec<Vec<byoc_core::adapter::Adapter>> = match &library {
                Some(l) => l.cell_adapters.clone(),
                None => adapters.iter().map(|ad| vec![ad.clone(); adapters.len()]).collect(),
            };
            let (results, m) = performance_sections(common, p, &a.characters, topology, &sets, &cross, a.save_playbacks.as_deref(), !a.no_head_turns)?;
            take_matrix = m;
            let mut results = results.into_iter();
            let first = results.next();
            let second = if companion_adapters.is_empty() { None } else { results.next() };
            let third = if library.is_some() { results.next() } else { None };
            (first, second, third, results.collect())
        }
        None => (None, None, None, Vec::new()),
    };
    let peer: Vec<Metrics> = data.iter().map(train::mediapipe_peer).collect();
    println!(
        "cross-face transfer ({} samples per character, sampler {}, inputs {:?}, MediaPipe prior {}, trained with identity warp {}); each cell: ratio to the better trivial predictor, mean r",
        a.n, a.sampler, cfg.inputs, cfg.mediapipe_prior, a.identity_warp
    );
    let (wc, wr) = column_widths(&names);
    println!("{:<wr$}{}", "trained on \\ tested on", names.iter().map(|n| format!("{n:>wc$}")).collect::<String>());
    for (i, row) in matrix.iter().enumerate() {
        println!("{:<wr$}{}", names[i], row.iter().map(|s| format!("{:>wc$}", cell(s))).collect::<String>());
    }
    if !pooled.is_empty() {
        println!("{:<wr$}{}", "all the other faces (pooled)", pooled.iter().map(|s| format!("{:>wc$}", cell(s))).collect::<String>());
    }
    println!("{:<wr$}{}", "MediaPipe's scores (none)", peer.iter().map(|s| format!("{:>wc$}", cell(s))).collect::<String>());
    let avg = |v: &[&Metrics], f: &dyn Fn(&Metrics) -> Option<f64>| v.iter().filter_map(|s| f(s)).sum::<f64>() / v.len().max(1) as f64;
    println!(
        "{}; MediaPipe alone: mean ratio {:.2}, key r {:.2}",
        matrix_summary(&matrix),
        avg(&peer.iter().collect::<Vec<_>>(), &|s| Some(s.ratio)),
        avg(&peer.iter().collect::<Vec<_>>(), &|s| s.key_r),
    );
    for (w, m) in &alone_by_prior {
        println!("the same adapters with the MediaPipe prior at {w}: {}", matrix_summary(m));
    }
    if !pooled.is_empty() {
        let p: Vec<&Metrics> = pooled.iter().collect();
        println!(
            "pooled, leave one out: mean ratio {:.2} (worst {:.2}), key r {:.2}",
            avg(&p, &|s| Some(s.ratio)),
            pooled.iter().map(|s| s.ratio).fold(0.0, f64::max),
            avg(&p, &|s| s.key_r)
        );
    }
    if !with_companions.is_empty() {
        println!("trained on its own renders and the {} companions' ({}):", a.companions.len(), a.companions.iter().map(|c| c.file_stem().unwrap_or_default().to_string_lossy()).collect::<Vec<_>>().join(", "));
        for (i, row) in with_companions.iter().enumerate() {
            println!("{:<wr$}{}", names[i], row.iter().map(|s| format!("{:>wc$}", cell(s))).collect::<String>());
        }
        println!("with companions: {}", matrix_summary(&with_companions));
    }
    if let Some(l) = &library {
        println!("trained on its own renders and the face library's ({}), never on the two faces of the cell:", l.faces.join(", "));
        for (i, row) in l.matrix.iter().enumerate() {
            println!("{:<wr$}{}", names[i], row.iter().map(|s| format!("{:>wc$}", cell(s))).collect::<String>());
        }
        println!("with the face library: {}", matrix_summary(&l.matrix));
        match &l.without_prior {
            Some(m) if cfg.mediapipe_prior > 0.0 => println!("the same adapters without the MediaPipe prior: {}", matrix_summary(m)),
            None => println!("(trained through the MediaPipe prior: their network alone is not read)"),
            _ => {}
        }
        for (w, m) in &l.by_prior {
            println!("the same adapters with the MediaPipe prior at {w}: {}", matrix_summary(m));
        }
    }
    if let Some(r) = &real {
        print_performance(r);
    }
    if let Some(r) = &real_with_companions {
        println!("the same take, read by the adapters trained with the companions:");
        print_performance(r);
    }
    if let Some(r) = &real_with_library {
        println!("the same take, read by the adapters trained with the face library (all but their own face):");
        print_performance(r);
    }
    for (w, r) in a.priors.iter().zip(&real_by_prior) {
        println!("the same adapters with the MediaPipe prior at {w}:");
        print_performance(r);
    }
    if let Some(m) = &take_matrix {
        print_take_matrix(m, if library.is_some() { "adapters trained with the face library that saw neither face" } else { "adapters trained on their character alone" });
    }
    if a.json {
        println!(
            "{}",
            json!({
                "characters": names,
                "performance": real.as_ref().map(performance_json),
                "take_matrix": take_matrix.as_ref().map(|m| take_matrix_json(m, &data[0].manifest.topology)),
                "matrix": matrix.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                "by_prior": alone_by_prior.iter().map(|(w, m)| json!({
                    "weight": w,
                    "matrix": m.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                })).collect::<Vec<_>>(),
                "mediapipe": peer.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>(),
                "pooled": pooled.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>(),
                "performance_with_companions": real_with_companions.as_ref().map(performance_json),
                "companions": a.companions.iter().map(|c| c.display().to_string()).collect::<Vec<_>>(),
                "face_library": library.as_ref().map(|l| json!({
                    "faces": l.faces,
                    "matrix": l.matrix.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                    "without_prior": l.without_prior.as_ref().map(|m| m.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>()),
                    "performance": real_with_library.as_ref().map(performance_json),
                    "by_prior": l.by_prior.iter().enumerate().map(|(k, (w, m))| json!({
                        "weight": w,
                        "matrix": m.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
                        "performance": real_by_prior.get(k).map(performance_json),
                    })).collect::<Vec<_>>(),
                })),
                "with_companions": with_companions.iter().map(|r| r.iter().map(|m| crate::adapt::metrics_json(m, &data[0].manifest.topology)).collect::<Vec<_>>()).collect::<Vec<_>>(),
            })
        );
    }
    Ok(())
}

/// A reader of the take in the character's blendshapes, scored two ways that need no
/// shared names: against the take's weights read under the character's blendshapes by
/// what they do, and by how far the character's landmarks are from the head's motion.
pub struct TakeReading {
    pub reader: String,
    pub found: usize,
    pub metrics: Metrics,
    pub motion: byoc_core::synth::retarget::MotionError,
}

/// The take played on its own head and read by `adapter` (a character of any names, `own`
/// a dataset of it that records its motions), beside MediaPipe FaceLandmarker on the same
/// frames with its scores reaching the character's blendshapes through `peer_terms` (the
/// prior's terms: what the library's faces' blendshapes become, since a user of
/// FaceLandmarker does not know the performer's face either). Scored against the take's
/// weights read under the character's blendshapes through the head's own motions.
/// The take is played once; each of `adapters` (variants of one adapter) gets its rows,
/// the peer's last.
pub fn take_on_any_character(common: &crate::Common, path: &Path, adapters: &[&byoc_core::adapter::Adapter], own: &Dataset, peer_terms: Option<&[byoc_core::adapter::PriorTerms]>) -> crate::Result<(usize, Vec<Vec<TakeReading>>)> {
    use byoc_core::synth::performance::coefficients_on;
    use byoc_core::synth::retarget::{MotionError, Retarget};
    let perf = Performance::load(path)?;
    let head = character::load(path, None)?;
    let to = own.motions.as_ref().ok_or_else(|| crate::Error::invalid(format!("{} records no blendshape motions: make it again with `byoc dataset`", own.manifest.character)))?;
    let Some(first) = adapters.first() else { return Ok((perf.len(), Vec::new())) };
    if adapters.iter().any(|a| own.manifest.topology != a.meta.topology) {
        return Err(crate::Error::invalid(format!("{} is not a dataset of the adapter's character ({})", own.manifest.character, first.meta.character)));
    }
    let home = byoc_core::onnx::runtime::find_home(common.home.as_deref())?;
    let mut tracker = byoc_core::face::tracker::FaceTracker::open(Some(&home), common.tracker_options(byoc_core::face::tracker::Mode::Video, 1))?;
    let dir = std::env::temp_dir().join(format!("byoc-take-any-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| crate::Error::io(&dir, e))?;
    eprintln!("eval: playing the take ({} frames) on its own head ...", perf.len());
    let pb = play(&head, &perf, &mut tracker, 256, Some(&dir));
    let peer = pb.as_ref().ok().map(|_| facelandmarker_scores(&home, &dir, perf.len()));
    let _ = std::fs::remove_dir_all(&dir);
    let pb = calibrated(pb?, &head.name, true)?;
    let from = pb.motions.as_ref().ok_or_else(|| crate::Error::invalid("the take's head: its landmarks could not be pinned to its mesh"))?;
    let map = Retarget::between(from, to);
    let on_head = |w: &[f32]| -> Vec<f32> {
        let mut arr = [0.0f32; byoc_core::face::blendshapes::NUM_SCORES];
        arr.copy_from_slice(w);
        coefficients_on(&head, &arr)
    };
    let truth: Vec<Vec<f32>> = perf.weights.iter().map(|w| on_head(w)).collect();
    let labels: Vec<Vec<f32>> = truth.iter().map(|y| map.map(y)).collect();
    let k = first.outputs();
    let score = |rows: &[Vec<f32>]| -> Metrics {
        let y = ndarray::Array2::from_shape_fn((labels.len(), k), |(i, j)| labels[i][j]);
        let p = ndarray::Array2::from_shape_fn((rows.len(), k), |(i, j)| rows[i][j]);
        let mean = y.mean_axis(ndarray::Axis(0)).unwrap_or_else(|| ndarray::Array1::zeros(k));
        Metrics::from_scores(&byoc_core::adapter::metrics::score(p.view(), y.view(), mean.view(), &first.meta.topology))
    };
    let mut out = Vec::new();
    for adapter in adapters {
        let read: Vec<Vec<f32>> = pb.features.iter().map(|f| f.as_ref().map(|(x, pose)| adapter.predict(x, *pose)).transpose().map(|p| p.unwrap_or_else(|| vec![0.0; k]))).collect::<byoc_core::Result<_>>()?;
        out.push(vec![TakeReading { reader: format!("{} adapter", adapter.meta.character), found: pb.features.iter().flatten().count(), metrics: score(&read), motion: MotionError::measure(&read, &truth, from, to, &map) }]);
    }
    match (peer, peer_terms) {
        (Some(Ok(scores)), Some(terms)) => {
            let through = |s: &[f32]| -> Vec<f32> { terms.iter().map(|t| t.iter().map(|&(k, c)| c * s[k].clamp(0.0, 1.0)).sum::<f32>().clamp(0.0, 1.0)).collect() };
            let rows: Vec<Vec<f32>> = scores.iter().map(|s| s.as_ref().map_or_else(|| vec![0.0; k], |s| through(s))).collect();
            let peer = TakeReading { reader: "MediaPipe FaceLandmarker through the library's map".into(), found: scores.iter().flatten().count(), metrics: score(&rows), motion: MotionError::measure(&rows, &truth, from, to, &map) };
            for rows in &mut out {
                rows.push(TakeReading { reader: peer.reader.clone(), metrics: peer.metrics.clone(), ..peer });
            }
        }
        (Some(Ok(_)), None) => eprintln!("eval: no face library with motions to map MediaPipe FaceLandmarker's scores onto {}'s blendshapes: the peer is left out", own.manifest.character),
        (Some(Err(e)), _) => eprintln!("eval: MediaPipe FaceLandmarker not run on the take ({e})"),
        (None, _) => {}
    }
    Ok((perf.len(), out))
}
