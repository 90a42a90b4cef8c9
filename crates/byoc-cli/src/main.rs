//! The `byoc` command line: the same work as the plugin, without Unity.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod adapt;
mod error;
mod input;
mod animate;
mod bench;
mod character;
mod dataset;
mod experiments;
mod faces;
mod transfer;
mod progress;
mod range;
mod reference;
mod track;

pub use error::{Error, Result};

#[derive(Parser)]
#[command(name = "byoc", version, about = "Facial animation for the characters you bring")]
struct Cli {
    /// Provisioned model folder (default: $BYOC_HOME, beside the program, or .cache/byoc)
    #[arg(long, global = true)]
    home: Option<PathBuf>,
    /// ONNX Runtime library (default: $BYOC_ORT_LIB, beside the program, or <home>/lib)
    #[arg(long, global = true)]
    ort_lib: Option<PathBuf>,
    /// ONNX Runtime intra-op threads per model
    #[arg(long, global = true, default_value_t = 1)]
    threads: usize,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Track faces in images, folders of frames or videos; one JSON object per frame
    Track(track::Args),
    /// Sample characters, topology, contact sheets
    #[command(subcommand)]
    Character(character::Command),
    /// Render a scripted performance of an ARKit-named character to PNG frames
    Perform(character::PerformArgs),
    /// Render a character with blendshape weights and a head pose to PNG
    Render(character::RenderArgs),
    /// Generate an adapter's training data: render, track, store features and labels
    Dataset(dataset::Args),
    /// Read one face's dataset under another character's blendshapes, by what each does to the face
    Retarget(dataset::RetargetArgs),
    /// Sampling rules
    #[command(subcommand)]
    Rules(dataset::RulesCommand),
    /// Drive a character from faces in pictures or video: previews and coefficients
    Animate(animate::Args),
    /// A performer's range from a calibration take (their neutral and named expressions)
    Range(range::Args),
    /// Make an adapter for a character: dataset, training, test
    Adapt(adapt::AdaptArgs),
    /// Build the face library: other faces' renders every adapter also trains on
    Faces(faces::Args),
    /// Train an adapter on an existing dataset
    Train(adapt::TrainArgs),
    /// Simulate a user's consistent preference, fine-tune, and measure before and after
    SimulateFeedback(adapt::SimulateArgs),
    /// Fine-tune an adapter on a feedback log of user adjustments
    Finetune(adapt::FinetuneArgs),
    /// Test an adapter on a dataset, or on a real person's captured take beside MediaPipe FaceLandmarker
    Eval(adapt::EvalArgs),
    /// Blendshape coefficients by name for images, folders or videos
    Predict(adapt::PredictArgs),
    /// Time our tracker against MediaPipe's face mesh; landmark parity; peak memory
    Bench(bench::Args),
    /// Repeat the paper's adapter experiments on the sample characters (docs/experiments.md)
    Experiments(experiments::Args),
    /// Cross-face transfer: adapters of each character tested on every other one's renders
    Transfer(transfer::Args),
    /// Time adapter inference per frame
    BenchAdapter(adapt::BenchAdapterArgs),
    /// Build the reference face (crates/byoc-core/assets/reference_face.json) from frontal neutral photos
    Reference(reference::Args),
}

pub struct Common {
    pub home: Option<PathBuf>,
    pub ort_lib: Option<PathBuf>,
    pub threads: usize,
}

impl Common {
    /// One video-mode tracker per core (at most 4): datasets run the base model on all of
    /// them beside the renderer.
    pub fn dataset_trackers(&self) -> crate::Result<Vec<byoc_core::face::tracker::FaceTracker>> {
        let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1).clamp(1, 4);
        (0..cores).map(|_| byoc_core::face::tracker::FaceTracker::open(self.home.as_deref(), self.tracker_options(byoc_core::face::tracker::Mode::Video, 1))).collect::<byoc_core::Result<_>>().map_err(Into::into)
    }

    pub fn tracker_options(&self, mode: byoc_core::face::tracker::Mode, max_faces: usize) -> byoc_core::face::tracker::TrackerOptions {
        byoc_core::face::tracker::TrackerOptions {
            mode,
            max_faces,
            session: byoc_core::onnx::model::SessionOptions { intra_threads: self.threads, spinning: false },
            ort_library: self.ort_lib.clone(),
            ..Default::default()
        }
    }
}

fn main() -> ExitCode {
    // Like other command-line tools, end quietly when the reader of our output goes
    // away (`byoc ... | head -1`): Rust ignores SIGPIPE, so a write to a closed pipe
    // would fail and print a panic instead.
    #[cfg(unix)]
    // SAFETY: restores the default action of one signal before any thread is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    let common = Common { home: cli.home, ort_lib: cli.ort_lib, threads: cli.threads };
    let result = match cli.command {
        Command::Track(a) => track::run(&common, a),
        Command::Reference(a) => reference::run(&common, a),
        Command::Bench(a) => bench::run(&common, a),
        Command::BenchAdapter(a) => adapt::bench_adapter(a),
        Command::Experiments(a) => experiments::run(&common, a),
        Command::Transfer(a) => transfer::run(&common, a),
        Command::Character(c) => character::run(&common, c),
        Command::Render(a) => character::render(a),
        Command::Perform(a) => character::perform(a),
        Command::Dataset(a) => dataset::run(&common, a),
        Command::Adapt(a) => adapt::adapt(&common, a),
        Command::Faces(a) => faces::run(&common, a),
        Command::Animate(a) => animate::run(&common, a),
        Command::Range(a) => range::run(&common, a),
        Command::Eval(a) => adapt::eval(&common, a),
        Command::SimulateFeedback(a) => adapt::simulate(a),
        Command::Finetune(a) => adapt::finetune(a),
        Command::Train(a) => adapt::train_cmd(a),
        Command::Predict(a) => adapt::predict(&common, a),
        Command::Rules(c) => dataset::rules(c),
        Command::Retarget(a) => dataset::retarget(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("byoc: error: {e}");
            ExitCode::FAILURE
        }
    }
}
