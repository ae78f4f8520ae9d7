//! `contour_grouping synth`: synthetic scenes with their ground truth.

use std::path::PathBuf;

use anyhow::bail;
use contour_grouping::synth::{self, Placement, SceneSpec};
use rand::SeedableRng;

use super::common::numbers;

/// Arguments of `synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// An object: `SHAPE` (random placement) or `SHAPE:X,Y,HEIGHT[,ROT_DEG]` (pixels,
    /// degrees). Shapes: bottle, mug, swan, apple. Repeatable.
    #[arg(long = "object", required = true, value_name = "SPEC")]
    objects: Vec<String>,
    /// Output folder.
    #[arg(short, long)]
    out: PathBuf,
    #[arg(long, default_value_t = 320)]
    width: u32,
    #[arg(long, default_value_t = 240)]
    height: u32,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Random line segments behind the objects.
    #[arg(long, default_value_t = 25)]
    clutter_lines: usize,
    /// Random line segments over the objects (distractors between the symmetric sides).
    #[arg(long, default_value_t = 0)]
    distractors: usize,
    /// Random filled shapes behind the objects.
    #[arg(long, default_value_t = 4)]
    clutter_shapes: usize,
    /// Pixel noise standard deviation (gray levels).
    #[arg(long, default_value_t = 4.0)]
    noise: f64,
    /// Gaussian blur (pixels).
    #[arg(long, default_value_t = 0.7)]
    blur: f32,
    /// Fraction of each outline whose edge is faded away (0..1).
    #[arg(long, default_value_t = 0.0)]
    gap: f64,
    /// Fraction of each object's box hidden by an occluder (0..1).
    #[arg(long, default_value_t = 0.0)]
    occlusion: f64,
    /// Frames to write; more than one writes `frame_NNNN_*` files of a moving object.
    #[arg(long, default_value_t = 1)]
    frames: usize,
    /// Motion per frame `DX,DY` (pixels) for sequences.
    #[arg(long, default_value = "2,0", value_name = "DX,DY")]
    velocity: String,
}

fn placement(
    spec: &str,
    w: u32,
    h: u32,
    rng: &mut rand_chacha::ChaCha8Rng,
) -> anyhow::Result<Placement> {
    let (shape, rest) = spec.split_once(':').unwrap_or((spec, ""));
    if synth::Shape::builtin(shape).is_none() {
        bail!(
            "--object {spec}: unknown shape `{shape}` (built-in: {})",
            synth::Shape::BUILTIN.join(", ")
        );
    }
    if rest.is_empty() {
        return Ok(synth::scene::random_placement(shape, w, h, rng));
    }
    let v = numbers(rest, &format!("--object {spec}"))?;
    if !(3..=4).contains(&v.len()) || v[2] <= 0.0 {
        bail!("--object {spec}: expected SHAPE:X,Y,HEIGHT[,ROT_DEG] with HEIGHT > 0");
    }
    Ok(Placement {
        shape: shape.to_string(),
        center: [v[0], v[1]],
        height: v[2],
        rotation: v.get(3).copied().unwrap_or(0.0).to_radians(),
    })
}

/// Renders and writes the scene (or sequence).
pub fn run(args: SynthArgs) -> anyhow::Result<()> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(args.seed ^ 0x5eed);
    let objects = args
        .objects
        .iter()
        .map(|o| placement(o, args.width, args.height, &mut rng))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let spec = SceneSpec {
        width: args.width,
        height: args.height,
        objects,
        clutter_lines: args.clutter_lines,
        distractor_lines: args.distractors,
        clutter_shapes: args.clutter_shapes,
        noise_sigma: args.noise,
        blur_sigma: args.blur,
        outline_gap: args.gap,
        occlusion: args.occlusion,
        seed: args.seed,
        ..SceneSpec::default()
    };
    if args.frames <= 1 {
        let scene = synth::render(&spec)?;
        synth::write_scene(&scene, &args.out, "")?;
    } else {
        let v = numbers(&args.velocity, "--velocity")?;
        if v.len() != 2 {
            bail!("--velocity: expected DX,DY");
        }
        for (i, scene) in synth::sequence(&spec, args.frames, [v[0], v[1]])?
            .iter()
            .enumerate()
        {
            synth::write_scene(scene, &args.out, &format!("frame_{i:04}_"))?;
        }
    }
    outln!(
        "wrote {} frame(s) to {}",
        args.frames.max(1),
        args.out.display()
    );
    Ok(())
}
