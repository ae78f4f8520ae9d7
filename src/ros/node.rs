//! The live node: subscribes to images, runs the [`Pipeline`](crate::grouping::Pipeline) on
//! a worker thread, publishes contours, markers, particles, path and (optionally) a debug
//! image.
//!
//! The DDS side never waits for the pipeline: the receiving tasks (tokio) put each frame in a
//! one-frame slot, replacing (and counting as dropped) any frame the worker has not taken
//! yet, so the newest frame wins. SIGINT or SIGTERM stops the node cleanly.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Condvar, Mutex};
use std::time::Instant;

use futures::StreamExt;
use ros2_client::qos::{History, QosProfile, WhenFull};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, ParameterValue,
    Publisher, Subscription,
};

use super::names::{NameResolver, ParamSource, RosArgs, params_from_file};
use super::params::{NodeConfig, json_to_ros};
use super::stats::Stats;
use super::worker::{self, Outputs};
use crate::error::{Error, Result};
use crate::grouping::{NoObserver, Observer};
use crate::interfaces::{CompressedImage, Image, RosMessage};
use crate::model::{ShapeModel, build_builtin};

/// The node's name when no `__node` remap is given.
pub const DEFAULT_NODE_NAME: &str = "contour_grouping";

/// What the node is started with: its resolved names, configuration and models.
#[derive(Debug, Clone)]
pub struct NodeSetup {
    pub resolver: NameResolver,
    pub config: NodeConfig,
    pub models: Vec<ShapeModel>,
}

impl NodeSetup {
    /// Resolves `ros_args` (everything from `--ros-args` on) against `base`: node name and
    /// namespace, remaps, then `--params-file` and `-p` values in the order given; loads the
    /// models the configuration names.
    pub fn new(base: NodeConfig, ros_args: &[String]) -> Result<Self> {
        let args = RosArgs::parse(ros_args)?;
        let resolver = NameResolver::new(DEFAULT_NODE_NAME, "/", &args)?;
        let fqn = resolver.fully_qualified_node();
        let mut overrides = Vec::new();
        for src in &args.params {
            match src {
                ParamSource::Single(p) => overrides.push(p.clone()),
                ParamSource::File(path) => {
                    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
                    overrides.extend(params_from_file(&text, &path.display().to_string(), &fqn)?);
                }
            }
        }
        // `use_sim_time` belongs to every node (ros2-client keeps it); it is not ours.
        overrides.retain(|(name, _)| name != "use_sim_time");
        let config = base.with_overrides(&overrides)?;
        let models = load_models(&config)?;
        Ok(NodeSetup {
            resolver,
            config,
            models,
        })
    }
}

/// The models named by `config.node.models`: a built-in silhouette name or a model file.
pub fn load_models(config: &NodeConfig) -> Result<Vec<ShapeModel>> {
    config
        .node
        .models
        .iter()
        .map(|m| {
            let path = std::path::Path::new(m);
            if path.extension().is_some() || path.exists() {
                ShapeModel::load(path)
            } else {
                build_builtin(m, &config.engine.model)
            }
        })
        .collect()
}

/// The latest frame not yet taken by the worker.
pub(super) enum Frame {
    Raw(Image),
    Compressed(CompressedImage),
}

/// A one-frame mailbox: a newer frame replaces an untaken one.
#[derive(Default)]
pub(super) struct Slot {
    frame: Mutex<(Option<(Frame, Instant)>, bool)>,
    ready: Condvar,
}

impl Slot {
    /// Puts a frame; returns whether an untaken frame was replaced.
    fn put(&self, frame: Frame) -> bool {
        let mut g = self.frame.lock().unwrap_or_else(|e| e.into_inner());
        let replaced = g.0.replace((frame, Instant::now())).is_some();
        self.ready.notify_one();
        replaced
    }

    /// Waits for a frame; `None` once closed.
    pub(super) fn take(&self) -> Option<(Frame, Instant)> {
        let mut g = self.frame.lock().unwrap_or_else(|e| e.into_inner());
        loop {
            if g.1 {
                return None;
            }
            if let Some(f) = g.0.take() {
                return Some(f);
            }
            g = self.ready.wait(g).unwrap_or_else(|e| e.into_inner());
        }
    }

    fn close(&self) {
        self.frame.lock().unwrap_or_else(|e| e.into_inner()).1 = true;
        self.ready.notify_all();
    }
}

/// The configuration as parameter clients change it; `generation` counts accepted sets.
pub(super) struct Shared {
    pub(super) config: Mutex<NodeConfig>,
    pub(super) generation: AtomicU64,
}

fn ros_err(what: &str, e: impl std::fmt::Debug) -> Error {
    Error::input(what, format!("{e:?}"))
}

