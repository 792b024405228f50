//! `histories.parquet`: the recorded histories as an Apache Parquet file, for runs whose CSV
//! would be large (`btcs simulate --format parquet`). pandas (`pd.read_parquet`), polars and
//! Arrow read it directly.
//!
//! One required DOUBLE column per channel, `t` first, in the order of `histories.csv`;
//! Snappy-compressed; row groups of at most [`ROW_GROUP`] records; the SI unit of every
//! column in the file's key–value metadata under `btcs.units` (a JSON object). Values are the
//! same `f64`s as the CSV's, bit for bit.

use std::fs::File;
use std::path::Path;
use std::sync::Arc;

use parquet::basic::{Compression, Repetition, Type as PhysicalType};
use parquet::column::reader::ColumnReader;
use parquet::data_type::DoubleType;
use parquet::file::metadata::KeyValue;
use parquet::file::properties::WriterProperties;
use parquet::file::reader::{FileReader, SerializedFileReader};
use parquet::file::writer::SerializedFileWriter;
use parquet::schema::types::Type;

use crate::pipeline::Outcome;

/// Most records per row group (a reader holds one group's column at a time).
pub const ROW_GROUP: usize = 1 << 20;

fn error(e: parquet::errors::ParquetError) -> std::io::Error {
    std::io::Error::other(e.to_string())
}

/// Writes the histories of `outcome` to `path`.
pub fn write_histories(path: &Path, outcome: &Outcome) -> std::io::Result<()> {
    let r = &outcome.response;
    let names: Vec<&str> = std::iter::once("t").chain(r.channels.iter().map(|c| c.name.as_str())).collect();
    let columns: Vec<&[f64]> =
        std::iter::once(r.time.as_slice()).chain(r.channels.iter().map(|c| c.values.as_slice())).collect();
    let units: Vec<&str> = std::iter::once("s").chain(r.channels.iter().map(|c| c.unit)).collect();
    write_columns(path, &names, &columns, &units, ROW_GROUP)
}

/// Writes equally long `columns` named `names` with their `units`, `row_group` records per
/// row group.
fn write_columns(
    path: &Path,
    names: &[&str],
    columns: &[&[f64]],
    units: &[&str],
    row_group: usize,
) -> std::io::Result<()> {
    let units: serde_json::Map<String, serde_json::Value> =
        names.iter().zip(units).map(|(n, u)| (n.to_string(), (*u).into())).collect();
    let fields = names
        .iter()
        .map(|n| {
            Type::primitive_type_builder(n, PhysicalType::DOUBLE)
                .with_repetition(Repetition::REQUIRED)
                .build()
                .map(Arc::new)
        })
        .collect::<Result<Vec<_>, _>>()
        .map_err(error)?;
    let schema = Arc::new(Type::group_type_builder("histories").with_fields(fields).build().map_err(error)?);
    let props = Arc::new(
        WriterProperties::builder()
            .set_compression(Compression::SNAPPY)
            .set_created_by(format!("btcs {}", env!("CARGO_PKG_VERSION")))
            .set_key_value_metadata(Some(vec![KeyValue::new(
                "btcs.units".to_string(),
                serde_json::Value::Object(units).to_string(),
            )]))
            .build(),
    );
    let mut writer = SerializedFileWriter::new(File::create(path)?, schema, props).map_err(error)?;
    let rows = columns.first().map_or(0, |c| c.len());
    for start in (0..rows.max(1)).step_by(row_group.max(1)) {
        let end = (start + row_group).min(rows);
        let mut group = writer.next_row_group().map_err(error)?;
        for values in columns {
            let mut column =
                group.next_column().map_err(error)?.ok_or_else(|| std::io::Error::other("column count"))?;
            column.typed::<DoubleType>().write_batch(&values[start..end], None, None).map_err(error)?;
            column.close().map_err(error)?;
        }
        group.close().map_err(error)?;
    }
    // Writes the footer and hands the file back, to sync.
    writer.into_inner().map_err(error)?.sync_all()
}

/// Reads a file written by [`write_histories`]: the column names and their values.
pub fn read_histories(path: &Path) -> std::io::Result<(Vec<String>, Vec<Vec<f64>>)> {
    let reader = SerializedFileReader::new(File::open(path)?).map_err(error)?;
    let meta = reader.metadata();
    let names: Vec<String> =
        meta.file_metadata().schema_descr().columns().iter().map(|c| c.name().to_string()).collect();
    let mut columns: Vec<Vec<f64>> = vec![Vec::new(); names.len()];
    for g in 0..meta.num_row_groups() {
        let group = reader.get_row_group(g).map_err(error)?;
        let rows = meta.row_group(g).num_rows() as usize;
        for (k, column) in columns.iter_mut().enumerate() {
            let ColumnReader::DoubleColumnReader(mut typed) = group.get_column_reader(k).map_err(error)?
            else {
                return Err(std::io::Error::other(format!(
                    "{}: column `{}` is not DOUBLE",
                    path.display(),
                    names[k]
                )));
            };
            let before = column.len();
            while column.len() - before < rows {
                let (records, _, _) = typed.read_records(rows, None, None, column).map_err(error)?;
                if records == 0 {
                    break;
                }
            }
        }
    }
    Ok((names, columns))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_come_back_bit_for_bit_across_row_groups() {
        let path = std::env::temp_dir().join(format!("btcs-parquet-{}.parquet", std::process::id()));
        let t: Vec<f64> = (0..100).map(|i| i as f64 * 1e-4).collect();
        let w: Vec<f64> = (0..100).map(|i| (i as f64).sin() * 1e-3 + f64::EPSILON * i as f64).collect();
        let odd = [f64::MIN_POSITIVE, -0.0, 1e308, -1e-308, 3.0];
        let z: Vec<f64> = (0..100).map(|i| odd[i % odd.len()]).collect();
        // 7 records per group: 15 groups, the last one short.
        write_columns(&path, &["t", "w", "car2.wheel1.contact"], &[&t, &w, &z], &["s", "m", "N"], 7).unwrap();
        let (names, cols) = read_histories(&path).unwrap();
        assert_eq!(names, ["t", "w", "car2.wheel1.contact"]);
        for (a, b) in cols.iter().zip([&t, &w, &z]) {
            assert_eq!(
                a.iter().map(|x| x.to_bits()).collect::<Vec<_>>(),
                b.iter().map(|x| x.to_bits()).collect::<Vec<_>>()
            );
        }
        let reader = SerializedFileReader::new(File::open(&path).unwrap()).unwrap();
        assert_eq!(reader.metadata().num_row_groups(), 15);
        let _ = std::fs::remove_file(path);
    }
}
