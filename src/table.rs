//! CSV tables, written and read through the `csv` crate.
//!
//! Written: numbers in Rust's shortest round-trip form (`{}` of an `f64`), so that a reader
//! parsing them with a correctly rounded parser gets back the same doubles; fields quoted only
//! where they must be (a name with a comma, which the scenario checks refuse anyway); `\n`
//! line ends; every row as wide as the header (the writer refuses a ragged table).
//!
//! Read: strictly — every row as wide as the header, every cell where a number is expected a
//! number — with errors that name the file, the line and the column. A malformed row is an
//! error, never skipped.

use std::fmt::{Display, Write as _};
use std::io::Write;
use std::path::Path;

/// A CSV writer that takes any displayable value as a cell.
pub struct TableWriter<W: Write> {
    csv: csv::Writer<W>,
    cell: String,
}

/// A writer's error as an I/O error: the underlying one, or the CSV error's message (a row
/// of the wrong width).
fn io(e: csv::Error) -> std::io::Error {
    let message = e.to_string();
    match e.into_kind() {
        csv::ErrorKind::Io(e) => e,
        _ => std::io::Error::other(message),
    }
}

impl<W: Write> TableWriter<W> {
    /// A writer into `out`.
    pub fn new(out: W) -> Self {
        Self { csv: csv::WriterBuilder::new().from_writer(out), cell: String::with_capacity(32) }
    }

    /// Writes a whole row of text cells (a header).
    pub fn row<I, S>(&mut self, cells: I) -> std::io::Result<()>
    where
        I: IntoIterator<Item = S>,
        S: AsRef<[u8]>,
    {
        self.csv.write_record(cells).map_err(io)
    }

    /// Appends one cell to the current row.
    pub fn cell(&mut self, value: impl Display) -> std::io::Result<()> {
        self.cell.clear();
        // Writing into a String cannot fail.
        let _ = write!(self.cell, "{value}");
        self.csv.write_field(self.cell.as_bytes()).map_err(io)
    }

    /// Ends the current row.
    pub fn end_row(&mut self) -> std::io::Result<()> {
        self.csv.write_record(None::<&[u8]>).map_err(io)
    }

    /// Hands what is buffered to the underlying writer and flushes it.
    pub fn flush(&mut self) -> std::io::Result<()> {
        self.csv.flush()
    }

    /// Flushes and returns the underlying writer.
    pub fn into_inner(self) -> std::io::Result<W> {
        self.csv.into_inner().map_err(|e| e.into_error())
    }
}

/// A CSV table built in memory by `fill`.
pub fn to_string(
    fill: impl FnOnce(&mut TableWriter<Vec<u8>>) -> std::io::Result<()>,
) -> std::io::Result<String> {
    let mut w = TableWriter::new(Vec::new());
    fill(&mut w)?;
    let bytes = w.into_inner()?;
    String::from_utf8(bytes).map_err(std::io::Error::other)
}

/// A table of numbers read from a file: its header and one column per header field.
#[derive(Debug, Clone, PartialEq)]
pub struct NumericTable {
    /// Column names.
    pub header: Vec<String>,
    /// One column per name, in order.
    pub columns: Vec<Vec<f64>>,
}

/// Reads `text` (named `file` in messages) as a header and rows of numbers, strictly.
pub fn read_numeric(text: &str, file: &str) -> Result<NumericTable, String> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).from_reader(text.as_bytes());
    let header: Vec<String> =
        reader.headers().map_err(|e| format!("{file}: {e}"))?.iter().map(str::to_string).collect();
    if header.is_empty() || header.iter().all(String::is_empty) {
        return Err(format!("{file}: empty (no header row)"));
    }
    let mut columns = vec![Vec::new(); header.len()];
    for record in reader.records() {
        let record = record.map_err(|e| located(file, &e))?;
        let line = record.position().map_or(0, |p| p.line());
        for (k, cell) in record.iter().enumerate() {
            let x = cell
                .parse::<f64>()
                .map_err(|_| format!("{file}:{line}: column `{}`: `{cell}` is not a number", header[k]))?;
            columns[k].push(x);
        }
    }
    Ok(NumericTable { header, columns })
}

/// A reader's error with the file and line it was found at.
pub fn located(file: &str, e: &csv::Error) -> String {
    match e.kind() {
        csv::ErrorKind::UnequalLengths { pos, expected_len, len } => format!(
            "{file}:{}: {len} fields where the header has {expected_len}",
            pos.as_ref().map_or(0, |p| p.line())
        ),
        _ => format!("{file}: {e}"),
    }
}

/// Reads the file at `path` as a [`NumericTable`].
pub fn read_numeric_file(path: &Path) -> Result<NumericTable, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    read_numeric(&text, &path.display().to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_go_out_in_shortest_form_and_come_back_the_same() {
        let values = [0.1, -3.0e-300, 1.0 / 3.0, 6.02e23, f64::MIN_POSITIVE, 0.0, -0.0];
        let text = to_string(|w| {
            w.row(["a", "b"])?;
            for v in values {
                w.cell(v)?;
                w.cell(-v)?;
                w.end_row()?;
            }
            Ok(())
        })
        .unwrap();
        assert!(text.starts_with("a,b\n0.1,-0.1\n"), "{text}");
        let back = read_numeric(&text, "t.csv").unwrap();
        assert_eq!(back.header, ["a", "b"]);
        for (k, v) in values.iter().enumerate() {
            assert_eq!(back.columns[0][k].to_bits(), v.to_bits());
            assert_eq!(back.columns[1][k].to_bits(), (-v).to_bits());
        }
    }

    #[test]
    fn a_malformed_row_is_an_error_with_its_line_never_skipped() {
        let short = read_numeric("t,x\n0,1\n1\n2,3\n", "h.csv").unwrap_err();
        assert_eq!(short, "h.csv:3: 1 fields where the header has 2");
        let word = read_numeric("t,x\n0,1\n1,abc\n", "h.csv").unwrap_err();
        assert_eq!(word, "h.csv:3: column `x`: `abc` is not a number");
        assert!(read_numeric("", "e.csv").unwrap_err().contains("empty"));
    }

    #[test]
    fn a_ragged_table_is_refused_by_the_writer() {
        let r = to_string(|w| {
            w.row(["a", "b"])?;
            w.cell(1)?;
            w.end_row()
        });
        let e = r.unwrap_err().to_string();
        assert!(e.contains("1 fields"), "{e}");
    }
}
