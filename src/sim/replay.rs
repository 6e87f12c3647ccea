//! Reading recordings back, complete or not. A run killed (SIGKILL, OOM, power loss) leaves
//! an MCAP without its summary and footer; its complete chunks still hold nearly everything.
//! Every reader of recordings (`view`, `recover`) goes through [`Replay::read`], which reads a
//! finished file through its summary and a truncated one record by record up to its last
//! complete chunk, and says which it was.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{Context, bail};

use super::msgs::topic;

/// A recording's contents.
pub struct Replay<'a> {
    /// The messages, in file order.
    pub messages: Vec<mcap::Message<'a>>,
    /// Attachments (the scenario and the URDF).
    pub attachments: Vec<mcap::Attachment<'a>>,
    /// Metadata name → key/value pairs.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// For a truncated file, what ended the read (`None`: a finished file).
    pub truncated: Option<String>,
}

impl<'a> Replay<'a> {
    /// Reads `bytes` (the file `path`, named in errors). A file that does not start as an
    /// MCAP is an error; one that stops short is read up to its last complete chunk.
    pub fn read(bytes: &'a [u8], path: &Path) -> anyhow::Result<Replay<'a>> {
        if !bytes.starts_with(mcap::MAGIC) {
            bail!(
                "{} is not an MCAP file (it does not start with the MCAP magic)",
                path.display()
            );
        }
        let finished = matches!(mcap::Summary::read(bytes), Ok(Some(_)));
        let replay = if finished {
            Self::finished(bytes)
        } else {
            Self::scanned(bytes)
        }
        .with_context(|| format!("reading {}", path.display()))?;
        if !replay
            .messages
            .iter()
            .any(|m| m.channel.topic == topic::SOIL_CONTACT)
        {
            let what = match &replay.truncated {
                Some(why) => format!("is truncated ({why}) before its first complete chunk"),
                None => format!(
                    "is not a testbed-sim recording (no {} messages)",
                    topic::SOIL_CONTACT
                ),
            };
            bail!("{} {what}", path.display());
        }
        Ok(replay)
    }

    /// A finished file: the messages by stream, attachments and metadata through the summary.
    fn finished(bytes: &'a [u8]) -> anyhow::Result<Replay<'a>> {
        let summary = mcap::Summary::read(bytes)?.context("no summary section")?;
        let messages = mcap::MessageStream::new(bytes)?.collect::<Result<_, _>>()?;
        let attachments = summary
            .attachment_indexes
            .iter()
            .map(|a| mcap::read::attachment(bytes, a))
            .collect::<Result<_, _>>()?;
        let mut metadata = BTreeMap::new();
        for m in &summary.metadata_indexes {
            let md = mcap::read::metadata(bytes, m)?;
            metadata.insert(md.name, md.metadata);
        }
        Ok(Replay {
            messages,
            attachments,
            metadata,
            truncated: None,
        })
    }

    /// A file without its end: every record up to the first incomplete one.
    fn scanned(bytes: &'a [u8]) -> anyhow::Result<Replay<'a>> {
        let lenient = mcap::read::Options::IgnoreEndMagic.into();
        let (mut attachments, mut metadata) = (Vec::new(), BTreeMap::new());
        let mut why = None;
        for record in mcap::read::LinearReader::new_with_options(bytes, lenient)? {
            match record {
                Ok(mcap::records::Record::Attachment { header, data, .. }) => {
                    attachments.push(mcap::Attachment {
                        log_time: header.log_time,
                        create_time: header.create_time,
                        name: header.name,
                        media_type: header.media_type,
                        data,
                    })
                }
                Ok(mcap::records::Record::Metadata(m)) => {
                    metadata.insert(m.name, m.metadata);
                }
                Ok(_) => {}
                Err(e) => {
                    why = Some(format!("the file ends inside a record: {e}"));
                    break;
                }
            }
        }
        let mut messages = Vec::new();
        for m in mcap::MessageStream::new_with_options(bytes, lenient)? {
            match m {
                Ok(m) => messages.push(m),
                Err(e) => {
                    why.get_or_insert(format!("the file ends inside a chunk: {e}"));
                    break;
                }
            }
        }
        Ok(Replay {
            messages,
            attachments,
            metadata,
            truncated: Some(why.unwrap_or_else(|| "no summary or footer".into())),
        })
    }

    /// The simulated time of the last message [s].
    pub fn duration_s(&self) -> f64 {
        self.messages.iter().map(|m| m.log_time).max().unwrap_or(0) as f64 * 1e-9
    }

    /// The attachment named `name`, as text.
    pub fn attachment_text(&self, name: &str) -> Option<String> {
        let a = self.attachments.iter().find(|a| a.name == name)?;
        Some(String::from_utf8_lossy(&a.data).into_owned())
    }

    /// A line for a truncated file: what was recovered, and why it ends there.
    pub fn recovered_note(&self) -> Option<String> {
        let why = self.truncated.as_ref()?;
        Some(format!(
            "truncated recording ({why}): recovered {} messages, {:.3} s simulated",
            self.messages.len(),
            self.duration_s()
        ))
    }
}
