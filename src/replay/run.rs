//! The replay loop: read the bag, run the [`Pipeline`] on every image, record the results.
//!
//! Three kinds of thread share the work: one reads the bag, `jobs` workers decode images and
//! run the pipeline, and the caller's thread writes. The reader sends every item, in bag
//! order, through one bounded queue to the writer; an image item carries a one-shot receiver
//! that its worker fills. The writer takes items in order and waits on each image's result,
//! so the output stays in bag order while the workers run ahead, and memory is bounded by the
//! queue length, not by the bag.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use super::messages::{self, FrameOutput, FrameSettings, ResultTopics};
use super::reader::{BagReader, ChannelInfo, Event, RawMessage, survey};
use super::rosbag2::bag_files;
use super::writer::{BagWriter, Layout, Recorded};
use crate::error::{Error, Result};
use crate::grouping::{Observer, Pipeline};

/// Items in flight per worker: enough to keep every worker busy while the writer catches up.
const QUEUE_PER_JOB: usize = 4;

/// What to replay and how.
#[derive(Debug, Clone)]
pub struct ReplayOptions {
    /// A `.mcap` file or a rosbag2 directory.
    pub input: PathBuf,
    /// The output `.mcap` file (or rosbag2 directory with `layout`).
    pub output: PathBuf,
    pub layout: Layout,
    /// Image topics to process; empty: every image topic of the bag.
    pub topics: Vec<String>,
    /// Copy the input messages into the output.
    pub passthrough: bool,
    /// Worker threads running the pipeline (at least 1).
    pub jobs: usize,
    /// Namespace of the result topics, e.g. `/contour_grouping`.
    pub node: String,
    /// Image size limits and marker drawing.
    pub frame: FrameSettings,
    /// Process every `every`-th image of each topic (1 = all); the others are only copied.
    pub every: usize,
}

impl ReplayOptions {
    /// Every image topic of `input` into the file `output`, input copied, one job, the
    /// node's namespace and drawing defaults.
    pub fn new(input: impl Into<PathBuf>, output: impl Into<PathBuf>) -> Self {
        ReplayOptions {
            input: input.into(),
            output: output.into(),
            layout: Layout::File,
            topics: Vec::new(),
            passthrough: true,
            jobs: 1,
            node: "/contour_grouping".into(),
            frame: FrameSettings::default(),
            every: 1,
        }
    }
}

/// Progress as the replay goes: bytes read of all, frames done.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Progress {
    pub bytes: u64,
    pub total_bytes: u64,
    pub frames: u64,
}

/// What a replay did.
#[derive(Debug, Clone)]
pub struct ReplaySummary {
    pub recorded: Recorded,
    /// Processed image topics and their result topics.
    pub topics: Vec<ResultTopics>,
    pub frames: u64,
    pub detections: u64,
    /// Input messages copied to the output.
    pub passed_through: u64,
    /// Frames not processed, by reason.
    pub skipped: BTreeMap<String, u64>,
    /// Damage found in the bag (truncation, bad chunks, unknown schemas), in file order.
    pub problems: Vec<String>,
    pub elapsed: Duration,
    /// Stopped early by the interrupt flag.
    pub interrupted: bool,
}

impl ReplaySummary {
    /// Images handled (processed or skipped) per second of wall time.
    pub fn fps(&self) -> f64 {
        let images = self.frames + self.skipped.values().sum::<u64>();
        images as f64 / self.elapsed.as_secs_f64().max(1e-9)
    }
}

/// One item of the ordered queue between the reader and the writer.
enum Item {
    /// An input message to copy (when passthrough is on).
    Pass(Arc<RawMessage>),
    /// An image to process (copied too when passthrough is on); the result comes on `result`.
    Frame {
        message: Arc<RawMessage>,
        /// Index of the image topic (into the result topics).
        topic: usize,
        copy: bool,
        result: Receiver<std::result::Result<FrameOutput, messages::Skip>>,
    },
    Problem(String),
    ReadError(Error),
}

struct Job {
    message: Arc<RawMessage>,
    reply: SyncSender<std::result::Result<FrameOutput, messages::Skip>>,
}

/// Replays `options.input` through `pipeline` into `options.output`.
///
/// Stops reading when `stop` becomes true (e.g. on SIGINT) and still finishes the output.
/// Damage in the bag is reported in the summary, not returned as an error; an error means
/// the bag could not be opened, holds no image topic to process, or the output failed.
pub fn replay(
    options: &ReplayOptions,
    pipeline: &Pipeline,
    stop: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
) -> Result<ReplaySummary> {
    replay_observed(options, pipeline, stop, on_progress, None)
}

