//! Adapter exports: load, save, predict; a dataset from the host's renders, training
//! stepped by the host, fine-tuning from a feedback log.

use std::ffi::c_char;

use crate::arguments::*;
use crate::frame::{byoc_frame, frame_from};
use crate::boundary::{byoc_status, guard, guard_void, Failure, FfiResult};
use crate::handles::*;
use byoc_core::adapter::train::{FinetuneConfig, Progress, TrainConfig, Trainer};
use byoc_core::adapter::{file, Adapter};
use byoc_core::synth::dataset::{Dataset, DatasetBuilder};
use byoc_core::anim::feedback;

/// A per-character adapter (features -> blendshape coefficients).
pub struct byoc_adapter {
    _opaque: [u8; 0],
}
opaque!(byoc_adapter, Adapter, "adapter");

#[no_mangle]
pub extern "C" fn byoc_adapter_load(path: *const c_char, out: *mut *mut byoc_adapter) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let a = file::load(&path_arg(path, "path")?)?;
        write_opt(out, register::<byoc_adapter>(a));
        Ok(())
    })
}

/// Saves atomically (a crash leaves the old file or the new one).
#[no_mangle]
pub extern "C" fn byoc_adapter_save(adapter: *const byoc_adapter, path: *const c_char) -> byoc_status {
    guard(|| {
        let p = path_arg(path, "path")?;
        with(adapter, "adapter", |a| Ok(file::save(a, &p)?))
    })
}

#[no_mangle]
pub extern "C" fn byoc_adapter_free(adapter: *mut byoc_adapter) {
    guard_void(|| release(adapter))
}

#[no_mangle]
pub extern "C" fn byoc_adapter_output_count(adapter: *const byoc_adapter, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(adapter, "adapter", |a| {
            write_opt(out, a.outputs());
            Ok(())
        })
    })
}

/// Copies blendshape name `index` (UTF-8, NUL-terminated); `needed` (may be NULL) gets
/// the size it takes.
#[no_mangle]
pub extern "C" fn byoc_adapter_name(adapter: *const byoc_adapter, index: usize, buf: *mut c_char, len: usize, needed: *mut usize) -> byoc_status {
    guard(|| {
        with(adapter, "adapter", |a| {
            let n = a.meta.topology.get(index).ok_or_else(|| Failure::invalid(format!("blendshape {index} is out of range ({} outputs)", a.outputs())))?;
            write_string(n, buf, len, needed)
        })
    })
}

/// Coefficients from expression features (`BYOC_FEATURE_LEN` values, as `byoc_tracker_process`
/// gives them) and head pose (yaw, pitch, roll degrees; NULL: straight on). Features and
/// pose must be finite and within ±10000 (`BYOC_ERR_INVALID_ARGUMENT` otherwise); on
/// `BYOC_OK` every coefficient is a finite number.
#[no_mangle]
pub extern "C" fn byoc_adapter_predict(adapter: *const byoc_adapter, features: *const f32, features_len: usize, pose: *const f32, out: *mut f32, out_len: usize) -> byoc_status {
    guard(|| {
        let x = slice_in(features, features_len, "features")?;
        let p = if pose.is_null() { [0.0; 3] } else { slice_in(pose, 3, "pose")?.try_into().expect("3 values") };
        with(adapter, "adapter", |a| {
            let o = slice_out(out, out_len, a.outputs(), "out")?;
            o.copy_from_slice(&a.predict(x, p)?);
            Ok(())
        })
    })
}

/// Test-split figures recorded when the adapter was trained. The headline is `ratio`:
/// below 1 the adapter beats both trivial predictors. Figures that are undefined (no
/// active entries, channels that never vary, no test sample with a face, training
/// finished before its first epoch) are NaN.
#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_adapter_metrics {
    pub test_mae: f64,
    /// The same for a predictor that always outputs the training mean.
    pub baseline_mae: f64,
    /// The same for a predictor that always outputs 0 (stronger on sparse labels).
    pub zero_mae: f64,
    /// test_mae / min(zero_mae, baseline_mae).
    pub ratio: f64,
    /// MAE over entries whose label is >= 0.1.
    pub active_mae: f64,
    /// Mean output where the label is 0.
    pub false_activation: f64,
    /// Mean per-channel Pearson r, and over the key channels (jawOpen, blinks, smiles, ...).
    pub mean_r: f64,
    pub key_r: f64,
    pub val_mae: f64,
    pub epochs: u32,
    pub test_samples: u32,
    pub finetunes: u32,
}

