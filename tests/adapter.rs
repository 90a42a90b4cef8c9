//! Adapters end to end on a small real dataset: learning, the file, fine-tuning.

mod common;

use std::sync::OnceLock;

use byoc_core::adapter::train::{self, FeedbackSample, FinetuneConfig, TrainConfig, Trainer};
use byoc_core::adapter::{file, Adapter};
use byoc_core::synth::dataset::{self, Dataset, Spec, Split};
use byoc_core::face::tracker::{FaceTracker, Mode, TrackerOptions};

fn sample_character(name: &str) -> std::path::PathBuf {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("Samples~/Characters").join(format!("{name}.glb"))
}

/// One dataset shared by the tests of this file (generating it takes a few seconds).
fn data() -> &'static Dataset {
    static D: OnceLock<Dataset> = OnceLock::new();
    D.get_or_init(|| {
        let c = byoc_core::synth::character::load(&sample_character("astronaut_arkit52"), None).unwrap();
        let mut t = FaceTracker::open(Some(&common::home()), TrackerOptions { mode: Mode::Video, ..Default::default() }).unwrap();
        let mut spec = Spec::new(4000, 11);
        spec.split = [3200, 400, 400];
        dataset::generate(&c, &mut t, &spec, |_, _| {}).unwrap()
    })
}

fn quick() -> TrainConfig {
    TrainConfig { max_epochs: 60, ..Default::default() }
}

fn trained() -> &'static Adapter {
    static A: OnceLock<Adapter> = OnceLock::new();
    A.get_or_init(|| {
        let mut t = Trainer::new(data(), quick()).unwrap();
        while !t.step(5).done {}
        t.finish().unwrap()
    })
}

#[test]
fn learns_better_than_both_trivial_predictors() {
    if !common::models() {
        return;
    }
    let m = &trained().meta.metrics;
    eprintln!("{}", m.summary());
    assert!(m.test_mae.is_finite() && m.baseline_mae > 0.0 && m.zero_mae > 0.0);
    assert!((m.ratio - m.test_mae / m.zero_mae.min(m.baseline_mae)).abs() < 1e-12);
    assert!(m.ratio < 1.0, "{}", m.summary());
    assert!(m.key_r.unwrap() > 0.6, "{}", m.summary());
    // the network itself, without the MediaPipe prior mixed in, reads its own renders well
    let mut alone = trained().clone();
    alone.meta.training.mediapipe_prior = 0.0;
    let m0 = train::evaluate(&alone, data()).unwrap();
    eprintln!("without the prior: {}", m0.summary());
    assert!(m0.ratio < 0.85, "{}", m0.summary());
    assert_eq!((m.per_blendshape.len(), m.per_blendshape_r.len()), (52, 52));
    // the strongest motion is learned well
    let jaw = trained().meta.topology.iter().position(|n| n == "jawOpen").unwrap();
    assert!(m.per_blendshape_r[jaw].unwrap() > 0.85, "jawOpen r {:?}", m.per_blendshape_r[jaw]);
}

#[test]
fn stepping_reports_progress_until_done() {
    if !common::models() {
        return;
    }
    let mut t = Trainer::new(data(), TrainConfig { max_epochs: 6, patience: 100, ..Default::default() }).unwrap();
    let p1 = t.step(2);
    assert_eq!((p1.epoch, p1.done), (2, false));
    assert!(p1.train_loss.is_finite() && p1.val_mae.is_finite() && p1.best_val_mae <= p1.val_mae + 1e-12);
    let p2 = t.step(10);
    assert_eq!((p2.epoch, p2.done), (6, true));
    assert_eq!(t.step(3).epoch, 6, "a finished trainer does not train on");
}

