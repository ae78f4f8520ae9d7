//! Synthetic scenes the whole test suite relies on: the project's own silhouettes placed into
//! cluttered, noisy images, with the true outline, mask and bounding box.

mod clutter;
mod object;
pub mod scene;
pub mod shapes;

pub use scene::{Placement, Scene, SceneSpec, Truth, render, render_shapes, sequence};
pub use shapes::Shape;

use std::path::Path;

use crate::error::{Error, Result};

/// Writes `image.png`, `mask.png`, `outline.png`, `mask.<i>.png` per object and `truth.json`
/// into `dir` (created if missing). With `prefix`, file names start with it (`frame_0003_`).
pub fn write_scene(scene: &Scene, dir: &Path, prefix: &str) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let save = |img: &image::GrayImage, name: &str| -> Result<()> {
        let path = dir.join(format!("{prefix}{name}"));
        img.save(&path)
            .map_err(|e| Error::image(path.display().to_string(), e))
    };
    save(&scene.image, "image.png")?;
    save(&scene.mask(), "mask.png")?;
    save(&scene.outline(), "outline.png")?;
    for (i, m) in scene.masks.iter().enumerate() {
        save(m, &format!("mask.{i}.png"))?;
    }
    let path = dir.join(format!("{prefix}truth.json"));
    let json = serde_json::to_string_pretty(&scene.truth)
        .map_err(|e| Error::input("truth", e.to_string()))?;
    std::fs::write(&path, json).map_err(|e| Error::io(&path, e))
}
