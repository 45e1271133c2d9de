//! BENCHMARKS.md's sections: a run that measures one section (`--specialization --report`,
//! `--batch-cost --report`, `--adaptive --report`) puts it in place of the old one, leaving the
//! rest of the full sweep's report as it was.

use anyhow::{bail, Context as _, Result};

use vkshade::output;

/// Put this run's `section` in place of BENCHMARKS.md's section under `heading`.
pub fn splice_report_section(heading: &str, section: &str) -> Result<()> {
    let path = crate::project::root().join("BENCHMARKS.md");
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}: run `bench --report` first", path.display()))?;
    let Some(spliced) = replace_section(&text, heading, section) else {
        bail!(
            "{}: no \"{heading}\" section to replace: run `bench --report` to write the whole file",
            path.display()
        );
    };
    output::write_atomically(&path, spliced.as_bytes())?;
    eprintln!("replaced the \"{heading}\" section of {}", path.display());
    Ok(())
}

/// `text` with the section whose heading line starts with `heading` (up to the next `## `
/// heading, or the end) replaced by `section`; None where there is no such section.
pub fn replace_section(text: &str, heading: &str, section: &str) -> Option<String> {
    let start = if text.starts_with(heading) {
        0
    } else {
        text.find(&format!("\n{heading}"))? + 1
    };
    let after = start + heading.len();
    let end = text[after..]
        .find("\n## ")
        .map_or(text.len(), |i| after + i + 1);
    let rest = &text[end..];
    let gap = if rest.is_empty() { "\n" } else { "\n\n" };
    Some(format!(
        "{}{}{gap}{rest}",
        &text[..start],
        section.trim_end()
    ))
}

#[cfg(test)]
mod tests {
    use super::replace_section;

    #[test]
    fn a_section_is_replaced_up_to_the_next_heading() {
        let text = "# T\n\n## A\n\nold a\n\n## B (x)\n\nold b\n| row |\n\n## C\n\nc\n";
        let new = replace_section(text, "## B", "## B (y)\n\nnew b\n").unwrap();
        assert_eq!(
            new,
            "# T\n\n## A\n\nold a\n\n## B (y)\n\nnew b\n\n## C\n\nc\n"
        );
        let last = replace_section(text, "## C", "## C\n\nd\n").unwrap();
        assert_eq!(
            last,
            "# T\n\n## A\n\nold a\n\n## B (x)\n\nold b\n| row |\n\n## C\n\nd\n"
        );
        assert_eq!(replace_section(text, "## D", "x"), None);
    }
}