#[test]
fn training_is_deterministic_for_a_seed() {
    if !common::models() {
        return;
    }
    let run = |seed: u64| {
        let mut t = Trainer::new(data(), TrainConfig { max_epochs: 3, patience: 100, seed, ..Default::default() }).unwrap();
        t.step(3);
        file::to_bytes(&t.finish().unwrap())
    };
    let (a, b, c) = (run(5), run(5), run(6));
    // bytes differ only in the recorded training time: compare the weights
    let w = |bytes: &[u8]| file::from_bytes(bytes, "x").unwrap().mlp.w2;
    assert_eq!(w(&a), w(&b));
    assert_ne!(w(&a), w(&c));
}

#[test]
fn predict_one_frame_matches_the_batch_path_and_checks_input() {
    if !common::models() {
        return;
    }
    let a = trained();
    let d = data();
    let i = d.rows(Split::Test)[0];
    let one = a.predict(d.feature_row(i), d.pose_row(i)).unwrap();
    let te = train::split_arrays(d, Split::Test);
    let batch = a.predict_batch(te.x.view(), te.pose.view());
    for (p, q) in one.iter().zip(batch.row(0)) {
        assert!((p - q).abs() < 1e-4);
    }
    assert!(one.iter().all(|v| (0.0..=1.0).contains(v)));
    assert!(a.predict(&[0.0; 10], [0.0; 3]).is_err());
    let mut nan = d.feature_row(i).to_vec();
    nan[7] = f32::NAN;
    assert!(a.predict(&nan, [0.0; 3]).is_err());
    assert!(a.predict(d.feature_row(i), [f32::INFINITY, 0.0, 0.0]).is_err());
}

#[test]
fn the_adapter_file_round_trips_and_refuses_damage() {
    if !common::models() {
        return;
    }
    let a = trained();
    let dir = common::tmp_dir("adapterfile");
    let p = dir.join("a.byoc");
    file::save(a, &p).unwrap();
    let b = file::load(&p).unwrap();
    assert_eq!(b.meta.topology, a.meta.topology);
    assert_eq!(b.mlp.w1, a.mlp.w1);
    assert_eq!(train::evaluate(&b, data()).unwrap().test_mae, a.meta.metrics.test_mae);

    let bytes = std::fs::read(&p).unwrap();
    let e = file::from_bytes(&bytes[..bytes.len() - 100], "t").unwrap_err().to_string();
    assert!(e.contains("truncated or corrupt"), "{e}");
    let mut flipped = bytes.clone();
    flipped[bytes.len() / 2] ^= 1;
    assert!(file::from_bytes(&flipped, "t").unwrap_err().to_string().contains("checksum"));
    assert!(file::from_bytes(b"hello", "t").unwrap_err().to_string().contains("not a BYOC adapter"));

    // NaN weights and another feature layout are refused even with a valid checksum
    let mut bad = a.clone();
    bad.mlp.w2[[0, 0]] = f32::NAN;
    assert!(file::from_bytes(&file::to_bytes(&bad), "t").unwrap_err().to_string().contains("NaN"));
    let mut other = a.clone();
    other.meta.feature_version = 99;
    assert!(file::from_bytes(&file::to_bytes(&other), "t").unwrap_err().to_string().contains("retrain"));
    // a dataset of another reference face is refused by evaluation
    let mut d2 = data().clone();
    d2.manifest.reference = "0000".into();
    assert!(train::evaluate(a, &d2).is_err());
}

