//! The check of an OBJ's face corners that tobj would overflow on, run beside tobj: tobj reads
//! the text only as far as the check has passed it, so it never sees a corner the check
//! rejects, and the check costs little more than its first pass.

use std::io::{BufRead, Read};
use std::sync::{Condvar, Mutex};

use rayon::prelude::*;

/// `parse` (tobj) run on `text` while [`attribute_out_of_range`]'s check runs beside it:
/// `parse` reads through a [`Gated`] reader that hands it only text the check has passed. The
/// check's failure (the 1-based line and tobj's error for it), if any, wins over whatever
/// `parse` made of the text before it.
pub(super) fn parse_checked<T>(
    text: &str,
    parse: impl FnOnce(&mut Gated) -> T,
) -> Result<T, (usize, tobj::LoadError)> {
    // Pieces of about 1 MiB, so tobj waits little for the first.
    let chunks = line_chunks(text, text.len() >> 20);
    let counts: Vec<[i128; 2]> = chunks
        .par_iter()
        .map(|&(_, c)| attribute_lines(c))
        .collect();
    let totals = counts
        .iter()
        .fold([0, 0], |t, c| [t[0] + c[0], t[1] + c[1]]);
    let gate = Gate {
        state: Mutex::new(Frontier {
            checked: 0,
            failed: false,
        }),
        moved: Condvar::new(),
    };
    let mut reader = Gated {
        text: text.as_bytes(),
        at: 0,
        gate: &gate,
    };
    if totals == [0, 0] {
        // Nothing to check: the whole text is open.
        gate.open(text.len());
        return Ok(parse(&mut reader));
    }
    let (parsed, failed) = std::thread::scope(|s| {
        let checker = s.spawn(|| {
            // Closes the gate if the check ends any other way than through its end.
            let mut guard = Closing {
                gate: &gate,
                through: false,
            };
            let mut before = [0, 0];
            for (&(start, chunk), count) in chunks.iter().zip(&counts) {
                if let Some((at, e)) = chunk_out_of_range(chunk, before, totals) {
                    return Some((start + at, e));
                }
                before = [before[0] + count[0], before[1] + count[1]];
                gate.open(start + chunk.len());
            }
            guard.through = true;
            None
        });
        let parsed = parse(&mut reader);
        (parsed, checker.join())
    });
    match failed {
        Ok(None) => Ok(parsed),
        Ok(Some((at, error))) => Err((line_of(text, at), error)),
        // The check panicked (a bug): tobj saw text only up to where it stopped.
        Err(_) => Err((line_of(text, reader.at), tobj::LoadError::ReadError)),
    }
}

/// The 1-based line of byte `at`: the newlines before it, plus one.
fn line_of(text: &str, at: usize) -> usize {
    text.as_bytes()[..at.min(text.len())]
        .iter()
        .filter(|&&b| b == b'\n')
        .count()
        + 1
}

/// How far the check has passed the text, shared between the checker and the reader.
struct Gate {
    state: Mutex<Frontier>,
    moved: Condvar,
}

struct Frontier {
    /// Bytes checked: the reader may hand out text up to here.
    checked: usize,
    /// The check failed or ended early: the reader ends where it is.
    failed: bool,
}

impl Gate {
    fn open(&self, checked: usize) {
        // A poisoned lock only means the other side panicked; its data is still usable.
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        state.checked = checked;
        self.moved.notify_all();
    }

    fn close(&self) {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        state.failed = true;
        self.moved.notify_all();
    }

    /// The end of the text the reader may hand out from `at`: past `at` once the check has
    /// got there, `at` itself (the end) once the check has failed.
    fn wait_past(&self, at: usize, len: usize) -> usize {
        let mut state = self.state.lock().unwrap_or_else(|e| e.into_inner());
        while state.checked <= at && !state.failed && at < len {
            state = self.moved.wait(state).unwrap_or_else(|e| e.into_inner());
        }
        if state.failed {
            at
        } else {
            state.checked.max(at)
        }
    }
}

/// Closes its gate when dropped unless `through` (the check went through to the end), so a
/// check that fails, or panics, never leaves tobj waiting.
struct Closing<'a> {
    gate: &'a Gate,
    through: bool,
}

impl Drop for Closing<'_> {
    fn drop(&mut self) {
        if !self.through {
            self.gate.close();
        }
    }
}

/// The text as far as the check has passed it, for tobj to read.
pub(super) struct Gated<'a> {
    text: &'a [u8],
    at: usize,
    gate: &'a Gate,
}

impl Read for Gated<'_> {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let n = {
            let open = self.fill_buf()?;
            let n = open.len().min(out.len());
            out[..n].copy_from_slice(&open[..n]);
            n
        };
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Gated<'_> {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        let end = self.gate.wait_past(self.at, self.text.len());
        Ok(&self.text[self.at..end.min(self.text.len())])
    }

    fn consume(&mut self, n: usize) {
        self.at = (self.at + n).min(self.text.len());
    }
}

