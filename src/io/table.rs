//! The CSV table writer of every CSV file the crate writes.
//!
//! A [`CsvTable`] is a header line and then data rows, built field by field into text:
//! numbers through [`format_f64`] (shortest round trip), counts, identifiers and free text.
//! Fields are separated by `,` and rows end with `\n`. A NaN or infinite number is refused
//! with [`OutputError::NonFinite`] naming the file, the column (its header name) and the
//! zero-based data row; a row with the wrong number of fields with
//! [`OutputError::RowLength`]. The caller writes the text only once the whole table is
//! built (or, with [`write_csv_atomic`], streams it into a temporary file that becomes the
//! file only on success), so a refused value never leaves a file behind.
//!
//! Quoting: identifiers and header names are written as they are, quoted (RFC 4180, `"`
//! doubled) only when they contain `,`, `"` or a line break; free text
//! ([`CsvTable::quoted`]) is always quoted, with `"` written as `'`.

use std::io::{self, Write};
use std::path::{Path, PathBuf};

use super::OutputError;
use super::atomic::AtomicWriter;
use super::float::format_f64;

/// A CSV table being built: the header is written on creation, then fields row by row.
#[derive(Debug, Clone)]
pub struct CsvTable {
    path: PathBuf,
    columns: Vec<String>,
    text: String,
    /// Zero-based index of the row being written.
    row: usize,
    /// Fields written in the current row.
    col: usize,
}

/// Appends `s` as a CSV field, quoted only when it has to be.
fn push_plain(out: &mut String, s: &str) {
    if s.contains([',', '"', '\n', '\r']) {
        out.push('"');
        out.push_str(&s.replace('"', "\"\""));
        out.push('"');
    } else {
        out.push_str(s);
    }
}

impl CsvTable {
    /// A table for the file `path` (named in errors) with the given header.
    pub fn new<S: AsRef<str>>(
        path: impl Into<PathBuf>,
        columns: impl IntoIterator<Item = S>,
    ) -> Self {
        let columns: Vec<String> = columns
            .into_iter()
            .map(|c| c.as_ref().to_string())
            .collect();
        let mut text = String::new();
        for (j, c) in columns.iter().enumerate() {
            if j > 0 {
                text.push(',');
            }
            push_plain(&mut text, c);
        }
        text.push('\n');
        Self {
            path: path.into(),
            columns,
            text,
            row: 0,
            col: 0,
        }
    }

    /// Reserves room for `additional` more bytes of text.
    pub fn reserve(&mut self, additional: usize) {
        self.text.reserve(additional);
    }

    fn separate(&mut self) {
        if self.col > 0 {
            self.text.push(',');
        }
        self.col += 1;
    }

    /// A number; NaN and infinities are refused.
    ///
    /// # Errors
    /// [`OutputError::NonFinite`] naming the file, the column and the row.
    pub fn number(&mut self, v: f64) -> Result<(), OutputError> {
        if !v.is_finite() {
            return Err(OutputError::NonFinite {
                path: self.path.clone(),
                column: self
                    .columns
                    .get(self.col)
                    .cloned()
                    .unwrap_or_else(|| format!("#{}", self.col + 1)),
                row: self.row,
                value: v,
            });
        }
        self.separate();
        format_f64(v, &mut self.text);
        Ok(())
    }

    /// A number, or an empty field for `None` (an undefined value).
    ///
    /// # Errors
    /// As [`CsvTable::number`].
    pub fn optional(&mut self, v: Option<f64>) -> Result<(), OutputError> {
        match v {
            Some(v) => self.number(v),
            None => {
                self.empty();
                Ok(())
            }
        }
    }

    /// An empty field (an undefined value).
    pub fn empty(&mut self) {
        self.separate();
    }

    /// A count or an index.
    pub fn count(&mut self, n: usize) {
        self.separate();
        // writing into a String cannot fail
        let _ = std::fmt::Write::write_fmt(&mut self.text, format_args!("{n}"));
    }

    /// An identifier (controller id, status word, system name), quoted only if needed.
    pub fn text(&mut self, s: &str) {
        self.separate();
        push_plain(&mut self.text, s);
    }

    /// Free text (a status or failure message), always quoted, `"` written as `'`.
    pub fn quoted(&mut self, s: &str) {
        self.separate();
        self.text.push('"');
        self.text.push_str(&s.replace('"', "'"));
        self.text.push('"');
    }

    /// Ends the current row.
    ///
    /// # Errors
    /// [`OutputError::RowLength`] when the row does not have one field per column.
    pub fn end_row(&mut self) -> Result<(), OutputError> {
        if self.col != self.columns.len() {
            return Err(OutputError::RowLength {
                path: self.path.clone(),
                row: self.row,
                expected: self.columns.len(),
                got: self.col,
            });
        }
        self.text.push('\n');
        self.row += 1;
        self.col = 0;
        Ok(())
    }

    /// A whole row of numbers; its length is checked before its values.
    ///
    /// # Errors
    /// [`OutputError::RowLength`], then as [`CsvTable::number`].
    pub fn number_row(&mut self, values: &[f64]) -> Result<(), OutputError> {
        if self.col + values.len() != self.columns.len() {
            return Err(OutputError::RowLength {
                path: self.path.clone(),
                row: self.row,
                expected: self.columns.len(),
                got: self.col + values.len(),
            });
        }
        for &v in values {
            self.number(v)?;
        }
        self.end_row()
    }