/// Two hidden layers: trained, saved as format version 3, read back to the same
/// predictions and fine-tuned; a file whose version or header disagrees with the layers it
/// holds is refused (an older build would read the layers it knows and predict nonsense).
#[test]
fn a_deeper_adapter_round_trips_and_its_file_says_how_deep_it_is() {
    if !common::models() {
        return;
    }
    let mut t = Trainer::new(data(), TrainConfig { max_epochs: 4, patience: 100, hidden_layers: 2, ..Default::default() }).unwrap();
    while !t.step(4).done {}
    let a = t.finish().unwrap();
    assert_eq!((a.mlp.hidden_layers(), a.meta.training.hidden_layers), (2, 2));
    let m = &a.meta.metrics;
    assert!(m.test_mae.is_finite() && m.test_mae < m.zero_mae, "{}", m.summary());

    let bytes = file::to_bytes(&a);
    assert_eq!(u32::from_le_bytes(bytes[8..12].try_into().unwrap()), file::FORMAT_VERSION_DEEP);
    let b = file::from_bytes(&bytes, "t").unwrap();
    assert_eq!((b.mlp.mid[0].w.clone(), b.mlp.w2.clone()), (a.mlp.mid[0].w.clone(), a.mlp.w2.clone()));
    let d = data();
    let i = d.rows(Split::Test)[3];
    assert_eq!(b.predict(d.feature_row(i), d.pose_row(i)).unwrap(), a.predict(d.feature_row(i), d.pose_row(i)).unwrap());
    let te = train::split_arrays(d, Split::Test);
    let batch = a.predict_batch(te.x.view(), te.pose.view());
    let first = d.rows(Split::Test)[0];
    let one = a.predict(d.feature_row(first), d.pose_row(first)).unwrap();
    for (p, q) in one.iter().zip(batch.row(0)) {
        assert!((p - q).abs() < 1e-4, "the frame and batch paths agree through the middle layer");
    }

    // the same file stamped as version 2 (with a valid checksum) is refused
    let mut v2 = bytes.clone();
    v2[8..12].copy_from_slice(&file::FORMAT_VERSION_PRIOR_TERMS.to_le_bytes());
    let n = v2.len() - 8;
    let sum = byoc_core::util::hash::fnv1a(&v2[..n]);
    v2[n..].copy_from_slice(&sum.to_le_bytes());
    let e = file::from_bytes(&v2, "t").unwrap_err().to_string();
    assert!(e.contains("hidden layers"), "{e}");
    // a header that says one layer over tensors of two is refused
    let mut lying = a.clone();
    lying.meta.training.hidden_layers = 1;
    let e = file::from_bytes(&file::to_bytes(&lying), "t").unwrap_err().to_string();
    assert!(e.contains("hidden layers"), "{e}");
    // too deep to train is refused before any work
    assert!(Trainer::new(d, TrainConfig { hidden_layers: 0, ..Default::default() }).is_err());
    assert!(Trainer::new(d, TrainConfig { hidden_layers: train::MAX_HIDDEN_LAYERS + 1, ..Default::default() }).is_err());

    // fine-tuning moves the middle layer too
    let smile: Vec<usize> = a.meta.topology.iter().enumerate().filter(|(_, n)| n.starts_with("mouthSmile")).map(|(i, _)| i).collect();
    let sim = train::simulate_preference(&a, d, &smile, 0.2, 30, &FinetuneConfig::default()).unwrap();
    assert!(sim.preferred_after < sim.preferred_before, "{} -> {}", sim.preferred_before, sim.preferred_after);
    assert_ne!(sim.tuned.mlp.mid[0].w, a.mlp.mid[0].w);
    assert_eq!(file::from_bytes(&file::to_bytes(&sim.tuned), "t").unwrap().mlp.mid[0].w, sim.tuned.mlp.mid[0].w);
}