#[no_mangle]
pub extern "C" fn byoc_adapter_get_metrics(adapter: *const byoc_adapter, out: *mut byoc_adapter_metrics) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(adapter, "adapter", |a| {
            let m = &a.meta.metrics;
            write_opt(
                out,
                byoc_adapter_metrics {
                    test_mae: m.test_mae,
                    baseline_mae: m.baseline_mae,
                    zero_mae: m.zero_mae,
                    ratio: m.ratio,
                    active_mae: m.active_mae.unwrap_or(f64::NAN),
                    false_activation: m.false_activation.unwrap_or(f64::NAN),
                    mean_r: m.mean_r.unwrap_or(f64::NAN),
                    key_r: m.key_r.unwrap_or(f64::NAN),
                    val_mae: m.val_mae,
                    epochs: m.epochs as u32,
                    test_samples: m.test_samples as u32,
                    finetunes: a.meta.finetunes.len() as u32,
                },
            );
            Ok(())
        })
    })
}

// ---- dataset from the host's renders ------------------------------------------------------

/// A training dataset being filled from the host's renders.
pub struct byoc_dataset {
    _opaque: [u8; 0],
}
opaque!(byoc_dataset, DatasetBuilder, "dataset");

/// Starts a dataset for a character with `count` blendshapes named `names`, planning
/// `planned` samples. `models_dir` / `ort_library` as for `byoc_tracker_new`.
#[no_mangle]
pub extern "C" fn byoc_dataset_new(
    character: *const c_char,
    names: *const *const c_char,
    count: usize,
    planned: usize,
    seed: u64,
    models_dir: *const c_char,
    ort_library: *const c_char,
    out: *mut *mut byoc_dataset,
) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let character = string_arg(character, "character")?;
        let names = strings_arg(names, count, "names")?;
        let builder = DatasetBuilder::new(&character, names, planned, seed)?.with_models(opt_path_arg(models_dir, "models_dir")?, opt_path_arg(ort_library, "ort_library")?);
        write_opt(out, register::<byoc_dataset>(builder));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_dataset_free(dataset: *mut byoc_dataset) {
    guard_void(|| release(dataset))
}

/// The coefficients to render for sample `index` (rule-constrained random values). A
/// blendshape that its name says is not an expression (a visibility toggle such as
/// `Fcl_EYE_Iris_Hide`, a neutral preset) is always 0, as `byoc dataset` leaves it out.
#[no_mangle]
pub extern "C" fn byoc_dataset_sample(dataset: *const byoc_dataset, index: usize, out: *mut f32, len: usize) -> byoc_status {
    guard(|| {
        with(dataset, "dataset", |d| {
            let o = slice_out(out, len, d.names().len(), "out")?;
            o.copy_from_slice(&d.sample(index)?);
            Ok(())
        })
    })
}

/// The character at rest, straight on, from the same camera as the samples. Required
/// before the first sample; it is the samples' neutral.
#[no_mangle]
pub extern "C" fn byoc_dataset_set_rest(dataset: *mut byoc_dataset, frame: *const byoc_frame) -> byoc_status {
    guard(|| {
        let f = frame_from(frame)?;
        with(dataset, "dataset", |d| {
            Ok(d.set_rest(&f)?)
        })
    })
}

/// Adds one rendered sample with the coefficients it was rendered with; `found` (may
/// be NULL) gets 1 when the base model found the face. The sample is read in the region
/// the rest pose was read in, as `byoc dataset` reads its renders where their landmarks
/// settle, and followed from there when the face has moved out of it (a turned head, a
/// camera that moved); render the samples from the rest pose's camera.
#[no_mangle]
pub extern "C" fn byoc_dataset_add(dataset: *mut byoc_dataset, frame: *const byoc_frame, coefficients: *const f32, count: usize, found: *mut u32) -> byoc_status {
    guard(|| {
        let f = frame_from(frame)?;
        let c = slice_in(coefficients, count, "coefficients")?;
        with(dataset, "dataset", |d| {
            let ok = d.add(&f, c)?;
            write_opt(found, ok as u32);
            Ok(())
        })
    })
}

