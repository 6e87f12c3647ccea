//! Recordings: what a run writes each step, through a [`Recorder`] the caller chooses.
//!
//! [`McapRecorder`] writes one zstd-chunked MCAP file (profile `ros2`) with summary and
//! indexes, log times in simulated time. Every channel is ROS 2 CDR with a `ros2msg` schema
//! (the messages and their schemas are in [`super::msgs`]). The Python `mcap-ros2-support` decoder,
//! Foxglove and Rerun's MCAP importer read them without project code. The scenario and URDF are
//! attachments; the soil, foot and run parameters are metadata.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::Path;

use anyhow::Context;
use serde::Serialize;

/// Where a run's messages go.
pub trait Recorder {
    /// Whether messages are kept: the run loop builds none when this is false.
    fn enabled(&self) -> bool {
        true
    }
    /// Records a CDR `payload` on `topic` at simulated time `t` [s].
    fn record(&mut self, topic: &'static str, t: f64, payload: &[u8]) -> anyhow::Result<()>;
    /// Writes the end of the file (summary, indexes). Called once, also after an error.
    fn finish(&mut self) -> anyhow::Result<()>;
}

/// Records nothing (benchmarks, tests).
pub struct NullRecorder;

impl Recorder for NullRecorder {
    fn enabled(&self) -> bool {
        false
    }
    fn record(&mut self, _: &'static str, _: f64, _: &[u8]) -> anyhow::Result<()> {
        Ok(())
    }
    fn finish(&mut self) -> anyhow::Result<()> {
        Ok(())
    }
}

/// An MCAP file being written.
///
/// The MCAP writer (framing, zstd, indexes) runs on its own thread: the step loop only
/// appends each CDR payload to a batch and hands full batches over a bounded channel, so on
/// a machine with two cores recording overlaps the physics instead of adding to it (zstd
/// alone was a fifth of a recorded run). The bound keeps memory flat on long runs; one
/// writer thread keeps the file byte-identical from run to run. The writer hands each
/// emptied batch back, so the step loop reuses its buffers instead of allocating fresh
/// ones that the writer frees: on braked_slope that took the recording's cost to the step
/// loop from 6.4 to 4.5 ms in 3 s simulated (`cargo bench --bench step_loop`).
pub struct McapRecorder {
    tx: Option<std::sync::mpsc::SyncSender<Batch>>,
    /// Batches the writer has emptied, for reuse.
    recycled: std::sync::mpsc::Receiver<Batch>,
    worker: Option<std::thread::JoinHandle<anyhow::Result<()>>>,
    batch: Batch,
    /// Each topic and its channel, in [`super::msgs::topics`]' order: a short list looked up
    /// by the address of the topic's (static) name first.
    channels: Vec<(&'static str, u16)>,
    sequence: u32,
    /// Batches taken back from the writer (the tests read it).
    #[cfg(test)]
    reused: usize,
}

/// Messages on their way to the writer thread: headers, and their payloads end to end.
#[derive(Default)]
struct Batch {
    headers: Vec<(mcap::records::MessageHeader, std::ops::Range<usize>)>,
    data: Vec<u8>,
}

/// Messages per batch handed to the writer thread.
const BATCH_MESSAGES: usize = 512;
/// Batches in flight before the step loop waits for the writer.
const BATCHES_IN_FLIGHT: usize = 16;

/// What to attach and tag a recording with.
#[derive(Debug, Clone, Serialize)]
pub struct RecordingInfo {
    /// Scenario file name and text.
    pub scenario: (String, String),
    /// URDF file name and text.
    pub urdf: (String, String),
    /// Metadata name → key/value pairs.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
}

impl McapRecorder {
    /// Starts the recording for `path` (the caller decides about overwriting) with every
    /// channel, attachment and metadata record. It is written under its temporary name
    /// ([`crate::output::partial_path`]) and renamed onto `path` when finished; a killed run
    /// leaves the temporary file.
    pub fn create(path: &Path, info: &RecordingInfo) -> anyhow::Result<McapRecorder> {
        Self::create_with(path, info, super::msgs::topics())
    }

