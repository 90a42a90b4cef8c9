/* BYOC: facial animation for custom characters. C ABI of the byoc library.
 * Generated from the Rust sources by cbindgen (cbindgen.toml); do not edit.
 *
 * Conventions: every fallible call returns a byoc_status (BYOC_OK = 0) and leaves the
 * message for byoc_last_error(); handles are opaque, created by byoc_x_new(..., &out)
 * (out written only on success) and released by byoc_x_free (NULL and double frees are
 * ignored); buffers belong to the caller and come with their lengths; flags are
 * uint32_t 0/1. One handle is used by one thread at a time (another thread gets
 * BYOC_ERR_BUSY); different handles may be used from different threads at once. */

#ifndef BYOC_H
#define BYOC_H



#include <stddef.h>
#include <stdint.h>

// Bumped whenever a signature, a struct layout or a meaning changes.
#define BYOC_ABI_VERSION 13

// Values in one frame's expression features (feature layout 4: 1404 landmark offsets,
// then MediaPipe's 52 blendshape scores).
#define BYOC_FEATURE_LEN 1456

// Values in a stored neutral face (468 points × xyz, then its 52 blendshape scores).
#define BYOC_NEUTRAL_LEN 1456

// The layout version of features and stored neutrals: a neutral saved under another one
// is not a face of this build's (calibrate again).
#define BYOC_FEATURE_VERSION 4

// The widest hidden layer `byoc_trainer_new` accepts.
#define BYOC_MAX_HIDDEN 4096

// The most names on either side of `byoc_binding_new`.
#define BYOC_BINDING_MAX_NAMES 1024

// The longest name `byoc_binding_new` accepts, in bytes (UTF-8, terminator excluded).
#define BYOC_BINDING_MAX_NAME_BYTES 256

// Longer names (once normalised, in characters) bind exactly or by normalised name only.
#define BYOC_BINDING_MAX_FUZZY_CHARS 64

// The largest magnitude `byoc_binding_new` accepts for `scale` and
// `byoc_binding_set_override` for `multiplier`, `offset`, `min` and `max`: bound
// weights then stay within ±1e12, always finite.
#define BYOC_BINDING_MAX_MAGNITUDE 1e6

#define BYOC_MATCH_EXACT 0

#define BYOC_MATCH_NORMALIZED 1

#define BYOC_MATCH_FUZZY 2

#define BYOC_INTERP_LINEAR 0

#define BYOC_INTERP_STEP 1

#define BYOC_INTERP_CATMULL_ROM 2

// The most frames `byoc_clip_new_from_image` makes: `(rise + hold + fall) * fps + 1`
// must not exceed it (100 s at 1000 fps, 55 min at 30 fps).
#define BYOC_MAX_PICTURE_FRAMES 100000

#define BYOC_EASING_LINEAR 0

#define BYOC_EASING_SMOOTH 1

// Pixel formats of byoc_frame.format.
#define BYOC_PIXEL_RGB8 0

#define BYOC_PIXEL_RGBA8 1

#define BYOC_PIXEL_BGRA8 2

// The per-coordinate median of the recording's faces (the default of `byoc animate`).
#define BYOC_CLIP_NEUTRAL_AUTO 0

// The built-in generic face.
#define BYOC_CLIP_NEUTRAL_GENERIC 1

// The face of frame `neutral_frame` (0-based), a calibration frame.
#define BYOC_CLIP_NEUTRAL_FRAME 2

// The stored neutral given (`BYOC_NEUTRAL_LEN` values, as `byoc_tracker_get_neutral` gave them).
#define BYOC_CLIP_NEUTRAL_STORED 3

#define BYOC_SMOOTHING_NONE 0

#define BYOC_SMOOTHING_ONE_EURO 1

#define BYOC_SMOOTHING_EMA 2

#define BYOC_NEUTRAL_GENERIC 0

#define BYOC_NEUTRAL_FIRST_FACE 1

// The most faces a head-turn take keeps (about 20 s at 30 fps; a few seconds do).
#define BYOC_MAX_HEAD_TURN_FRAMES 600

enum byoc_status
#if defined(__cplusplus) || __STDC_VERSION__ >= 202311L
  : uint32_t
