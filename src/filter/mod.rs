//! Sects. 3 and 6: the Rao-Blackwellized SIR particle filter that walks one model skeleton
//! path over the frame's center points.
//!
//! Each particle is a trajectory of center points (a node in the shared [`tree::Tree`]), its
//! own similarity frame ([`motion::Frame`]) and its log weight. One filter step, for each
//! particle: predict the next pose from the model path (motion model, [`motion`]); collect the
//! candidates `x_j` — center points with motion density above `α` — and their likelihood
//! `p(z | m, x_j) = C(c_{t−1}, x_j) M(x_j)` (eqs. 13-15); update the weight by eq. (6); draw
//! the next center through the Gaussian of eqs. (7)-(9) ([`proposal`]). Then normalise and
//! resample selectively when `N_eff < N/2` (eq. 10, [`resample`]).
//!
//! Departures, each for a stated reason:
//! - The walk starts at a model point `k0` inside the path (where the disk is large and the
//!   symmetry is well defined; a skeleton endpoint has radius ~0) and walks to the path's end,
//!   then from `k0` back to its start.
//! - A "gap" candidate with likelihood `miss_likelihood` is always offered: the particle moves
//!   to the predicted pose without a center, so partial contours (occlusion, faded edges) do
//!   not end the walk (the paper: "grouping of only parts of contours is possible").
//! - Eq. (6) sums `p(z | m, x_j)` times the motion density (the discrete form of eq. 5), so a
//!   candidate barely inside the `α` region counts less than one on the predicted point.

mod candidates;
pub mod motion;
pub mod proposal;
pub mod resample;
pub mod tree;

use rustc_hash::FxHashMap as HashMap;

use rand::Rng;

use crate::centers::{CenterIndex, CenterPoint};
use crate::model::ModelPath;
use crate::params::{FilterParams, SmoothnessParams};
use crate::segments::Segment;
use motion::{Frame, SimilarityFit};
use proposal::Candidate;
use tree::{TNode, Tree};

/// What one filter run sees: the frame's segments and center points, and the model path.
#[derive(Debug, Clone, Copy)]
pub struct Scene<'a> {
    pub segments: &'a [Segment],
    pub centers: &'a [CenterPoint],
    pub index: &'a CenterIndex,
}

/// Where a particle set starts: the model point `k0`, the center (if any) and pose it is
/// placed on, and its similarity frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    pub model_index: usize,
    pub center: Option<u32>,
    pub pose: [f64; 3],
    pub frame: Frame,
}

/// The best particle at the end of a run.
#[derive(Debug, Clone, PartialEq)]
pub struct Walk {
    /// Its trajectory in walking order (start first).
    pub nodes: Vec<TNode>,
    /// Its similarity fit of walked centers to model points.
    pub fit: SimilarityFit,
    /// Its frame at the end.
    pub frame: Frame,
    /// Mean over steps of the chosen candidate's likelihood (gaps count `miss_likelihood`).
    pub quality: f64,
    /// Steps that landed on a center point (the start included).
    pub real_steps: usize,
}

/// What all particles on one leaf share in one step: the motion mean and sigmas, the
/// candidates and the weight factor of eq. (6).
struct Step {
    mean: [f64; 3],
    sigma: [f64; 2],
    total: f64,
    /// `ln total`, the weight factor's log, taken once for all particles on the leaf.
    log_total: f64,
    /// Its candidates: `arena[cands.0..cands.1]` (one buffer for all leaves of a step).
    cands: (usize, usize),
    /// The Gaussian of eqs. (7)-(9) over them, fitted once for the leaf.
    proposal: Option<proposal::Proposal>,
}

/// One particle: a leaf of the trajectory tree, its weight and its walking state.
#[derive(Debug, Clone, Copy)]
struct Particle {
    node: u32,
    log_w: f64,
    pose: [f64; 3],
    last: Option<u32>,
    anchor: ([f64; 3], Option<u32>),
    fit: SimilarityFit,
    frame: Frame,
    quality: f64,
    real: u32,
}

/// Every particle's walk (poses, oldest first) with its normalised weight.
pub type Walks = Vec<(Vec<[f64; 3]>, f64)>;

/// Called after every step with the particles' walks (oldest first) and normalised weights;
/// built only when the observer asks (`want_walks`).
pub struct StepReport {
    pub step: usize,
    pub walks: Walks,
    pub n_eff: f64,
    pub candidates: usize,
    pub resampled: bool,
}

/// The order model points are visited in from `k0`: `(index, predecessor)` pairs, forward to
/// the end, then backward from `k0` to 0.
pub fn visiting_order(n: usize, k0: usize) -> Vec<(usize, usize)> {
    let mut order: Vec<(usize, usize)> = (k0 + 1..n).map(|m| (m, m - 1)).collect();
    order.extend((0..k0).rev().map(|m| (m, m + 1)));
    order
}