/// The character's geometry, so that what each blendshape does to the face is measured on
/// its mesh: training then reads the face library's faces of other names by those motions
/// (as `byoc adapt` reads a glTF's), not by what the renders show, and mirrors the samples
/// by the sides the motions show rather than by the names. Give the vertices of the meshes
/// the blendshapes move (concatenated; those outside the picture may be left out), after
/// `byoc_dataset_set_rest`, from the same camera and pose:
/// - `screen`: `3 * vertices` values, x, y in the rest render's pixels (y from the top row,
///   or from the bottom one when `bottom_up` is 1, as Unity's `WorldToScreenPoint` gives
///   it), then the depth (distance from the camera along its view: smaller is nearer,
///   which picks the surface in front where vertices overlap);
/// - `rest`: `3 * vertices` values, the vertex at rest in any model space;
/// - `deltas`: `deltas_len` = blendshapes × `3 * vertices` values, blendshape after
///   blendshape (the dataset's order), each vertex's motion at full weight in that space
///   (0 where a blendshape's mesh does not have the vertex).
/// `moving` (may be NULL) gets how many blendshapes move a vertex under the landmarks.
/// Before the rest pose, with lengths that do not match, values that are not finite, or
/// vertices that do not lie under the face in the rest render:
/// `BYOC_ERR_INVALID_ARGUMENT`, changing nothing. A later call replaces the mesh.
#[no_mangle]
pub extern "C" fn byoc_dataset_set_mesh(
    dataset: *mut byoc_dataset,
    screen: *const f32,
    rest: *const f32,
    vertices: usize,
    deltas: *const f32,
    deltas_len: usize,
    bottom_up: u32,
    moving: *mut usize,
) -> byoc_status {
    guard(|| {
        let bottom_up = flag(bottom_up, "bottom_up")?;
        let len = vertices.checked_mul(3).ok_or_else(|| Failure::invalid(format!("{vertices} vertices is more than memory holds")))?;
        let points = |v: &[f32]| v.chunks_exact(3).map(glam::Vec3::from_slice).collect::<Vec<_>>();
        if deltas_len % 3 != 0 {
            return Err(Failure::invalid(format!("deltas_len {deltas_len} is not 3 values per vertex")));
        }
        let (screen, rest, deltas) = (points(slice_in(screen, len, "screen")?), points(slice_in(rest, len, "rest")?), points(slice_in(deltas, deltas_len, "deltas")?));
        with(dataset, "dataset", |d| {
            let n = d.set_mesh(&screen, &rest, &deltas, bottom_up)?;
            write_opt(moving, n);
            Ok(())
        })
    })
}

/// Samples added so far and how many of them had a face found.
#[no_mangle]
pub extern "C" fn byoc_dataset_count(dataset: *const byoc_dataset, samples: *mut usize, found: *mut usize) -> byoc_status {
    guard(|| {
        with(dataset, "dataset", |d| {
            write_opt(samples, d.len());
            write_opt(found, d.found());
            Ok(())
        })
    })
}

/// Opens a dataset saved with `byoc_dataset_save` (or by `byoc dataset`), e.g. to
/// rehearse on when fine-tuning. Adding samples to it needs the rest pose again; what its
/// mesh showed each blendshape does (`byoc_dataset_set_mesh`) is saved with it and kept.
#[no_mangle]
pub extern "C" fn byoc_dataset_load(dir: *const c_char, models_dir: *const c_char, ort_library: *const c_char, out: *mut *mut byoc_dataset) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let dir = path_arg(dir, "dir")?;
        let builder = DatasetBuilder::from_dataset(&Dataset::load(&dir)?)?.with_models(opt_path_arg(models_dir, "models_dir")?, opt_path_arg(ort_library, "ort_library")?);
        write_opt(out, register::<byoc_dataset>(builder));
        Ok(())
    })
}

