//! The skeleton of a binary shape, pruned by discrete curve evolution (Bai, Latecki, Liu, PAMI
//! 2007) and cut into endpoint-to-endpoint paths: the shape model of Adluru et al. 2007,
//! Sects. 1 and 7.
//!
//! Pipeline: largest part, small holes filled -> border tracing ([`contour`]) -> DCE of the
//! outer border, convex vertices partition it ([`dce`]) -> Euclidean feature transform to the
//! border pixels ([`distance`]) -> pixels whose generating points lie on different segments,
//! thinned ([`prune`]) -> graph ([`graph`]) -> ligatures removed, paths chosen ([`paths`]).

pub mod contour;
pub mod dce;
pub mod distance;
pub mod drawing;
pub mod graph;
pub mod paths;
pub mod preview;
pub mod prune;

use image::GrayImage;

use crate::error::{Error, Result};
use crate::params::ModelParams;
use contour::{Borders, Px};
use distance::FeatureTransform;
use graph::Graph;
use paths::Route;

/// Most endpoint-to-endpoint paths enumerated (only skeletons with many loops reach it).
const MAX_ROUTES: usize = 20_000;

/// A pruned skeleton and everything needed to turn it into a model or draw it.
#[derive(Debug, Clone)]
pub struct Skeleton {
    /// The working grid: the shape's bounding box plus a one-pixel empty margin.
    pub width: usize,
    pub height: usize,
    /// Input pixel of the working grid's `(0, 0)` (may be -1: the margin).
    pub offset: (i64, i64),
    pub inside: Vec<bool>,
    pub borders: Borders,
    /// Convex vertices of the evolved outer border (pixels of the working grid).
    pub dce_convex: Vec<Px>,
    /// All vertices of the evolved outer border.
    pub dce_vertices: Vec<Px>,
    /// Feature transform to the border pixels.
    pub ft: FeatureTransform,
    /// The one-pixel skeleton after DCE pruning, before ligatures are removed.
    pub raw: Vec<bool>,
    /// The final one-pixel skeleton.
    pub grid: Vec<bool>,
    pub graph: Graph,
    /// Kept paths, main first, each directed (see [`direct`]).
    pub routes: Vec<Route>,
    /// What was done to the input.
    pub notes: Vec<String>,
}

impl Skeleton {
    /// Maps a working-grid pixel position to model coordinates: origin at the top-left corner
    /// of the shape's bounding box, pixel centers at half-integers.
    pub fn to_model(&self, p: [f64; 2]) -> [f64; 2] {
        [p[0] - 0.5, p[1] - 0.5]
    }

    /// Width and height of the shape's bounding box (pixels).
    pub fn bbox_size(&self) -> (f64, f64) {
        ((self.width - 2) as f64, (self.height - 2) as f64)
    }
}

fn shape_err(what: &str, reason: impl Into<String>) -> Error {
    Error::Shape {
        what: what.to_string(),
        reason: reason.into(),
    }
}

/// Checks a mask (nonzero = inside) for the ways it can be unusable.
fn check_mask(mask: &GrayImage, what: &str) -> Result<()> {
    let (w, h) = mask.dimensions();
    if w == 0 || h == 0 {
        return Err(shape_err(what, "the mask has no pixels"));
    }
    let inside = mask.pixels().filter(|p| p.0[0] > 0).count();
    if inside == 0 {
        return Err(shape_err(what, "the mask is empty (no nonzero pixel)"));
    }
    if inside == (w * h) as usize {
        return Err(shape_err(
            what,
            "every pixel of the mask is inside: there is no background",
        ));
    }
    let on = |x: u32, y: u32| mask.get_pixel(x, y).0[0] > 0;
    let top = (0..w).any(|x| on(x, 0));
    let bottom = (0..w).any(|x| on(x, h - 1));
    let left = (0..h).any(|y| on(0, y));
    let right = (0..h).any(|y| on(w - 1, y));
    if top && bottom && left && right {
        return Err(shape_err(
            what,
            "the shape touches all four image borders: it is not a separated silhouette \
             (inverted mask, or background not removed?)",
        ));
    }
    Ok(())
}

/// The shape's largest part cropped to its bounding box plus a one-pixel margin.
fn crop(part: &GrayImage) -> (GrayImage, (i64, i64)) {
    let (mut x0, mut y0, mut x1, mut y1) = (u32::MAX, u32::MAX, 0, 0);
    for (x, y, p) in part.enumerate_pixels() {
        if p.0[0] > 0 {
            x0 = x0.min(x);
            y0 = y0.min(y);
            x1 = x1.max(x);
            y1 = y1.max(y);
        }
    }
    let (cw, ch) = (x1 - x0 + 3, y1 - y0 + 3);
    let out = GrayImage::from_fn(cw, ch, |x, y| {
        let (sx, sy) = (x as i64 + x0 as i64 - 1, y as i64 + y0 as i64 - 1);
        if sx < x0 as i64 || sy < y0 as i64 || sx > x1 as i64 || sy > y1 as i64 {
            image::Luma([0])
        } else {
            *part.get_pixel(sx as u32, sy as u32)
        }
    });
    (out, (x0 as i64 - 1, y0 as i64 - 1))
}

