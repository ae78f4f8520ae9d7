//! `--rerun-save`, `--rerun-connect`, `--rerun-spawn`: the Rerun timeline of a run, shared by
//! `detect`, `replay` and `node`. Off by default, and then the observer is
//! [`NoObserver`](contour_grouping::grouping::NoObserver): free.
//!
//! The flags exist in every build so the subcommands need no `cfg`; a build without the
//! `viz` feature refuses them with a clear error.
//!
//! Usage in a subcommand:
//! ```ignore
//! let mut viz = args.rerun.start("detect", &name)?;
//! viz.observer().set_stamp(header_ns); // optional, per frame
//! let result = pipeline.run(input, viz.observer())?; // or &mut Tee(&mut other, viz.observer())
//! viz.finish()?;
//! // or hand the whole session to a thread: `let viz = ros::run_observed(setup, viz)?;`
//! ```

use std::path::PathBuf;

use contour_grouping::Detection;
use contour_grouping::grouping::{NoObserver, Observer, StepView};
use contour_grouping::segments::Segment;
use image::GrayImage;

/// Where to send the Rerun recording of the run (any combination; none = no logging).
#[derive(Debug, Clone, Default, clap::Args)]
pub struct RerunArgs {
    /// Save a Rerun recording (image, edges, segments, center points, every particle-filter
    /// step, results) to this .rrd file; open it with `rerun FILE.rrd`.
    #[arg(long, value_name = "FILE.rrd")]
    pub rerun_save: Option<PathBuf>,
    /// Stream the recording to a running Rerun viewer or server (gRPC proxy URL).
    #[arg(
        long,
        value_name = "URL",
        num_args = 0..=1,
        default_missing_value = DEFAULT_URL,
    )]
    pub rerun_connect: Option<String>,
    /// Start a Rerun viewer (the `rerun` executable on PATH) and stream to it.
    #[arg(long)]
    pub rerun_spawn: bool,
}

/// The viewer's default gRPC proxy address (`rerun::DEFAULT_CONNECT_URL`).
const DEFAULT_URL: &str = "rerun+http://127.0.0.1:9876/proxy";

impl RerunArgs {
    /// Whether any Rerun flag was given.
    pub fn enabled(&self) -> bool {
        self.rerun_save.is_some() || self.rerun_connect.is_some() || self.rerun_spawn
    }

    /// Opens the recording `name` (shown in the viewer) of subcommand `command` on the
    /// requested sinks; without flags, a session that logs nothing.
    pub fn start(&self, command: &str, name: &str) -> anyhow::Result<Session> {
        if !self.enabled() {
            return Ok(Session::off());
        }
        imp::start(self, command, name)
    }
}

/// The observer of one run (one recording, however many frames), or none.
pub struct Session {
    #[cfg(feature = "viz")]
    observer: Option<contour_grouping::viz::RerunObserver>,
    off: NoObserver,
}

impl std::fmt::Debug for Session {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Session")
            .field("enabled", &self.enabled())
            .finish()
    }
}

impl Session {
    fn off() -> Self {
        Session {
            #[cfg(feature = "viz")]
            observer: None,
            off: NoObserver,
        }
    }

    /// Whether this session logs anything.
    pub fn enabled(&self) -> bool {
        #[cfg(feature = "viz")]
        return self.observer.is_some();
        #[cfg(not(feature = "viz"))]
        false
    }

    /// The observer to pass to `Pipeline::run` (`Send`, for a worker thread).
    pub fn observer(&mut self) -> &mut (dyn Observer + Send) {
        #[cfg(feature = "viz")]
        if let Some(obs) = self.observer.as_mut() {
            return obs;
        }
        &mut self.off
    }

    /// Flushes the recording and reports the first logging error; call once, at the end.
    pub fn finish(self) -> anyhow::Result<()> {
        #[cfg(feature = "viz")]
        if let Some(obs) = self.observer {
            let (frames, steps) = (obs.frames_logged(), obs.steps_logged());
            obs.finish()?;
            tracing::info!("rerun: recorded {frames} frames, {steps} filter steps");
        }
        Ok(())
    }
}

/// The library's observer pair, re-exported for the subcommands (`detect`'s preview and the
/// Rerun session).
pub use contour_grouping::grouping::observer::Tee;