    /// Takes the text of the completed rows written so far (for streaming); the table keeps
    /// counting rows.
    fn take_completed(&mut self) -> String {
        debug_assert_eq!(self.col, 0, "taken in the middle of a row");
        std::mem::take(&mut self.text)
    }

    /// Writes the text of the completed rows to `w` and clears it, keeping its capacity.
    fn drain_into(&mut self, w: &mut impl Write) -> io::Result<()> {
        debug_assert_eq!(self.col, 0, "drained in the middle of a row");
        w.write_all(self.text.as_bytes())?;
        self.text.clear();
        Ok(())
    }

    /// The CSV text.
    pub fn into_text(self) -> String {
        self.text
    }
}

/// Bytes of text a [`CsvStream`] collects before it writes them to its file.
const STREAM_CHUNK: usize = 1 << 16;

/// A CSV file of `f64` rows written as the rows come, in bounded memory: the rows go
/// through a [`CsvTable`] (the format of every CSV file of the crate) into an
/// [`AtomicWriter`], in chunks of 64 KiB. The file appears only on [`commit`](Self::commit);
/// dropped uncommitted (an error, an interrupted run), its temporary file is removed.
#[derive(Debug)]
pub struct CsvStream {
    path: PathBuf,
    table: CsvTable,
    writer: AtomicWriter,
}

impl CsvStream {
    /// Starts the file `path` with its header.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming `path` (a missing or unwritable folder).
    pub fn create<S: AsRef<str>>(
        path: &Path,
        header: impl IntoIterator<Item = S>,
    ) -> Result<Self, OutputError> {
        let writer = AtomicWriter::create(path).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Ok(Self::with_writer(writer, header))
    }

    /// Starts the file of `writer` (created earlier, e.g. before a run) with its header.
    pub fn with_writer<S: AsRef<str>>(
        writer: AtomicWriter,
        header: impl IntoIterator<Item = S>,
    ) -> Self {
        let path = writer.target().to_path_buf();
        let mut table = CsvTable::new(&path, header);
        table.reserve(STREAM_CHUNK + 4096);
        Self {
            path,
            table,
            writer,
        }
    }

    /// Data rows written so far.
    pub fn rows(&self) -> usize {
        self.table.row
    }

    fn io_err(&self) -> impl FnOnce(io::Error) -> OutputError + '_ {
        |source| OutputError::Io {
            path: self.path.clone(),
            source,
        }
    }

    /// Appends one row. Allocation-free once the chunk buffer has grown.
    ///
    /// # Errors
    /// As [`CsvTable::number_row`]; [`OutputError::Io`] when a chunk cannot be written.
    pub fn number_row(&mut self, values: &[f64]) -> Result<(), OutputError> {
        self.table.number_row(values)?;
        if self.table.text.len() >= STREAM_CHUNK {
            let r = self.table.drain_into(&mut self.writer);
            r.map_err(self.io_err())?;
        }
        Ok(())
    }

    /// Writes the rest and syncs the temporary file, not yet in place: after it,
    /// [`commit`](Self::commit) needs no more room on the disk.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file (e.g. a full disk).
    pub fn sync(&mut self) -> Result<(), OutputError> {
        let r = self.table.drain_into(&mut self.writer);
        r.map_err(self.io_err())?;
        let r = self.writer.sync();
        r.map_err(self.io_err())
    }

    /// Writes the rest into the temporary file and returns its writer, to be staged with
    /// the folder's other files ([`super::manifest::OutputFiles::stage`]).
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file (e.g. a full disk).
    pub fn into_writer(mut self) -> Result<AtomicWriter, OutputError> {
        let r = self.table.drain_into(&mut self.writer);
        r.map_err(self.io_err())?;
        Ok(self.writer)
    }

    /// Writes the rest, flushes, syncs and renames the file into place.
    ///
    /// # Errors
    /// [`OutputError::Io`] naming the file.
    pub fn commit(mut self) -> Result<(), OutputError> {
        let r = self.table.drain_into(&mut self.writer);
        r.map_err(self.io_err())?;
        let Self { path, writer, .. } = self;
        writer
            .commit()
            .map_err(|source| OutputError::Io { path, source })
    }
}

/// Writes a CSV file of `f64` rows atomically: one header line, then one line per row.
///
/// Rows are streamed (not collected in memory) through a [`CsvTable`] into an
/// [`AtomicWriter`], so the format is that of every other CSV file of the crate.
///
/// # Errors
/// [`OutputError::NonFinite`] naming the column and data row of a NaN/infinite value,
/// [`OutputError::RowLength`] for a row with the wrong number of values,
/// [`OutputError::Io`] for file-system failures. In every error case the target is not
/// created (or keeps its previous content) and no temporary file remains.
pub fn write_csv_atomic<I, R>(path: &Path, header: &[&str], rows: I) -> Result<(), OutputError>
where
    I: IntoIterator<Item = R>,
    R: AsRef<[f64]>,
{
    let io_err = |source: io::Error| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let mut writer = AtomicWriter::create(path).map_err(io_err)?;
    let mut table = CsvTable::new(path, header);
    for values in rows {
        table.number_row(values.as_ref())?;
        writer
            .write_all(table.take_completed().as_bytes())
            .map_err(io_err)?;
    }
    writer
        .write_all(table.take_completed().as_bytes())
        .map_err(io_err)?;
    writer.commit().map_err(io_err)
}