#endif // defined(__cplusplus) || __STDC_VERSION__ >= 202311L
 {
  BYOC_OK = 0,
  // A required pointer was NULL.
  BYOC_ERR_NULL = 1,
  // A value out of range, NaN or infinite, a wrong size, an index past the end.
  BYOC_ERR_INVALID_ARGUMENT = 2,
  // An output buffer is too small; nothing was written except the needed length.
  BYOC_ERR_BUFFER_TOO_SMALL = 3,
  // A file could not be read or written.
  BYOC_ERR_IO = 4,
  // A file is corrupt, truncated, of another version or for another topology.
  BYOC_ERR_FORMAT = 5,
  // ONNX Runtime could not be found or loaded.
  BYOC_ERR_RUNTIME = 6,
  // A model file is missing or not the expected model.
  BYOC_ERR_MODEL = 7,
  BYOC_ERR_INFERENCE = 8,
  // An image could not be decoded.
  BYOC_ERR_IMAGE = 9,
  // Not returned by this version: external tools (ffmpeg) are the command line's, not
  // the library's. Kept so that the numbers after it do not move.
  BYOC_ERR_TOOL = 10,
  // An internal error; the handle involved is unusable and should be freed.
  BYOC_ERR_PANIC = 11,
  // The handle is freed, of another kind, or not a handle at all.
  BYOC_ERR_BAD_HANDLE = 12,
  // Another thread is using this handle right now.
  BYOC_ERR_BUSY = 13,
  // The call does not fit the object's state (e.g. a finished trainer).
  BYOC_ERR_STATE = 14,
};
#ifndef __cplusplus
#if __STDC_VERSION__ >= 202311L
typedef enum byoc_status byoc_status;
#else
typedef uint32_t byoc_status;
#endif // __STDC_VERSION__ >= 202311L
#endif // __cplusplus

// A per-character adapter (features -> blendshape coefficients).
typedef struct byoc_adapter byoc_adapter;

// Names of an adapter bound to the names of a mesh.
typedef struct byoc_binding byoc_binding;

// An editable clip: frames, keyframes, adjustments, preference.
typedef struct byoc_clip byoc_clip;

// A training dataset being filled from the host's renders.
typedef struct byoc_dataset byoc_dataset;

// An append-only, fsynced log of the user's adjustments.
typedef struct byoc_feedback byoc_feedback;

// Frames on their way to a clip; the adapter it was made for rides along.
typedef struct byoc_recording byoc_recording;

// The base model plus an adapter, a neutral face and smoothing: live driving.
typedef struct byoc_tracker byoc_tracker;

// Adapter training, stepped by the host.
typedef struct byoc_trainer byoc_trainer;

// Test-split figures recorded when the adapter was trained. The headline is `ratio`:
// below 1 the adapter beats both trivial predictors. Figures that are undefined (no
// active entries, channels that never vary, no test sample with a face, training
// finished before its first epoch) are NaN.
typedef struct byoc_adapter_metrics {
  double test_mae;
  // The same for a predictor that always outputs the training mean.
  double baseline_mae;
  // The same for a predictor that always outputs 0 (stronger on sparse labels).
  double zero_mae;
  // test_mae / min(zero_mae, baseline_mae).
  double ratio;
  // MAE over entries whose label is >= 0.1.
  double active_mae;
  // Mean output where the label is 0.
  double false_activation;
  // Mean per-channel Pearson r, and over the key channels (jawOpen, blinks, smiles, ...).
  double mean_r;
  double key_r;
  double val_mae;
  uint32_t epochs;
  uint32_t test_samples;
  uint32_t finetunes;
} byoc_adapter_metrics;

// A picture in memory. `data_len` bytes at `data`; rows `stride` bytes apart;
// `bottom_up` = 1 when the first row is the bottom one (Unity textures).
typedef struct byoc_frame {
  const uint8_t *data;
  size_t data_len;
  uint32_t width;
  uint32_t height;
  uint32_t stride;
  // `BYOC_PIXEL_*`
  uint32_t format;
  uint32_t bottom_up;
} byoc_frame;

typedef struct byoc_train_options {
  // Hidden layer width (256): 1 to `BYOC_MAX_HIDDEN`.
  uint32_t hidden;
  uint32_t max_epochs;
  // Stop after this many epochs without a better validation MAE.
  uint32_t patience;
  float learning_rate;
  uint64_t seed;
  // Weight of MediaPipe's own scores in the outputs that carry their ARKit names, 0 to 1
  // (0.5; 0: the adapter alone). See the README's "The prior's weight".
  float mediapipe_prior;
  // 1: train through the prior (the loss on the mixed output, so the network learns what
  // MediaPipe's score misses); 0 (the default): mix it in only when predicting. With the
  // face library and a prior of 0.75 it read a captured real take better and renders of
  // other faces worse (the README's "Training through the prior").
  uint32_t prior_in_loss;
  // 1 (the default): also train on the left-right mirror image of every render, its
  // left/right blendshapes swapped (as measured on the mesh when the host gave it with
  // `byoc_dataset_set_mesh` or `byoc dataset` made the dataset, else by name; the README's
  // "Mirror images"); 0: not, for a character without a mesh whose names pair shapes that
  // are not each other's mirror image.
  uint32_t mirror;
} byoc_train_options;

typedef struct byoc_train_progress {
  uint32_t epoch;
  uint32_t max_epochs;
  double train_loss;
  double val_mae;
  double best_val_mae;
  // 1 when training has ended (finish it then).
  uint32_t done;
} byoc_train_progress;

typedef struct byoc_finetune_report {
  uint32_t feedback_samples;
  uint32_t rehearsal_samples;
  uint32_t epochs;
  double final_loss;
  // 1 when the log's last line was torn (a crash mid-write) and skipped.
  uint32_t torn_tail;
} byoc_finetune_report;