/// Adds the face library in `dir` (the folders `byoc faces` makes, e.g. `<models>/faces`)
/// to what `byoc_trainer_new` trains on: other faces' renders under this dataset's
/// blendshapes, so that the adapter has seen more than one face (the adapter is still
/// scored on this dataset's own test samples). A face whose names do not cover the
/// dataset's is read under its blendshapes by what each does to the face (when
/// `byoc_trainer_new` starts, once the renders are in): on the meshes, when the host gave
/// its own (`byoc_dataset_set_mesh`), else as the base model reads this dataset's renders
/// and the face's (a face that cannot be read so, for want of renders with a face found,
/// is left out then). A face named like its character is left out; together the
/// faces add at most as many samples as were planned. `faces` (may be NULL) gets how many
/// faces were added (0 is not an error). Replaces an earlier call's faces; they are not saved with
/// the dataset. A corrupt entry (or one read against another reference face) is
/// `BYOC_ERR_FORMAT`, naming it, and changes nothing.
#[no_mangle]
pub extern "C" fn byoc_dataset_add_face_library(dataset: *mut byoc_dataset, dir: *const c_char, faces: *mut usize) -> byoc_status {
    guard(|| {
        let dir = path_arg(dir, "dir")?;
        with(dataset, "dataset", |d| {
            let found = byoc_core::synth::library::load_for(&dir, d.names(), &[d.character().to_string()], d.planned())?;
            let n = found.sets.len() + found.unmatched.len();
            d.set_companions(found.sets)?;
            d.set_unmatched(found.unmatched);
            write_opt(faces, n);
            Ok(())
        })
    })
}

/// How many blendshapes the dataset's samples have.
#[no_mangle]
pub extern "C" fn byoc_dataset_blendshape_count(dataset: *const byoc_dataset, out: *mut usize) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        with(dataset, "dataset", |d| {
            write_opt(out, d.names().len());
            Ok(())
        })
    })
}

/// The dataset's blendshape `index`, or why there is none.
fn dataset_blendshape(d: &DatasetBuilder, index: usize) -> FfiResult<&String> {
    let names = d.names();
    names.get(index).ok_or_else(|| Failure::invalid(format!("blendshape {index} is out of range ({})", names.len())))
}

/// Copies blendshape name `index` of the dataset, as `byoc_adapter_name` does.
#[no_mangle]
pub extern "C" fn byoc_dataset_name(dataset: *const byoc_dataset, index: usize, buf: *mut c_char, len: usize, needed: *mut usize) -> byoc_status {
    guard(|| with(dataset, "dataset", |d| write_string(dataset_blendshape(d, index)?, buf, len, needed)))
}

/// Why blendshape `index` of the dataset is never drawn (`byoc_dataset_sample` always
/// gives it 0): its name says it is not an expression, a visibility toggle such as
/// `Fcl_EYE_Iris_Hide` or a neutral preset, as `byoc dataset` leaves such shapes out. An
/// empty string when it is drawn. Copied as `byoc_adapter_name` copies a name.
#[no_mangle]
pub extern "C" fn byoc_dataset_left_out(dataset: *const byoc_dataset, index: usize, buf: *mut c_char, len: usize, needed: *mut usize) -> byoc_status {
    guard(|| {
        with(dataset, "dataset", |d| {
            let name = dataset_blendshape(d, index)?;
            write_string(d.left_out().get(name).map_or("", |why| why.as_str()), buf, len, needed)
        })
    })
}

/// Writes the dataset to a folder (`byoc train --dataset` reads it).
#[no_mangle]
pub extern "C" fn byoc_dataset_save(dataset: *const byoc_dataset, dir: *const c_char) -> byoc_status {
    guard(|| {
        let dir = path_arg(dir, "dir")?;
        with(dataset, "dataset", |d| Ok(d.build()?.save(&dir)?))
    })
}

// ---- training, stepped by the host -----------------------------------------------------

/// The trainer until it is finished (it keeps what it trains and tests on; no copy of
/// the dataset is held here).
pub struct TrainerState {
    trainer: Option<Trainer>,
}

