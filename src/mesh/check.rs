//! The check of an OBJ's face corners that tobj would overflow on, made before tobj reads the
//! file, over all cores.

use rayon::prelude::*;

/// The first face corner whose texture-coordinate or normal index lies outside the file's, as
/// tobj resolves it (1-based, negative counting back, 0 or -(read so far + 1) meaning none;
/// checked only where the file has such values at all). tobj bounds these indices with
/// unchecked arithmetic (`vt * 2 + 1`, `vn * 3 + 2`), which overflows far out of range: a
/// panic in debug builds; in release a wrapped bound that passes, then an out-of-bounds panic
/// or the wrong normal. So they are rejected here first. Lines tobj fails to parse are left to
/// it; `l` lines of three or more corners are faces to tobj.
///
/// It reads every line before tobj does, so it runs on all cores: the text cut into chunks of
/// whole lines, each chunk's `vt` and `vn` lines counted, then each chunk checked knowing how
/// many came before it.
pub(super) fn attribute_out_of_range(text: &str) -> Option<(usize, tobj::LoadError)> {
    let chunks = line_chunks(text, 4 * rayon::current_num_threads());
    let counts: Vec<[i128; 2]> = chunks
        .par_iter()
        .map(|&(_, c)| attribute_lines(c))
        .collect();
    let totals = counts
        .iter()
        .fold([0, 0], |t, c| [t[0] + c[0], t[1] + c[1]]);
    if totals == [0, 0] {
        return None;
    }
    let mut before = Vec::with_capacity(counts.len());
    counts.iter().fold([0, 0], |b, c| {
        before.push(b);
        [b[0] + c[0], b[1] + c[1]]
    });
    let (at, error) =
        chunks
            .par_iter()
            .zip(before)
            .find_map_first(|(&(start, chunk), before)| {
                let (at, e) = chunk_out_of_range(chunk, before, totals)?;
                Some((start + at, e))
            })?;
    // 1-based: the newlines before the failing line's first byte, plus one.
    Some((
        text.as_bytes()[..at]
            .iter()
            .filter(|&&b| b == b'\n')
            .count()
            + 1,
        error,
    ))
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