/// The paper's offline human in the loop: a user who consistently wants more smile.
/// After fine-tuning on 30 adjusted frames, unseen frames get the preferred smile while
/// the other blendshapes stay as good as they were.
#[test]
fn finetuning_learns_a_consistent_preference_without_forgetting() {
    if !common::models() {
        return;
    }
    let base = trained();
    let d = data();
    let smile: Vec<usize> = base.meta.topology.iter().enumerate().filter(|(_, n)| n.starts_with("mouthSmile")).map(|(i, _)| i).collect();
    assert_eq!(smile.len(), 2);
    let sim = train::simulate_preference(base, d, &smile, 0.2, 30, &FinetuneConfig::default()).unwrap();
    assert_eq!(sim.report.adjusted_blendshapes, vec!["mouthSmileLeft", "mouthSmileRight"]);
    let (pref0, pref1, other0, other1) = (sim.preferred_before, sim.preferred_after, sim.other_before, sim.other_after);
    eprintln!("preferred-target MAE {pref0:.4} -> {pref1:.4}, other blendshapes {other0:.4} -> {other1:.4}");
    assert!(pref1 <= 0.5 * pref0, "preferred-target MAE {pref0:.4} -> {pref1:.4}");
    assert!(other1 <= 1.1 * other0, "other blendshapes {other0:.4} -> {other1:.4}");
    let tuned = sim.tuned;
    assert_eq!(tuned.meta.finetunes.len(), 1);

    // bad feedback changes nothing
    let mut untouched = base.clone();
    let bad = FeedbackSample { features: vec![0.0; 5], pose: [0.0; 3], coefficients: vec![0.0; 52], adjusted: vec![] };
    assert!(train::finetune(&mut untouched, &[bad], None, &FinetuneConfig::default()).is_err());
    assert!(train::finetune(&mut untouched, &[], None, &FinetuneConfig::default()).is_err());
    assert_eq!(untouched.mlp.w2, base.mlp.w2);
}

/// A preference beyond what the MediaPipe prior lets the network reach: the user wants
/// jawOpen at 0.9 on frames where MediaPipe reads it near 0. With the prior's weight fixed,
/// the mix could give at most `1 - a`; fine-tuning lowers that blendshape's weight (and no
/// other's), and the saved adapter keeps it.
#[test]
fn finetuning_reaches_a_preference_beyond_the_prior() {
    if !common::models() {
        return;
    }
    use byoc_core::face::features::SHAPE_LEN;
    // a strong prior, so that the fixed mix is far from what the user asks
    let a0 = 0.75;
    let mut base = trained().clone();
    base.meta.training.mediapipe_prior = a0;
    let base = &base;
    let d = data();
    let jaw = base.meta.topology.iter().position(|n| n == "jawOpen").unwrap();
    let k = byoc_core::face::blendshapes::arkit_channel("jawOpen").unwrap();
    let frames: Vec<usize> = d.rows(Split::Test).iter().copied().filter(|&i| d.feature_row(i)[SHAPE_LEN + k] < 0.05).take(20).collect();
    assert!(frames.len() == 20, "test frames with a closed mouth");
    let feedback: Vec<FeedbackSample> = frames
        .iter()
        .map(|&i| {
            let mut c = base.predict(d.feature_row(i), d.pose_row(i)).unwrap();
            c[jaw] = 0.9;
            FeedbackSample { features: d.feature_row(i).to_vec(), pose: d.pose_row(i), coefficients: c, adjusted: vec![jaw] }
        })
        .collect();
    let mut tuned = base.clone();
    train::finetune(&mut tuned, &feedback, Some(d), &FinetuneConfig::default()).unwrap();
    let got: Vec<f32> = frames.iter().map(|&i| tuned.predict(d.feature_row(i), d.pose_row(i)).unwrap()[jaw]).collect();
    let mean = got.iter().sum::<f32>() / got.len() as f32;
    eprintln!("jawOpen wanted 0.9: before at most {:.2}, after mean {mean:.3}; prior weight {a0} -> {}", 1.0 - a0 + 0.05, tuned.prior_weight(jaw));
    // well beyond what the fixed mix could give (1 - a on these frames)
    assert!(mean > 1.0 - a0 + 0.3, "jawOpen after fine-tuning {mean:.3}, wanted 0.9, the mix alone reaches {:.2}", 1.0 - a0);
    assert!(tuned.prior_weight(jaw) < a0);
    for j in (0..tuned.outputs()).filter(|&j| j != jaw) {
        assert_eq!(tuned.prior_weight(j), base.prior_weight(j), "{}: not adjusted", tuned.meta.topology[j]);
    }
    let back = file::from_bytes(&file::to_bytes(&tuned), "t").unwrap();
    assert_eq!(back.prior_weight(jaw), tuned.prior_weight(jaw));
}