/// Adapter training, stepped by the host.
pub struct byoc_trainer {
    _opaque: [u8; 0],
}
opaque!(byoc_trainer, TrainerState, "trainer");

/// The widest hidden layer `byoc_trainer_new` accepts.
pub const BYOC_MAX_HIDDEN: usize = 4096;
const _: () = assert!(BYOC_MAX_HIDDEN == byoc_core::adapter::train::MAX_HIDDEN);

#[repr(C)]
#[derive(Clone, Copy)]
pub struct byoc_train_options {
    /// Hidden layer width (256): 1 to `BYOC_MAX_HIDDEN`.
    pub hidden: u32,
    pub max_epochs: u32,
    /// Stop after this many epochs without a better validation MAE.
    pub patience: u32,
    pub learning_rate: f32,
    pub seed: u64,
    /// Weight of MediaPipe's own scores in the outputs that carry their ARKit names, 0 to 1
    /// (0.5; 0: the adapter alone). See the README's "The prior's weight".
    pub mediapipe_prior: f32,
    /// 1: train through the prior (the loss on the mixed output, so the network learns what
    /// MediaPipe's score misses); 0 (the default): mix it in only when predicting. With the
    /// face library and a prior of 0.75 it read a captured real take better and renders of
    /// other faces worse (the README's "Training through the prior").
    pub prior_in_loss: u32,
    /// 1 (the default): also train on the left-right mirror image of every render, its
    /// left/right blendshapes swapped (as measured on the mesh when the host gave it with
    /// `byoc_dataset_set_mesh` or `byoc dataset` made the dataset, else by name; the README's
    /// "Mirror images"); 0: not, for a character without a mesh whose names pair shapes that
    /// are not each other's mirror image.
    pub mirror: u32,
}

#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_train_progress {
    pub epoch: u32,
    pub max_epochs: u32,
    pub train_loss: f64,
    pub val_mae: f64,
    pub best_val_mae: f64,
    /// 1 when training has ended (finish it then).
    pub done: u32,
}

fn progress(p: &Progress) -> byoc_train_progress {
    byoc_train_progress { epoch: p.epoch as u32, max_epochs: p.max_epochs as u32, train_loss: p.train_loss, val_mae: p.val_mae, best_val_mae: p.best_val_mae, done: p.done as u32 }
}

#[no_mangle]
pub extern "C" fn byoc_train_options_default(out: *mut byoc_train_options) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let d = TrainConfig::default();
        write_opt(out, byoc_train_options { hidden: d.hidden as u32, max_epochs: d.max_epochs as u32, patience: d.patience as u32, learning_rate: d.learning_rate, seed: d.seed, mediapipe_prior: d.mediapipe_prior, prior_in_loss: d.prior_in_loss as u32, mirror: d.mirror as u32 });
        Ok(())
    })
}

/// Prepares training on the dataset so far (copied: the dataset may be freed).
#[no_mangle]
pub extern "C" fn byoc_trainer_new(dataset: *const byoc_dataset, options: *const byoc_train_options, out: *mut *mut byoc_trainer) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let mut config = TrainConfig::default();
        if !options.is_null() {
            // SAFETY: non-NULL; the caller promises a valid struct.
            let o = unsafe { *options };
            if !(o.learning_rate.is_finite() && o.learning_rate > 0.0) || o.hidden == 0 || o.max_epochs == 0 {
                return Err(Failure::invalid("training options: hidden, max_epochs and learning_rate must be positive"));
            }
            if !(o.mediapipe_prior.is_finite() && (0.0..=1.0).contains(&o.mediapipe_prior)) {
                return Err(Failure::invalid(format!("training options: mediapipe_prior {} is not between 0 and 1", o.mediapipe_prior)));
            }
            if o.prior_in_loss > 1 {
                return Err(Failure::invalid(format!("training options: prior_in_loss is a flag (0 or 1), not {}", o.prior_in_loss)));
            }
            if o.mirror > 1 {
                return Err(Failure::invalid(format!("training options: mirror is a flag (0 or 1), not {}", o.mirror)));
            }
            if o.hidden as usize > BYOC_MAX_HIDDEN {
                return Err(Failure::invalid(format!("training options: a hidden layer of {} units (at most {BYOC_MAX_HIDDEN})", o.hidden)));
            }
            config.hidden = o.hidden as usize;
            config.max_epochs = o.max_epochs as usize;
            config.patience = o.patience.max(1) as usize;
            config.learning_rate = o.learning_rate;
            config.seed = o.seed;
            config.mediapipe_prior = o.mediapipe_prior;
            config.prior_in_loss = o.prior_in_loss == 1;
            config.mirror = o.mirror == 1;
        }
        let (data, companions) = with(dataset, "dataset", |d| {
            let data = d.build()?;
            let (companions, _skipped) = d.training_companions(&data);
            Ok((data, companions))
        })?;
        let trainer = Trainer::with_companions(&data, &companions, config)?;
        write_opt(out, register::<byoc_trainer>(TrainerState { trainer: Some(trainer) }));
        Ok(())
    })
}