/// Parameters of one run.
#[derive(Debug, Clone, Copy)]
pub struct RunParams<'a> {
    pub filter: &'a FilterParams,
    pub smoothness: &'a SmoothnessParams,
    /// Mean radius `R̄` of the path (model pixels): unit of the motion and radius sigmas.
    pub r_mean: f64,
    /// Allowed scale range `[s_min, s_max]` (image pixels per model pixel).
    pub scale_range: [f64; 2],
}

/// Runs the particle filter along `path` from `start`; `report` gets every step when
/// `want_walks` (walk reconstruction costs `O(N t)` per step). Each step moves every
/// particle (`Stepper::advance`: eqs. 6 to 9), then normalises the weights and resamples
/// when `N_eff` falls below `resample_threshold · N` (`reweigh`: eq. 10). The walk of the
/// heaviest particle is the result (ties: the better mean likelihood).
pub fn run(
    scene: Scene<'_>,
    path: &ModelPath,
    start: Start,
    p: RunParams<'_>,
    rng: &mut impl Rng,
    want_walks: bool,
    report: &mut dyn FnMut(StepReport),
) -> Walk {
    let f = p.filter;
    let n = f.particles;
    let pts = &path.points;
    let k0 = start.model_index.min(pts.len() - 1);
    let mut tree = Tree::new();
    let mut particles = vec![initial(&mut tree, start, pts, k0, f); n];
    let order = visiting_order(pts.len(), k0);
    let mut stepper = Stepper {
        search: candidates::Search::new(scene, pts, k0, p),
        seed_frame: start.frame,
        cache: HashMap::default(),
        children: HashMap::default(),
        arena: Vec::new(),
    };
    for (t, &(m, pm)) in order.iter().enumerate() {
        let n_cands = stepper.advance(&mut particles, &mut tree, (m, pm), rng);
        let (walks, n_eff, resampled) = reweigh(&mut particles, &tree, f, rng, want_walks);
        report(StepReport {
            step: t,
            walks,
            n_eff,
            candidates: n_cands,
            resampled,
        });
    }
    let best = particles
        .iter()
        .max_by(|a, b| {
            a.log_w
                .total_cmp(&b.log_w)
                .then(a.quality.total_cmp(&b.quality))
        })
        .copied()
        .expect("at least one particle");
    let steps = order.len() + 1;
    Walk {
        nodes: tree.walk(best.node),
        fit: best.fit,
        frame: best.frame,
        quality: best.quality / steps as f64,
        real_steps: best.real as usize,
    }
}

/// The particle every one of the set starts as: on `start`'s center (or pose) at model
/// point `k0`, the root of `tree`, weight `1 / N`.
fn initial(
    tree: &mut Tree,
    start: Start,
    pts: &[crate::model::PathPoint],
    k0: usize,
    f: &FilterParams,
) -> Particle {
    let root = tree.push(TNode {
        center: start.center,
        pose: start.pose,
        model_index: k0 as u32,
        parent: None,
    });
    let mut fit = SimilarityFit::default();
    if start.center.is_some() {
        fit.add(
            [pts[k0].x, pts[k0].y],
            pts[k0].r,
            [start.pose[0], start.pose[1]],
            start.pose[2],
        );
    }
    Particle {
        node: root,
        log_w: -(f.particles as f64).ln(),
        pose: start.pose,
        last: start.center,
        anchor: (start.pose, start.center),
        fit,
        frame: start.frame,
        quality: if start.center.is_some() {
            1.0
        } else {
            f.miss_likelihood
        },
        real: start.center.is_some() as u32,
    }
}

/// One run's step machinery: what the steps read, and their buffers (cleared at each step,
/// allocated once).
struct Stepper<'a> {
    /// The candidate search, with what it reads: the scene, the model path, the parameters.
    search: candidates::Search<'a>,
    /// The start's frame: a particle's frame until its walk fixes one ([`refit`]).
    seed_frame: Frame,
    /// Each leaf's shared step.
    cache: HashMap<u32, Step>,
    /// The leaf each (leaf, drawn center) made.
    children: HashMap<(u32, Option<u32>), Particle>,
    /// The candidates of all leaves of the step.
    arena: Vec<Candidate>,
}

