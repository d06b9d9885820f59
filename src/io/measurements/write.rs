//! The CSV files axiscal writes, through one writer: what `import` makes of a recording or a
//! point list (the format [`super::read_measurements`] reads), and the writer that `simulate`
//! and the validation files use too.

use std::fmt::{Display, Write as _};

use super::Measurements;

/// The one writer of axiscal's CSV files: `#` comment lines, then rows whose fields are quoted
/// where they need it (a comma, a quote, a line end), as [`crate::io::lines`] reads them
/// back. A marker named `L1, left` or `5"` used to break the file it was written to.
pub struct CsvWriter {
    writer: csv::Writer<Vec<u8>>,
    field: String,
}

impl CsvWriter {
    /// A file that starts with `comment`'s lines as `#` comments, then the `header` row.
    pub fn new(comment: &str, header: &[&str]) -> Self {
        let mut start = String::new();
        for line in comment.lines() {
            let _ = writeln!(start, "# {line}");
        }
        let mut writer = CsvWriter {
            writer: csv::Writer::from_writer(start.into_bytes()),
            field: String::new(),
        };
        for name in header {
            writer.field(name);
        }
        writer.end_row();
        writer
    }

    /// Appends one field to the row being written.
    pub fn field(&mut self, value: impl Display) -> &mut Self {
        self.field.clear();
        let _ = write!(self.field, "{value}");
        self.writer
            .write_field(&self.field)
            .expect("writing to memory cannot fail");
        self
    }

    /// Ends the row being written.
    pub fn end_row(&mut self) {
        self.writer
            .write_record(None::<&[u8]>)
            .expect("writing to memory cannot fail");
    }

    /// The file's text.
    pub fn finish(self) -> String {
        let bytes = self
            .writer
            .into_inner()
            .expect("flushing to memory cannot fail");
        String::from_utf8(bytes).expect("every field was text")
    }
}

/// Rows of a serde struct as CSV, the struct's field names as the header (the study's
/// tables): the same quoting as [`CsvWriter`].
pub fn serialized_csv<T: serde::Serialize>(rows: &[T]) -> Result<Vec<u8>, csv::Error> {
    let mut writer = csv::Writer::from_writer(Vec::new());
    for row in rows {
        writer.serialize(row)?;
    }
    writer.into_inner().map_err(|e| e.into_error().into())
}

/// The measurement CSV of `measurements`: one row per marker per pose, its mean, with
/// `effective_samples` the independent samples it is worth and `angle_deg` where known;
/// `header_comment`'s lines first, as `#` comments.
pub fn measurements_csv(measurements: &Measurements, header_comment: &str) -> String {
    let mut out = CsvWriter::new(
        header_comment,
        &[
            "joint",
            "pose",
            "marker",
            "angle_deg",
            "effective_samples",
            "x",
            "y",
            "z",
        ],
    );
    for joint in &measurements.joints {
        for pose in &joint.poses {
            let angle = pose
                .commanded_deg
                .map(|a| a.to_string())
                .unwrap_or_default();
            for (marker, observation) in pose.markers.iter().enumerate() {
                if let Some(o) = observation {
                    out.field(joint.joint)
                        .field(pose.pose)
                        .field(&measurements.marker_names[marker])
                        .field(&angle)
                        .field(o.effective_samples)
                        .field(o.position.x)
                        .field(o.position.y)
                        .field(o.position.z)
                        .end_row();
                }
            }
        }
    }
    out.finish()
}