/// Runs up to `epochs` epochs and reports progress (call again until `done`).
#[no_mangle]
pub extern "C" fn byoc_trainer_step(trainer: *mut byoc_trainer, epochs: u32, out: *mut byoc_train_progress) -> byoc_status {
    guard(|| {
        with(trainer, "trainer", |t| {
            let tr = t.trainer.as_mut().ok_or_else(|| Failure::new(byoc_status::BYOC_ERR_STATE, "the trainer has finished"))?;
            let p = tr.step(epochs as usize);
            write_opt(out, progress(&p));
            Ok(())
        })
    })
}

/// Ends training (early, or when done): the adapter with the best validation weights,
/// evaluated on the test split. The trainer is spent afterwards (free it).
#[no_mangle]
pub extern "C" fn byoc_trainer_finish(trainer: *mut byoc_trainer, out: *mut *mut byoc_adapter) -> byoc_status {
    guard(|| {
        let out = out_ptr(out, "out")?;
        let a = with(trainer, "trainer", |t| {
            let tr = t.trainer.take().ok_or_else(|| Failure::new(byoc_status::BYOC_ERR_STATE, "the trainer has finished"))?;
            Ok(tr.finish()?)
        })?;
        write_opt(out, register::<byoc_adapter>(a));
        Ok(())
    })
}

#[no_mangle]
pub extern "C" fn byoc_trainer_free(trainer: *mut byoc_trainer) {
    guard_void(|| release(trainer))
}

// ---- fine-tuning from feedback ------------------------------------------------------------

#[repr(C)]
#[derive(Clone, Copy, Default)]
pub struct byoc_finetune_report {
    pub feedback_samples: u32,
    pub rehearsal_samples: u32,
    pub epochs: u32,
    pub final_loss: f64,
    /// 1 when the log's last line was torn (a crash mid-write) and skipped.
    pub torn_tail: u32,
}

/// Fine-tunes `adapter` in place from the feedback log at `feedback_log`, rehearsing on
/// `rehearsal` (may be NULL) so it does not forget. Save it afterwards.
#[no_mangle]
pub extern "C" fn byoc_adapter_finetune(adapter: *mut byoc_adapter, feedback_log: *const c_char, rehearsal: *const byoc_dataset, epochs: u32, report: *mut byoc_finetune_report) -> byoc_status {
    guard(|| {
        let path = path_arg(feedback_log, "feedback_log")?;
        let log = feedback::read(&path)?;
        let data = if rehearsal.is_null() { None } else { Some(with(rehearsal, "rehearsal", |d| Ok(d.build()?))?) };
        let mut cfg = FinetuneConfig::default();
        if epochs > 0 {
            cfg.epochs = epochs as usize;
        }
        with(adapter, "adapter", |a| {
            let r = log.finetune(a, data.as_ref(), &cfg)?;
            write_opt(
                report,
                byoc_finetune_report {
                    feedback_samples: r.feedback_samples as u32,
                    rehearsal_samples: r.rehearsal_samples as u32,
                    epochs: r.epochs as u32,
                    final_loss: r.final_loss,
                    torn_tail: log.torn_tail as u32,
                },
            );
            Ok(())
        })
    })
}