/// The first face corner whose texture-coordinate or normal index lies outside the file's, as
/// tobj resolves it (1-based, negative counting back, 0 or -(read so far + 1) meaning none;
/// checked only where the file has such values at all). tobj bounds these indices with
/// unchecked arithmetic (`vt * 2 + 1`, `vn * 3 + 2`), which overflows far out of range: a
/// panic in debug builds; in release a wrapped bound that passes, then an out-of-bounds panic
/// or the wrong normal. So they are rejected first ([`parse_checked`]). Lines tobj fails to
/// parse are left to it; `l` lines of three or more corners are faces to tobj.
#[cfg(test)]
fn attribute_out_of_range(text: &str) -> Option<(usize, tobj::LoadError)> {
    parse_checked(text, |r| std::io::copy(r, &mut std::io::sink())).err()
}

/// `text` cut into at most about `count` pieces of whole lines, each with its byte offset.
fn line_chunks(text: &str, count: usize) -> Vec<(usize, &str)> {
    let size = text.len().div_ceil(count.max(1)).max(1 << 16);
    let mut chunks = Vec::new();
    let mut start = 0;
    while start < text.len() {
        let end = match text.as_bytes()[(start + size).min(text.len())..]
            .iter()
            .position(|&b| b == b'\n')
        {
            Some(i) => (start + size).min(text.len()) + i + 1,
            None => text.len(),
        };
        chunks.push((start, &text[start..end]));
        start = end;
    }
    chunks
}

/// What a line is to the check, from its first word.
enum Line<'a> {
    Texcoord,
    Normal,
    /// An `f` or `l` line with its corners (a word iterator over the rest).
    Face(Corners<'a>),
    Other,
}

/// The words after a face line's keyword: Unicode whitespace (as `split_whitespace`) where the
/// line has a non-ASCII byte, else the ASCII bytes str's whitespace includes, read bytewise:
/// the common case, several times faster.
#[derive(Clone)]
enum Corners<'a> {
    Ascii(&'a [u8]),
    Unicode(std::str::SplitWhitespace<'a>),
}

impl<'a> Iterator for Corners<'a> {
    type Item = &'a [u8];
    fn next(&mut self) -> Option<&'a [u8]> {
        match self {
            Corners::Ascii(rest) => {
                let start = rest.iter().position(|b| !is_space(b))?;
                let word = &rest[start..];
                let end = word.iter().position(is_space).unwrap_or(word.len());
                *rest = &word[end..];
                Some(&word[..end])
            }
            Corners::Unicode(words) => words.next().map(str::as_bytes),
        }
    }
}

/// The ASCII characters `char::is_whitespace` is true for.
#[inline]
fn is_space(b: &u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | 0x0b | 0x0c | b'\r')
}

/// The line's kind by its first word, read bytewise: a non-ASCII byte before that word ends
/// (where Unicode whitespace could be) sends the whole line through `split_whitespace`.
fn classify(line: &str) -> Line<'_> {
    let bytes = line.as_bytes();
    let start = bytes
        .iter()
        .position(|b| !is_space(b))
        .unwrap_or(bytes.len());
    let word = &bytes[start..];
    let end = word
        .iter()
        .position(|b| is_space(b) || !b.is_ascii())
        .unwrap_or(word.len());
    if word.get(end).is_some_and(|b| !b.is_ascii()) {
        let mut words = line.split_whitespace();
        return kind(words.next().map(str::as_bytes), Corners::Unicode(words));
    }
    let rest = &line[start + end..];
    let corners = if rest.is_ascii() {
        Corners::Ascii(rest.as_bytes())
    } else {
        Corners::Unicode(rest.split_whitespace())
    };
    kind((end > 0).then_some(&word[..end]), corners)
}

fn kind<'a>(first: Option<&[u8]>, corners: Corners<'a>) -> Line<'a> {
    match first {
        Some(b"vt") => Line::Texcoord,
        Some(b"vn") => Line::Normal,
        Some(b"f" | b"l") => Line::Face(corners),
        _ => Line::Other,
    }
}

/// `word` as `str::parse::<isize>` reads it (an optional sign, then decimal digits, within
/// range), without building a str.
fn parse_index(word: &[u8]) -> Option<isize> {
    let (negative, digits) = match word {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, word),
    };
    if digits.is_empty() {
        return None;
    }
    let mut value: isize = 0;
    for &d in digits {
        if !d.is_ascii_digit() {
            return None;
        }
        let d = (d - b'0') as isize;
        // Accumulated with the sign, so isize::MIN reads as str's parse reads it.
        value = value.checked_mul(10)?;
        value = if negative {
            value.checked_sub(d)?
        } else {
            value.checked_add(d)?
        };
    }
    Some(value)
}