/// [`replay`] with an observer of every frame, in bag order and with its header stamp (one
/// worker then runs the pipeline, whatever `options.jobs` says, so the frames reach the
/// observer in order).
pub fn replay_observed(
    options: &ReplayOptions,
    pipeline: &Pipeline,
    stop: &AtomicBool,
    on_progress: &(dyn Fn(Progress) + Sync),
    observer: Option<&mut (dyn Observer + Send)>,
) -> Result<ReplaySummary> {
    let start = Instant::now();
    let files = bag_files(&options.input)?;
    let found = survey(&files)?;
    let image_topics = messages::select_image_topics(&found, &options.topics, &options.input)?;
    let result_topics = messages::result_topics(&image_topics, &options.node);
    let (mut writer, result_channels) = open_output(options, &result_topics)?;
    let reader = BagReader::new(files)?;
    let total_bytes = reader.total_bytes();
    let observed = observer.is_some();
    let observer = Mutex::new(observer);
    let jobs = if observed { 1 } else { options.jobs.max(1) };
    let (item_tx, item_rx) = sync_channel::<Item>(jobs * QUEUE_PER_JOB);
    let (job_tx, job_rx) = sync_channel::<Job>(jobs * QUEUE_PER_JOB);
    let job_rx = Mutex::new(job_rx);
    let position = std::sync::atomic::AtomicU64::new(0);
    let mut summary = ReplaySummary::nothing_yet(result_topics.clone());
    let outcome: Result<()> = std::thread::scope(|scope| {
        let job_rx = &job_rx;
        let settings = &options.frame;
        let observer = &observer;
        for _ in 0..jobs {
            scope.spawn(move || work(job_rx, pipeline, settings, observed.then_some(observer)));
        }
        let position = &position;
        let image_topics = &image_topics;
        scope.spawn(move || {
            read_all(
                reader,
                image_topics,
                (options.passthrough, options.every.max(1)),
                stop,
                position,
                item_tx,
                job_tx,
            )
        });
        let mut last_report = Instant::now();
        for item in item_rx {
            write_item(item, &mut writer, &result_channels, &mut summary)?;
            if last_report.elapsed() > Duration::from_millis(100) {
                last_report = Instant::now();
                on_progress(Progress {
                    bytes: position.load(Ordering::Relaxed),
                    total_bytes,
                    frames: summary.frames,
                });
            }
        }
        Ok(())
    });
    summary.interrupted = stop.load(Ordering::Relaxed);
    // The output is finished even when writing failed part way, so it is always readable.
    let recorded = writer.finish();
    outcome?;
    summary.recorded = recorded?;
    summary.elapsed = start.elapsed();
    on_progress(Progress {
        bytes: total_bytes,
        total_bytes,
        frames: summary.frames,
    });
    Ok(summary)
}

/// The output bag, with the contour and marker channels of each result topic.
fn open_output(
    options: &ReplayOptions,
    result_topics: &[messages::ResultTopics],
) -> Result<(BagWriter, Vec<[u16; 2]>)> {
    let mut writer = BagWriter::create(&options.output, options.layout)?;
    let mut channels = Vec::new();
    for t in result_topics {
        let [c, m] = messages::result_channels(t);
        channels.push([writer.channel(&c)?, writer.channel(&m)?]);
    }
    Ok((writer, channels))
}

impl ReplaySummary {
    /// The summary of a replay onto `topics` before its first message.
    fn nothing_yet(topics: Vec<messages::ResultTopics>) -> Self {
        ReplaySummary {
            recorded: Recorded {
                mcap: PathBuf::new(),
                directory: None,
                message_count: 0,
            },
            topics,
            frames: 0,
            detections: 0,
            passed_through: 0,
            skipped: BTreeMap::new(),
            problems: Vec::new(),
            elapsed: Duration::ZERO,
            interrupted: false,
        }
    }
}

/// A worker thread: runs the pipeline on each job's image until the queue closes, and sends
/// back its results or why the frame is skipped. With an observer, frames pass it one at a
/// time, under its lock (the single worker then keeps bag order); without one, workers run
/// side by side and never take that lock.
fn work(
    job_rx: &Mutex<Receiver<Job>>,
    pipeline: &Pipeline,
    settings: &FrameSettings,
    observer: Option<&Mutex<Option<&mut (dyn Observer + Send)>>>,
) {
    loop {
        // The queue's lock is held while waiting for a job, not while working on it.
        let Ok(job) = job_rx.lock().expect("job queue").recv() else {
            break;
        };
        // A panic in the engine costs this frame, not the recording.
        let out = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            let Some(observer) = observer else {
                return messages::process_frame(pipeline, &job.message, settings);
            };
            let mut guard = observer.lock().unwrap_or_else(|e| e.into_inner());
            match guard.as_deref_mut() {
                Some(o) => messages::process_frame_observed(pipeline, &job.message, settings, o),
                None => messages::process_frame(pipeline, &job.message, settings),
            }
        }))
        .unwrap_or_else(|panic| Err(messages::Skip::panic(panic.as_ref())));
        let _ = job.reply.send(out);
    }
}

