//! A batch's images are encoded and written on a thread of their own, so the next image renders
//! while the last one is encoded: at 1920×1080 a PNG takes as long to encode as a cheap frame
//! takes to render (BENCHMARKS.md, "Batch rendering").
//!
//! One image waits in the channel at most, so a batch holds at most three frames at once (one
//! rendering, one queued, one being written). The main thread logs what the writer reports, in
//! order, and stops at the writer's first failure.

use std::path::PathBuf;
use std::sync::mpsc::{self, Receiver, SyncSender};
use std::time::Instant;

use crate::encoding::Encoding;
use crate::error::Result;
use crate::frame::AnyFrame;
use crate::output::{self, ImageFormat};

/// An image to write.
pub(super) struct Pending {
    pub frame: AnyFrame,
    pub path: PathBuf,
    pub format: ImageFormat,
    pub encoding: Encoding,
    /// When its image started, for the log line.
    pub started: Instant,
}

/// An image written (or not).
pub(super) struct Written {
    pub path: PathBuf,
    pub started: Instant,
    pub result: Result<()>,
}

/// The main thread's ends of the writer's two channels.
pub(super) struct Writer {
    to_writer: Option<SyncSender<Pending>>,
    from_writer: Receiver<Written>,
}

impl Writer {
    /// Start the writer thread in `scope`.
    pub fn start<'s>(scope: &'s std::thread::Scope<'s, '_>) -> Writer {
        let (to_writer, pending) = mpsc::sync_channel::<Pending>(1);
        let (written, from_writer) = mpsc::channel();
        scope.spawn(move || {
            for image in pending {
                let result = write(&image);
                let failed = result.is_err();
                let done = Written {
                    path: image.path,
                    started: image.started,
                    result,
                };
                // After a failure nothing more is written: the run stops there.
                if written.send(done).is_err() || failed {
                    return;
                }
            }
        });
        Writer {
            to_writer: Some(to_writer),
            from_writer,
        }
    }

    /// Queue `image`, waiting while one is already queued; false if the writer has stopped.
    pub fn send(&self, image: Pending) -> bool {
        self.to_writer
            .as_ref()
            .is_some_and(|to| to.send(image).is_ok())
    }

    /// Images written since the last call, without waiting.
    pub fn written(&self) -> Vec<Written> {
        self.from_writer.try_iter().collect()
    }

    /// Let the writer finish what is queued, and every image it wrote since the last call.
    pub fn finish(mut self) -> Vec<Written> {
        self.to_writer = None;
        self.from_writer.iter().collect()
    }
}

fn write(image: &Pending) -> Result<()> {
    super::create_parent(&image.path)?;
    let bytes = output::encode_any(&image.path, &image.frame, image.format, image.encoding)?;
    output::write_atomically(&image.path, &bytes)
}
