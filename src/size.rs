//! Byte sizes as people read and write them: [`format`] prints one short, for messages and the
//! `memory` line; [`parse`] reads one as `--max-memory` takes it.

/// `bytes` written short: "512 B", "3.5 KiB", "16.0 MiB", "1.5 GiB" (powers of 1024, one
/// decimal), through bytesize's IEC display.
pub fn format(bytes: u64) -> String {
    bytesize::ByteSize::b(bytes).display().iec().to_string()
}

/// A size as `--max-memory` takes it: a number of bytes with an optional unit K, M, G or T
/// (powers of 1024; "KiB", "MB", "gb" and the like mean the same), e.g. "8G", "512MiB", "1.5g".
///
/// Not bytesize's parser: that reads "K", "KB", "M" and "G" as powers of 1000, and this
/// syntax (README, `--max-memory`) has always meant powers of 1024 for every spelling.
pub fn parse(text: &str) -> std::result::Result<u64, String> {
    let t = text.trim();
    let split = t
        .find(|c: char| !(c.is_ascii_digit() || c == '.'))
        .unwrap_or(t.len());
    let (number, unit) = t.split_at(split);
    let value: f64 = number
        .parse()
        .map_err(|_| format!("{text:?} is not a size: write e.g. 8G, 512M or 2000000000"))?;
    let scale: u64 = match unit.trim().to_ascii_lowercase().as_str() {
        "" | "b" => 1,
        "k" | "kb" | "kib" => 1 << 10,
        "m" | "mb" | "mib" => 1 << 20,
        "g" | "gb" | "gib" => 1 << 30,
        "t" | "tb" | "tib" => 1 << 40,
        _ => return Err(format!("{text:?}: unknown unit: use K, M, G or T")),
    };
    let bytes = value * scale as f64;
    if !(bytes.is_finite() && bytes >= 1.0) || bytes >= u64::MAX as f64 {
        return Err(format!("{text:?} is out of range: give at least one byte"));
    }
    Ok(bytes as u64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_parse_with_units() {
        assert_eq!(parse("123"), Ok(123));
        assert_eq!(parse("8G"), Ok(8 << 30));
        assert_eq!(parse("512MiB"), Ok(512 << 20));
        assert_eq!(parse("1.5g"), Ok(3 << 29));
        assert_eq!(parse(" 2 kb "), Ok(2048));
        assert!(parse("lots").is_err());
        assert!(parse("0").is_err());
        assert!(parse("3X").unwrap_err().contains("unit"));
        assert!(parse("1KiBB").is_err() && parse("1Kiiib").is_err());
        assert_eq!(parse("1gb"), Ok(1 << 30));
        assert!(parse("1e30T").is_err());
    }

    /// What the three formatters this replaced printed (budget's and input's, the same rule,
    /// and the renderer's limit messages, which now print the same way).
    #[test]
    fn sizes_print_short() {
        assert_eq!(format(0), "0 B");
        assert_eq!(format(512), "512 B");
        assert_eq!(format(1023), "1023 B");
        assert_eq!(format(1024), "1.0 KiB");
        assert_eq!(format(3 << 10 | 512), "3.5 KiB");
        assert_eq!(format(3 << 20), "3.0 MiB");
        assert_eq!(format(16 << 20), "16.0 MiB");
        assert_eq!(format((16 << 20) + 1), "16.0 MiB");
        // Just under a unit rounds up to 1024 of the smaller one, as before.
        assert_eq!(format((1 << 20) - 1), "1024.0 KiB");
        assert_eq!(format(3 << 29), "1.5 GiB");
        assert_eq!(format(4 << 30), "4.0 GiB");
        assert_eq!(format(1 << 40), "1.0 TiB");
        // Past TiB (the old table's last unit): PiB and EiB, not 16777216.0 TiB.
        assert_eq!(format(u64::MAX), "16.0 EiB");
    }
}