/// The reader thread: every event, in order, onto the writer's queue; images also onto the
/// workers' queue.
fn read_all(
    mut reader: BagReader,
    image_topics: &[String],
    (passthrough, every): (bool, usize),
    stop: &AtomicBool,
    position: &std::sync::atomic::AtomicU64,
    items: SyncSender<Item>,
    jobs: SyncSender<Job>,
) {
    let mut kinds: std::collections::HashMap<usize, Option<usize>> = Default::default();
    let mut seen = vec![0usize; image_topics.len()];
    while let Some(event) = reader.next_event() {
        if stop.load(Ordering::Relaxed) {
            break;
        }
        position.store(reader.position(), Ordering::Relaxed);
        let item = match event {
            Err(e) => Item::ReadError(e),
            Ok(Event::Problem(p)) => Item::Problem(p.to_string()),
            Ok(Event::Message(m)) => {
                let key = Arc::as_ptr(&m.channel) as usize;
                let topic = *kinds
                    .entry(key)
                    .or_insert_with(|| image_index(&m.channel, image_topics));
                let message = Arc::new(m);
                let chosen = topic.filter(|&t| {
                    seen[t] += 1;
                    (seen[t] - 1).is_multiple_of(every)
                });
                match chosen {
                    Some(topic) => {
                        let (reply, result) = sync_channel(1);
                        let job = Job {
                            message: message.clone(),
                            reply,
                        };
                        if jobs.send(job).is_err() {
                            break;
                        }
                        Item::Frame {
                            message,
                            topic,
                            copy: passthrough,
                            result,
                        }
                    }
                    None if passthrough => Item::Pass(message),
                    None => continue,
                }
            }
        };
        if items.send(item).is_err() {
            break;
        }
    }
}

/// Which processed image topic a channel is (its index), if any.
fn image_index(channel: &ChannelInfo, image_topics: &[String]) -> Option<usize> {
    if !messages::is_image_channel(channel) {
        return None;
    }
    image_topics.iter().position(|t| *t == channel.topic)
}

fn write_item(
    item: Item,
    writer: &mut BagWriter,
    result_channels: &[[u16; 2]],
    summary: &mut ReplaySummary,
) -> Result<()> {
    match item {
        Item::Problem(p) => {
            tracing::warn!("{p}");
            summary.problems.push(p);
        }
        Item::ReadError(e) => {
            tracing::warn!("{e}");
            summary.problems.push(e.to_string());
        }
        Item::Pass(m) => copy(writer, &m, summary)?,
        Item::Frame {
            message,
            topic,
            copy: copy_input,
            result,
        } => {
            if copy_input {
                copy(writer, &message, summary)?;
            }
            let out = result.recv().map_err(|_| {
                Error::input("replay", "a worker stopped without a result (it panicked)")
            })?;
            match out {
                Ok(frame) => {
                    let [contours, markers] = result_channels[topic];
                    let (log, publish) = (message.log_time, message.publish_time);
                    writer.write(contours, None, log, publish, &frame.contours)?;
                    writer.write(markers, None, log, publish, &frame.markers)?;
                    summary.frames += 1;
                    summary.detections += frame.detections as u64;
                }
                Err(skip) => {
                    let n = summary.skipped.entry(skip.reason.clone()).or_insert(0);
                    if *n == 0 {
                        tracing::warn!(
                            "{}: frame at {} ns skipped: {} ({})",
                            message.channel.topic,
                            message.log_time,
                            skip.reason,
                            skip.detail
                        );
                    }
                    *n += 1;
                }
            }
        }
    }
    Ok(())
}

/// Copies an input message with its times and sequence number.
fn copy(writer: &mut BagWriter, m: &RawMessage, summary: &mut ReplaySummary) -> Result<()> {
    let channel = writer.channel(&m.channel)?;
    writer.write(
        channel,
        Some(m.sequence),
        m.log_time,
        m.publish_time,
        &m.data,
    )?;
    summary.passed_through += 1;
    Ok(())
}