/// The error for `corner` (`v/vt/vn`) if its vt or vn index lies outside the file's.
fn corner_out_of_range(
    corner: &[u8],
    before: [i128; 2],
    totals: [i128; 2],
) -> Option<tobj::LoadError> {
    for (k, part) in corner.split(|&b| b == b'/').enumerate().skip(1).take(2) {
        let Some(x) = parse_index(part) else {
            continue;
        };
        let (x, n) = (x as i128, k - 1);
        let index = if x < 0 { before[n] + x } else { x - 1 };
        if totals[n] > 0 && index != -1 && !(0..totals[n]).contains(&index) {
            let error = [
                tobj::LoadError::FaceTexCoordOutOfBounds,
                tobj::LoadError::FaceNormalOutOfBounds,
            ];
            return Some(error[n]);
        }
    }
    None
}

/// How many `vt` and `vn` lines `chunk` has.
fn attribute_lines(chunk: &str) -> [i128; 2] {
    let mut counts = [0, 0];
    for line in chunk.lines() {
        match classify(line) {
            Line::Texcoord => counts[0] += 1,
            Line::Normal => counts[1] += 1,
            _ => {}
        }
    }
    counts
}

/// [`attribute_out_of_range`] over one chunk, with `before` `vt` and `vn` lines ahead of it:
/// the byte offset in `chunk` of the failing line, and the error.
fn chunk_out_of_range(
    chunk: &str,
    mut before: [i128; 2],
    totals: [i128; 2],
) -> Option<(usize, tobj::LoadError)> {
    let mut offset = 0;
    for raw in chunk.split_inclusive('\n') {
        let at = offset;
        offset += raw.len();
        match classify(raw) {
            Line::Texcoord => before[0] += 1,
            Line::Normal => before[1] += 1,
            Line::Face(corners) => {
                // One scan: a line of fewer than three corners is no face, whatever it holds.
                let (mut count, mut failed) = (0, None);
                for corner in corners {
                    count += 1;
                    if failed.is_none() {
                        failed = corner_out_of_range(corner, before, totals);
                    }
                }
                if let Some(e) = failed.filter(|_| count >= 3) {
                    return Some((at, e));
                }
            }
            Line::Other => {}
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_gated_check_finds_the_line_past_many_pieces() {
        // About 3 MiB: tobj's reader waits on the check piece by piece.
        let mut text = String::from("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\n");
        while text.len() < 3 << 20 {
            text.push_str("f 1//1 2//1 3//1\n");
        }
        let lines = text.lines().count();
        let mut read = Vec::new();
        let whole = parse_checked(&text, |r| r.read_to_end(&mut read).map(|_| ()));
        assert!(matches!(whole, Ok(Ok(()))));
        assert_eq!(read, text.as_bytes());
        for (corner, error) in [
            ("f 1//1 2//2 3//1\n", tobj::LoadError::FaceNormalOutOfBounds),
            (
                "f 1//-3 2//1 3//1\n",
                tobj::LoadError::FaceNormalOutOfBounds,
            ),
            (
                "f 1/2/1 2//1 3//1\n",
                tobj::LoadError::FaceTexCoordOutOfBounds,
            ),
        ] {
            let bad = format!("vt 0 0\n{text}{corner}f 1//1 2//1 3//1\n");
            assert_eq!(
                attribute_out_of_range(&bad),
                Some((lines + 2, error)),
                "{corner}"
            );
        }
        let mut read = Vec::new();
        let bad = format!("{text}f 1//9 2//1 3//1\n{text}");
        let cut = parse_checked(&bad, |r| r.read_to_end(&mut read).map(|_| ()));
        assert!(cut.is_err());
        // The reader stopped at the failing line's piece, never past it.
        assert!(read.len() <= text.len() + (2 << 20), "{}", read.len());
    }

    #[test]
    fn indices_read_as_str_parse_reads_them() {
        for word in [
            "0",
            "12",
            "-3",
            "+4",
            "",
            "-",
            "+",
            "1x",
            "٣",
            "9223372036854775807",
            "9223372036854775808",
            "-9223372036854775808",
            "-9223372036854775809",
            "--1",
        ] {
            assert_eq!(
                parse_index(word.as_bytes()),
                word.parse::<isize>().ok(),
                "{word:?}"
            );
        }
    }

    #[test]
    fn words_split_as_split_whitespace_splits_them() {
        for line in [
            "f 1 2 3",
            "f\t1\x0b2\x0c3\r\n",
            "f 1\u{a0}2 3",
            "  l 1/2/3 4//5 6",
            "vn 0 0 1",
            "vt 0 0",
            "fx 1 2 3",
            "",
            "\n",
        ] {
            let expected: Vec<&str> = line.split_whitespace().skip(1).collect();
            let words: Vec<&[u8]> = match classify(line) {
                Line::Face(corners) => corners.collect(),
                _ => Vec::new(),
            };
            let first = line.split_whitespace().next();
            if matches!(first, Some("f" | "l")) {
                let expected: Vec<&[u8]> = expected.iter().map(|w| w.as_bytes()).collect();
                assert_eq!(words, expected, "{line:?}");
            } else {
                assert!(words.is_empty(), "{line:?}");
            }
        }
    }
}
