//! Training data through the real base model: generation on every sample character,
//! determinism, rules, the files on disk, and the `dataset` / `rules` commands.

mod common;

use std::path::PathBuf;
use std::process::Command;

use byoc_core::synth::character::{self, Character};
use byoc_core::synth::dataset::{self, Dataset, Spec, Split};
use byoc_core::face::features::FEATURE_LEN;
use byoc_core::synth::render::RenderOptions;
use byoc_core::synth::sampling::{self, Rules, Sampler};
use byoc_core::face::tracker::{FaceTracker, TrackerOptions};

fn sample(stem: &str) -> PathBuf {
    common::sample_character(stem)
}

fn tracker() -> FaceTracker {
    FaceTracker::open(Some(&common::home()), TrackerOptions::default()).unwrap()
}

fn generate(c: &Character, t: &mut FaceTracker, spec: &Spec) -> Dataset {
    dataset::generate(c, t, spec, |_, _| {}).unwrap()
}

fn base_options(spec: &Spec) -> RenderOptions {
    RenderOptions { width: spec.size, height: spec.size, ..Default::default() }
}

/// A dataset of one sample character with the rules `byoc rules suggest` proposes, checked
/// from the labels to the files.
fn check_character(stem: &str) -> Dataset {
    const N: usize = 150;
    let c = character::load(&sample(stem), None).unwrap();
    let names = c.topology();
    let mut spec = Spec::new(N, 11);
    spec.rules = sampling::suggest(&names);
    let d = generate(&c, &mut tracker(), &spec);
    let m = &d.manifest;
    eprintln!("{stem}: detection rate {:.3} ({} of {N}), {} conflicts, {} symmetric pairs", m.detection_rate, d.found.iter().filter(|f| **f).count(), spec.rules.conflicts.len(), spec.rules.symmetry.len());
    assert!(m.detection_rate >= 0.98, "{stem}: the detector found the face in only {:.1}% of the renders", m.detection_rate * 100.0);
    assert!(m.presence_rate >= 0.98, "{stem}: the landmark model read only {:.1}% of the renders", m.presence_rate * 100.0);
    assert_eq!((m.n, m.topology.clone(), m.feature_len, m.character.as_str()), (N, names.clone(), FEATURE_LEN, stem));
    assert_eq!((d.features.len(), d.coefficients.len(), d.pose.len(), d.found.len()), (N * FEATURE_LEN, N * names.len(), N * 3, N));
    // what each blendshape does, measured on the mesh: a jaw that opens moves the chin down
    let motions = d.motions.as_ref().unwrap_or_else(|| panic!("{stem}: no motions measured"));
    assert!(m.motions && motions.shapes.len() == names.len(), "{stem}");
    assert_eq!(m.rest_turns, dataset::REST_TURNS, "{stem}: the head-turn calibration was fitted on fewer rest renders");
    if let Some(jaw) = names.iter().position(|n| n == "jawOpen") {
        assert!(motions.shapes[jaw][152].y < -0.05, "{stem}: jawOpen moves the chin by {}", motions.shapes[jaw][152]);
    }
    // mirror partners, measured on the mesh: every pair the names make stands
    let partners = m.mirror.clone().unwrap_or_else(|| panic!("{stem}: no mirror partners measured"));
    for (j, &p) in sampling::mirror_partners(&names).iter().enumerate() {
        if p != j {
            assert_eq!(partners[j], Some(p), "{stem}: {} lost its named partner {}", names[j], names[p]);
        }
    }

    // labels: exactly what the spec reproduces, sample by sample, within [0, 1]
    let rules = spec.rules.compile(&names).unwrap();
    let base = base_options(&spec);
    for i in 0..N {
        let (coefs, _) = dataset::sample_inputs(&spec, &rules, &names, &base, i);
        assert_eq!(d.label_row(i), &coefs[..], "{stem}: sample {i} has labels the spec does not give");
        assert!(coefs.iter().all(|x| (0.0..=1.0).contains(x)), "{stem}: sample {i} {coefs:?}");
    }
    // the rules hold in every label row
    let idx = |n: &str| names.iter().position(|x| x == n).unwrap();
    for (a, b) in &spec.rules.conflicts {
        let (ia, ib) = (idx(a), idx(b));
        let both = (0..N).filter(|&i| d.label_row(i)[ia] > 0.0 && d.label_row(i)[ib] > 0.0).count();
        assert_eq!(both, 0, "{stem}: {a} and {b} conflict but are both active in {both} samples");
    }
    if let Some(s) = spec.rules.symmetry.first() {
        let (l, r) = (idx(&s.left), idx(&s.right));
        let tied = (0..N).filter(|&i| d.label_row(i)[l] > 0.0 && d.label_row(i)[l] == d.label_row(i)[r]).count();
        assert!(tied > 0, "{stem}: {} / {} never tied", s.left, s.right);
    }
    // features: finite, zero exactly where no face was found
    for i in 0..N {
        let f = d.feature_row(i);
        assert!(f.iter().all(|x| x.is_finite()));
        assert_eq!(d.found[i], f.iter().any(|x| *x != 0.0), "{stem}: sample {i}");
    }

    // splits: 80/10/10 in order
    assert_eq!((d.range(Split::Train), d.range(Split::Val), d.range(Split::Test)), (0..120, 120..135, 135..150));
    for s in [Split::Train, Split::Val, Split::Test] {
        let rows = d.rows(s);
        assert!(rows.iter().all(|&i| d.range(s).contains(&i) && d.found[i]));
        assert_eq!(rows.len(), d.range(s).filter(|&i| d.found[i]).count());
    }

    // on disk and back
    let dir = common::tmp_dir(&format!("dataset-{stem}"));
    let ds = dir.join("data");
    d.save(&ds).unwrap();
    let e = Dataset::load(&ds).unwrap();
    assert!(e.features == d.features && e.coefficients == d.coefficients && e.pose == d.pose && e.found == d.found, "{stem}: arrays changed on disk");
    // the manifest comes back equal; its f64 figures to the last bit or two (serde_json
    // without `float_roundtrip` can read a printed f64 back one ulp off)
    let (mut me, mut md) = (serde_json::to_value(&e.manifest).unwrap(), serde_json::to_value(&d.manifest).unwrap());
    for k in ["detection_rate", "seconds", "renders_per_s"] {
        let (a, b) = (me[k].as_f64().unwrap(), md[k].as_f64().unwrap());
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{stem}: manifest {k} {a} != {b}");
        me[k] = serde_json::Value::Null;
        md[k] = serde_json::Value::Null;
    }
    assert_eq!(me, md, "{stem}: manifest changed on disk");

    // a truncated array is refused, naming the file
    let bad = dir.join("truncated");
    common::copy_dir(&ds, &bad);
    let f = bad.join("features.f32");
    let bytes = std::fs::read(&f).unwrap();
    std::fs::write(&f, &bytes[..bytes.len() - FEATURE_LEN * 4 - 2]).unwrap();
    let err = Dataset::load(&bad).unwrap_err().to_string();
    assert!(err.contains("features.f32") && err.contains("truncated"), "{err}");

    // features of another layout are refused
    let other = dir.join("other_layout");
    common::copy_dir(&ds, &other);
    let mp = other.join("manifest.json");
    let mut mj: serde_json::Value = serde_json::from_slice(&std::fs::read(&mp).unwrap()).unwrap();
    mj["feature_version"] = serde_json::json!(byoc_core::face::features::FEATURE_VERSION + 1);
    std::fs::write(&mp, serde_json::to_vec(&mj).unwrap()).unwrap();
    let err = Dataset::load(&other).unwrap_err().to_string();
    assert!(err.contains(&format!("v{}", byoc_core::face::features::FEATURE_VERSION + 1)) && err.contains("manifest.json"), "{err}");

    // mirror partners that are not one per blendshape, each one of them, are refused
    for bad_partners in [serde_json::json!([0]), serde_json::json!(vec![names.len(); names.len()])] {
        let bad = dir.join("bad_mirror");
        common::copy_dir(&ds, &bad);
        let mp = bad.join("manifest.json");
        let mut mj: serde_json::Value = serde_json::from_slice(&std::fs::read(&mp).unwrap()).unwrap();
        mj["mirror"] = bad_partners;
        std::fs::write(&mp, serde_json::to_vec(&mj).unwrap()).unwrap();
        let err = Dataset::load(&bad).unwrap_err().to_string();
        assert!(err.contains("mirror partners") && err.contains("manifest.json"), "{err}");
        std::fs::remove_dir_all(&bad).unwrap();
    }
    d
}

