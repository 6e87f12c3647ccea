//! Reading recordings back, complete or not. A run killed (SIGKILL, OOM, power loss) leaves
//! an MCAP without its summary and footer; its complete chunks still hold nearly everything.
//! Every reader of recordings (`view`, `recover`) goes through [`Replay::read`], which reads a
//! finished file through its summary and a truncated one record by record up to its last
//! complete chunk, and says which it was.

use std::collections::{BTreeMap, BTreeSet};
use std::path::Path;

use anyhow::{Context, bail};

use super::msgs::{rover, topic};

/// A recording's contents. The messages are streamed from the file's bytes on demand
/// ([`Replay::messages`]), never held all at once.
pub struct Replay<'a> {
    bytes: &'a [u8],
    /// Messages that read whole, and the simulated time of the last [s].
    pub message_count: usize,
    duration: f64,
    /// Attachments (the scenario and the URDF).
    pub attachments: Vec<mcap::Attachment<'a>>,
    /// Metadata name → key/value pairs.
    pub metadata: BTreeMap<String, BTreeMap<String, String>>,
    /// For a truncated file, what ended the read (`None`: a finished file).
    pub truncated: Option<String>,
    /// The topics of the messages that read whole.
    pub topics: BTreeSet<String>,
}

/// The largest record a recording may hold [bytes]: the writer's chunks are 768 KiB and its
/// messages far smaller. A damaged length, in a chunk header or in a record inside a
/// compressed chunk, would otherwise make the reader allocate whatever it claims (the mcap
/// crate's message stream sets no limit: found by fuzzing, an allocation of 6.9e18 bytes).
pub const MAX_RECORD_BYTES: usize = 256 << 20;

/// The attachment and metadata opcodes.
const ATTACHMENT: u8 = 0x09;
const METADATA: u8 = 0x0C;
const CHUNK: u8 = 0x06;

/// The little-endian unsigned integer of `n` bytes at `at` in `b`, as a length (`None`
/// past the end, or if it does not fit a `usize`).
fn le_at(b: &[u8], at: usize, n: usize) -> Option<usize> {
    let v = b
        .get(at..at.checked_add(n)?)?
        .iter()
        .rev()
        .fold(0u64, |v, &x| (v << 8) | u64::from(x));
    usize::try_from(v).ok()
}

/// Whether an attachment record's body is too short for its header, data length and CRC:
/// mcap 0.26's `parse_record` slices such a body without a check and panics (found by
/// fuzzing). Bodies whose header does not parse are left to it (it reports those).
fn attachment_too_short(body: &[u8]) -> bool {
    let Some(name) = le_at(body, 16, 4) else {
        return false;
    };
    let media_at = 20usize.saturating_add(name);
    let Some(media) = le_at(body, media_at, 4) else {
        return false;
    };
    let header_len = media_at.saturating_add(4).saturating_add(media).saturating_add(8);
    header_len <= body.len() && body.len() < header_len + 4
}

/// Refuses a recording that the mcap readers would mishandle (they check none of this):
/// a record longer than [`MAX_RECORD_BYTES`] in a chunk (the message stream would allocate
/// what it claims), an uncompressed chunk whose records overrun it, an attachment shorter than
/// its header: a walk over the top-level records, a bounded sans-io pass into the chunks, and
/// one over the summary section the footer points to. Other errors (a file cut short) are
/// left to the readers that report them.
fn check_records(bytes: &[u8]) -> anyhow::Result<()> {
    use mcap::sans_io::LinearReaderOptions;
    let options = || {
        LinearReaderOptions::default()
            .with_skip_end_magic(true)
            .with_record_length_limit(MAX_RECORD_BYTES)
    };
    check_top_level(bytes)?;
    scan(bytes, options())?;
    if let Ok(footer) = mcap::read::footer(bytes) {
        let start = usize::try_from(footer.summary_start).unwrap_or(usize::MAX);
        if start > 0 && start < bytes.len() {
            scan(
                &bytes[start..],
                options().with_emit_chunks(true).with_skip_start_magic(true),
            )?;
        }
    }
    Ok(())
}

