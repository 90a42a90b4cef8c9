//! The base model on real photos and on the sample sequence, through the library.

mod common;

use byoc_core::face::detector::FaceDetector;
use byoc_core::face::frame::{Frame, PixelFormat, RgbImage};
use byoc_core::onnx::model::SessionOptions;
use byoc_core::face::tracker::{FaceTracker, Mode, TrackerOptions};

fn tracker(mode: Mode, max_faces: usize) -> FaceTracker {
    FaceTracker::open(Some(&common::home()), TrackerOptions { mode, max_faces, ..Default::default() }).unwrap()
}

#[test]
fn finds_the_face_in_every_portrait_and_none_in_the_others() {
    if !common::models() {
        return;
    }
    let mut t = tracker(Mode::Still, 1);
    let photos = common::photos();
    assert!(photos.len() >= 6, "expected the sample photos");
    for p in photos {
        let img = RgbImage::load(&p.path).unwrap();
        let faces = t.process(&img.frame()).unwrap();
        if p.faces == 0 {
            assert!(faces.is_empty(), "{}: found a face where there is none", p.name);
        } else {
            assert_eq!(faces.len(), 1, "{}: expected one (the largest) face", p.name);
            let f = &faces[0];
            assert!(f.score > 0.9, "{}: presence {}", p.name, f.score);
            assert!(f.landmarks.points.iter().all(|q| q.is_finite()));
        }
    }
}

/// The landmarks must sit on the face the detector found: their centre inside the
/// detection box and nearly all of them inside the box grown by a third (the box stops
/// at the brows; the mesh reaches the forehead).
#[test]
fn landmarks_fall_inside_the_detected_face_box() {
    if !common::models() {
        return;
    }
    let home = common::home();
    let env = byoc_core::onnx::runtime::environment(None, Some(&home)).unwrap();
    let mut det = FaceDetector::open(&env, &home.join("models").join(FaceDetector::FILE), SessionOptions::default()).unwrap();
    let mut t = tracker(Mode::Still, 1);
    for name in ["astronaut.png", "obama.jpg", "obama2.jpg", "biden.jpg"] {
        let img = RgbImage::load(&common::photo(name)).unwrap();
        let d = det.detect(&img.frame()).unwrap();
        let best = d.iter().max_by(|a, b| a.area().total_cmp(&b.area())).expect("detector finds the face");
        let f = &t.process(&img.frame()).unwrap()[0];
        let c = f.landmarks.points.iter().map(|p| p.truncate()).sum::<glam::Vec2>() / 468.0;
        assert!(c.cmpge(best.min).all() && c.cmple(best.max).all(), "{name}: landmark centre {c} outside box");
        let grow = (best.max - best.min) / 6.0;
        let (lo, hi) = (best.min - grow, best.max + grow);
        let inside = f.landmarks.points.iter().filter(|p| p.truncate().cmpge(lo).all() && p.truncate().cmple(hi).all()).count();
        assert!(inside as f32 >= 0.95 * 468.0, "{name}: only {inside} of 468 landmarks in the face box");
        // the eyes are where the detector put them (keypoints 0/1 = right/left eye)
        let iod = f.landmarks.interocular();
        let right_eye = (f.landmarks.points[33].truncate() + f.landmarks.points[133].truncate()) * 0.5;
        assert!(right_eye.distance(best.keypoints[0]) < 0.35 * iod, "{name}: right eye off");
    }
}

#[test]
fn all_faces_on_request_in_a_group_photo() {
    if !common::models() {
        return;
    }
    let mut t = tracker(Mode::Still, 10);
    let img = RgbImage::load(&common::photo("group_t1.jpg")).unwrap();
    let faces = t.process(&img.frame()).unwrap();
    assert_eq!(faces.len(), 6, "six people in the photo");
    // no two results are the same face
    for (i, a) in faces.iter().enumerate() {
        for b in &faces[i + 1..] {
            let (ca, cb) = ((a.bbox.0 + a.bbox.1) * 0.5, (b.bbox.0 + b.bbox.1) * 0.5);
            assert!(ca.distance(cb) > 30.0, "duplicate face");
        }
    }
    // with the default (largest face) only one comes back
    assert_eq!(tracker(Mode::Still, 1).process(&img.frame()).unwrap().len(), 1);
}

/// Unity hands over bottom-up RGBA rows with padding; the result must not change.
#[test]
fn layout_of_the_frame_does_not_change_the_result() {
    if !common::models() {
        return;
    }
    let img = RgbImage::load(&common::photo("obama.jpg")).unwrap();
    let (w, h) = (img.width as usize, img.height as usize);
    let stride = w * 4 + 12;
    let mut rgba = vec![0u8; stride * h];
    for y in 0..h {
        let dst = (h - 1 - y) * stride;
        for x in 0..w {
            let s = (y * w + x) * 3;
            rgba[dst + x * 4..dst + x * 4 + 4].copy_from_slice(&[img.data[s], img.data[s + 1], img.data[s + 2], 255]);
        }
    }
    let mut t = tracker(Mode::Still, 1);
    let a = t.process(&img.frame()).unwrap();
    let b = t.process(&Frame::new(&rgba, w as u32, h as u32, stride, PixelFormat::Rgba8, true).unwrap()).unwrap();
    let d = a[0].landmarks.points.iter().zip(&b[0].landmarks.points).map(|(p, q)| p.distance(*q)).fold(0.0, f32::max);
    assert!(d < 1e-3, "landmarks moved by {d} px");
}