#[test]
fn dataset_astronaut_simple25() {
    if !common::models() {
        return;
    }
    check_character("astronaut_simple25");
}

#[test]
fn dataset_astronaut_arkit52() {
    if !common::models() {
        return;
    }
    check_character("astronaut_arkit52");
}

#[test]
fn dataset_astronaut_unity66() {
    if !common::models() {
        return;
    }
    check_character("astronaut_unity66");
}

#[test]
fn dataset_astronaut_vroid113() {
    if !common::models() {
        return;
    }
    let d = check_character("astronaut_vroid113");
    // its local segments are one-sided with no side in their names (Fcl_MTH_UpperLip_Up_0
    // to _8, left to right across the lip): paired by where they act, outermost with
    // outermost; by name each would be its own mirror image
    let names = &d.manifest.topology;
    let partners = d.manifest.mirror.clone().unwrap();
    let at = |n: &str| names.iter().position(|x| x.ends_with(n)).unwrap_or_else(|| panic!("no {n} in {names:?}"));
    for (a, b) in [("Fcl_MTH_UpperLip_Up_0", "Fcl_MTH_UpperLip_Up_8"), ("Fcl_MTH_UpperLip_Up_3", "Fcl_MTH_UpperLip_Up_5"), ("Fcl_BRW_Segment_Up_4", "Fcl_BRW_Segment_Up_5"), ("Fcl_EYE_UpperLid_Up_0", "Fcl_EYE_UpperLid_Up_5")] {
        assert_eq!((partners[at(a)], partners[at(b)]), (Some(at(b)), Some(at(a))), "{a} and {b} are each other's mirror image");
    }
    let paired = (0..names.len()).filter(|&j| partners[j].is_some_and(|k| k != j)).count();
    let by_name = sampling::mirror_partners(names).iter().enumerate().filter(|(j, p)| *p != j).count();
    assert!(paired >= by_name + 30, "{paired} shapes paired, {by_name} by name");
}

#[test]
fn dataset_obama_arkit52() {
    if !common::models() {
        return;
    }
    check_character("obama_arkit52");
}

#[test]
fn dataset_obama2_arkit52() {
    if !common::models() {
        return;
    }
    check_character("obama2_arkit52");
}

/// Identity augmentation: the labels are the same, the faces (and so the features) are
/// not, each group of samples is read against its own warped rest pose, and the warps are
/// a function of the spec (the same dataset again).
#[test]
fn identity_warps_change_the_faces_not_the_labels() {
    if !common::models() {
        return;
    }
    let c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let mut t = tracker();
    let n = 2 * dataset::IDENTITY_GROUP;
    let plain = generate(&c, &mut t, &Spec::new(n, 3));
    let mut spec = Spec::new(n, 3);
    spec.identity_warp = 0.1;
    let warped = generate(&c, &mut t, &spec);
    assert_eq!(warped.coefficients, plain.coefficients);
    assert!(warped.manifest.presence_rate > 0.95, "warped faces are still read: {}", warped.manifest.presence_rate);
    let differing = (0..n).filter(|&i| warped.found[i] && plain.found[i] && warped.feature_row(i) != plain.feature_row(i)).count();
    assert!(differing >= n - 2, "only {differing} of {n} feature rows changed");
    assert!(generate(&c, &mut t, &spec).features == warped.features, "the same spec, another dataset");
    let mut two = [tracker(), tracker()];
    assert!(dataset::generate_with(&c, &mut two, &spec, |_, _| {}).unwrap().features == warped.features, "two trackers read the identities differently");
    assert!(!plain.manifest.made_like(&spec, &c.topology()), "a cache must not take one for the other");
    spec.identity_warp = 0.9;
    assert!(dataset::generate(&c, &mut t, &spec, |_, _| {}).is_err(), "a warp beyond 0.5 is refused");
}