/// Real photos: the adapter trained on renders alone reads a real open mouth as jawOpen.
/// Two photos of one person, calibrated on the smiling portrait (as a user calibrates on
/// a frame): the speaking photo must open the jaw, the calibration frame must not.
#[test]
fn a_real_open_mouth_drives_jaw_open() {
    if !common::models() {
        return;
    }
    let a = trained();
    let jaw_index = a.meta.topology.iter().position(|n| n == "jawOpen").unwrap();
    let mut t = FaceTracker::open(Some(&common::home()), TrackerOptions { mode: Mode::Still, ..Default::default() }).unwrap();
    let mut track = |name: &str| {
        let img = byoc_core::face::frame::RgbImage::load(&common::photo(name)).unwrap();
        t.process(&img.frame()).unwrap().remove(0)
    };
    let (smiling, speaking) = (track("obama.jpg"), track("obama2.jpg"));
    let neutral = byoc_core::face::features::Neutral::calibrated((&smiling).into()).unwrap();
    let jaw = |f: &byoc_core::face::tracker::TrackedFace| {
        a.predict(&neutral.features(f.into()).unwrap(), [f.pose.yaw, f.pose.pitch, f.pose.roll]).unwrap()[jaw_index]
    };
    let (open, calm) = (jaw(&speaking), jaw(&smiling));
    assert!(open > calm + 0.1, "jawOpen speaking {open} vs calibration frame {calm}");
}

/// The MediaPipe prior mixes MediaPipe's own relative score into the outputs that carry
/// its ARKit names, by the weight the adapter was trained with; other outputs are the
/// adapter's alone.
#[test]
fn the_mediapipe_prior_mixes_mediapipes_own_scores_by_name() {
    if !common::models() {
        return;
    }
    use byoc_core::face::blendshapes::NAMES;
    use byoc_core::face::features::SHAPE_LEN;
    let d = data();
    let i = d.rows(Split::Test)[0];
    let x = d.feature_row(i);
    let with = |prior: f32| {
        let mut a = trained().clone();
        a.meta.training.mediapipe_prior = prior;
        a.predict(x, d.pose_row(i)).unwrap()
    };
    let (alone, half, mp) = (with(0.0), with(0.5), with(1.0));
    let mut named = 0;
    for (j, name) in trained().meta.topology.iter().enumerate() {
        match NAMES.iter().position(|n| n == name) {
            Some(k) => {
                named += 1;
                let s = x[SHAPE_LEN + k].clamp(0.0, 1.0);
                assert!((mp[j] - s).abs() < 1e-6, "{name}: prior 1 must give MediaPipe's score");
                assert!((half[j] - 0.5 * (alone[j] + s)).abs() < 1e-5, "{name}: prior 0.5 is the mean");
            }
            None => assert_eq!(half[j], alone[j], "{name} has no MediaPipe score: the adapter alone"),
        }
    }
    assert!(named >= 50, "ARKit-52 shares 51 names with MediaPipe's scores, found {named}");
}

