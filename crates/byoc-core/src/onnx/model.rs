//! Opening an ONNX model as an `ort` session and checking that its tensors are the ones
//! the code around it expects, so a wrong or corrupt file fails at load with a message
//! instead of producing garbage later.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use ort::session::builder::GraphOptimizationLevel;
use ort::session::Session;

use crate::error::{Error, Result};

/// Threading of one session. On a 2-core laptop the host (Unity) competes for cores, so
/// the default is one intra-op thread without spinning.
#[derive(Clone, Copy, Debug)]
pub struct SessionOptions {
    pub intra_threads: usize,
    pub spinning: bool,
}

impl Default for SessionOptions {
    fn default() -> Self {
        SessionOptions { intra_threads: 1, spinning: false }
    }
}

/// A tensor the model must have: name and exact shape.
pub struct TensorSpec {
    pub name: &'static str,
    pub shape: &'static [i64],
}

pub fn open_session(
    env: &ort::environment::Environment,
    path: &Path,
    inputs: &[TensorSpec],
    outputs: &[TensorSpec],
    options: SessionOptions,
) -> Result<Session> {
    let model_err = |message: String| Error::Model { path: path.to_path_buf(), message };
    if !path.is_file() {
        return Err(model_err("file not found (run `make models`)".into()));
    }
    if options.intra_threads == 0 || options.intra_threads > 64 {
        return Err(Error::invalid(format!("intra_threads must be 1..=64, got {}", options.intra_threads)));
    }
    let built = catch_unwind(AssertUnwindSafe(|| -> std::result::Result<Session, String> {
        let s = Session::builder(env)
            .map_err(|e| e.to_string())?
            .with_optimization_level(GraphOptimizationLevel::All)
            .map_err(|e| e.to_string())?
            .with_intra_threads(options.intra_threads)
            .map_err(|e| e.to_string())?
            .with_intra_op_spinning(options.spinning)
            .map_err(|e| e.to_string())?
            .with_inter_threads(1)
            .map_err(|e| e.to_string())?
            .commit_from_file(path)
            .map_err(|e| e.to_string())?;
        Ok(s)
    }));
    let session = match built {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => return Err(model_err(format!("cannot load: {e}"))),
        Err(_) => return Err(model_err("ONNX Runtime panicked while loading the model".into())),
    };
    check_tensors(path, "input", session.inputs().iter().map(|o| (o.name(), o.dtype())), inputs)?;
    check_tensors(path, "output", session.outputs().iter().map(|o| (o.name(), o.dtype())), outputs)?;
    Ok(session)
}

fn check_tensors<'a>(
    path: &Path,
    kind: &str,
    got: impl Iterator<Item = (&'a str, &'a ort::value::ValueType)>,
    want: &[TensorSpec],
) -> Result<()> {
    let got: Vec<(String, Option<Vec<i64>>)> = got
        .map(|(n, t)| (n.to_string(), t.tensor_shape().map(|s| s.iter().copied().collect())))
        .collect();
    let describe = |v: &[(String, Option<Vec<i64>>)]| {
        v.iter().map(|(n, s)| format!("{n} {s:?}")).collect::<Vec<_>>().join(", ")
    };
    let ok = got.len() == want.len()
        && want.iter().all(|w| got.iter().any(|(n, s)| n == w.name && s.as_deref() == Some(w.shape)));
    if !ok {
        let want_s: Vec<(String, Option<Vec<i64>>)> =
            want.iter().map(|w| (w.name.to_string(), Some(w.shape.to_vec()))).collect();
        return Err(Error::Model {
            path: path.to_path_buf(),
            message: format!(
                "wrong {kind} tensors: has [{}], expected [{}]",
                describe(&got),
                describe(&want_s)
            ),
        });
    }
    Ok(())
}