#[test]
fn the_same_seed_gives_the_same_dataset_and_another_seed_another() {
    if !common::models() {
        return;
    }
    let c = character::load(&sample("astronaut_simple25"), None).unwrap();
    let mut t = tracker();
    let a = generate(&c, &mut t, &Spec::new(40, 3));
    // the same tracker again (generate resets it) and a fresh one
    let b = generate(&c, &mut t, &Spec::new(40, 3));
    let b2 = generate(&c, &mut tracker(), &Spec::new(40, 3));
    for x in [&b, &b2] {
        assert!(x.features == a.features, "same seed, different features");
        assert!(x.coefficients == a.coefficients && x.pose == a.pose && x.found == a.found);
    }
    // several trackers in parallel read every sample from a fresh state: the same data
    let mut two = [tracker(), tracker()];
    let p = dataset::generate_with(&c, &mut two, &Spec::new(40, 3), |_, _| {}).unwrap();
    assert!(p.features == a.features && p.coefficients == a.coefficients && p.pose == a.pose && p.found == a.found, "two trackers changed the data");
    let other = generate(&c, &mut t, &Spec::new(40, 4));
    assert!(other.coefficients != a.coefficients, "another seed gave the same labels");
    let differing = (0..40).filter(|&i| other.feature_row(i) != a.feature_row(i)).count();
    assert!(differing >= 38, "another seed: only {differing} of 40 feature rows differ");
    // what a cache of datasets may reuse: one made the same way, by this reader
    let names = c.topology();
    assert!(a.manifest.made_like(&Spec::new(40, 3), &names));
    assert!(!a.manifest.made_like(&Spec::new(40, 4), &names) && !a.manifest.made_like(&Spec::new(41, 3), &names));
    let mut no_augment = Spec::new(40, 3);
    no_augment.augment = dataset::Augment::none();
    assert!(!a.manifest.made_like(&no_augment, &names), "another augmentation");
    // a manifest from before the reader was recorded read its renders twice
    let mut old = serde_json::to_value(&a.manifest).unwrap();
    old.as_object_mut().unwrap().remove("reader_version");
    let old: dataset::Manifest = serde_json::from_value(old).unwrap();
    assert!(old.reader_version != dataset::READER_VERSION && !old.made_like(&Spec::new(40, 3), &names));
}

/// The suggested rules for ARKit names include mouthLeft/mouthRight as a conflict; without
/// rules the samplers do activate both at once, with them no sample does, whatever the
/// sampler.
#[test]
fn rules_shape_the_labels() {
    if !common::models() {
        return;
    }
    let c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let names = c.topology();
    let suggested = sampling::suggest(&names);
    assert!(suggested.conflicts.iter().any(|(a, b)| a == "mouthLeft" && b == "mouthRight"), "{:?}", suggested.conflicts);
    let (l, r) = (c.blendshape_index("mouthLeft").unwrap(), c.blendshape_index("mouthRight").unwrap());
    let n = 2000;
    let none = Rules::default().compile(&names).unwrap();
    let rules = suggested.compile(&names).unwrap();
    let mut both_without_rules = 0;
    for sampler in [Sampler::default(), Sampler::Sparse { mean_active: 5.0 }, Sampler::PaperMix, Sampler::Uniform { max: 1.0 }, Sampler::KHot { k: 3, lo: 0.3, hi: 1.0 }] {
        let mut spec = Spec::new(n, 5);
        spec.sampler = sampler.clone();
        let base = base_options(&spec);
        both_without_rules += (0..n)
            .filter(|&i| {
                let (v, _) = dataset::sample_inputs(&spec, &none, &names, &base, i);
                v[l] > 0.0 && v[r] > 0.0
            })
            .count();
        spec.rules = suggested.clone();
        let (mut left, mut right) = (0, 0);
        for i in 0..n {
            let (v, _) = dataset::sample_inputs(&spec, &rules, &names, &base, i);
            assert!(!(v[l] > 0.0 && v[r] > 0.0), "{sampler:?} sample {i}: mouthLeft {} and mouthRight {}", v[l], v[r]);
            left += (v[l] > 0.0) as usize;
            right += (v[r] > 0.0) as usize;
        }
        assert!(left > 10 && right > 10, "{sampler:?}: each side still occurs ({left}, {right})");
    }
    assert!(both_without_rules > 100, "without rules both sides should occur together ({both_without_rules})");

    // ranges squeeze active values into [lo, hi]
    let mut spec = Spec::new(n, 5);
    let base = base_options(&spec);
    spec.rules = Rules { ranges: [("jawOpen".to_string(), (0.2, 0.5))].into_iter().collect(), ..Rules::default() };
    let ranged = spec.rules.compile(&names).unwrap();
    let jaw = c.blendshape_index("jawOpen").unwrap();
    let active: Vec<f32> = (0..n).map(|i| dataset::sample_inputs(&spec, &ranged, &names, &base, i).0[jaw]).filter(|v| *v > 0.0).collect();
    assert!(active.len() > 20 && active.iter().all(|v| (0.2..=0.5).contains(v)), "{active:?}");
    // a rule naming a blendshape the character does not have is refused
    let bad = Rules { conflicts: vec![("mouthLeft".into(), "mouthGrin".into())], ..Rules::default() };
    let e = bad.compile(&names).unwrap_err().to_string();
    assert!(e.contains("mouthGrin"), "{e}");
}

fn cli() -> Command {
    let mut c = Command::new(common::byoc_bin());
    c.env("BYOC_HOME", common::home());
    c
}

#[test]
fn rules_suggest_cli_prints_the_suggested_rules() {
    if !common::models() {
        return;
    }
    let path = sample("astronaut_arkit52");
    let out = cli().args(["rules", "suggest"]).arg(&path).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stdout is one JSON document");
    let sym = v["symmetry"].as_array().unwrap();
    assert!(sym.iter().any(|s| s["left"] == "eyeBlinkLeft" && s["right"] == "eyeBlinkRight"), "{v}");
    let conflicts = v["conflicts"].as_array().unwrap();
    assert!(conflicts.iter().any(|c| c[0] == "mouthLeft" && c[1] == "mouthRight"), "{v}");
    assert!(!sym.iter().any(|s| s["left"] == "mouthLeft"), "mouthLeft/Right is a direction, not a side: {v}");
    // what it prints is a rules file the dataset command accepts, equal to the library's
    let dir = common::tmp_dir("rules-cli");
    let file = dir.join("rules.json");
    std::fs::write(&file, &out.stdout).unwrap();
    let names = character::load(&path, None).unwrap().topology();
    assert_eq!(Rules::load(&file).unwrap(), sampling::suggest(&names));
}

