//! `byoc dataset` and `byoc rules suggest`.

use std::path::PathBuf;

use byoc_core::synth::character;
use byoc_core::synth::dataset::{self, Spec};
use byoc_core::synth::sampling::{self, Rules, Sampler};
use serde_json::json;

/// What a dataset is made of; shared by `byoc dataset` and `byoc adapt`.
#[derive(clap::Args)]
pub struct DataArgs {
    #[arg(long)]
    pub character: PathBuf,
    /// Which blendshapes: arkit | vrm | raw | a JSON list of names | a topology JSON file
    #[arg(long)]
    pub topology: Option<character::TopologyChoice>,
    #[arg(long, default_value_t = 10000)]
    pub n: usize,
    /// Train,validation,test sizes (default 80/10/10)
    #[arg(long)]
    pub split: Option<String>,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// default | paper | uniform:MAX | khot:K:LO:HI | sparse:MEAN_ACTIVE | expressions[:DENSE] | expressions-by-motion[:DENSE]
    #[arg(long, default_value = "default")]
    pub sampler: String,
    /// Rules JSON (conflicts, symmetry, groups, ranges)
    #[arg(long)]
    pub rules: Option<PathBuf>,
    /// Render size in pixels
    #[arg(long, default_value_t = Spec::new(1, 1).size)]
    pub size: u32,
    /// Render without head, light and background variation
    #[arg(long)]
    pub no_augment: bool,
    /// Scale the head-rotation jitter (default ±12° yaw, ±8° pitch, ±8° roll)
    #[arg(long, default_value_t = 1.0)]
    pub augment_scale: f32,
    /// Identity augmentation: every 25 samples share a random warp of the head, up to this
    /// relative change (0: off)
    #[arg(long, default_value_t = Spec::new(1, 1).identity_warp)]
    pub identity_warp: f32,
    /// How far the camera's rendition of each render varies: tone curve, noise, blur (0:
    /// off, the default; 1: gamma e^±0.4, contrast ±35%, brightness ±12%, noise up to 6
    /// steps, half blurred; README, "The camera's look")
    #[arg(long, default_value_t = Spec::new(1, 1).augment.look)]
    pub look: f32,
}

impl DataArgs {
    pub fn spec(&self) -> crate::Result<Spec> {
        let mut spec = Spec::new(self.n, self.seed);
        if let Some(s) = &self.split {
            let v: Vec<usize> = s.split(',').map(|x| x.trim().parse()).collect::<Result<_, _>>().map_err(|_| crate::Error::invalid("--split takes TRAIN,VAL,TEST"))?;
            if v.len() != 3 {
                return Err(crate::Error::invalid("--split takes TRAIN,VAL,TEST"));
            }
            spec.split = [v[0], v[1], v[2]];
        }
        spec.sampler = Sampler::parse(&self.sampler)?;
        if let Some(r) = &self.rules {
            spec.rules = Rules::load(r)?;
        }
        spec.size = self.size;
        if self.no_augment {
            spec.augment = dataset::Augment::none();
        }
        if !(self.augment_scale >= 0.0 && self.augment_scale.is_finite()) {
            return Err(crate::Error::invalid("--augment-scale must be a number >= 0"));
        }
        spec.augment.yaw *= self.augment_scale;
        spec.augment.pitch *= self.augment_scale;
        spec.augment.roll *= self.augment_scale;
        spec.identity_warp = self.identity_warp;
        if !self.no_augment {
            spec.augment.look = self.look;
        }
        Ok(spec)
    }

    /// The spec for character `c`: without a rules file, blendshapes that are not
    /// expressions (`sampling::non_expression`) are left out, and said so.
    pub fn spec_for(&self, c: &character::Character) -> crate::Result<Spec> {
        let mut spec = self.spec()?;
        if self.rules.is_none() {
            spec.rules.left_out = sampling::suggest(&c.topology()).left_out;
            for (n, why) in &spec.rules.left_out {
                eprintln!("left out {n}: {why}");
            }
        }
        Ok(spec)
    }

    pub fn character(&self) -> crate::Result<character::Character> {
        Ok(character::load_with(&self.character, self.topology.as_ref())?)
    }
}

#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    data: DataArgs,
    #[arg(long)]
    out: PathBuf,
    /// Print one JSON object with the figures as the last line
    #[arg(long)]
    json: bool,
}

