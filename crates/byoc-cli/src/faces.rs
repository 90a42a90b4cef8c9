//! `byoc faces`: builds the face library (`byoc_core::synth::library`) that `byoc adapt`
//! trains every adapter on beside its character's own renders.

use std::path::PathBuf;

use byoc_core::synth::{character, dataset, library};

#[derive(clap::Args)]
pub struct Args {
    /// Characters whose faces join the library (e.g. faces made with `byoc character
    /// make` from portraits); each is rendered and read under its blendshapes' names
    #[arg(required = true, num_args = 1..)]
    characters: Vec<PathBuf>,
    /// Which blendshapes of every character (see `byoc dataset --help`)
    #[arg(long)]
    topology: Option<character::TopologyChoice>,
    /// The library folder (default: <home>/faces, where `byoc adapt` looks)
    #[arg(long)]
    out: Option<PathBuf>,
    /// Renders of each face
    #[arg(long, default_value_t = library::ENTRY_SAMPLES)]
    n: usize,
    /// Render a face again even when its entry is up to date
    #[arg(long)]
    force: bool,
}

/// Where `byoc adapt` looks for the library unless told otherwise.
pub fn default_dir(common: &crate::Common) -> crate::Result<PathBuf> {
    Ok(byoc_core::onnx::runtime::find_home(common.home.as_deref())?.join("faces"))
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let dir = match &a.out {
        Some(d) => d.clone(),
        None => default_dir(common)?,
    };
    // every face is loaded before anything is rendered: a bad one fails first
    let faces: Vec<character::Character> = a.characters.iter().map(|p| character::load_with(p, a.topology.as_ref())).collect::<byoc_core::Result<_>>()?;
    let mut trackers = None;
    for (c, path) in faces.iter().zip(&a.characters) {
        let mut spec = library::entry_spec(&c.name, a.n);
        spec.rules.left_out = byoc_core::synth::sampling::suggest(&c.topology()).left_out;
        let entry = dir.join(&c.name);
        let source = library::source_fingerprint(path)?;
        // an entry is current when this build would make it again from this very file
        let current = dataset::Dataset::load(&entry).map(|d| d.manifest.made_like(&spec, &c.topology()) && d.manifest.source.as_ref() == Some(&source) && d.manifest.motions).unwrap_or(false);
        if current && !a.force {
            println!("faces: {} is up to date in {}", c.name, entry.display());
            continue;
        }
        if trackers.is_none() {
            trackers = Some(common.dataset_trackers()?);
        }
        let pb = crate::progress::bar(spec.n, &c.name);
        let mut d = dataset::generate_with(c, trackers.as_mut().expect("opened above"), &spec, |done, _| pb.set_position(done as u64))?;
        d.manifest.source = Some(source);
        pb.finish_and_clear();
        let saved = library::save_entry(&dir, &d)?;
        println!("faces: {} ({} blendshapes, {} renders, read {:.1}%) -> {}", c.name, c.blendshapes.len(), d.manifest.n, d.manifest.presence_rate * 100.0, saved.display());
    }
    Ok(())
}