/// `ROS_DOMAIN_ID` (default 0).
fn domain_id() -> Result<u16> {
    match std::env::var("ROS_DOMAIN_ID") {
        Ok(v) if !v.trim().is_empty() => v
            .trim()
            .parse()
            .map_err(|_| Error::input("ROS_DOMAIN_ID", format!("`{v}` is not a domain id"))),
        _ => Ok(0),
    }
}

/// The node options: every parameter declared, sets validated against the whole
/// configuration and applied to `shared`.
fn node_options(shared: &Arc<Shared>) -> Result<NodeOptions> {
    let cfg = shared
        .config
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .clone();
    let mut options = NodeOptions::new().enable_rosout(true);
    for (name, v) in cfg.flat()? {
        let value = json_to_ros(&v).map_err(|e| Error::param(&name, e))?;
        options = options.declare_parameter(&name, value);
    }
    let check = Arc::clone(shared);
    let apply = Arc::clone(shared);
    let unchanged = |cfg: &NodeConfig, name: &str, value: &ParameterValue| {
        cfg.flat().ok().and_then(|flat| {
            flat.into_iter()
                .find(|(n, _)| n == name)
                .and_then(|(_, v)| json_to_ros(&v).ok())
        }) == Some(value.clone())
    };
    Ok(options
        .parameter_validator(Box::new(move |name, value| {
            let cfg = check.config.lock().unwrap_or_else(|e| e.into_inner());
            if unchanged(&cfg, name, value) {
                return Ok(());
            }
            cfg.with_ros(name, value).map(|_| ())
        }))
        .parameter_set_action(Box::new(move |name, value| {
            let mut cfg = apply.config.lock().unwrap_or_else(|e| e.into_inner());
            if unchanged(&cfg, name, value) {
                return Ok(());
            }
            *cfg = cfg.with_ros(name, value)?;
            apply.generation.fetch_add(1, Ordering::SeqCst);
            tracing::info!("parameter {name} set to {value:?}; applies from the next frame");
            Ok(())
        })))
}

/// Keep-last `depth`, volatile; reliable (a full history waits up to 100 ms) or best effort.
fn qos(reliable: bool, depth: usize) -> QosProfile {
    let q = QosProfile::subscription_default().history(History::KeepLast { depth });
    if reliable {
        q.reliability_reliable(WhenFull::DEFAULT)
    } else {
        q
    }
}

/// The topic `name` (resolved against the node's namespace) of message type `M`, with its
/// full name.
fn topic<M: RosMessage>(
    node: &mut Node,
    resolver: &NameResolver,
    name: &str,
    qos: &QosProfile,
) -> Result<(String, ros2_client::dds::rustdds::Topic)> {
    let full = resolver.resolve(name)?;
    let topic = node
        .create_topic(
            &Name::parse(&full).map_err(|e| ros_err(&full, e))?,
            MessageTypeName::new(M::PACKAGE, M::NAME),
            qos,
        )
        .map_err(|e| ros_err(&full, e))?;
    Ok((full, topic))
}

fn publisher<M: RosMessage>(
    node: &mut Node,
    resolver: &NameResolver,
    name: &str,
    qos: &QosProfile,
) -> Result<Publisher<M>> {
    let (full, topic) = topic::<M>(node, resolver, name, qos)?;
    tracing::info!("publishing {} on {full}", M::type_name());
    node.create_publisher(&topic, None)
        .map_err(|e| ros_err(&full, e))
}

fn subscription<M: RosMessage + 'static>(
    node: &mut Node,
    resolver: &NameResolver,
    name: &str,
    qos: &QosProfile,
) -> Result<(String, Subscription<M>)> {
    let (full, topic) = topic::<M>(node, resolver, name, qos)?;
    tracing::info!("subscribing to {} on {full}", M::type_name());
    let sub = node
        .create_subscription(&topic, None)
        .map_err(|e| ros_err(&full, e))?;
    Ok((full, sub))
}

/// Feeds a subscription's messages into the slot until the node stops.
async fn receive<M: RosMessage + 'static>(
    topic: String,
    sub: Subscription<M>,
    wrap: fn(M) -> Frame,
    slot: Arc<Slot>,
    stats: Arc<Stats>,
) {
    let stream = sub.async_stream();
    futures::pin_mut!(stream);
    while let Some(msg) = stream.next().await {
        stats.received.fetch_add(1, Ordering::Relaxed);
        match msg {
            Ok((m, _info)) => {
                if slot.put(wrap(m)) {
                    stats.dropped.fetch_add(1, Ordering::Relaxed);
                }
            }
            Err(e) => stats.error(&topic, &format!("undecodable message: {e:?}")),
        }
    }
}

/// Runs the node until SIGINT or SIGTERM.
pub fn run(setup: NodeSetup) -> Result<()> {
    run_observed(setup, NoObserver).map(drop)
}