/// The session is itself an observer (its recording's, or none), so a subcommand can hand
/// it by value to a thread that owns it, e.g. the node's pipeline worker, and get it back
/// to [`Session::finish`].
impl Observer for Session {
    fn set_stamp(&mut self, nanos_since_epoch: i64) {
        self.observer().set_stamp(nanos_since_epoch);
    }
    fn frame(
        &mut self,
        width: u32,
        height: u32,
        image: Option<&GrayImage>,
        colour: Option<&image::RgbImage>,
    ) {
        self.observer().frame(width, height, image, colour);
    }
    fn edges(&mut self, edges: &GrayImage) {
        self.observer().edges(edges);
    }
    fn segments(&mut self, segments: &[Segment]) {
        self.observer().segments(segments);
    }
    fn centers(&mut self, centers: &[[f64; 3]]) {
        self.observer().centers(centers);
    }
    fn placed_path(&mut self, model: &str, path: usize, start: usize, points: &[[f64; 3]]) {
        self.observer().placed_path(model, path, start, points);
    }
    fn wants_particles(&self) -> bool {
        #[cfg(feature = "viz")]
        if let Some(obs) = &self.observer {
            return obs.wants_particles();
        }
        self.off.wants_particles()
    }
    fn step(&mut self, step: &StepView<'_>) {
        self.observer().step(step);
    }
    fn detections(&mut self, detections: &[Detection]) {
        self.observer().detections(detections);
    }
}

#[cfg(feature = "viz")]
mod imp {
    use ::rerun::sink::{FileSink, GrpcSink, LogSink};
    use anyhow::Context as _;

    use super::{RerunArgs, Session};

    /// The Rerun application id of every recording of this program.
    const APPLICATION_ID: &str = "contour_grouping";

    pub fn start(args: &RerunArgs, command: &str, name: &str) -> anyhow::Result<Session> {
        let mut sinks: Vec<Box<dyn LogSink>> = Vec::new();
        if let Some(path) = &args.rerun_save {
            let sink = FileSink::new(path)
                .with_context(|| format!("--rerun-save: cannot write {}", path.display()))?;
            sinks.push(Box::new(sink));
        }
        if let Some(url) = &args.rerun_connect {
            sinks.push(Box::new(grpc(url, "--rerun-connect")?));
        }
        if args.rerun_spawn {
            let opts = ::rerun::SpawnOptions::default();
            let spawned = ::rerun::spawn(&opts).context(
                "--rerun-spawn: could not start the `rerun` viewer (is it on PATH? \
                 `pip install rerun-sdk==0.36.3` provides it)",
            )?;
            let url = format!("rerun+http://127.0.0.1:{}/proxy", spawned.port);
            sinks.push(Box::new(grpc(&url, "--rerun-spawn")?));
        }
        let rec = ::rerun::RecordingStreamBuilder::new(APPLICATION_ID)
            .recording_name(format!("{command} {name}"))
            .set_sinks(sinks)
            .context("opening the Rerun recording")?;
        Ok(Session {
            observer: Some(contour_grouping::viz::RerunObserver::new(rec)),
            off: contour_grouping::grouping::NoObserver,
        })
    }

    fn grpc(url: &str, flag: &str) -> anyhow::Result<GrpcSink> {
        let uri = url.parse().with_context(|| {
            format!("{flag}: `{url}` is not a Rerun gRPC proxy URL (rerun+http://HOST:PORT/proxy)")
        })?;
        Ok(GrpcSink::new(uri))
    }
}

#[cfg(not(feature = "viz"))]
mod imp {
    use super::{RerunArgs, Session};

    pub fn start(_: &RerunArgs, _: &str, _: &str) -> anyhow::Result<Session> {
        anyhow::bail!(
            "this build has no Rerun support: rebuild with the `viz` feature to use \
             --rerun-save, --rerun-connect or --rerun-spawn"
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn no_flags_is_off_and_free() {
        let mut s = RerunArgs::default().start("detect", "x").unwrap();
        assert!(!s.enabled());
        let obs = s.observer();
        obs.set_stamp(5);
        assert!(!obs.wants_particles(), "off costs nothing");
        s.finish().unwrap();
    }

    #[cfg(feature = "viz")]
    #[test]
    fn a_bad_connect_url_is_named() {
        let args = RerunArgs {
            rerun_connect: Some("ftp://nowhere".into()),
            ..RerunArgs::default()
        };
        let err = args.start("detect", "x").unwrap_err().to_string();
        assert!(
            err.contains("--rerun-connect") && err.contains("ftp://nowhere"),
            "{err}"
        );
    }

    #[cfg(feature = "viz")]
    #[test]
    fn the_default_url_is_rerun_s() {
        assert_eq!(DEFAULT_URL, ::rerun::DEFAULT_CONNECT_URL);
    }

    #[cfg(not(feature = "viz"))]
    #[test]
    fn flags_without_viz_are_refused() {
        let args = RerunArgs {
            rerun_spawn: true,
            ..RerunArgs::default()
        };
        let err = args.start("detect", "x").unwrap_err().to_string();
        assert!(err.contains("viz"), "{err}");
    }
}
