//! A Parquet file's layout checked before polars decodes it. polars 0.52 trusts the counts in
//! a file: a data page that claims a negative number of values is read as 2^64 - n values and
//! the process aborts allocating its validity bitmap, which no `catch_unwind` can catch
//! (found by `tests/fuzz_readers.rs`). This walk reads only the footer and the page headers,
//! through polars' own Parquet layer, and refuses any count that is negative, that disagrees
//! with the counts around it, or that would decode to more memory than a signal table can
//! need.

use polars_parquet::parquet::metadata::FileMetadata;
use polars_parquet::parquet::page::{CompressedPage, DataPageHeader};
use polars_parquet::parquet::read::{get_page_iterator, read_metadata};
use polars_utils::mmap::MemReader;

/// The most decoded bytes a table may claim (rows x columns x 8). A signal table logged at
/// 1 kHz for an hour with 70 columns is 2 GB; anything beyond 8 GB is refused rather than
/// allocated.
pub const MAX_DECODED_BYTES: u64 = 8 << 30;

/// Checks that every count in the Parquet file `bytes` is consistent: row groups against the
/// footer, column chunks against their row group, pages against their chunk, and the
/// decoded size against [`MAX_DECODED_BYTES`]. The error says which count is wrong.
pub fn check_parquet_layout(bytes: Vec<u8>) -> Result<(), String> {
    let file_len = bytes.len();
    let mut reader = MemReader::from_vec(bytes);
    let metadata = read_metadata(&mut reader).map_err(|e| format!("unreadable footer: {e}"))?;
    check_row_counts(&metadata)?;
    for (group_index, group) in metadata.row_groups.iter().enumerate() {
        let rows = group.num_rows();
        for column in group.parquet_columns() {
            let name = column.descriptor().path_in_schema.join(".");
            let place = format!("row group {group_index}, column '{name}'");
            if column.column_chunk().meta_data.is_none() {
                return Err(format!("{place}: the column chunk has no metadata"));
            }
            let values = column.num_values();
            if values < 0 || values as u64 != rows as u64 {
                return Err(format!(
                    "{place}: the chunk claims {values} values for {rows} rows"
                ));
            }
            let range = column.byte_range();
            if range.start > range.end || range.end > file_len as u64 {
                return Err(format!(
                    "{place}: the chunk spans bytes {}..{} of a {file_len}-byte file",
                    range.start, range.end
                ));
            }
            check_pages(column, reader.clone(), file_len, values, &place)?;
        }
    }
    Ok(())
}

/// The footer's row count equals its row groups' and decodes to a bounded size.
fn check_row_counts(metadata: &FileMetadata) -> Result<(), String> {
    let group_rows: u64 = metadata
        .row_groups
        .iter()
        .map(|g| g.num_rows() as u64)
        .sum();
    if group_rows != metadata.num_rows as u64 {
        return Err(format!(
            "the footer claims {} rows, its row groups hold {group_rows}",
            metadata.num_rows
        ));
    }
    let columns = metadata.schema_descr.columns().len() as u64;
    let decoded = group_rows.saturating_mul(columns).saturating_mul(8);
    if decoded > MAX_DECODED_BYTES {
        return Err(format!(
            "the table claims {group_rows} rows of {columns} columns ({decoded} bytes decoded), \
             more than the {MAX_DECODED_BYTES} bytes a signal table is allowed"
        ));
    }
    Ok(())
}

/// Every page of one column chunk: counts non-negative, values adding up to the chunk's, and
/// no page claiming more than 256 bytes a value decompressed (a float takes 8, a run label
/// a few dozen).
fn check_pages(
    column: &polars_parquet::parquet::metadata::ColumnChunkMetadata,
    reader: MemReader,
    file_len: usize,
    chunk_values: i64,
    place: &str,
) -> Result<(), String> {
    let max_page_size = file_len.max(1);
    let pages = get_page_iterator(column, reader, Vec::new(), max_page_size)
        .map_err(|e| format!("{place}: {e}"))?;
    let mut seen: i64 = 0;
    for page in pages {
        let page = page.map_err(|e| format!("{place}: unreadable page: {e}"))?;
        let CompressedPage::Data(page) = page else {
            continue;
        };
        // The page's counts, the number of values first (a v1 header has only that one).
        let counts = match page.header() {
            DataPageHeader::V1(h) => [h.num_values, 0, 0, 0, 0],
            DataPageHeader::V2(h) => [
                h.num_values,
                h.num_nulls,
                h.num_rows,
                h.definition_levels_byte_length,
                h.repetition_levels_byte_length,
            ],
        };
        if let Some(negative) = counts.iter().find(|&&c| c < 0) {
            return Err(format!("{place}: a page header holds the count {negative}"));
        }
        seen += i64::from(counts[0]);
        if seen > chunk_values {
            return Err(format!(
                "{place}: its pages hold more than the chunk's {chunk_values} values"
            ));
        }
        let decoded = page.uncompressed_size() as u64;
        let bound = (i64::from(counts[0]) as u64 + 1) * 256 + 4096;
        if decoded > bound {
            return Err(format!(
                "{place}: a page of {} values claims {decoded} bytes decompressed",
                counts[0]
            ));
        }
    }
    if seen != chunk_values {
        return Err(format!(
            "{place}: its pages hold {seen} of the chunk's {chunk_values} values"
        ));
    }
    Ok(())
}