#[test]
fn dataset_cli_reports_json_figures_and_writes_a_loadable_dataset() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("dataset-cli");
    let out_dir = dir.join("d");
    let out = cli()
        .args(["dataset", "--n", "30", "--split", "20,5,5", "--seed", "9", "--json", "--character"])
        .arg(sample("obama_arkit52"))
        .arg("--out")
        .arg(&out_dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stdout = String::from_utf8(out.stdout).unwrap();
    let last = stdout.lines().last().expect("some output");
    let v: serde_json::Value = serde_json::from_str(last).unwrap_or_else(|e| panic!("last line is not JSON ({e}): {last}"));
    assert!(v.is_object());
    let rate = v["detection_rate"].as_f64().expect("detection_rate");
    assert!((0.0..=1.0).contains(&rate));
    assert!(v["renders_per_s"].as_f64().expect("renders_per_s") > 0.0);
    assert!(v["seconds"].as_f64().expect("seconds") > 0.0);
    assert_eq!(v["n"], 30);
    let d = Dataset::load(&out_dir).unwrap();
    assert_eq!((d.manifest.n, d.manifest.spec.split, d.manifest.spec.seed), (30, [20, 5, 5], 9));
    assert!((d.manifest.detection_rate - rate).abs() < 1e-12);

    // a split that does not add up is an error and writes nothing
    let out = cli().args(["dataset", "--n", "30", "--split", "20,5,4", "--character"]).arg(sample("obama_arkit52")).arg("--out").arg(dir.join("e")).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("split"));
    assert!(!dir.join("e").join("manifest.json").exists());
}

/// The region a dataset reads a sample in, predicted from the rest pose's landmarks pinned
/// to the mesh, is the region video tracking settles on for that held expression: at
/// rest, and with the jaw open and the head turned (where the face box moves and grows).
#[test]
fn pinned_landmarks_predict_the_settled_region() {
    if !common::models() {
        return;
    }
    use byoc_core::synth::anchors::LandmarkAnchors;
    use byoc_core::synth::render::{Camera, Renderer};
    for stem in ["astronaut_arkit52", "obama_arkit52"] {
        let c = character::load(&sample(stem), None).unwrap();
        let camera = Camera::front_of_face(&c, 1.35);
        let base = base_options(&Spec::new(1, 1));
        let mut t = tracker();
        let settled = |t: &mut FaceTracker, coefs: &[f32], o: &RenderOptions| {
            let img = Renderer::new().render(&c, coefs, &camera, o).unwrap();
            t.reset();
            let first = t.find_landmarks(&img.frame()).unwrap().into_iter().next().expect("a face");
            t.reset();
            t.landmarks_in(&img.frame(), &first.next_roi()).unwrap().expect("a face").next_roi()
        };
        let rest = vec![0.0; c.blendshapes.len()];
        let img = Renderer::new().render(&c, &rest, &camera, &base).unwrap();
        t.reset();
        let rest_face = t.find_landmarks(&img.frame()).unwrap().into_iter().next().expect("a face at rest");
        let rest_face = t.landmarks_in(&img.frame(), &rest_face.next_roi()).unwrap().unwrap();
        let anchors = LandmarkAnchors::pin(&c, &camera, &base, &rest_face).expect("a face mesh in view");
        let mut open = rest.clone();
        open[c.blendshape_index("jawOpen").unwrap()] = 0.8;
        let turned = RenderOptions { head_rotation: glam::Quat::from_euler(glam::EulerRot::YXZ, 0.2, 0.1, 0.1), ..base.clone() };
        for (what, coefs, o) in [("rest", &rest, &base), ("jaw open, head turned", &open, &turned)] {
            let want = settled(&mut t, coefs, o);
            let got = anchors.roi(&c.pose(coefs).unwrap(), &camera, o).expect("a region");
            let (moved, grown) = (got.center.distance(want.center) / want.size, got.size / want.size);
            eprintln!("{stem} {what}: predicted region off by {moved:.3} of its size, size ratio {grown:.3}, rotation {:.3} vs {:.3}", got.rotation, want.rotation);
            assert!(moved < 0.04 && (grown - 1.0).abs() < 0.05 && (got.rotation - want.rotation).abs() < 0.05, "{stem} {what}: {got:?} vs settled {want:?}");
        }
    }
}