/// One pass of the sans-io reader over `bytes` with `options` (see [`check_records`]); a
/// record longer than all of `bytes` ends a pass over whole chunks (the file is cut there).
fn scan(bytes: &[u8], options: mcap::sans_io::LinearReaderOptions) -> anyhow::Result<()> {
    use mcap::McapError::{ChunkTooLarge, RecordTooLarge};
    use mcap::sans_io::{LinearReadEvent, LinearReader};
    let mut reader = LinearReader::new_with_options(options.clone());
    let mut rest = bytes;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(rest.len());
                if n == 0 {
                    break;
                }
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(LinearReadEvent::Record {
                opcode: ATTACHMENT,
                data,
            }) if attachment_too_short(data) => {
                bail!(damaged_attachment(data.len()))
            }
            Ok(LinearReadEvent::Record { .. }) => {}
            Err(RecordTooLarge { len, .. }) if options.emit_chunks && len > bytes.len() as u64 => break,
            Err(RecordTooLarge { opcode, len }) => bail!(
                "a record (opcode {opcode:#04x}) claims {len} bytes, more than {MAX_RECORD_BYTES}: the file is damaged"
            ),
            Err(ChunkTooLarge(len)) => {
                bail!("a chunk claims {len} bytes, more than {MAX_RECORD_BYTES}: the file is damaged")
            }
            Err(_) => break,
        }
    }
    Ok(())
}

/// Whether a chunk record's body (cut short by the file's end unless `whole`) is an
/// uncompressed chunk whose records run past its records' length: mcap 0.26's reader
/// subtracts each record's length from what remains of the chunk without a check (an
/// overflow panic where overflow checks are on; found by fuzzing). Bodies whose header does
/// not parse are left to the reader.
fn uncompressed_chunk_overruns(body: &[u8], whole: bool) -> bool {
    // start time, end time, uncompressed size, CRC, compression, compressed size, records.
    if le_at(body, 28, 4) != Some(0) {
        return false;
    }
    let Some(size) = le_at(body, 32, 8) else {
        return false;
    };
    let Some(end) = 40usize.checked_add(size) else {
        return true;
    };
    if whole && end > body.len() {
        return true;
    }
    let mut at = 40usize;
    while at < end {
        let Some(len) = le_at(body, at + 1, 8) else {
            return at + 9 > end; // the file ends inside a record header
        };
        match at.checked_add(9).and_then(|a| a.checked_add(len)) {
            Some(next) if next <= end => at = next,
            _ => return true,
        }
    }
    false
}

/// The top-level records, walked by hand: a chunk or attachment the mcap readers would
/// mishandle is refused, also when the file is cut inside it (a reader would not emit it).
fn check_top_level(bytes: &[u8]) -> anyhow::Result<()> {
    let mut at = mcap::MAGIC.len();
    while let Some(head) = bytes.get(at..at + 9) {
        let end = le_at(head, 1, 8).and_then(|l| (at + 9).checked_add(l));
        let whole = end.is_some_and(|e| e <= bytes.len());
        let body = &bytes[at + 9..end.unwrap_or(usize::MAX).min(bytes.len())];
        match head[0] {
            CHUNK if uncompressed_chunk_overruns(body, whole) => {
                bail!("an uncompressed chunk holds a record that runs past its end: the file is damaged")
            }
            ATTACHMENT if whole && attachment_too_short(body) => bail!(damaged_attachment(body.len())),
            _ => {}
        }
        match end {
            Some(e) if whole => at = e,
            _ => break,
        }
    }
    Ok(())
}

fn damaged_attachment(len: usize) -> String {
    format!("an attachment record of {len} bytes is shorter than its header and CRC: the file is damaged")
}

