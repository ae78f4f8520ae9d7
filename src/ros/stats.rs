//! The node's counters: frames received, processed, dropped as stale, refused as bad input,
//! and the latency from reception to publication. Logged periodically and at shutdown.

use std::collections::HashSet;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

/// Counters shared by the receiving tasks and the worker.
#[derive(Debug, Default)]
pub struct Stats {
    pub received: AtomicU64,
    pub processed: AtomicU64,
    /// Frames replaced by a newer one before the worker took them.
    pub dropped: AtomicU64,
    /// Frames refused (bad input) or failed in the pipeline.
    pub errors: AtomicU64,
    /// Results that could not be published (e.g. a reliable history full for too long).
    pub publish_failed: AtomicU64,
    /// Reception-to-publication latencies (ms) since the last report, and over the whole run.
    latencies: Mutex<(Vec<f64>, Vec<f64>)>,
    /// Distinct error reasons already logged (each is logged once, at warn level).
    seen: Mutex<HashSet<String>>,
}

/// Bound on the distinct error reasons remembered (past it, every error logs at debug).
const MAX_REASONS: usize = 256;

/// One line of the log: counters and latency percentiles (ms).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub received: u64,
    pub processed: u64,
    pub dropped: u64,
    pub errors: u64,
    pub publish_failed: u64,
    /// (p50, p99, max) of the latencies in the summarised period; `None` without frames.
    pub latency_ms: Option<(f64, f64, f64)>,
}

impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "received {} processed {} dropped {} errors {} publish_failed {}",
            self.received, self.processed, self.dropped, self.errors, self.publish_failed
        )?;
        if let Some((p50, p99, max)) = self.latency_ms {
            write!(f, " latency ms p50 {p50:.1} p99 {p99:.1} max {max:.1}")?;
        }
        Ok(())
    }
}

fn percentile(sorted: &[f64], q: f64) -> f64 {
    let i = ((sorted.len() as f64 - 1.0) * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

impl Stats {
    /// Records one published frame.
    pub fn processed(&self, latency_ms: f64) {
        self.processed.fetch_add(1, Ordering::Relaxed);
        let mut l = self.latencies.lock().unwrap_or_else(|e| e.into_inner());
        l.0.push(latency_ms);
        l.1.push(latency_ms);
    }

    /// Counts a refused or failed frame and logs `reason` the first time it is seen.
    pub fn error(&self, topic: &str, reason: &str) {
        self.errors.fetch_add(1, Ordering::Relaxed);
        self.log_once(topic, &format!("frame skipped: {reason}"));
    }

    /// Counts a result that could not be published; each reason is logged once.
    pub fn publish_failed(&self, topic: &str, reason: &str) {
        self.publish_failed.fetch_add(1, Ordering::Relaxed);
        self.log_once(topic, &format!("not published: {reason}"));
    }

    fn log_once(&self, topic: &str, what: &str) {
        let mut seen = self.seen.lock().unwrap_or_else(|e| e.into_inner());
        if seen.len() < MAX_REASONS && seen.insert(format!("{topic}: {what}")) {
            tracing::warn!(topic, "{what} (counted; logged once)");
        } else {
            tracing::debug!(topic, "{what}");
        }
    }

    /// The counters, with the latencies of the period since the last call (`whole_run` =
    /// false) or of the whole run.
    pub fn summary(&self, whole_run: bool) -> Summary {
        let mut l = self.latencies.lock().unwrap_or_else(|e| e.into_inner());
        let mut lat = if whole_run {
            l.1.clone()
        } else {
            std::mem::take(&mut l.0)
        };
        drop(l);
        lat.sort_by(f64::total_cmp);
        Summary {
            received: self.received.load(Ordering::Relaxed),
            processed: self.processed.load(Ordering::Relaxed),
            dropped: self.dropped.load(Ordering::Relaxed),
            errors: self.errors.load(Ordering::Relaxed),
            publish_failed: self.publish_failed.load(Ordering::Relaxed),
            latency_ms: (!lat.is_empty()).then(|| {
                (
                    percentile(&lat, 0.5),
                    percentile(&lat, 0.99),
                    lat[lat.len() - 1],
                )
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_counts_and_percentiles() {
        let s = Stats::default();
        for ms in 1..=100 {
            s.processed(ms as f64);
        }
        s.error("image", "bad");
        s.error("image", "bad");
        let p = s.summary(false);
        assert_eq!((p.processed, p.errors), (100, 2));
        let (p50, p99, max) = p.latency_ms.unwrap();
        assert!((50.0..=51.0).contains(&p50) && p99 == 99.0 && max == 100.0);
        assert_eq!(s.summary(false).latency_ms, None);
        assert!(s.summary(true).latency_ms.is_some());
        assert!(s.summary(true).to_string().contains("processed 100"));
    }
}