/// A host's samples are read in the region the rest pose's landmarks give, and followed
/// when the face has left it: a sample at rest reads close to the rest, and one whose
/// picture moved (the face a fifth of the picture aside) reads the expression it reads where
/// it was.
#[test]
fn a_hosts_samples_are_read_from_the_rest_region_and_followed_when_the_face_moves() {
    if !common::models() {
        return;
    }
    use byoc_core::synth::dataset::DatasetBuilder;
    use byoc_core::synth::render::{Camera, Renderer, Rgba};
    let c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let names = c.topology();
    let mut b = DatasetBuilder::new(&c.name, names.clone(), 10, 1).unwrap().with_models(Some(common::home()), None);
    let camera = Camera::front_of_face(&c, 1.35);
    let o = RenderOptions { width: 256, height: 256, ..Default::default() };
    // the same picture, its content `dx` pixels to the right (the background fills in)
    let moved = |img: &Rgba, dx: usize| {
        let w = img.width as usize;
        let mut data = img.data.clone();
        for row in data.chunks_mut(4 * w) {
            let (fill, src) = ([row[0], row[1], row[2], row[3]], row.to_vec());
            for x in 0..w {
                let from = if x >= dx { &src[4 * (x - dx)..4 * (x - dx) + 4] } else { &fill[..] };
                row[4 * x..4 * x + 4].copy_from_slice(from);
            }
        }
        Rgba { width: img.width, height: img.height, data }
    };
    let mut r = Renderer::new();
    let rest = vec![0.0; names.len()];
    let mut w = rest.clone();
    w[c.blendshape_index("jawOpen").unwrap()] = 0.8;
    w[c.blendshape_index("eyeBlinkLeft").unwrap()] = 0.7;
    let rest_img = r.render(&c, &rest, &camera, &o).unwrap();
    let img = r.render(&c, &w, &camera, &o).unwrap();
    b.set_rest(&rest_img.frame()).unwrap();
    for (frame, coefs) in [(rest_img.frame(), &rest), (img.frame(), &w), (moved(&img, 50).frame(), &w), (moved(&rest_img, 50).frame(), &rest)] {
        assert!(b.add(&frame, coefs).unwrap(), "a face found");
    }
    for _ in 0..6 {
        b.add(&rest_img.frame(), &rest).unwrap();
    }
    let d = b.build().unwrap();
    let shape = |i: usize| &d.feature_row(i)[..byoc_core::face::features::SHAPE_LEN];
    let norm = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
    let off = |i: usize, j: usize| norm(&shape(i).iter().zip(shape(j)).map(|(a, b)| a - b).collect::<Vec<_>>());
    eprintln!("expression {:.3}; the rest {:.3}; moved aside, off it by {:.3}; the rest moved aside {:.3}", norm(shape(1)), norm(shape(0)), off(2, 1), norm(shape(3)));
    // the neutral is the rest read where it settled, the samples are read in the region
    // those landmarks give: MediaPipe reads a face a little differently wherever the crop
    // puts it, so the rest reads a little off itself, as in `byoc dataset`
    assert!(norm(shape(0)) < 0.1 * norm(shape(1)), "the rest reads {:.3}", norm(shape(0)));
    assert!(norm(shape(1)) > 0.5, "the expression moves the face: {}", norm(shape(1)));
    // on a build that did not follow, the moved picture read 73% off it
    assert!(off(2, 1) < 0.25 * norm(shape(1)), "moved aside, {:.3} off an expression of {:.3}", off(2, 1), norm(shape(1)));
    assert!(norm(shape(3)) < 0.15 * norm(shape(1)), "the rest moved aside reads {:.3}", norm(shape(3)));
}

/// `byoc adapt --companions`: the companions' renders join the training set under the
/// character's names, and the adapter is still scored on the character's own test renders
/// (its test count is the character's test split, not the pooled one). A companion that
/// that cannot be loaded is refused, naming the file, and nothing is written.
#[test]
fn adapt_with_companions_trains_on_them_and_tests_on_its_own_character() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("adapt-companions");
    let out = dir.join("astronaut.byoc");
    let names = r#"["jawOpen","eyeBlinkLeft","eyeBlinkRight","mouthSmileLeft","mouthSmileRight"]"#;
    let run = cli()
        .args(["adapt", "--n", "100", "--max-epochs", "3", "--companion-n", "60", "--json", "--topology", names, "--character"])
        .arg(sample("astronaut_arkit52"))
        .arg("--companions")
        .arg(sample("obama_arkit52"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let last = String::from_utf8_lossy(&run.stdout).lines().last().unwrap().to_string();
    let v: serde_json::Value = serde_json::from_str(&last).expect("the last line is the JSON summary");
    assert_eq!(v["companions"][0]["character"], "obama_arkit52");
    assert_eq!(v["companions"][0]["samples"], 60);
    assert_eq!(v["metrics"]["test_samples"], 10, "scored on the character's own 10 test renders: {v}");

    let adapter = byoc_core::adapter::file::load(&out).unwrap();
    assert_eq!(adapter.meta.topology.len(), 5);
    assert!(adapter.meta.character.contains("astronaut_arkit52") && adapter.meta.character.contains("obama_arkit52"), "{}", adapter.meta.character);

    let refused = dir.join("refused.byoc");
    let broken = dir.join("not_a_character.glb");
    std::fs::write(&broken, b"glTF, but not really").unwrap();
    let run = cli()
        .args(["adapt", "--n", "100", "--max-epochs", "3", "--character"])
        .arg(sample("astronaut_arkit52"))
        .arg("--companions")
        .arg(&broken)
        .arg("--out")
        .arg(&refused)
        .output()
        .unwrap();
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("not_a_character.glb"), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(!refused.exists());
}

/// `byoc transfer --faces` reads the library's adapters with the prior taken off too, but
/// not adapters trained through the prior: their network alone learnt only what the prior
/// misses, so that matrix is left out (JSON null) rather than printed as a figure.
#[test]
fn transfer_reads_adapters_without_their_prior_only_when_it_was_mixed_in_when_predicting() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("transfer-prior-off");
    let lib = dir.join("faces");
    let run = cli().args(["faces", "--n", "40", "--out"]).arg(&lib).arg(sample("obama2_arkit52")).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let names = r#"["jawOpen","eyeBlinkLeft","eyeBlinkRight","mouthSmileLeft","mouthSmileRight"]"#;
    let transfer = |through: bool| {
        let mut c = cli();
        c.args(["transfer", "--n", "40", "--max-epochs", "2", "--json", "--topology", names, "--faces"]).arg(&lib).arg("--work").arg(dir.join("work"));
        if through {
            c.arg("--prior-in-loss");
        }
        let run = c.arg(sample("astronaut_arkit52")).arg(sample("obama_arkit52")).output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
        let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).expect("the last line is the JSON summary");
        (stdout, v["face_library"].clone())
    };
    let (_, mixed) = transfer(false);
    assert_eq!(mixed["without_prior"].as_array().map(|m| m.len()), Some(2), "{mixed}");
    let (stdout, through) = transfer(true);
    assert_eq!(through["matrix"].as_array().map(|m| m.len()), Some(2), "{through}");
    assert!(through["without_prior"].is_null(), "{through}");
    assert!(stdout.contains("trained through the MediaPipe prior") && !stdout.contains("without the MediaPipe prior"), "{stdout}");
}