/// Mirroring the picture mirrors the head: yaw and roll change sign, pitch stays.
#[test]
fn pose_follows_a_mirrored_picture() {
    if !common::models() {
        return;
    }
    let img = RgbImage::load(&common::photo("obama2.jpg")).unwrap();
    let mut flipped = img.clone();
    let w = img.width as usize;
    for (src, dst) in img.data.chunks(w * 3).zip(flipped.data.chunks_mut(w * 3)) {
        for x in 0..w {
            dst[x * 3..x * 3 + 3].copy_from_slice(&src[(w - 1 - x) * 3..(w - 1 - x) * 3 + 3]);
        }
    }
    let mut t = tracker(Mode::Still, 1);
    let a = t.process(&img.frame()).unwrap()[0].pose;
    let b = t.process(&flipped.frame()).unwrap()[0].pose;
    assert!(a.yaw.abs() > 8.0, "obama2 is turned: yaw {}", a.yaw);
    assert!((a.yaw + b.yaw).abs() < 3.0, "yaw {} vs mirrored {}", a.yaw, b.yaw);
    assert!((a.roll + b.roll).abs() < 3.0, "roll {} vs mirrored {}", a.roll, b.roll);
    assert!((a.pitch - b.pitch).abs() < 3.0, "pitch {} vs mirrored {}", a.pitch, b.pitch);
}

/// The sample sequence is a camera rolling over a photo with a known angle: the tracked
/// roll must follow it, and video mode must run the detector only to acquire the face.
#[test]
fn video_mode_tracks_the_known_camera_roll() {
    if !common::models() {
        return;
    }
    let manifest = common::samples_manifest();
    let truth = manifest["sequences"]["sequence"]["frames"].as_array().unwrap();
    let dir = common::sequence_dir();
    let mut t = tracker(Mode::Video, 1);
    let (mut detector_runs, mut worst) = (0, 0.0f32);
    let mut first: Option<(f32, f32)> = None;
    for f in truth.iter().take(150) {
        let img = RgbImage::load(&dir.join(f["file"].as_str().unwrap())).unwrap();
        let faces = t.process(&img.frame()).unwrap();
        assert_eq!(faces.len(), 1, "{} lost the face", f["file"]);
        detector_runs += t.last_timings().detector_ran as usize;
        let roll = faces[0].pose.roll;
        let want = f["image_roll_deg"].as_f64().unwrap() as f32;
        let (r0, w0) = *first.get_or_insert((roll, want));
        worst = worst.max(((roll - r0) - (want - w0)).abs());
    }
    assert!(worst < 2.5, "tracked roll off the known roll by up to {worst} deg");
    assert_eq!(detector_runs, 1, "detector should run only on the first frame");
}

/// Renders the sample astronaut (a square picture of `size` pixels) with the named
/// blendshapes at full weight, and tracks the render.
fn astronaut_reader(size: u32) -> impl FnMut(&[&str]) -> byoc_core::face::tracker::TrackedFace {
    use byoc_core::synth::render::{Camera, RenderOptions, Renderer};
    let c = byoc_core::synth::character::load(&common::sample_character("astronaut_arkit52"), None).unwrap();
    let camera = Camera::front_of_face(&c, 1.35);
    let options = RenderOptions { width: size, height: size, ..Default::default() };
    let mut renderer = Renderer::new();
    let mut t = tracker(Mode::Still, 1);
    move |names: &[&str]| {
        let mut w = vec![0.0; c.blendshapes.len()];
        for n in names {
            w[c.blendshape_index(n).unwrap()] = 1.0;
        }
        let img = renderer.render(&c, &w, &camera, &options).unwrap();
        t.reset();
        t.process(&img.frame()).unwrap().remove(0)
    }
}

/// MediaPipe's blendshape model reads eyelids: it must be fed the iris model's sharp ones.
/// With the face mesh's own, a fully closed eye on a render read as eyeBlink +0.04.
#[test]
fn a_closed_eye_on_a_render_reads_as_a_blink() {
    if !common::models() {
        return;
    }
    use byoc_core::face::blendshapes::NAMES;
    let mut read = astronaut_reader(256);
    let rest = read(&[]).scores;
    let closed = read(&["eyeBlinkLeft", "eyeBlinkRight"]).scores;
    for side in ["eyeBlinkLeft", "eyeBlinkRight"] {
        let k = NAMES.iter().position(|n| *n == side).unwrap();
        assert!(closed[k] - rest[k] > 0.25, "{side}: rest {:.2}, closed {:.2}", rest[k], closed[k]);
    }
}