impl Stepper<'_> {
    /// Moves every particle to model point `m` (from `pm`): its weight times the candidates'
    /// total mass (eq. 6), its next center drawn through the proposal of eqs. (7)-(9), or
    /// the gap with probability `miss_likelihood / total`. Returns how many candidates the
    /// step weighed.
    fn advance(
        &mut self,
        particles: &mut [Particle],
        tree: &mut Tree,
        (m, pm): (usize, usize),
        rng: &mut impl Rng,
    ) -> usize {
        let (f, pts, p) = (self.search.p.filter, self.search.pts, self.search.p);
        let mut n_cands = 0;
        // Particles on one leaf have one state (copies made by resampling): they share
        // their candidates, and copies that draw the same next center share the new leaf,
        // so the work per step follows the number of distinct hypotheses, not N.
        self.cache.clear();
        self.children.clear();
        self.arena.clear();
        for part in particles.iter_mut() {
            let leaf = part.node;
            let st = self.cache.entry(leaf).or_insert_with(|| {
                let pred = self.search.candidates((m, pm), &*part);
                let cands = &self.search.cands;
                let mass: f64 = cands.iter().map(Candidate::mass).sum();
                n_cands += cands.len();
                let at = self.arena.len();
                self.arena.extend_from_slice(cands);
                let total = mass + f.miss_likelihood;
                Step {
                    mean: pred.mean,
                    sigma: [pred.sigma_xy, pred.sigma_r],
                    total,
                    log_total: total.ln(),
                    cands: (at, self.arena.len()),
                    proposal: proposal::Proposal::fit(cands, 1.0),
                }
            });
            let sc = &self.arena[st.cands.0..st.cands.1];
            part.log_w += st.log_total;
            let pick = if rng.random::<f64>() * st.total < f.miss_likelihood {
                None
            } else {
                st.proposal.and_then(|g| g.draw(sc, st.sigma, rng))
            };
            let (center, pose, lik) = match pick {
                Some(i) => (sc[i].center, sc[i].xyr, sc[i].likelihood),
                None => (None, st.mean, f.miss_likelihood),
            };
            if let Some(child) = self.children.get(&(leaf, center)) {
                *part = Particle {
                    log_w: part.log_w,
                    ..*child
                };
                continue;
            }
            part.node = tree.push(TNode {
                center,
                pose,
                model_index: m as u32,
                parent: Some(leaf),
            });
            part.pose = pose;
            part.quality += lik;
            if center.is_some() {
                part.last = center;
                part.real += 1;
                part.fit
                    .add([pts[m].x, pts[m].y], pts[m].r, [pose[0], pose[1]], pose[2]);
                part.frame = refit(&part.fit, self.seed_frame, p, f);
            }
            self.children.insert((leaf, center), *part);
        }
        n_cands
    }
}

/// Normalises the particles' weights and resamples them (systematic, weights reset to
/// `1 / N`) when `N_eff` (eq. 10) is below `resample_threshold · N`. Returns the walks
/// and normalised weights before resampling (when `want_walks`), `N_eff` and whether it
/// resampled.
fn reweigh(
    particles: &mut Vec<Particle>,
    tree: &Tree,
    f: &FilterParams,
    rng: &mut impl Rng,
    want_walks: bool,
) -> (Walks, f64, bool) {
    let n = particles.len();
    let mut log_w: Vec<f64> = particles.iter().map(|q| q.log_w).collect();
    let w = resample::normalise(&mut log_w);
    for (q, lw) in particles.iter_mut().zip(&log_w) {
        q.log_w = *lw;
    }
    let ne = resample::n_eff(&w);
    let walks = if want_walks {
        particles
            .iter()
            .zip(&w)
            .map(|(q, wi)| (tree.walk(q.node).iter().map(|nd| nd.pose).collect(), *wi))
            .collect()
    } else {
        Vec::new()
    };
    let resampled = ne < f.resample_threshold * n as f64;
    if resampled {
        let idx = resample::systematic(&w, n, rng);
        let old = particles.clone();
        let u = -(n as f64).ln();
        *particles = idx
            .into_iter()
            .map(|i| Particle { log_w: u, ..old[i] })
            .collect();
    }
    (walks, ne, resampled)
}

/// A particle's frame re-estimated from its walk: Procrustes rotation (clamped to
/// `±max_rotation`) once the walked model points spread over a radius, scale from the
/// radii and the positions (geometric mean), clamped to the scale range.
fn refit(fit: &SimilarityFit, seed: Frame, p: RunParams<'_>, f: &FilterParams) -> Frame {
    let max_rot = f.max_rotation_deg.to_radians();
    let rs = fit.radius_scale().unwrap_or(seed.scale);
    let (scale, theta) = match fit.solve(p.r_mean) {
        Some((s, th, _)) if fit.count() >= 3 => ((s * rs).sqrt(), th.clamp(-max_rot, max_rot)),
        _ => (rs, seed.theta),
    };
    Frame {
        scale: scale.clamp(p.scale_range[0], p.scale_range[1]),
        theta,
    }
}