/// A character of other names reaches MediaPipe's scores through terms (scores and
/// coefficients per output, from what its blendshapes do to the face): the prior mixes in
/// their clamped sum, the file keeps them, and terms that name no score are refused.
#[test]
fn the_prior_reaches_outputs_of_other_names_through_its_terms() {
    if !common::models() {
        return;
    }
    use byoc_core::face::features::SHAPE_LEN;
    let d = data();
    let i = d.rows(Split::Test)[0];
    let x = d.feature_row(i);
    let mut a = trained().clone();
    a.meta.training.mediapipe_prior = 1.0;
    let n = a.outputs();
    let mut terms = vec![Vec::new(); n];
    terms[0] = vec![(9, 0.5), (25, 0.5)];
    terms[1] = vec![(9, 4.0)];
    a.set_prior_terms(terms.clone()).unwrap();
    let out = a.predict(x, d.pose_row(i)).unwrap();
    let s = |k: usize| x[SHAPE_LEN + k].clamp(0.0, 1.0);
    assert!((out[0] - 0.5 * (s(9) + s(25))).abs() < 1e-6, "the weighted sum of the scores");
    assert!((out[1] - (4.0 * s(9)).min(1.0)).abs() < 1e-6, "clamped to [0, 1]");
    let mut alone = a.clone();
    alone.meta.training.mediapipe_prior = 0.0;
    assert_eq!(out[2], alone.predict(x, d.pose_row(i)).unwrap()[2], "no terms: the network alone");
    let path = common::tmp_dir("prior-terms").join("a.byoc");
    file::save(&a, &path).unwrap();
    let back = file::load(&path).unwrap();
    assert_eq!(back.meta.prior_terms.as_ref(), Some(&terms));
    assert_eq!(back.predict(x, d.pose_row(i)).unwrap(), out);
    let mut bad = terms.clone();
    bad[0] = vec![(52, 1.0)];
    assert!(a.set_prior_terms(bad).is_err(), "a score that does not exist");
    assert!(a.set_prior_terms(vec![Vec::new(); n - 1]).is_err(), "not one list per output");
}