/// Checks what a summary index points to before mcap reads it (it slices `offset..offset +
/// length` unchecked): inside the file, and for an attachment a whole attachment record.
fn check_index(bytes: &[u8], offset: u64, length: u64, opcode: u8) -> anyhow::Result<()> {
    let range = usize::try_from(offset)
        .ok()
        .zip(usize::try_from(length).ok())
        .and_then(|(o, l)| Some(o..o.checked_add(l)?))
        .filter(|r| r.end <= bytes.len() && r.len() >= 9);
    let Some(range) = range else {
        bail!("a summary index points outside the file ({offset} + {length} bytes): the file is damaged");
    };
    let record = &bytes[range];
    let body = le_at(record, 1, 8).and_then(|l| record.get(9..9usize.checked_add(l)?));
    match body {
        Some(body) if record[0] == opcode && !(opcode == ATTACHMENT && attachment_too_short(body)) => Ok(()),
        Some(body) if record[0] == opcode => bail!(damaged_attachment(body.len())),
        _ => bail!(
            "a summary index at {offset} does not point to a whole record of opcode {opcode:#04x}: the file is damaged"
        ),
    }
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
        check_records(bytes).with_context(|| format!("reading {}", path.display()))?;
        let finished = match mcap::Summary::read(bytes) {
            Ok(Some(_)) => true,
            // A file with its end magic whose summary does not read is damaged, not cut
            // short: no silent repair.
            Err(e) if bytes.len() > 16 && bytes.ends_with(mcap::MAGIC) => bail!(
                "{} is a damaged MCAP file (it ends whole, but its summary does not read: {e})",
                path.display()
            ),
            _ => false,
        };
        let mut replay = if finished {
            Self::finished(bytes)
        } else {
            Self::scanned(bytes)
        }
        .with_context(|| format!("reading {}", path.display()))?;
        let (mut count, mut duration, mut topics) = (0, 0.0f64, BTreeSet::new());
        for m in replay.messages() {
            let m = m.with_context(|| format!("reading {}", path.display()))?;
            count += 1;
            duration = duration.max(m.log_time as f64 * 1e-9);
            if !topics.contains(&m.channel.topic) {
                topics.insert(m.channel.topic.clone());
            }
        }
        (replay.message_count, replay.duration) = (count, duration);
        // A testbed's run records its soil contact every step, a rover's its status.
        let soil = [topic::SOIL_CONTACT, rover::topic::STATUS]
            .iter()
            .any(|t| topics.contains(*t));
        replay.topics = topics;
        if !soil {
            let what = match &replay.truncated {
                Some(why) => format!("is truncated ({why}) before its first complete chunk"),
                None => format!(
                    "is not a testbed-sim recording (no {} or {} messages)",
                    topic::SOIL_CONTACT,
                    rover::topic::STATUS
                ),
            };
            bail!("{} {what}", path.display());
        }
        Ok(replay)
    }

    /// A finished file: the messages by stream, attachments and metadata through the summary.
    fn finished(bytes: &'a [u8]) -> anyhow::Result<Replay<'a>> {
        let summary = mcap::Summary::read(bytes)?.context("no summary section")?;
        for a in &summary.attachment_indexes {
            check_index(bytes, a.offset, a.length, ATTACHMENT)?;
        }
        for m in &summary.metadata_indexes {
            check_index(bytes, m.offset, m.length, METADATA)?;
        }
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
        Ok(Replay::new(bytes, attachments, metadata, None))
    }

    /// The contents before the messages are counted (by [`Replay::read`]).
    fn new(
        bytes: &'a [u8],
        attachments: Vec<mcap::Attachment<'a>>,
        metadata: BTreeMap<String, BTreeMap<String, String>>,
        truncated: Option<String>,
    ) -> Replay<'a> {
        Replay {
            bytes,
            message_count: 0,
            duration: 0.0,
            attachments,
            metadata,
            truncated,
            topics: BTreeSet::new(),
        }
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
        if why.is_none() {
            // Every record read, but no footer: the stream's own end says where it stops.
            let mut stream = mcap::MessageStream::new_with_options(bytes, lenient)?;
            if let Some(Err(e)) = stream.find(|m| m.is_err()) {
                why = Some(format!("the file ends inside a chunk: {e}"));
            }
        }
        let why = why.unwrap_or_else(|| "no summary or footer".into());
        Ok(Replay::new(bytes, attachments, metadata, Some(why)))
    }

    /// The messages in file order, decoded from the bytes as they are read: every one of a
    /// finished file (an error is an error), those before the first incomplete chunk of a
    /// truncated one.
    pub fn messages(&self) -> impl Iterator<Item = anyhow::Result<mcap::Message<'static>>> + '_ {
        let truncated = self.truncated.is_some();
        let options = if truncated {
            mcap::read::Options::IgnoreEndMagic.into()
        } else {
            Default::default()
        };
        let stream = mcap::MessageStream::new_with_options(self.bytes, options);
        let mut done = false;
        stream.into_iter().flatten().map_while(move |m| {
            if done {
                return None;
            }
            match m {
                Ok(m) => Some(Ok(m)),
                Err(_) if truncated => None,
                Err(e) => {
                    done = true;
                    Some(Err(e.into()))
                }
            }
        })
    }

    /// The simulated time of the last message [s].
    pub fn duration_s(&self) -> f64 {
        self.duration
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
            self.message_count,
            self.duration_s()
        ))
    }
}