/// [`run`] with `observer` seeing every processed frame (after its stamp is set from the
/// image header with [`Observer::set_stamp`]), e.g. a Rerun recording; the pipeline thread
/// owns it while the node runs, and it is handed back after a clean shutdown so that the
/// caller can flush it. The node's own observer (the particle cloud) and this one see the
/// frame through a [`Tee`](crate::grouping::observer::Tee).
pub fn run_observed<O: Observer + Send + 'static>(setup: NodeSetup, observer: O) -> Result<O> {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .map_err(|e| Error::input("tokio runtime", e))?;
    rt.block_on(serve(setup, observer))
}

async fn serve<O: Observer + Send + 'static>(setup: NodeSetup, mut observer: O) -> Result<O> {
    let NodeSetup {
        resolver,
        config,
        models,
    } = setup;
    let shared = Arc::new(Shared {
        config: Mutex::new(config.clone()),
        generation: AtomicU64::new(0),
    });
    let ctx = Context::with_options(ContextOptions::new().domain_id(domain_id()?))
        .map_err(|e| ros_err("DDS participant", e))?;
    let name =
        NodeName::new(&resolver.namespace, &resolver.node).map_err(|e| ros_err("node name", e))?;
    let mut node = ctx
        .new_node(name, node_options(&shared)?)
        .map_err(|e| ros_err("node", e))?;
    let spinner = node.spinner().map_err(|e| ros_err("node spinner", e))?;
    std::thread::Builder::new()
        .name("ros spinner".into())
        .spawn(move || {
            if let Err(e) = futures::executor::block_on(spinner.spin()) {
                tracing::error!("node spinner stopped: {e:?}");
            }
        })
        .map_err(|e| Error::input("spinner thread", e))?;

    let p = &config.node;
    let image_qos = qos(p.image_reliability == "reliable", 1);
    let out_qos = qos(true, usize::try_from(p.output_depth).unwrap_or(1));
    let outputs = Outputs {
        contours: publisher(&mut node, &resolver, "~/contours", &out_qos)?,
        markers: publisher(&mut node, &resolver, "~/markers", &out_qos)?,
        particles: publisher(&mut node, &resolver, "~/particles", &out_qos)?,
        path: publisher(&mut node, &resolver, "~/path", &out_qos)?,
        debug_image: publisher(&mut node, &resolver, "~/debug_image", &out_qos)?,
    };
    let slot = Arc::new(Slot::default());
    let stats = Arc::new(Stats::default());
    let (topic, sub) = subscription::<Image>(&mut node, &resolver, &p.image_topic, &image_qos)?;
    let mut tasks = vec![tokio::spawn(receive(
        topic,
        sub,
        Frame::Raw,
        Arc::clone(&slot),
        Arc::clone(&stats),
    ))];
    if p.use_compressed {
        let (topic, sub) =
            subscription::<CompressedImage>(&mut node, &resolver, &p.compressed_topic, &image_qos)?;
        tasks.push(tokio::spawn(receive(
            topic,
            sub,
            Frame::Compressed,
            Arc::clone(&slot),
            Arc::clone(&stats),
        )));
    }

    let stop = Arc::new(AtomicBool::new(false));
    let worker = {
        let (slot, stats, shared, stop) = (
            Arc::clone(&slot),
            Arc::clone(&stats),
            Arc::clone(&shared),
            Arc::clone(&stop),
        );
        std::thread::Builder::new()
            .name("pipeline".into())
            .spawn(move || {
                worker::run(
                    models,
                    outputs,
                    &slot,
                    &stats,
                    &shared,
                    &stop,
                    &mut observer,
                );
                observer
            })
            .map_err(|e| Error::input("pipeline thread", e))?
    };
    let period = std::time::Duration::from_secs_f64(config.node.stats_period_s);
    let reporter = {
        let stats = Arc::clone(&stats);
        tokio::spawn(async move {
            let mut tick = tokio::time::interval(period);
            tick.tick().await;
            loop {
                tick.tick().await;
                tracing::info!("{}", stats.summary(false));
            }
        })
    };
    tracing::info!("node {} up", resolver.fully_qualified_node());
    wait_for_signal().await?;

    tracing::info!("shutting down");
    stop.store(true, Ordering::SeqCst);
    slot.close();
    reporter.abort();
    for t in &tasks {
        t.abort();
    }
    let observer = tokio::task::spawn_blocking(move || worker.join())
        .await
        .map_err(|e| Error::input("pipeline thread", e))?
        .map_err(|_| Error::input("pipeline thread", "panicked"))?;
    tracing::info!("final counters: {}", stats.summary(true));
    node.stop_spinner();
    Ok(observer)
}

async fn wait_for_signal() -> Result<()> {
    use tokio::signal::unix::{SignalKind, signal};
    let mut term = signal(SignalKind::terminate()).map_err(|e| Error::input("SIGTERM", e))?;
    let mut int = signal(SignalKind::interrupt()).map_err(|e| Error::input("SIGINT", e))?;
    tokio::select! {
        _ = term.recv() => tracing::info!("SIGTERM"),
        _ = int.recv() => tracing::info!("SIGINT"),
    }
    Ok(())
}