    /// As [`create`](Self::create), with the channels `topics` (topic, ROS type, schema) instead
    /// of the testbed's (the rover's: [`super::msgs::rover::topics`]).
    pub fn create_with(
        path: &Path,
        info: &RecordingInfo,
        topics: Vec<(&'static str, &'static str, String)>,
    ) -> anyhow::Result<McapRecorder> {
        let partial = crate::output::partial_path(path);
        let file = File::create(&partial).with_context(|| format!("creating {}", partial.display()))?;
        let mut w = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            // Level 1, not zstd's default 3: 11 % less work for the writer thread on
            // braked_slope (callgrind), and no bigger a file (the noisy sensor channels
            // dominate it: 793 kB against 802 kB).
            .compression_level(1)
            .compression_threads(0)
            .profile("ros2")
            .library(concat!("testbed-sim ", env!("CARGO_PKG_VERSION")))
            .create(BufWriter::new(file))
            .with_context(|| format!("starting MCAP {}", path.display()))?;
        let mut channels = Vec::new();
        for (topic, ty, schema) in topics {
            let schema_id = w.add_schema(ty, "ros2msg", schema.as_bytes())?;
            channels.push((topic, w.add_channel(schema_id, topic, "cdr", &BTreeMap::new())?));
        }
        for (name, (file_name, text)) in [("scenario", &info.scenario), ("urdf", &info.urdf)] {
            w.attach(&mcap::Attachment {
                log_time: 0,
                create_time: 0,
                name: file_name.clone(),
                media_type: if name == "urdf" {
                    "application/xml".into()
                } else {
                    "application/toml".into()
                },
                data: std::borrow::Cow::Owned(text.clone().into_bytes()),
            })?;
        }
        for (name, pairs) in &info.metadata {
            w.write_metadata(&mcap::records::Metadata {
                name: name.clone(),
                metadata: pairs.clone(),
            })?;
        }
        let (tx, rx) = std::sync::mpsc::sync_channel::<Batch>(BATCHES_IN_FLIGHT);
        let (give_back, recycled) = std::sync::mpsc::sync_channel::<Batch>(BATCHES_IN_FLIGHT);
        let name = path.display().to_string();
        let (final_path, written) = (path.to_path_buf(), partial.clone());
        let worker = std::thread::Builder::new()
            .name("mcap-writer".into())
            .spawn(move || -> anyhow::Result<()> {
                for mut batch in rx {
                    for (header, range) in &batch.headers {
                        w.write_to_known_channel(header, &batch.data[range.clone()])
                            .with_context(|| format!("writing {name}"))?;
                    }
                    batch.headers.clear();
                    batch.data.clear();
                    // Full when the step loop has not taken the earlier ones back: then dropped.
                    let _ = give_back.try_send(batch);
                }
                w.finish().with_context(|| format!("finishing {name}"))?;
                // Complete (summary, footer) once the buffer is flushed; then it takes its name.
                let mut file = w.into_inner();
                std::io::Write::flush(&mut file).with_context(|| format!("writing {name}"))?;
                drop(file);
                crate::output::commit(&written, &final_path)
            })
            .context("starting the MCAP writer thread")?;
        Ok(McapRecorder {
            tx: Some(tx),
            recycled,
            worker: Some(worker),
            batch: Batch::default(),
            channels,
            sequence: 0,
            #[cfg(test)]
            reused: 0,
        })
    }

    /// The channel of `topic`: by the address of its name (the messages' topics are
    /// constants), else by its text.
    fn channel(&self, topic: &'static str) -> anyhow::Result<u16> {
        let same = |t: &&'static str| std::ptr::eq(t.as_ptr(), topic.as_ptr()) && t.len() == topic.len();
        (self.channels.iter().find(|(t, _)| same(t)))
            .or_else(|| self.channels.iter().find(|(t, _)| *t == topic))
            .map(|&(_, id)| id)
            .with_context(|| format!("no channel for topic {topic}"))
    }

    /// Hands the current batch to the writer; if the writer has stopped, its error.
    fn flush_batch(&mut self) -> anyhow::Result<()> {
        let Some(tx) = self.tx.as_ref() else {
            anyhow::bail!("recording already finished")
        };
        // An emptied batch if the writer has given one back; else one of this one's size, so
        // the buffers do not regrow message by message.
        let next = match self.recycled.try_recv() {
            Ok(emptied) => {
                #[cfg(test)]
                {
                    self.reused += 1;
                }
                emptied
            }
            Err(_) => Batch {
                headers: Vec::with_capacity(self.batch.headers.capacity()),
                data: Vec::with_capacity(self.batch.data.capacity()),
            },
        };
        let batch = std::mem::replace(&mut self.batch, next);
        if tx.send(batch).is_err() {
            // The writer thread ended early: report why.
            self.tx = None;
            return match self.worker.take().map(|h| h.join()) {
                Some(Ok(Err(e))) => Err(e),
                Some(Err(_)) => anyhow::bail!("the MCAP writer thread panicked"),
                _ => anyhow::bail!("the MCAP writer stopped"),
            };
        }
        Ok(())
    }
}

impl Recorder for McapRecorder {
    fn record(&mut self, topic: &'static str, t: f64, payload: &[u8]) -> anyhow::Result<()> {
        if self.tx.is_none() {
            anyhow::bail!("recording already finished")
        }
        let channel_id = self.channel(topic)?;
        let ns = (t * 1e9).round() as u64;
        self.sequence += 1;
        let header = mcap::records::MessageHeader {
            channel_id,
            sequence: self.sequence,
            log_time: ns,
            publish_time: ns,
        };
        let start = self.batch.data.len();
        self.batch.data.extend_from_slice(payload);
        self.batch.headers.push((header, start..self.batch.data.len()));
        if self.batch.headers.len() >= BATCH_MESSAGES {
            self.flush_batch()?;
        }
        Ok(())
    }