/// `byoc transfer --performance` plays the captured take on every character and reads
/// each play with the other characters' adapters too: the cross-face matrix on a real
/// performance, with nothing on its diagonal (the own-character reading is the row above
/// it) and FaceLandmarker on the same frames, the very figures of the take's own rows;
/// `--priors` scores the adapters trained alone at other weights of the prior too, and
/// `--save-playbacks` keeps what the base model read of the take on each face.
#[test]
fn transfer_reads_the_take_played_on_each_face_with_the_other_faces_adapters() {
    if !common::models() {
        return;
    }
    let take = common::home().join("samples/performance/facecap.glb");
    assert!(take.is_file(), "run `make models`");
    let dir = common::tmp_dir("transfer-take-matrix");
    let names = r#"["jawOpen","eyeBlinkLeft","eyeBlinkRight","mouthSmileLeft","mouthSmileRight"]"#;
    let run = cli()
        .args(["transfer", "--n", "40", "--max-epochs", "2", "--json", "--priors", "0,0.5", "--topology", names, "--work"])
        .arg(dir.join("work"))
        .arg("--performance")
        .arg(&take)
        .arg("--save-playbacks")
        .arg(dir.join("playbacks"))
        .arg(sample("astronaut_arkit52"))
        .arg(sample("obama_arkit52"))
        .output()
        .unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout).into_owned();
    assert!(stdout.contains("the take on other faces:"), "{stdout}");
    // what the base model read of the take on each face and on its head, for the probe
    for face in ["astronaut_arkit52", "obama_arkit52", "facecap_head"] {
        let meta: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("playbacks").join(face).join("playback.json")).unwrap()).unwrap();
        let frames = meta["frames"].as_u64().unwrap() as usize;
        assert!(frames > 100 && meta["face"] == face, "{meta}");
        let found = std::fs::read(dir.join("playbacks").join(face).join("found.u8")).unwrap();
        assert_eq!(found.len(), frames);
        assert!(found.iter().filter(|&&f| f == 1).count() * 10 >= frames * 9, "{face}: the face found in 90% of the frames");
        assert_eq!(std::fs::metadata(dir.join("playbacks").join(face).join("features.f32")).unwrap().len() as usize, frames * meta["feature_len"].as_u64().unwrap() as usize * 4);
    }
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    let m = &v["take_matrix"];
    assert_eq!(m["faces"], serde_json::json!(["astronaut_arkit52", "obama_arkit52"]), "{m}");
    let frames = v["performance"]["frames"].as_u64().unwrap();
    let rows = v["performance"]["rows"].as_array().unwrap();
    let (mut beat_own, mut beat_head, mut beat_cells) = ((0, 0), (0, 0), (0, 0));
    for i in 0..2 {
        assert!(m["cells"][i][i].is_null(), "the diagonal is the take's own rows");
        let cell = &m["cells"][i][1 - i];
        assert_eq!(cell["test_samples"].as_u64(), Some(frames), "{cell}");
        assert!(cell["ratio"].as_f64().unwrap().is_finite() && cell["zero_mae"].as_f64().unwrap() > 0.0, "{cell}");
        let face = m["faces"][i].as_str().unwrap();
        let fl = rows.iter().find(|r| r["reader"] == "MediaPipe FaceLandmarker" && r["frames"] == format!("on {face}")).expect("FaceLandmarker's row");
        assert_eq!(m["facelandmarker"][i]["test_mae"], fl["metrics"]["test_mae"], "the same frames, the same figures");
        let own = rows.iter().find(|r| r["frames"] == format!("on {face}") && r["reader"].as_str().unwrap().ends_with("adapter")).expect("the own adapter's row");
        assert_eq!(own["reader"], format!("{face} adapter"));
        assert_ne!(own["metrics"]["test_mae"], m["cells"][1 - i][i]["test_mae"], "another adapter reads the same frames otherwise");
        // the count of adapters that beat FaceLandmarker is the rows' own verdict
        let head = format!("on {}'s head", v["performance"]["take"].as_str().unwrap());
        let on_head = |reader: &str| rows.iter().find(|r| r["reader"] == reader && r["frames"] == head.as_str()).expect("a row on the take's head");
        // (a figure that could not be computed is null, and never better)
        let better = |a: &serde_json::Value, b: &serde_json::Value| {
            let f = |r: &serde_json::Value, k: &str| r["metrics"][k].as_f64();
            matches!((f(a, "ratio"), f(b, "ratio"), f(a, "mean_r"), f(b, "mean_r")), (Some(ra), Some(rb), Some(a), Some(b)) if ra < rb && a > b)
        };
        beat_own.0 += better(own, fl) as u64;
        beat_head.0 += better(on_head(&format!("{face} adapter")), on_head("MediaPipe FaceLandmarker")) as u64;
        let cell_of = |c: &serde_json::Value| serde_json::json!({"metrics": c});
        beat_cells.0 += better(&cell_of(&m["cells"][1 - i][i]), &cell_of(&m["facelandmarker"][i])) as u64;
        beat_own.1 += 1;
        beat_head.1 += 1;
        beat_cells.1 += 1;
        // --priors reads the same adapters again: at their own weight (0.5) as they are
        for j in 0..2 {
            let at = |k: usize| v["by_prior"][k]["matrix"][i][j]["test_mae"].as_f64().unwrap();
            assert_eq!(v["by_prior"][1]["matrix"][i][j]["test_mae"], v["matrix"][i][j]["test_mae"], "{}", v["by_prior"]);
            assert_ne!(at(0), at(1), "the prior's weight changes the reading");
        }
    }
    let pair = |(a, b): (u64, u64)| serde_json::json!([a, b]);
    assert_eq!(v["performance"]["beat_facelandmarker"], serde_json::json!({"own_character": pair(beat_own), "own_head": pair(beat_head)}));
    assert_eq!(m["beat_facelandmarker"], pair(beat_cells));
    assert!(stdout.contains(&format!("on its own character {} of 2 adapters", beat_own.0)), "{stdout}");
    std::fs::remove_dir_all(&dir).unwrap();
}