/// `byoc eval --mediapipe-prior`: one adapter scored at several prior weights (the prior is
/// mixed in when predicting, so nothing is retrained). Each weight gives what the library
/// computes for the adapter with that weight, the adapter's own weight gives the plain
/// figures, and a weight outside [0, 1] is refused before anything is read.
#[test]
fn eval_scores_one_adapter_at_several_prior_weights() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("eval-priors");
    let data_dir = dir.join("data");
    data().save(&data_dir).unwrap();
    let ap = dir.join("a.byoc");
    file::save(trained(), &ap).unwrap();
    let own = trained().meta.training.mediapipe_prior;
    let eval = |extra: &[&str]| std::process::Command::new(common::byoc_bin()).args(["eval", "--json", "--adapter"]).arg(&ap).arg("--dataset").arg(&data_dir).args(extra).output().unwrap();
    let summary = |o: &std::process::Output| -> serde_json::Value {
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap()
    };
    let plain = summary(&eval(&[]));
    let weights = format!("0,{own},1");
    let swept = summary(&eval(&["--mediapipe-prior", &weights]));
    let v = swept["mediapipe_prior"].as_array().unwrap_or_else(|| panic!("{swept}"));
    assert_eq!(v.len(), 3, "{swept}");
    for (entry, w) in v.iter().zip([0.0, own, 1.0]) {
        assert_eq!(entry["mediapipe_prior"].as_f64().unwrap() as f32, w);
        let mut a = trained().clone();
        a.meta.training.mediapipe_prior = w;
        let expected = train::evaluate(&a, data()).unwrap().test_mae;
        let got = entry["metrics"]["test_mae"].as_f64().unwrap();
        assert!((got - expected).abs() < 1e-9, "prior {w}: {got} against {expected}");
    }
    assert_eq!(v[1]["metrics"]["test_mae"], plain["metrics"]["test_mae"], "the adapter's own weight is the plain figure");
    assert_ne!(v[0]["metrics"]["test_mae"], v[2]["metrics"]["test_mae"], "the weight changes the reading");
    for bad in ["1.5", "-0.1", "nan"] {
        let o = eval(&["--mediapipe-prior", bad]);
        assert!(!o.status.success(), "{bad} accepted");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--mediapipe-prior"), "{}", String::from_utf8_lossy(&o.stderr));
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// `byoc eval --predictions-out`: the test split sample by sample, the labels the figures
/// are scored against beside the adapter's predictions, which average back to the reported
/// test MAE; two prior weights at once are refused and nothing is written.
#[test]
fn eval_writes_the_test_split_predictions_it_scores() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("eval-predictions");
    let data_dir = dir.join("data");
    data().save(&data_dir).unwrap();
    let ap = dir.join("a.byoc");
    file::save(trained(), &ap).unwrap();
    let csv = dir.join("pred.csv");
    let eval = |extra: &[&str]| std::process::Command::new(common::byoc_bin()).args(["eval", "--json", "--adapter"]).arg(&ap).arg("--dataset").arg(&data_dir).arg("--predictions-out").arg(&csv).args(extra).output().unwrap();
    let o = eval(&[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let names = &trained().meta.topology;
    let n = names.len();
    assert_eq!(head.len(), 1 + 2 * n);
    assert_eq!(head[1], format!("label:{}", names[0]));
    assert_eq!(head[1 + n], format!("predicted:{}", names[0]));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let (labels, pred) = train::test_predictions(trained(), data()).unwrap();
    assert_eq!(rows.len(), labels.nrows(), "one row per test sample");
    assert_eq!(rows.len(), summary["metrics"]["test_samples"].as_u64().unwrap() as usize);
    let mut sum = 0.0;
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[0] as usize, i);
        for j in 0..n {
            assert!((r[1 + j] - labels[[i, j]] as f64).abs() < 1e-5 && (r[1 + n + j] - pred[[i, j]] as f64).abs() < 1e-5, "sample {i}, {}", names[j]);
            sum += (r[1 + j] - r[1 + n + j]).abs();
        }
    }
    let mae = summary["metrics"]["test_mae"].as_f64().unwrap();
    assert!((sum / (rows.len() * n) as f64 - mae).abs() < 1e-4, "the rows average to the reported MAE {mae}");
    std::fs::remove_file(&csv).unwrap();
    let o = eval(&["--mediapipe-prior", "0,1"]);
    assert!(!o.status.success() && String::from_utf8_lossy(&o.stderr).contains("at most one"), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!csv.exists(), "nothing written");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Transfer to a real person: the captured take (provisioned `samples/performance`) played
/// on the take's own head, a face the adapter never saw, read by the astronaut's adapter
/// and scored against the weights captured from the performer. It must beat doing nothing.
#[test]
fn a_real_take_on_another_face_drives_the_adapter_better_than_doing_nothing() {
    if !common::models() {
        return;
    }
    use byoc_core::synth::performance::{play, score, Performance};
    let path = common::home().join("samples/performance/facecap.glb");
    let perf = Performance::load(&path).unwrap_or_else(|e| panic!("{e} (run `make models`)"));
    assert!(perf.len() > 100 && perf.recorded.iter().filter(|r| **r).count() >= 50);
    let head = byoc_core::synth::character::load(&path, None).unwrap();
    let mut t = FaceTracker::open(Some(&common::home()), TrackerOptions { mode: Mode::Video, ..Default::default() }).unwrap();
    let pb = play(&head, &perf, &mut t, 256, None).unwrap();
    assert!(pb.features.iter().flatten().count() * 10 >= perf.len() * 9, "the take's head must be found in 90% of its frames");
    let a = trained();
    let pred: Vec<Option<Vec<f32>>> = pb.features.iter().map(|f| f.as_ref().map(|(x, pose)| a.predict(x, *pose).unwrap())).collect();
    let (s, channels) = score(&pred, &a.meta.topology, &perf).unwrap();
    eprintln!("astronaut adapter on the take's head ({} channels): MAE {:.4}, zero {:.4}, ratio {:.2}, mean r {:?}", channels.len(), s.mae, s.zero_mae, s.ratio, s.mean_r);
    assert!(s.ratio < 1.0, "ratio {:.3} to the better trivial predictor", s.ratio);
}

/// `byoc eval --performance`: any adapter against a real person's captured take, played on
/// the take's own head, beside MediaPipe FaceLandmarker on the same frames. The sample
/// adapter (trained as `byoc adapt` trains, with the face library) beats doing nothing; and
/// `eval` with nothing to test on is refused before anything runs.
#[test]
fn eval_scores_an_adapter_on_a_captured_take_beside_facelandmarker() {
    let Some(adapter) = common::sample_adapter() else { return };
    let take = common::home().join("samples/performance/facecap.glb");
    let run = std::process::Command::new(common::byoc_bin()).env("BYOC_HOME", common::home()).args(["eval", "--json", "--adapter"]).arg(&adapter).arg("--performance").arg(&take).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).expect("the last line is the JSON summary");
    let rows = v["performance"]["rows"].as_array().unwrap();
    let row = |reader: &str| rows.iter().find(|r| r["reader"] == reader && r["frames"] == "on facecap's head");
    let ours = row("adapter").unwrap_or_else(|| panic!("no adapter row: {v}"));
    let ratio = ours["metrics"]["ratio"].as_f64().unwrap();
    assert!(ratio < 1.0, "the adapter reads the take at {ratio:.3} of the better trivial predictor");
    assert!(row("MediaPipe FaceLandmarker").is_some(), "FaceLandmarker read the same frames: {v}");
    assert!(stdout.contains("on facecap's head"), "{stdout}");
    // the second-half rows (a performer's range from the first half) count their own frames
    let frames = v["performance"]["frames"].as_u64().unwrap();
    let half = rows.iter().find(|r| r["frames"] == "on facecap's head, 2nd half").unwrap_or_else(|| panic!("no second-half row: {v}"));
    assert_eq!(half["scored"].as_u64(), Some(frames - frames / 2), "{half}");
    assert!(half["faces"].as_u64().unwrap() <= frames - frames / 2, "{half}");
    assert_eq!(ours["scored"].as_u64(), Some(frames), "{ours}");

    let nothing = std::process::Command::new(common::byoc_bin()).args(["eval", "--adapter"]).arg(&adapter).output().unwrap();
    assert!(!nothing.status.success());
    assert!(String::from_utf8_lossy(&nothing.stderr).contains("--dataset"), "{}", String::from_utf8_lossy(&nothing.stderr));
}