/// Segment label of every border pixel: outer-border arcs between consecutive convex DCE
/// vertices, then one label per hole. Also flags the border pixels that the border passes
/// more than once with different labels (one pixel wide parts: skeleton by themselves).
fn segment_labels(
    b: &Borders,
    convex_idx: &[usize],
    w: usize,
    h: usize,
) -> (Vec<Option<u32>>, Vec<bool>) {
    let mut labels: Vec<Option<u32>> = vec![None; w * h];
    let mut multi = vec![false; w * h];
    let mut set = |k: usize, l: u32| {
        if labels[k].is_some_and(|old| old != l) {
            multi[k] = true;
        }
        labels[k] = Some(l);
    };
    let m = convex_idx.len();
    let n = b.outer.len();
    for (i, p) in b.outer.iter().enumerate() {
        // Arc j covers [v_j, v_{j+1}); indices before v_0 belong to the last arc.
        let j = convex_idx.partition_point(|&v| v <= i);
        let seg = if j == 0 { m.saturating_sub(1) } else { j - 1 };
        set(p.1 as usize * w + p.0 as usize, seg as u32);
    }
    debug_assert!(n > 0);
    for (k, hole) in b.holes.iter().enumerate() {
        for p in hole {
            set(p.1 as usize * w + p.0 as usize, (m + k) as u32);
        }
    }
    (labels, multi)
}

/// Fails when one inscribed disk covers nearly the whole shape (a disk-like shape: its
/// skeleton collapses to a point, there is no path to walk).
fn check_degenerate(
    inside: &[bool],
    ft: &FeatureTransform,
    fraction: f64,
    what: &str,
) -> Result<()> {
    let w = ft.width;
    let (best, _) = (0..inside.len())
        .filter(|&i| inside[i])
        .map(|i| (i, ft.dist2[i]))
        .max_by_key(|&(i, d)| (d, std::cmp::Reverse(i)))
        .expect("the shape is not empty");
    let (cx, cy) = ((best % w) as f64, (best / w) as f64);
    let r = ft.dist(best % w, best / w) + 0.5;
    let area = inside.iter().filter(|&&b| b).count();
    let covered = (0..inside.len())
        .filter(|&i| inside[i])
        .filter(|&i| ((i % w) as f64 - cx).hypot((i / w) as f64 - cy) <= r)
        .count();
    let share = covered as f64 / area as f64;
    if r < 1.5 || share >= fraction {
        return Err(shape_err(
            what,
            format!(
                "degenerate: the skeleton collapses to a point — the largest inscribed disk \
                 (radius {r:.1} px) covers {:.0}% of the shape (model.degenerate_disk_fraction \
                 = {fraction}); a disk-like or tiny shape has no skeleton path",
                100.0 * share
            ),
        ));
    }
    Ok(())
}

/// Orients a route to start at its end point lower in the image (larger y; then smaller x):
/// upright objects are walked bottom to top (bottle: bottom to neck).
pub fn direct(graph: &Graph, route: &Route) -> Route {
    let key = |n: usize| {
        let p = graph.nodes[n].pixels[0];
        (std::cmp::Reverse(p / graph.w), p % graph.w)
    };
    if key(route.from) <= key(route.to) {
        return route.clone();
    }
    Route {
        steps: route.steps.iter().rev().map(|&(b, r)| (b, !r)).collect(),
        from: route.to,
        to: route.from,
        length: route.length,
    }
}

/// Computes the pruned skeleton of `mask` (nonzero = inside) and its kept paths.
pub fn skeletonize(mask: &GrayImage, what: &str, p: &ModelParams) -> Result<Skeleton> {
    check_mask(mask, what)?;
    let mut notes = Vec::new();
    let (work, offset) = clean(mask, p, &mut notes);
    let (w, h) = (work.width() as usize, work.height() as usize);
    let inside: Vec<bool> = work.pixels().map(|q| q.0[0] > 0).collect();
    let borders = contour::trace(&work).ok_or_else(|| shape_err(what, "no border found"))?;
    let mut is_border = vec![false; w * h];
    for q in borders.outer.iter().chain(borders.holes.iter().flatten()) {
        is_border[q.1 as usize * w + q.0 as usize] = true;
    }
    let ft = distance::feature_transform(&is_border, w, h);
    check_degenerate(&inside, &ft, p.degenerate_disk_fraction, what)?;
    let evolved = evolve_border(&borders, p, what)?;
    let convex_idx = evolved.convex_vertices();
    let (labels, multi) = segment_labels(&borders, &convex_idx, w, h);
    let mut grid = prune::mark(&inside, &ft, &labels);
    for (g, m) in grid.iter_mut().zip(&multi) {
        *g |= *m;
    }
    prune::fill_gaps(&mut grid, &inside, &is_border, w, h);
    // Branches end at their convex vertices (Bai et al. 2007, Sect. 3): thinning keeps them.
    let mut anchors = vec![false; w * h];
    for &i in &convex_idx {
        let v = borders.outer[i];
        let k = v.1 as usize * w + v.0 as usize;
        grid[k] = true;
        anchors[k] = true;
    }
    prune::thin(&mut grid, w, h, &ft, prune::Keep::Anchors(&anchors));
    let raw = grid.clone();
    let graph = without_ligatures(&mut grid, &mut anchors, &inside, &ft, (w, h), p);
    let routes = chosen_routes(&graph, what)?;
    Ok(Skeleton {
        width: w,
        height: h,
        offset,
        inside,
        dce_convex: convex_idx.iter().map(|&i| borders.outer[i]).collect(),
        dce_vertices: evolved.vertices.iter().map(|&i| borders.outer[i]).collect(),
        borders,
        ft,
        raw,
        grid,
        graph,
        routes,
        notes,
    })
}