// One bound mesh blendshape: `weight = clamp(c * multiplier + offset, min, max) * scale`.
typedef struct byoc_binding_entry {
  uint32_t mesh_index;
  uint32_t source_index;
  // `BYOC_MATCH_*`
  uint32_t kind;
  float similarity;
  float multiplier;
  float offset;
  float min;
  float max;
} byoc_binding_entry;

// Smoothing per channel. One Euro: cutoffs in Hz, beta per unit of speed (defaults
// 1.0, 0.5, 1.0); EMA: weight of the previous value (the paper's 0.6 and 0.8).
typedef struct byoc_smoothing {
  // `BYOC_SMOOTHING_*`
  uint32_t kind;
  float min_cutoff;
  float beta;
  float d_cutoff;
  float head_min_cutoff;
  float head_beta;
  float ema_expression;
  float ema_head;
} byoc_smoothing;

typedef struct byoc_clip_options {
  // A keyframe every `key_every` frames (5), plus the first, the last and the user's.
  uint32_t key_every;
  // `BYOC_INTERP_*`
  uint32_t interpolation;
  struct byoc_smoothing smoothing;
} byoc_clip_options;

// A picture as a clip: 0 -> peak over `rise` s, held `hold` s, back over `fall` s.
typedef struct byoc_ramp {
  double rise;
  double hold;
  double fall;
  // `BYOC_EASING_*`
  uint32_t easing;
  double fps;
} byoc_ramp;

// What one frame gave.
typedef struct byoc_face {
  uint32_t found;
  // Face-presence probability.
  float score;
  // This frame's head pose in degrees (what the adapter saw).
  float yaw;
  float pitch;
  float roll;
  // Smoothed head rotation (x, y, z, w); right-handed camera frame. For Unity
  // negate x and y.
  float rotation[4];
  // Head position in image pixels (x right, y down) and relative depth.
  float translation[3];
  // Image pixels per reference unit (one outer inter-ocular distance).
  float scale;
  // How many coefficients were written (the adapter's outputs; 0 without one).
  uint32_t coefficient_count;
} byoc_face;

// One row of the frame diagram.
typedef struct byoc_diagram_row {
  // Mean final coefficient of the frame.
  float mean;
  uint32_t key;
  uint32_t adjusted;
} byoc_diagram_row;

typedef struct byoc_tracker_options {
  // ONNX Runtime intra-op threads (1-2 on a laptop next to a game engine).
  uint32_t threads;
  // 1: every frame is an unrelated picture (no tracking between frames).
  uint32_t still;
  struct byoc_smoothing smoothing;
  // `BYOC_NEUTRAL_*`
  uint32_t neutral;
} byoc_tracker_options;