/// The sample faces' gaze blendshapes turn the eyes, as an eyeball would: the iris the
/// landmark model finds moves across the opening (the eye corners stay), and MediaPipe's
/// scores read the look. Their eyes used to be the photo's, painted on the lids, so that a
/// look moved the lids and dragged the iris only a little.
#[test]
fn a_look_on_a_render_turns_the_iris_the_tracker_finds() {
    if !common::models() {
        return;
    }
    use byoc_core::face::blendshapes::NAMES;
    let mut track = astronaut_reader(384);
    let mut read = |names: &[&str]| {
        let f = track(names);
        let p = &f.landmarks.points;
        // per eye in the picture (subject's right first): iris centre and corners, in x
        let eyes = [(f.landmarks.iris[0].x, p[33].x, p[133].x), (f.landmarks.iris[5].x, p[362].x, p[263].x)];
        (eyes, f.scores)
    };
    let (rest, rest_scores) = read(&[]);
    // both eyes turn to the subject's left: the left one outwards, the right one inwards
    let (look, look_scores) = read(&["eyeLookOutLeft", "eyeLookInRight"]);
    for (k, (a, b)) in rest.iter().zip(&look).enumerate() {
        let width = (a.1 - a.2).abs();
        let iris = (b.0 - a.0) / width;
        let corners = ((b.1 - a.1).abs().max((b.2 - a.2).abs())) / width;
        // the subject's left is the picture's right
        eprintln!("eye {k}: the iris moved {iris:.3} of the eye's width, the corners as read {corners:.3}");
        assert!(iris > 0.12, "eye {k}: the iris moved {iris:.3} of the eye's width, not towards the look");
        // the mesh holds the corners still; the landmark model reads them a little along
        assert!(corners < iris / 2.0, "eye {k}: the corners moved {corners:.3} of the eye's width, the iris {iris:.3}");
    }
    for name in ["eyeLookOutLeft", "eyeLookInRight"] {
        let j = NAMES.iter().position(|n| *n == name).unwrap();
        assert!(look_scores[j] - rest_scores[j] > 0.2, "{name}: rest {:.2}, look {:.2}", rest_scores[j], look_scores[j]);
    }
}

/// A face made from a portrait looks ahead at rest, whatever the photo's gaze: obama2.jpg
/// looks aside, and the character made from it has its irises, as the landmark model finds
/// them on a front render, where it finds a person's looking at the camera (astronaut.png's:
/// not quite midway between the corners it reads). Otherwise a weight of 0 on every gaze
/// blendshape would be a look aside.
#[test]
fn a_face_made_from_a_portrait_looking_aside_looks_ahead_at_rest() {
    if !common::models() {
        return;
    }
    use byoc_core::synth::render::{Camera, RenderOptions, Renderer};
    // per eye: where the iris sits between the corners, in eye widths from their middle
    let off_centre = |f: &byoc_core::face::tracker::TrackedFace| -> [f32; 2] {
        let p = &f.landmarks.points;
        let at = |iris: f32, a: f32, b: f32| (iris - (a + b) / 2.0) / (a - b).abs();
        [at(f.landmarks.iris[0].x, p[33].x, p[133].x), at(f.landmarks.iris[5].x, p[362].x, p[263].x)]
    };
    let mut t = tracker(Mode::Still, 1);
    let mut read = |photo: &str| {
        let img = RgbImage::load(&common::home().join("samples/photos").join(photo)).unwrap();
        t.reset();
        let face = t.process(&img.frame()).unwrap().remove(0);
        (img, face)
    };
    let ahead = off_centre(&read("astronaut.png").1);
    let (img, face) = read("obama2.jpg");
    let photo = off_centre(&face);
    let apart = |d: [f32; 2]| [(d[0] - ahead[0]).abs(), (d[1] - ahead[1]).abs()];
    eprintln!("looking at the camera {ahead:?}; obama2.jpg {photo:?} (eye widths off the corners' middle)");
    assert!(apart(photo).iter().any(|d| *d > 0.1), "the photo looks aside: {photo:?} against {ahead:?}");
    let indices = byoc_core::face::indices::FaceIndices::load(&common::home()).unwrap();
    let (c, _) = byoc_core::synth::character::portrait::make(&img, &face, &indices, "arkit52", "aside").unwrap();
    let render = Renderer::new().render(&c, &vec![0.0; c.blendshapes.len()], &Camera::front_of_face(&c, 1.35), &RenderOptions { width: 384, height: 384, ..Default::default() }).unwrap();
    t.reset();
    let rest = off_centre(&t.process(&render.frame()).unwrap().remove(0));
    eprintln!("the character at rest {rest:?}");
    assert!(apart(rest).iter().all(|d| *d < 0.05), "the character looks aside at rest: {rest:?} against {ahead:?}");
}