/// The face library: `byoc faces` renders a face once; `byoc adapt --faces` trains with
/// it, never with the character's own face, and never with more renders than the
/// character's own. A corrupt entry is refused, naming it, before anything is rendered.
#[test]
fn adapt_trains_with_the_face_library_but_not_with_its_own_face() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("face-library");
    let lib = dir.join("faces");
    let names = r#"["jawOpen","eyeBlinkLeft","eyeBlinkRight","mouthSmileLeft","mouthSmileRight"]"#;
    let run = cli().args(["faces", "--n", "60", "--out"]).arg(&lib).arg(sample("obama_arkit52")).arg(sample("astronaut_arkit52")).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    assert!(lib.join("obama_arkit52/manifest.json").is_file() && lib.join("astronaut_arkit52/manifest.json").is_file());
    // a second run finds both up to date and renders nothing
    let again = cli().args(["faces", "--n", "60", "--out"]).arg(&lib).arg(sample("obama_arkit52")).output().unwrap();
    assert!(String::from_utf8_lossy(&again.stdout).contains("up to date"), "{}", String::from_utf8_lossy(&again.stdout));
    // a face whose file changed is rendered again, though its name and settings are the same
    let edited = dir.join("edited");
    std::fs::create_dir_all(&edited).unwrap();
    let face = edited.join("astronaut_arkit52.glb");
    std::fs::copy(sample("obama2_arkit52"), &face).unwrap();
    let changed = cli().args(["faces", "--n", "60", "--out"]).arg(&lib).arg(&face).output().unwrap();
    assert!(changed.status.success(), "{}", String::from_utf8_lossy(&changed.stderr));
    assert!(!String::from_utf8_lossy(&changed.stdout).contains("up to date"), "{}", String::from_utf8_lossy(&changed.stdout));
    std::fs::copy(sample("astronaut_arkit52"), &face).unwrap();
    let back = cli().args(["faces", "--n", "60", "--out"]).arg(&lib).arg(&face).output().unwrap();
    assert!(back.status.success() && !String::from_utf8_lossy(&back.stdout).contains("up to date"), "{}", String::from_utf8_lossy(&back.stdout));

    let out = dir.join("astronaut.byoc");
    let adapt = |out: &std::path::Path| {
        cli().args(["adapt", "--n", "100", "--max-epochs", "3", "--json", "--topology", names, "--character"]).arg(sample("astronaut_arkit52")).arg("--faces").arg(&lib).arg("--out").arg(out).output().unwrap()
    };
    let run = adapt(&out);
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).expect("the last line is the JSON summary");
    let used = v["face_library"].as_array().unwrap();
    assert_eq!(used.len(), 1, "the astronaut's own face is left out: {v}");
    assert_eq!(used[0]["character"], "obama_arkit52");
    assert!(used[0]["samples"].as_u64().unwrap() <= 100, "no more renders than the character's own: {v}");
    assert!(stdout.contains("skipped astronaut_arkit52"), "{stdout}");
    assert_eq!(v["metrics"]["test_samples"], 10, "scored on the character's own 10 test renders: {v}");

    // a character of other names (VRoid-style segments): both faces are read under its
    // blendshapes by what they do to the face, not skipped
    let own = dir.join("vroid113_data");
    let other = dir.join("vroid113.byoc");
    let run = cli().args(["adapt", "--n", "100", "--max-epochs", "3", "--json", "--character"]).arg(sample("astronaut_vroid113")).arg("--faces").arg(&lib).arg("--out").arg(&other).arg("--dataset-out").arg(&own).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let stdout = String::from_utf8_lossy(&run.stdout);
    let v: serde_json::Value = serde_json::from_str(stdout.lines().last().unwrap()).unwrap();
    assert_eq!(v["face_library"].as_array().unwrap().len(), 2, "{v}");
    assert_eq!(v["face_library_retargeted"], 2, "{v}");
    // with --prior-by-motion, MediaPipe's scores reach its blendshapes the same way
    let terms = dir.join("vroid113_terms.byoc");
    let run = cli().args(["adapt", "--n", "100", "--max-epochs", "3", "--prior-by-motion", "--character"]).arg(sample("astronaut_vroid113")).arg("--faces").arg(&lib).arg("--out").arg(&terms).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let a = byoc_core::adapter::file::load(&terms).unwrap();
    let t = a.meta.prior_terms.as_ref().expect("terms recorded");
    let jaw = a.meta.topology.iter().position(|n| n.ends_with("Fcl_ARK_jawOpen")).unwrap();
    let score = byoc_core::face::blendshapes::arkit_channel("jawOpen").unwrap();
    assert!(t[jaw].iter().any(|&(k, c)| k == score && c > 0.5), "its jaw is reached by MediaPipe's jawOpen: {:?}", t[jaw]);
    assert!(byoc_core::adapter::file::load(&other).unwrap().meta.prior_terms.is_none(), "not without the flag");
    // the same reading on its own, and an adapter scored on a face of other names by it
    let read = dir.join("obama_as_vroid113");
    let run = cli().args(["retarget", "--json", "--dataset"]).arg(lib.join("obama_arkit52")).arg("--to").arg(&own).arg("--out").arg(&read).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let jaw = r["blendshapes"].as_array().unwrap().iter().find(|b| b["blendshape"] == "jawOpen").unwrap();
    assert!(jaw["shown"].as_f64().unwrap() > 0.5, "the astronaut's own jaw shapes make most of another face's jawOpen: {jaw}");
    let d = byoc_core::synth::dataset::Dataset::load(&read).unwrap();
    assert_eq!(d.manifest.topology.len(), 113);
    // between two ARKit faces, the reading by motion comes close to the names they share
    let run = cli().args(["retarget", "--json", "--dataset"]).arg(lib.join("obama_arkit52")).arg("--to").arg(lib.join("astronaut_arkit52")).arg("--out").arg(dir.join("obama_as_astronaut")).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let r: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(r["by_name"]["blendshapes"], 52, "{}", r["by_name"]);
    assert!(r["by_name"]["key_r"].as_f64().unwrap() > 0.5 && r["by_name"]["ratio"].as_f64().unwrap() < 1.0, "{}", r["by_name"]);
    // compared by the renders instead, 100 renders cannot tell what 113 blendshapes do:
    // refused, naming the dataset, and nothing written
    let by_renders = dir.join("by_renders");
    let run = cli().args(["retarget", "--by", "renders", "--dataset"]).arg(lib.join("obama_arkit52")).arg("--to").arg(&own).arg("--out").arg(&by_renders).output().unwrap();
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success() && err.contains("too few renders") && err.contains("obama_arkit52"), "{err}");
    assert!(!by_renders.exists());
    let run = cli().args(["eval", "--json", "--adapter"]).arg(&other).arg("--dataset").arg(lib.join("obama_arkit52")).arg("--character-dataset").arg(&own).output().unwrap();
    assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
    let e: serde_json::Value = serde_json::from_str(String::from_utf8_lossy(&run.stdout).lines().last().unwrap()).unwrap();
    let (moved, rest) = (e["motion"]["read"].as_f64().unwrap(), e["motion"]["rest"].as_f64().unwrap());
    assert!(moved.is_finite() && rest > 0.0 && e["motion"]["retargeted"].as_f64().unwrap() < rest, "{e}");
    // without the character's dataset, a face of other names is refused
    let run = cli().args(["eval", "--adapter"]).arg(&other).arg("--dataset").arg(lib.join("obama_arkit52")).output().unwrap();
    assert!(!run.status.success() && String::from_utf8_lossy(&run.stderr).contains("topology"), "{}", String::from_utf8_lossy(&run.stderr));

    std::fs::write(lib.join("obama_arkit52/coefficients.f32"), b"cut short").unwrap();
    let refused = dir.join("refused.byoc");
    let run = adapt(&refused);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(err.contains("obama_arkit52") && err.contains("byoc faces"), "{err}");
    assert!(!refused.exists());
}