pub fn run(common: &crate::Common, a: Args) -> crate::Result<()> {
    let c = a.data.character()?;
    let spec = a.data.spec_for(&c)?;
    let cores = std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1);
    let render_one = dataset::render_throughput(&c, &spec, 300.min(spec.n), 1)?;
    let render_all = dataset::render_throughput(&c, &spec, 600.min(spec.n.max(2)), cores)?;
    let mut trackers = common.dataset_trackers()?;
    let pb = crate::progress::bar(spec.n, "dataset");
    let d = dataset::generate_with(&c, &mut trackers, &spec, |done, _| pb.set_position(done as u64))?;
    pb.finish_and_clear();
    d.save(&a.out)?;
    let m = &d.manifest;
    println!("dataset: {} samples of {} ({} blendshapes) in {}", m.n, c.name, m.topology.len(), a.out.display());
    println!("  presence rate    {:.2}%  (samples the landmark model read: the ones used)", m.presence_rate * 100.0);
    println!(
        "  detection rate   {:.2}%  (renders where the detector alone finds the face; it checked {} of {})",
        m.detection_rate * 100.0,
        m.detector_checked.unwrap_or(m.n),
        m.n
    );
    println!("  total            {:.1} s ({:.0} samples/s, render + base model)", m.seconds, m.renders_per_s);
    println!("  renderer alone   {:.0} renders/s at {}x{} on {cores} threads ({:.0} on one)", render_all, spec.size, spec.size, render_one);
    println!("  {}{}", m.sides().summary(&m.topology), if m.mirror.is_none() { " (by name: the landmarks could not be pinned to the mesh)" } else { "" });
    if let Some(e) = m.expressions_summary() {
        println!("  {e}");
    }
    if a.json {
        println!(
            "{}",
            json!({"n": m.n, "detection_rate": m.detection_rate, "detector_checked": m.detector_checked.unwrap_or(m.n), "presence_rate": m.presence_rate, "seconds": m.seconds, "samples_per_s": m.renders_per_s, "renders_per_s": render_all, "renders_per_s_one_thread": render_one, "threads": cores, "size": spec.size, "blendshapes": m.topology.len(), "mirror": m.mirror})
        );
    }
    Ok(())
}