/// Transfer: an adapter driven by *another* face must do better than doing nothing. The
/// obama2 character's adapter, trained with the default configuration on its own renders
/// and the astronaut's (a companion), reads the obama character's renders (a face it never
/// saw) better than the better trivial predictor of that test set, and better than
/// MediaPipe's own scores mapped by name. Deterministic (seeded renders and training);
/// `byoc transfer` measures the whole matrix.
#[test]
fn an_adapter_driven_by_another_face_beats_the_trivial_predictor() {
    if !common::models() {
        return;
    }
    let mut tracker = FaceTracker::open(Some(&common::home()), TrackerOptions { mode: Mode::Video, ..Default::default() }).unwrap();
    let mut data = |name: &str| {
        let c = byoc_core::synth::character::load(&sample_character(name), None).unwrap();
        dataset::generate(&c, &mut tracker, &Spec::new(600, 1), |_, _| {}).unwrap()
    };
    let (own, companion, other) = (data("obama2_arkit52"), data("astronaut_arkit52"), data("obama_arkit52"));
    let training = dataset::pooled(&[&own, &companion]).unwrap();
    let mut t = Trainer::new(&training, TrainConfig::default()).unwrap();
    while !t.step(5).done {}
    let adapter = t.finish().unwrap();
    let m = train::evaluate(&adapter, &other).unwrap();
    let peer = train::mediapipe_peer(&other);
    assert!(m.ratio < 1.0, "on another face the adapter reads {:.3} of the better trivial predictor (MAE {:.4}, zero {:.4}, mean {:.4})", m.ratio, m.test_mae, m.zero_mae, m.baseline_mae);
    assert!(m.ratio < peer.ratio, "the adapter ({:.3}) does not beat MediaPipe's scores alone ({:.3})", m.ratio, peer.ratio);
    assert!(m.key_r.unwrap_or(0.0) > peer.key_r.unwrap_or(0.0), "key r {:?} against MediaPipe's {:?}", m.key_r, peer.key_r);
}
