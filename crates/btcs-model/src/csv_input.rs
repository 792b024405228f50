//! The small CSV files a scenario reads (a controlling function's `x,value` rows, a measured
//! profile's `x,z` rows), through the `csv` crate: `#` comment lines and blank lines skipped,
//! cells trimmed, rows of any width handed over with their line numbers, so that the reader
//! checks each row's width and reports the line of a malformed one.

/// Every row of `text` with its 1-based line number; a row the CSV syntax cannot read (an
/// unclosed quote) is an error naming its line.
pub(crate) fn rows(text: &str) -> impl Iterator<Item = Result<(u64, csv::StringRecord), String>> + '_ {
    // The reader's position of a record is where it began to look for it — before the
    // comment and blank lines it skipped (csv 1.4) — so the record's own line is the first
    // line from there that is neither.
    let line_at = |p: &csv::Position| {
        let mut at = usize::try_from(p.byte()).unwrap_or(usize::MAX).min(text.len());
        while let Some(rest) = text.get(at..) {
            let line = rest.split('\n').next().unwrap_or("");
            let skipped = line.is_empty() || line == "\r" || line.starts_with('#');
            if !skipped || line.len() == rest.len() {
                break;
            }
            at += line.len() + 1;
        }
        1 + text.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count() as u64
    };
    csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes())
        .into_records()
        .map(move |r| {
            r.map(|rec| (rec.position().map_or(0, line_at), rec)).map_err(|e| match e.position() {
                Some(p) => format!("line {}: {e}", line_at(p)),
                None => e.to_string(),
            })
        })
}

#[cfg(test)]
mod tests {
    #[test]
    fn comments_and_blank_lines_are_skipped_and_lines_counted() {
        let rows: Vec<(u64, Vec<String>)> = super::rows("# a comment\nx,z\n\n 1 , 2 \n3,4,5\n")
            .map(|r| r.map(|(l, rec)| (l, rec.iter().map(str::to_string).collect())).unwrap())
            .collect();
        assert_eq!(
            rows,
            vec![
                (2, vec!["x".into(), "z".into()]),
                (4, vec!["1".into(), "2".into()]),
                (5, vec!["3".into(), "4".into(), "5".into()])
            ]
        );
    }
}