#[derive(clap::Subcommand)]
pub enum RulesCommand {
    /// Propose conflict and symmetry rules from a character's blendshape names
    Suggest {
        character: PathBuf,
        #[arg(long)]
        topology: Option<character::TopologyChoice>,
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

pub fn rules(cmd: RulesCommand) -> crate::Result<()> {
    match cmd {
        RulesCommand::Suggest { character: path, topology, out } => {
            let c = character::load_with(&path, topology.as_ref())?;
            let r = sampling::suggest(&c.topology());
            for (n, why) in &r.left_out {
                eprintln!("left out {n}: {why}");
            }
            let text = serde_json::to_string_pretty(&r).expect("rules serialise");
            match out {
                Some(p) => {
                    byoc_core::util::fsutil::write_atomic(&p, text.as_bytes())?;
                    eprintln!("wrote {} ({} conflicts, {} symmetric pairs)", p.display(), r.conflicts.len(), r.symmetry.len());
                }
                None => println!("{text}"),
            }
        }
    }
    Ok(())
}

/// Where the two faces share blendshape names, the reading by motion scored against them:
/// a check of the map that does not depend on it (between two ARKit faces it should come
/// close to the names). None when they share none.
fn against_shared_names(face: &dataset::Dataset, read: &dataset::Dataset) -> Option<(usize, byoc_core::adapter::metrics::Scores)> {
    use byoc_core::anim::binding::normalize;
    let theirs: Vec<String> = read.manifest.topology.iter().map(|n| normalize(n)).collect();
    let pairs: Vec<(usize, usize)> = face.manifest.topology.iter().enumerate().filter_map(|(i, n)| theirs.iter().position(|t| *t == normalize(n)).map(|j| (i, j))).collect();
    if pairs.is_empty() {
        return None;
    }
    let n = face.manifest.n;
    let pick = |d: &dataset::Dataset, col: fn(&(usize, usize)) -> usize| ndarray::Array2::from_shape_fn((n, pairs.len()), |(r, c)| d.label_row(r)[col(&pairs[c])]);
    let (labels, pred) = (pick(face, |p| p.0), pick(read, |p| p.1));
    let mean = labels.mean_axis(ndarray::Axis(0))?;
    let names: Vec<String> = pairs.iter().map(|p| face.manifest.topology[p.0].clone()).collect();
    Some((pairs.len(), byoc_core::adapter::metrics::score(pred.view(), labels.view(), mean.view(), &names)))
}

/// `byoc retarget`: one face's dataset read under another character's blendshapes.
#[derive(clap::Args)]
pub struct RetargetArgs {
    /// The face's dataset (its labels are read by what each blendshape does to the face)
    #[arg(long)]
    pub dataset: PathBuf,
    /// A dataset of the character whose blendshapes to read it under
    #[arg(long)]
    pub to: PathBuf,
    /// Where to write the dataset with the new labels
    #[arg(long)]
    pub out: PathBuf,
    /// What the two are compared by: mesh (each pinned landmark's motion at full weight,
    /// recorded by `byoc dataset`) | renders (the same as the base model reads it,
    /// estimated from the renders: what a host's dataset has)
    #[arg(long, default_value = "mesh", value_parser = crate::adapt::parse_basis)]
    pub by: byoc_core::synth::library::Basis,
    #[arg(long)]
    pub json: bool,
}

pub fn retarget(a: RetargetArgs) -> crate::Result<()> {
    use byoc_core::synth::{library, retarget::Retarget};
    let (d, own) = (dataset::Dataset::load(&a.dataset)?, dataset::Dataset::load(&a.to)?);
    let unmeasured = |p: &PathBuf| match a.by {
        library::Basis::Mesh => crate::Error::invalid(format!("{} records no blendshape motions (made before they were measured, or by a host): make it again with `byoc dataset`, or compare by --by renders", p.display())),
        library::Basis::Renders => crate::Error::invalid(format!("{}: too few renders with a face found to tell what its blendshapes do", p.display())),
    };
    let from = a.by.motions(&d).ok_or_else(|| unmeasured(&a.dataset))?;
    let to = a.by.motions(&own).ok_or_else(|| unmeasured(&a.to))?;
    let map = Retarget::between(&from, &to);
    let out = library::retarget_with(&d, &own, &map);
    out.save(&a.out)?;
    let by_name = against_shared_names(&d, &out);
    // what each of the face's blendshapes becomes: its largest weights at full strength
    let names = &own.manifest.topology;
    // (the face's blendshape, the share of its motion shown, what it becomes)
    type Row = (String, f32, Vec<(String, f32)>);
    let rows: Vec<Row> = d
        .manifest
        .topology
        .iter()
        .enumerate()
        .map(|(f, name)| {
            let mut y = vec![0.0; d.n_outputs()];
            y[f] = 1.0;
            let w = map.map(&y);
            let mut top: Vec<(String, f32)> = w.iter().enumerate().filter(|(_, &x)| x >= 0.05).map(|(i, &x)| (names[i].clone(), x)).collect();
            top.sort_by(|a, b| b.1.total_cmp(&a.1));
            top.truncate(3);
            (name.clone(), map.shown()[f], top)
        })
        .collect();
    if a.json {
        let rows: Vec<_> = rows.iter().map(|(n, s, t)| json!({"blendshape": n, "shown": s, "becomes": t.iter().map(|(n, w)| json!({"blendshape": n, "weight": w})).collect::<Vec<_>>()})).collect();
        let by_name = by_name.map(|(k, m)| json!({"blendshapes": k, "mae": m.mae, "zero_mae": m.zero_mae, "ratio": m.ratio, "mean_r": m.mean_r, "key_r": m.key_r}));
        println!("{}", json!({"dataset": a.out.display().to_string(), "from": d.manifest.character, "to": own.manifest.character, "unused": map.usable().iter().filter(|&&u| !u).count(), "blendshapes": rows, "by_name": by_name}));
        return Ok(());
    }
    println!("{} read under {}'s {} blendshapes ({} move no landmark and are never used): {}", d.manifest.character, own.manifest.character, names.len(), map.usable().iter().filter(|&&u| !u).count(), a.out.display());
    if let Some((k, m)) = &by_name {
        println!("  against the {k} blendshape names both have: {}", m.summary());
    }
    for (n, s, t) in rows {
        let becomes: Vec<String> = t.iter().map(|(n, w)| format!("{n} {w:.2}")).collect();
        println!("  {n:<22} shown {:>3.0}%  -> {}", s * 100.0, if becomes.is_empty() { "nothing".to_string() } else { becomes.join(", ") });
    }
    Ok(())
}