    fn finish(&mut self) -> anyhow::Result<()> {
        if self.tx.is_none() {
            return Ok(());
        }
        self.flush_batch()?;
        // Closing the channel ends the writer's loop; it then writes the summary.
        self.tx = None;
        match self.worker.take().map(|h| h.join()) {
            Some(Ok(r)) => r,
            Some(Err(_)) => anyhow::bail!("the MCAP writer thread panicked"),
            None => Ok(()),
        }
    }
}

impl Drop for McapRecorder {
    fn drop(&mut self) {
        // A run that returns early still leaves a readable file.
        let _ = self.finish();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn info() -> RecordingInfo {
        RecordingInfo {
            scenario: ("s.toml".into(), String::new()),
            urdf: ("u.urdf".into(), String::new()),
            metadata: BTreeMap::new(),
        }
    }

    #[test]
    fn a_topic_is_found_by_its_text_too_and_an_unknown_one_is_an_error() {
        let dir = std::env::temp_dir().join(format!("testbed-sim-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("t.mcap");
        let mut rec = McapRecorder::create(&path, &info()).unwrap();
        let (first, _, _) = crate::sim::msgs::topics()[0].clone();
        // The same text at another address: found by its text, on the same channel.
        let copy: &'static str = Box::leak(first.to_string().into_boxed_str());
        assert!(!std::ptr::eq(copy.as_ptr(), first.as_ptr()));
        assert_eq!(rec.channel(copy).unwrap(), rec.channel(first).unwrap());
        assert_eq!(rec.channel(first).unwrap(), rec.channels[0].1);
        let err = rec.record("/no/such/topic", 0.0, &[0, 1, 0, 0]).unwrap_err();
        assert!(err.to_string().contains("/no/such/topic"), "{err}");
        // Batch after batch, each message its own payload: the emptied batches come back (the
        // writer empties one while the next fills), and every message is in the file, in order,
        // with its own bytes (a batch reused with its old headers or data would repeat them).
        let payload = |k: usize| [[0, 1, 0, 0], (k as u32).to_le_bytes()].concat();
        // At least BATCHES_IN_FLIGHT + 4 batches, and on until one has come back (the writer
        // given a millisecond a batch; bounded, on a machine too busy to let it run).
        let (mut n, deadline) = (0, std::time::Instant::now() + std::time::Duration::from_secs(10));
        while n < BATCH_MESSAGES * (BATCHES_IN_FLIGHT + 4)
            || (rec.reused == 0 && std::time::Instant::now() < deadline)
        {
            rec.record(first, n as f64 * 1e-3, &payload(n)).unwrap();
            n += 1;
            if n % BATCH_MESSAGES == 0 {
                std::thread::sleep(std::time::Duration::from_millis(1));
            }
        }
        let reused = rec.reused;
        // Every topic on its own channel, found by its address and by its text (topics of one
        // length included).
        let topics = crate::sim::msgs::topics();
        for (k, (topic, _, _)) in topics.iter().enumerate() {
            let copy: &'static str = Box::leak(topic.to_string().into_boxed_str());
            assert_eq!(rec.channel(topic).unwrap(), rec.channels[k].1, "{topic}");
            assert_eq!(rec.channel(copy).unwrap(), rec.channels[k].1, "{topic}");
        }
        rec.finish().unwrap();
        let batches = n.div_ceil(BATCH_MESSAGES);
        assert!(
            reused > 0 && reused < batches,
            "{reused} of {batches} batches came back"
        );
        let bytes = std::fs::read(&path).unwrap();
        // The attachments with their media types.
        let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
        let media: Vec<(&str, &str)> = (summary.attachment_indexes.iter())
            .map(|a| (a.name.as_str(), a.media_type.as_str()))
            .collect();
        assert_eq!(
            media,
            [("s.toml", "application/toml"), ("u.urdf", "application/xml")]
        );
        let messages: Vec<_> = mcap::MessageStream::new(&bytes)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        assert_eq!(messages.len(), n);
        for (k, m) in messages.iter().enumerate() {
            assert_eq!(m.sequence as usize, k + 1);
            assert_eq!(m.log_time, (k as f64 * 1e6).round() as u64);
            assert_eq!(&m.data[..], &payload(k)[..], "message {k}");
        }
        std::fs::remove_dir_all(&dir).ok();
    }
}