#ifdef __cplusplus
extern "C" {
#endif // __cplusplus

// The ABI version this library implements; compare with `BYOC_ABI_VERSION`.
uint32_t byoc_abi_version(void);

// Copies the calling thread's last error message into `buf` (truncated to `len - 1`
// bytes, always NUL-terminated when `len > 0`). Returns the size the whole message
// needs, terminator included (1 when there is none).
size_t byoc_last_error(char *buf, size_t len);

byoc_status byoc_adapter_load(const char *path, struct byoc_adapter **out);

// Saves atomically (a crash leaves the old file or the new one).
byoc_status byoc_adapter_save(const struct byoc_adapter *adapter, const char *path);

void byoc_adapter_free(struct byoc_adapter *adapter);

byoc_status byoc_adapter_output_count(const struct byoc_adapter *adapter, size_t *out);

// Copies blendshape name `index` (UTF-8, NUL-terminated); `needed` (may be NULL) gets
// the size it takes.
byoc_status byoc_adapter_name(const struct byoc_adapter *adapter,
                              size_t index,
                              char *buf,
                              size_t len,
                              size_t *needed);

// Coefficients from expression features (`BYOC_FEATURE_LEN` values, as `byoc_tracker_process`
// gives them) and head pose (yaw, pitch, roll degrees; NULL: straight on). Features and
// pose must be finite and within ±10000 (`BYOC_ERR_INVALID_ARGUMENT` otherwise); on
// `BYOC_OK` every coefficient is a finite number.
byoc_status byoc_adapter_predict(const struct byoc_adapter *adapter,
                                 const float *features,
                                 size_t features_len,
                                 const float *pose,
                                 float *out,
                                 size_t out_len);

byoc_status byoc_adapter_get_metrics(const struct byoc_adapter *adapter,
                                     struct byoc_adapter_metrics *out);

// Starts a dataset for a character with `count` blendshapes named `names`, planning
// `planned` samples. `models_dir` / `ort_library` as for `byoc_tracker_new`.
byoc_status byoc_dataset_new(const char *character,
                             const char *const *names,
                             size_t count,
                             size_t planned,
                             uint64_t seed,
                             const char *models_dir,
                             const char *ort_library,
                             struct byoc_dataset **out);

void byoc_dataset_free(struct byoc_dataset *dataset);

// The coefficients to render for sample `index` (rule-constrained random values). A
// blendshape that its name says is not an expression (a visibility toggle such as
// `Fcl_EYE_Iris_Hide`, a neutral preset) is always 0, as `byoc dataset` leaves it out.
byoc_status byoc_dataset_sample(const struct byoc_dataset *dataset,
                                size_t index,
                                float *out,
                                size_t len);

// The character at rest, straight on, from the same camera as the samples. Required
// before the first sample; it is the samples' neutral.
byoc_status byoc_dataset_set_rest(struct byoc_dataset *dataset, const struct byoc_frame *frame);

// Adds one rendered sample with the coefficients it was rendered with; `found` (may
// be NULL) gets 1 when the base model found the face. The sample is read in the region
// the rest pose was read in, as `byoc dataset` reads its renders where their landmarks
// settle, and followed from there when the face has moved out of it (a turned head, a
// camera that moved); render the samples from the rest pose's camera.
byoc_status byoc_dataset_add(struct byoc_dataset *dataset,
                             const struct byoc_frame *frame,
                             const float *coefficients,
                             size_t count,
                             uint32_t *found);

// The character's geometry, so that what each blendshape does to the face is measured on
// its mesh: training then reads the face library's faces of other names by those motions
// (as `byoc adapt` reads a glTF's), not by what the renders show, and mirrors the samples
// by the sides the motions show rather than by the names. Give the vertices of the meshes
// the blendshapes move (concatenated; those outside the picture may be left out), after
// `byoc_dataset_set_rest`, from the same camera and pose:
// - `screen`: `3 * vertices` values, x, y in the rest render's pixels (y from the top row,
//   or from the bottom one when `bottom_up` is 1, as Unity's `WorldToScreenPoint` gives
//   it), then the depth (distance from the camera along its view: smaller is nearer,
//   which picks the surface in front where vertices overlap);
// - `rest`: `3 * vertices` values, the vertex at rest in any model space;
// - `deltas`: `deltas_len` = blendshapes × `3 * vertices` values, blendshape after
//   blendshape (the dataset's order), each vertex's motion at full weight in that space
//   (0 where a blendshape's mesh does not have the vertex).
// `moving` (may be NULL) gets how many blendshapes move a vertex under the landmarks.
// Before the rest pose, with lengths that do not match, values that are not finite, or
// vertices that do not lie under the face in the rest render:
// `BYOC_ERR_INVALID_ARGUMENT`, changing nothing. A later call replaces the mesh.
byoc_status byoc_dataset_set_mesh(struct byoc_dataset *dataset,
                                  const float *screen,
                                  const float *rest,
                                  size_t vertices,
                                  const float *deltas,
                                  size_t deltas_len,
                                  uint32_t bottom_up,
                                  size_t *moving);

// Samples added so far and how many of them had a face found.
byoc_status byoc_dataset_count(const struct byoc_dataset *dataset, size_t *samples, size_t *found);

// Opens a dataset saved with `byoc_dataset_save` (or by `byoc dataset`), e.g. to
// rehearse on when fine-tuning. Adding samples to it needs the rest pose again; what its
// mesh showed each blendshape does (`byoc_dataset_set_mesh`) is saved with it and kept.
byoc_status byoc_dataset_load(const char *dir,
                              const char *models_dir,
                              const char *ort_library,
                              struct byoc_dataset **out);

// Adds the face library in `dir` (the folders `byoc faces` makes, e.g. `<models>/faces`)
// to what `byoc_trainer_new` trains on: other faces' renders under this dataset's
// blendshapes, so that the adapter has seen more than one face (the adapter is still
// scored on this dataset's own test samples). A face whose names do not cover the
// dataset's is read under its blendshapes by what each does to the face (when
// `byoc_trainer_new` starts, once the renders are in): on the meshes, when the host gave
// its own (`byoc_dataset_set_mesh`), else as the base model reads this dataset's renders
// and the face's (a face that cannot be read so, for want of renders with a face found,
// is left out then). A face named like its character is left out; together the
// faces add at most as many samples as were planned. `faces` (may be NULL) gets how many
// faces were added (0 is not an error). Replaces an earlier call's faces; they are not saved with
// the dataset. A corrupt entry (or one read against another reference face) is
// `BYOC_ERR_FORMAT`, naming it, and changes nothing.
byoc_status byoc_dataset_add_face_library(struct byoc_dataset *dataset,
                                          const char *dir,
                                          size_t *faces);

// How many blendshapes the dataset's samples have.
byoc_status byoc_dataset_blendshape_count(const struct byoc_dataset *dataset, size_t *out);

// Copies blendshape name `index` of the dataset, as `byoc_adapter_name` does.
byoc_status byoc_dataset_name(const struct byoc_dataset *dataset,
                              size_t index,
                              char *buf,
                              size_t len,
                              size_t *needed);

// Why blendshape `index` of the dataset is never drawn (`byoc_dataset_sample` always
// gives it 0): its name says it is not an expression, a visibility toggle such as
// `Fcl_EYE_Iris_Hide` or a neutral preset, as `byoc dataset` leaves such shapes out. An
// empty string when it is drawn. Copied as `byoc_adapter_name` copies a name.
byoc_status byoc_dataset_left_out(const struct byoc_dataset *dataset,
                                  size_t index,
                                  char *buf,
                                  size_t len,
                                  size_t *needed);

// Writes the dataset to a folder (`byoc train --dataset` reads it).
byoc_status byoc_dataset_save(const struct byoc_dataset *dataset, const char *dir);

byoc_status byoc_train_options_default(struct byoc_train_options *out);

// Prepares training on the dataset so far (copied: the dataset may be freed).
byoc_status byoc_trainer_new(const struct byoc_dataset *dataset,
                             const struct byoc_train_options *options,
                             struct byoc_trainer **out);

// Runs up to `epochs` epochs and reports progress (call again until `done`).
byoc_status byoc_trainer_step(struct byoc_trainer *trainer,
                              uint32_t epochs,
                              struct byoc_train_progress *out);

// Ends training (early, or when done): the adapter with the best validation weights,
// evaluated on the test split. The trainer is spent afterwards (free it).
byoc_status byoc_trainer_finish(struct byoc_trainer *trainer, struct byoc_adapter **out);

void byoc_trainer_free(struct byoc_trainer *trainer);

// Fine-tunes `adapter` in place from the feedback log at `feedback_log`, rehearsing on
// `rehearsal` (may be NULL) so it does not forget. Save it afterwards.
byoc_status byoc_adapter_finetune(struct byoc_adapter *adapter,
                                  const char *feedback_log,
                                  const struct byoc_dataset *rehearsal,
                                  uint32_t epochs,
                                  struct byoc_finetune_report *report);

// Binds `source_names` (the adapter's, in its output order) to `mesh_names`.
// `scale`: mesh weight at coefficient 1 (Unity: 100), positive and at most
// `BYOC_BINDING_MAX_MAGNITUDE`. `threshold`: fuzzy similarity in
// [0, 1] (0.8 is a good start; 1 disables fuzzy matching). At most
// `BYOC_BINDING_MAX_NAMES` names per side, each at most `BYOC_BINDING_MAX_NAME_BYTES`
// bytes: then binding takes well under a second whatever the names.
byoc_status byoc_binding_new(const char *const *source_names,
                             size_t source_count,
                             const char *const *mesh_names,
                             size_t mesh_count,
                             float scale,
                             float threshold,
                             struct byoc_binding **out);

void byoc_binding_free(struct byoc_binding *binding);

// Bound entries, unmatched source names, unmatched mesh names (any may be NULL).
byoc_status byoc_binding_counts(const struct byoc_binding *binding,
                                size_t *entries,
                                size_t *unmatched_source,
                                size_t *unmatched_mesh);

byoc_status byoc_binding_get_entry(const struct byoc_binding *binding,
                                   size_t index,
                                   struct byoc_binding_entry *out);

// Indices of the unmatched source names (`which` = 0) or mesh names (`which` = 1);
// `out` holds at least the count from `byoc_binding_counts`.
byoc_status byoc_binding_unmatched(const struct byoc_binding *binding,
                                   uint32_t which,
                                   uint32_t *out,
                                   size_t len);

// Per-binding override of one bound mesh blendshape. All four values must be finite
// and within ±`BYOC_BINDING_MAX_MAGNITUDE`, and `min` <= `max`.
byoc_status byoc_binding_set_override(struct byoc_binding *binding,
                                      size_t mesh_index,
                                      float multiplier,
                                      float offset,
                                      float min,
                                      float max);

// Mesh weights from coefficients (finite); unbound mesh weights keep their values.
// A success writes finite weights only.
byoc_status byoc_binding_apply(const struct byoc_binding *binding,
                               const float *coefficients,
                               size_t count,
                               float *weights,
                               size_t weights_len);

byoc_status byoc_clip_options_default(struct byoc_clip_options *out);

byoc_status byoc_ramp_default(struct byoc_ramp *out);

// An empty clip for the adapter's blendshapes; `options` NULL for the defaults.
byoc_status byoc_clip_new(const struct byoc_adapter *adapter,
                          const struct byoc_clip_options *options,
                          struct byoc_clip **out);

// A clip from one picture's result (`face`, its `count` = the adapter's outputs
// coefficients and, optionally, its `BYOC_FEATURE_LEN` features for feedback), shaped
// by `ramp` (NULL: the default; at most `BYOC_MAX_PICTURE_FRAMES` frames). The ramp is
// the clip's smoothing: `options->smoothing` is not applied (and the clip says none).
byoc_status byoc_clip_new_from_image(const struct byoc_adapter *adapter,
                                     const struct byoc_clip_options *options,
                                     const struct byoc_face *face,
                                     const float *coefficients,
                                     size_t count,
                                     const float *features,
                                     size_t features_len,
                                     const struct byoc_ramp *ramp,
                                     struct byoc_clip **out);

void byoc_clip_free(struct byoc_clip *clip);

// Appends a frame at `time` seconds (increasing). `face` NULL or not found: the frame
// holds the last estimate. `count` must be the clip's blendshape count. `features`
// (NULL / 0, or `BYOC_FEATURE_LEN` values) let adjustments on this frame become
// feedback samples.
byoc_status byoc_clip_push(struct byoc_clip *clip,
                           double time,
                           const struct byoc_face *face,
                           const float *coefficients,
                           size_t count,
                           const float *features,
                           size_t features_len);

byoc_status byoc_clip_frame_count(const struct byoc_clip *clip, size_t *out);

byoc_status byoc_clip_blendshape_count(const struct byoc_clip *clip, size_t *out);

byoc_status byoc_clip_name(const struct byoc_clip *clip,
                           size_t index,
                           char *buf,
                           size_t len,
                           size_t *needed);

// Index of a blendshape by name: exact, else case/separator-insensitive.
byoc_status byoc_clip_blendshape_index(const struct byoc_clip *clip, const char *name, size_t *out);

// Time of frame `index`, duration and mean frame rate (any may be NULL).
byoc_status byoc_clip_timing(const struct byoc_clip *clip,
                             size_t index,
                             double *time,
                             double *duration,
                             double *fps);

// Final coefficients and head rotation (x, y, z, w; may be NULL) at `time` seconds.
byoc_status byoc_clip_evaluate(const struct byoc_clip *clip,
                               double time,
                               float *coefficients,
                               size_t len,
                               float *rotation);

// Final coefficients and head rotation of frame `index`.
byoc_status byoc_clip_frame_values(const struct byoc_clip *clip,
                                   size_t index,
                                   float *coefficients,
                                   size_t len,
                                   float *rotation);

// The automatic (smoothed) estimate of frame `index`.
byoc_status byoc_clip_auto_values(const struct byoc_clip *clip,
                                  size_t index,
                                  float *coefficients,
                                  size_t len);

byoc_status byoc_clip_set_interpolation(struct byoc_clip *clip, uint32_t interp);

byoc_status byoc_clip_set_key_every(struct byoc_clip *clip, uint32_t key_every);

// Re-smooths every frame's automatic estimate with new settings.
byoc_status byoc_clip_set_smoothing(struct byoc_clip *clip, const struct byoc_smoothing *smoothing);

byoc_status byoc_clip_add_key(struct byoc_clip *clip, size_t frame);

byoc_status byoc_clip_remove_key(struct byoc_clip *clip, size_t frame);

// Sets blendshape `blendshape` of frame `frame` to `value` (in [0, 1]); the frame
// becomes a keyframe. With a feedback log (may be NULL) and known features, the
// frame's features and adjusted coefficients are appended to it (fsynced) before this
// returns; `logged` (may be NULL) gets 1 then. If the log write fails, the clip is
// left as it was.
byoc_status byoc_clip_adjust(struct byoc_clip *clip,
                             size_t frame,
                             size_t blendshape,
                             float value,
                             struct byoc_feedback *log,
                             uint32_t *logged);

// Reverts the last adjustment; `undone` (may be NULL) gets 0 when there was none.
// With the feedback log it went to (may be NULL), its sample is retracted there too.
byoc_status byoc_clip_undo(struct byoc_clip *clip, struct byoc_feedback *log, uint32_t *undone);

// The preference: mean adjustment delta per blendshape (0 where never adjusted).
byoc_status byoc_clip_preference(const struct byoc_clip *clip, float *out, size_t len);

// Adds the preference to every frame (clamped to [0, 1]); adjusted values stay.
byoc_status byoc_clip_apply_preference(struct byoc_clip *clip);

byoc_status byoc_clip_clear_preference(struct byoc_clip *clip);

// The frame diagram: one row per frame (`rows` holds at least the frame count).
byoc_status byoc_clip_diagram(const struct byoc_clip *clip,
                              struct byoc_diagram_row *rows,
                              size_t len);

// JSON results (re-importable with `byoc_clip_import_json`), written atomically.
byoc_status byoc_clip_export_json(const struct byoc_clip *clip, const char *path);

byoc_status byoc_clip_import_json(const char *path, struct byoc_clip **out);

// Live Link Face CSV (ARKit-named clips only).
byoc_status byoc_clip_export_live_link(const struct byoc_clip *clip, const char *path);

// A copy of the character's `.glb` at `out_path` with the clip as a glTF animation.
byoc_status byoc_clip_export_glb(const struct byoc_clip *clip,
                                 const char *character_glb,
                                 const char *out_path);

// Opens (or creates) a feedback log for the clip's blendshapes.
byoc_status byoc_feedback_open(const char *path,
                               const struct byoc_clip *clip,
                               struct byoc_feedback **out);

void byoc_feedback_free(struct byoc_feedback *log);

// A recording for `adapter`'s clips (a copy of the adapter is kept). `neutral` is a
// `BYOC_CLIP_NEUTRAL_*`; `neutral_frame` is read for `FRAME`, `stored` / `stored_len` for
// `STORED` (NULL / 0 otherwise). `options`: the clip's settings (NULL: the defaults,
// no smoothing). Refuses an adapter of another feature layout ("retrain").
byoc_status byoc_recording_new(const struct byoc_adapter *adapter,
                               uint32_t neutral,
                               uint32_t neutral_frame,
                               const float *stored,
                               size_t stored_len,
                               const struct byoc_clip_options *options,
                               struct byoc_recording **out);

void byoc_recording_free(struct byoc_recording *recording);

// Tracks `frame`, taken at `time` seconds (not before the previous frame), with
// `tracker`'s base model and appends it; `found` (may be NULL) gets 1 when it has a face.
// The tracker's tracking state follows the video; its neutral, adapter and smoothing are
// not used.
byoc_status byoc_recording_push(struct byoc_recording *recording,
                                struct byoc_tracker *tracker,
                                const struct byoc_frame *frame,
                                double time,
                                uint32_t *found);

// How many frames were pushed, and how many of them have a face (either may be NULL).
byoc_status byoc_recording_counts(const struct byoc_recording *recording,
                                  size_t *frames,
                                  size_t *faces);

// Makes the clip of the frames pushed (the recording stays usable). `picture` = 1: the
// recording is one picture, made into a 0 -> peak -> 0 clip shaped by `ramp` (NULL: the
// default); 0: `ramp` is not read.
byoc_status byoc_recording_finish(const struct byoc_recording *recording,
                                  uint32_t picture,
                                  const struct byoc_ramp *ramp,
                                  struct byoc_clip **out);

// Maps the clip's estimates through a performer's range (a file saved by
// `byoc_tracker_range_save` or `byoc range`, for the recording's adapter); `path` NULL
// clears it. A clip made with a range logs no fine-tuning feedback (its adjustments are
// of mapped values). A refused file changes nothing.
byoc_status byoc_recording_set_range(struct byoc_recording *recording, const char *path);

// Frames `first` .. `first + count - 1` (0-based, in push order) show the performer with a
// relaxed face turning their head (left, right, up, down, a tilt; a few seconds): they fit
// a head-turn calibration taken out of every frame's features, as the adapters' training
// renders have theirs taken out. `count` 0 clears it. The frames may be pushed later:
// they are checked when the clip is made, which fails with what is missing when they do
// not exist or fewer than 8 of them have a face.
byoc_status byoc_recording_set_head_turns(struct byoc_recording *recording,
                                          uint32_t first,
                                          uint32_t count);

// Defaults: 1 thread, video mode, One Euro smoothing, generic neutral.
byoc_status byoc_tracker_options_default(struct byoc_tracker_options *out);

// Opens the base model. `models_dir`: the folder with `models/` and `lib/` (NULL: the
// documented search, `BYOC_HOME` first); `ort_library`: an explicit ONNX Runtime
// library (NULL: next to this library, then the models folder's `lib/`);
// `options`: NULL for the defaults.
byoc_status byoc_tracker_new(const char *models_dir,
                             const char *ort_library,
                             const struct byoc_tracker_options *options,
                             struct byoc_tracker **out);

void byoc_tracker_free(struct byoc_tracker *tracker);

// Loads (a copy of) `adapter` into the tracker, replacing the previous one; NULL
// unloads. The tracker keeps its state; smoothing restarts.
byoc_status byoc_tracker_set_adapter(struct byoc_tracker *tracker,
                                     const struct byoc_adapter *adapter);

// How many coefficients `process` writes (the loaded adapter's outputs).
byoc_status byoc_tracker_output_count(const struct byoc_tracker *tracker, size_t *out);

// Processes one frame taken at `time` seconds (must not go backwards). `face` gets
// the result; when a face is found, `coefficients` (at least the output count) gets
// the adapter's coefficients, and `landmarks` (468 × xyz image pixels) and `features`
// (`BYOC_FEATURE_LEN` values) are filled when not NULL. Buffers are checked before any work and
// left untouched when no face is found.
byoc_status byoc_tracker_process(struct byoc_tracker *tracker,
                                 const struct byoc_frame *frame,
                                 double time,
                                 struct byoc_face *face,
                                 float *coefficients,
                                 size_t coefficients_len,
                                 float *landmarks,
                                 size_t landmarks_len,
                                 float *features,
                                 size_t features_len);

// Makes the last face seen the neutral (ask the user to relax first).
byoc_status byoc_tracker_calibrate(struct byoc_tracker *tracker);

// Back to the generic (or first-face) neutral and fresh tracking, for a new clip.
byoc_status byoc_tracker_reset(struct byoc_tracker *tracker);

// Copies the neutral face (`BYOC_NEUTRAL_LEN` values: its 468 points, then its 52
// blendshape scores) to persist it; `calibrated` (may be NULL)
// gets 1 when it came from the user's face.
byoc_status byoc_tracker_get_neutral(const struct byoc_tracker *tracker,
                                     float *out,
                                     size_t len,
                                     uint32_t *calibrated);

// Restores a neutral saved with `byoc_tracker_get_neutral`: `BYOC_NEUTRAL_LEN` finite
// values within ±1000 (a face is about 2 units wide).
byoc_status byoc_tracker_set_neutral(struct byoc_tracker *tracker,
                                     const float *neutral,
                                     size_t len);

// How many named expressions a calibration take can have (`byoc_range_expression`).
size_t byoc_range_expression_count(void);

// Copies expression `index`'s name (what `byoc_tracker_range_capture` takes) and the
// prompt to show the performer (UTF-8, NUL-terminated). `*_needed` (may be NULL) get the
// sizes they take; a NULL buffer of length 0 is skipped, so a host can read one of the
// two, or ask for both sizes.
byoc_status byoc_range_expression(size_t index,
                                  char *name,
                                  size_t name_len,
                                  size_t *name_needed,
                                  char *prompt,
                                  size_t prompt_len,
                                  size_t *prompt_needed);

// Starts a calibration take of the performer's range for the loaded adapter (dropping
// one in progress). Then, for frames of the relaxed face and of named expressions,
// process the frame and call `byoc_tracker_range_capture`; end with
// `byoc_tracker_range_finish`.
byoc_status byoc_tracker_range_begin(struct byoc_tracker *tracker);

// Adds the last frame processed (with a face, since the adapter and the neutral were set)
// to the take: `expression` NULL for the relaxed face (the neutral), else a name of `byoc_range_expression` made at `weight` in (0, 1] (1: as
// far as the performer can; ignored for the neutral).
byoc_status byoc_tracker_range_capture(struct byoc_tracker *tracker,
                                       const char *expression,
                                       float weight);

// Ends the take (it needs at least one neutral frame) and maps every coefficient through
// the range from the next frame on; `unread` (may be NULL) gets how many of the
// blendshapes the take's expressions name barely moved (their gain is left as it was).
// On failure the take is kept.
byoc_status byoc_tracker_range_finish(struct byoc_tracker *tracker, uint32_t *unread);

// Saves the tracker's range as JSON, atomically (`byoc range` and `byoc animate --range`
// read the same file).
byoc_status byoc_tracker_range_save(const struct byoc_tracker *tracker, const char *path);

// Loads a range saved before (it must be for the loaded adapter's blendshapes); `path`
// NULL clears it (coefficients as the adapter gives them). A refused file changes
// nothing.
byoc_status byoc_tracker_range_load(struct byoc_tracker *tracker, const char *path);

// `active` gets 1 when coefficients go through a range, `taking` 1 while a calibration
// take is in progress (either may be NULL).
byoc_status byoc_tracker_range_state(const struct byoc_tracker *tracker,
                                     uint32_t *active,
                                     uint32_t *taking);

// Starts a head-turn take (dropping one in progress): from the next frame on, every face
// `byoc_tracker_process` finds is kept while the performer holds a relaxed face and turns
// their head (left and right, up and down, a tilt) for a few seconds; end with
// `byoc_tracker_head_turns_finish`. Frames are read as before until then. What
// `byoc_recording_set_head_turns` does for a recording.
byoc_status byoc_tracker_head_turns_begin(struct byoc_tracker *tracker);

// Ends the take: its faces fit the head-turn calibration, taken out of every frame's
// features from the next frame on (and moved along when the neutral changes). `frames` (may
// be NULL) gets how many faces it was fitted from; `spread` (NULL, or 3 values) the
// spread (standard deviation, degrees) of yaw, pitch and roll over them: an axis turned
// by less than about a degree is left uncorrected. It needs at least 8 faces; a refused
// take is kept, and so is the calibration in use.
byoc_status byoc_tracker_head_turns_finish(struct byoc_tracker *tracker,
                                           uint32_t *frames,
                                           float *spread,
                                           size_t spread_len);

// Drops the head-turn calibration and a take in progress.
byoc_status byoc_tracker_head_turns_clear(struct byoc_tracker *tracker);

// Saves the head-turn calibration in use as JSON, atomically. It keeps the performer's face
// at rest itself, not against the neutral, so it loads against whichever neutral is in use
// then.
byoc_status byoc_tracker_head_turns_save(const struct byoc_tracker *tracker, const char *path);

// Uses a head-turn calibration saved before; `path` NULL clears it (as
// `byoc_tracker_head_turns_clear`). A refused file (damaged, of another feature layout)
// changes nothing.
byoc_status byoc_tracker_head_turns_load(struct byoc_tracker *tracker, const char *path);

// `active` gets 1 when a head-turn calibration is in use, `taking` 1 while a take is in
// progress, `frames` how many faces that take holds so far (0 without one; it stops
// growing at `BYOC_MAX_HEAD_TURN_FRAMES`). Any may be NULL.
byoc_status byoc_tracker_head_turns_state(const struct byoc_tracker *tracker,
                                          uint32_t *active,
                                          uint32_t *taking,
                                          uint32_t *frames);

#ifdef __cplusplus
}  // extern "C"
#endif  // __cplusplus

#endif  /* BYOC_H */