/// The shape to skeletonize: the mask's largest part, its small holes filled, cropped to its
/// box; and the input pixel of the crop's `(0, 0)`. What was changed goes to `notes`.
fn clean(mask: &GrayImage, p: &ModelParams, notes: &mut Vec<String>) -> (GrayImage, (i64, i64)) {
    // Work on the bounding box of the nonzero pixels only.
    let (pre, pre_offset) = crop(mask);
    let (part, dropped) = contour::largest_part(&pre);
    if !dropped.is_empty() {
        notes.push(format!(
            "kept the largest of {} parts; dropped parts of {dropped:?} pixels",
            dropped.len() + 1
        ));
    }
    let (mut work, offset) = crop(&part);
    let offset = (offset.0 + pre_offset.0, offset.1 + pre_offset.1);
    let area = work.pixels().filter(|q| q.0[0] > 0).count();
    let min_hole = (p.hole_min_fraction * area as f64).ceil() as usize;
    let (filled, kept) = contour::fill_small_holes(&mut work, min_hole);
    if !filled.is_empty() {
        notes.push(format!("filled small holes of {filled:?} pixels"));
    }
    if !kept.is_empty() {
        notes.push(format!("kept holes of {kept:?} pixels"));
    }
    (work, offset)
}

/// Discrete curve evolution of the outer border (Bai et al. 2007, Sect. 2); an error when it
/// leaves fewer than two convex vertices and no hole (no skeleton branch to keep).
fn evolve_border(borders: &Borders, p: &ModelParams, what: &str) -> Result<dce::Evolved> {
    let poly: Vec<[f64; 2]> = borders
        .outer
        .iter()
        .map(|q| [q.0 as f64, q.1 as f64])
        .collect();
    let evolved = dce::evolve(
        &poly,
        dce::DceStop {
            max_vertices: p.dce_vertices,
            min_relevance: p.dce_min_relevance,
        },
    );
    let convex = evolved.convex_vertices().len();
    if convex < 2 && borders.holes.is_empty() {
        return Err(shape_err(
            what,
            format!(
                "degenerate: discrete curve evolution left {convex} convex vertex, a skeleton needs two"
            ),
        ));
    }
    Ok(evolved)
}

/// Removes ligatures from the thinned `grid` until none is left, thinning the stubs they
/// leave at the junctions; the graph of what remains.
fn without_ligatures(
    grid: &mut [bool],
    anchors: &mut [bool],
    inside: &[bool],
    ft: &FeatureTransform,
    (w, h): (usize, usize),
    p: &ModelParams,
) -> Graph {
    let mut graph = graph::build(grid, w, h);
    loop {
        let removed = paths::remove_ligatures(
            grid,
            anchors,
            inside,
            ft,
            &graph,
            paths::LigatureTest {
                ratio: p.ligature_ratio,
                area: p.ligature_area,
                share: p.ligature_share,
            },
        );
        if removed == 0 {
            return graph;
        }
        // Stubs left at the junctions are spurs now: thinning eats them.
        prune::thin(grid, w, h, ft, prune::Keep::Anchors(anchors));
        graph = graph::build(grid, w, h);
    }
}

/// The kept endpoint-to-endpoint paths of the pruned skeleton, main first, each directed.
fn chosen_routes(graph: &Graph, what: &str) -> Result<Vec<Route>> {
    let all = paths::enumerate(graph, MAX_ROUTES);
    if all.is_empty() {
        return Err(shape_err(
            what,
            format!(
                "degenerate: the pruned skeleton has {} end point(s), a path needs two",
                graph.ends().len()
            ),
        ));
    }
    Ok(paths::select(graph, &all)
        .into_iter()
        .map(|i| direct(graph, &all[i]))
        .collect())
}