/// `--sampler expressions-by-motion`: a character whose names do not say which shape is
/// which (the sample VRoid-style astronaut) has its expressions drawn through its mesh and
/// says so; the default draws by the names, and so does an ARKit-named character.
#[test]
fn expressions_by_motion_draws_through_the_mesh_where_the_names_say_nothing() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("by-motion");
    let make = |stem: &str, sampler: &str| {
        let out = dir.join(format!("{stem}_{sampler}"));
        let run = cli().args(["dataset", "--n", "20", "--size", "160", "--sampler", sampler, "--character"]).arg(sample(stem)).arg("--out").arg(&out).output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        (String::from_utf8_lossy(&run.stdout).to_string(), Dataset::load(&out).unwrap())
    };
    let (said, through) = make("astronaut_vroid113", "expressions-by-motion");
    assert!(said.contains("expressions: drawn as ARKit's and read as these blendshapes"), "{said}");
    assert!(through.manifest.expressions_by_motion && through.manifest.spec.sampler.by_motion());
    let (said, by_name) = make("astronaut_vroid113", "default");
    assert!(!said.contains("expressions:") && !by_name.manifest.expressions_by_motion, "{said}");
    assert_ne!(through.coefficients, by_name.coefficients, "drawn another way");
    assert!(through.coefficients.iter().all(|x| (0.0..=1.0).contains(x)));
    let (said, named) = make("astronaut_arkit52", "expressions-by-motion");
    assert!(said.contains("expressions: drawn by the blendshapes' names") && !named.manifest.expressions_by_motion, "{said}");
}

/// `byoc transfer` keeps each character's dataset between runs, but only for the very file
/// it was rendered from: a character made again under the same name is rendered again.
#[test]
fn transfer_renders_a_character_again_when_its_file_has_changed() {
    if !common::models() {
        return;
    }
    let dir = common::tmp_dir("transfer-cache");
    let chars = dir.join("chars");
    std::fs::create_dir_all(&chars).unwrap();
    let (a, b) = (chars.join("astronaut_arkit52.glb"), chars.join("face_arkit52.glb"));
    std::fs::copy(sample("astronaut_arkit52"), &a).unwrap();
    std::fs::copy(sample("obama_arkit52"), &b).unwrap();
    let names = r#"["jawOpen","eyeBlinkLeft","eyeBlinkRight"]"#;
    let transfer = || {
        let run = cli().args(["transfer", "--n", "40", "--max-epochs", "2", "--topology", names, "--work"]).arg(dir.join("work")).arg(&a).arg(&b).output().unwrap();
        assert!(run.status.success(), "{}", String::from_utf8_lossy(&run.stderr));
        String::from_utf8_lossy(&run.stderr).into_owned()
    };
    let first = transfer();
    assert!(!first.contains("cached"), "{first}");
    let again = transfer();
    assert!(again.contains("dataset astronaut_arkit52 (cached") && again.contains("dataset face_arkit52 (cached"), "{again}");
    // another face under the same file name
    std::fs::copy(sample("obama2_arkit52"), &b).unwrap();
    let changed = transfer();
    assert!(changed.contains("dataset astronaut_arkit52 (cached") && !changed.contains("dataset face_arkit52 (cached"), "{changed}");
}

/// A face at rest that turns its head reads nearly as rest once the head-turn calibration
/// is taken out: fitted on the character's rest sweep (`performance::HEAD_TURNS`), tested
/// on other poses, a take of the face at rest turning about all three axes.
#[test]
fn a_turned_head_at_rest_reads_as_rest_once_the_head_turns_are_calibrated() {
    use byoc_core::face::blendshapes::NUM_SCORES;
    use byoc_core::face::features::SHAPE_LEN;
    use byoc_core::synth::performance::{play, Performance};
    let c = character::load(&sample("astronaut_arkit52"), None).unwrap();
    let mut rng = byoc_core::util::rng::Rng::new(5);
    let head: Vec<glam::Quat> = (0..30)
        .map(|_| glam::Quat::from_euler(glam::EulerRot::YXZ, rng.range(-0.2, 0.2), rng.range(-0.12, 0.12), rng.range(-0.1, 0.1)))
        .collect();
    let perf = Performance { times: (0..30).map(|i| i as f32 / 30.0).collect(), weights: vec![[0.0; NUM_SCORES]; 30], recorded: [true; NUM_SCORES], head, node: 0 };
    let mut t = FaceTracker::open(Some(&common::home()), TrackerOptions { mode: byoc_core::face::tracker::Mode::Video, ..Default::default() }).unwrap();
    let mut pb = play(&c, &perf, &mut t, 256, None).unwrap();
    let rms = |pb: &byoc_core::synth::performance::Playback| {
        let v: Vec<f32> = pb.features.iter().flatten().flat_map(|(x, _)| x[..SHAPE_LEN].to_vec()).collect();
        (v.iter().map(|x| x * x).sum::<f32>() / v.len() as f32).sqrt()
    };
    let before = rms(&pb);
    assert!(pb.calibration.is_some() && pb.calibrate().unwrap() && pb.calibrated);
    let after = rms(&pb);
    // a second call changes nothing
    assert!(pb.calibrate().unwrap());
    assert_eq!(rms(&pb), after);
    eprintln!("the astronaut at rest, turned: landmark offsets rms {before:.4} with the neutral frame alone, {after:.4} with the head turns taken out");
    // measured 0.0086 and 0.0048
    assert!(after < 0.7 * before, "calibrated {after} against {before}");
}
