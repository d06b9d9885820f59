//! Robot controllers' joint logs: the commanded joint angles over time, from which each still
//! pose of a recording gets its commanded angles.
//!
//! ```text
//! time_s,q1_deg,q2_deg,q3_deg
//! 0.000,0.0,-90.0,90.0
//! 0.004,0.0,-90.0,90.1
//! ```
//!
//! Where logs differ, the reader decides as follows.
//! - **Comment lines** (`#`) and blank lines are skipped. Fields are separated by commas, or
//!   by semicolons or tabs where the header has no comma.
//! - **Time**: the column headed `time_s`, `time`, `t` or `timestamp` (any case), in seconds.
//!   Times must not decrease.
//! - **Angles**: `q{n}_deg`, `joint_{n}` and `joint_{n}_deg` are degrees, `q{n}_rad` and
//!   `joint_{n}_rad` radians; the joints are 1 to N, each once. Other columns are skipped,
//!   except `q{n}` and `j{n}`, whose unit cannot be told: they are an error.
//! - Every row gives every angle.

use super::{Limits, Line, Lines, ReadError, Separator, number, shown};

const HEADER_HINT: &str = "head the log's columns time_s (seconds) and q1_deg, q2_deg, ... (or q1_rad, ... in radians), such as time_s,q1_deg,q2_deg";

/// A joint log as read: one row of angles per time.
#[derive(Debug, Clone, PartialEq)]
pub struct JointLog {
    joints: usize,
    times_s: Vec<f64>,
    /// Row-major: `angles_deg[row * joints + joint]`, degrees.
    angles_deg: Vec<f64>,
}

/// What a header names a column: the time, or joint `n` (1-based) in degrees or radians.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Column {
    Time,
    Joint {
        number: usize,
        degrees_per_unit: f64,
    },
    Other,
}

impl JointLog {
    /// Reads a joint log from its bytes (UTF-8 or ASCII; a byte order mark is skipped).
    pub fn read(bytes: &[u8], limits: &Limits) -> Result<Self, ReadError> {
        let mut lines = Lines::new(bytes, limits.max_line_bytes);
        let mut content = lines.by_ref().filter(|line| {
            !matches!(line, Ok(line) if line.is_blank() || line.text.trim_ascii_start().starts_with(b"#"))
        });
        let Some(header) = content.next().transpose()? else {
            return Err(ReadError::new(
                1,
                None,
                "the joint log is empty",
                HEADER_HINT,
            ));
        };
        let separator = if header.text.contains(&b',') {
            Separator::Byte(b',')
        } else if header.text.contains(&b';') {
            Separator::Byte(b';')
        } else {
            Separator::Byte(b'\t')
        };
        let (time_column, joint_columns) = read_header(&header, separator, limits)?;
        let joints = joint_columns.len();

        let mut log = Self {
            joints,
            times_s: Vec::new(),
            angles_deg: Vec::new(),
        };
        let mut fields = Vec::new();
        for line in content {
            let line = line?;
            line.split_into(separator, &mut fields)?;
            let field = |column: usize| fields.get(column).map_or(&[][..], |field| &field[..]);
            let time = number(field(time_column), &line, time_column + 1, "the time")?;
            if let Some(&last) = log.times_s.last()
                && time < last
            {
                return Err(line.error_at(
                    time_column + 1,
                    format!("time {time} s comes after {last} s"),
                    "sort the log's rows by time",
                ));
            }
            let rows = log.times_s.len() as u64 + 1;
            if rows > limits.max_frames
                || rows.saturating_mul(joints as u64) > limits.max_total_points
            {
                return Err(line.error(
                    format!(
                        "more rows than the limits allow ({} rows, {} angles in all: Limits::max_frames, Limits::max_total_points)",
                        limits.max_frames, limits.max_total_points
                    ),
                    "if the log is genuine, read it with larger limits",
                ));
            }
            for &(column, degrees_per_unit) in &joint_columns {
                let angle = number(field(column), &line, column + 1, "the angle")?;
                log.angles_deg.push(angle * degrees_per_unit);
            }
            log.times_s.push(time);
        }
        if log.times_s.is_empty() {
            return Err(ReadError::new(
                lines.last_number() + 1,
                None,
                "the joint log has a header but no rows",
                "log at least one row of time and angles",
            ));
        }
        Ok(log)
    }

    /// A log of `joints` angles per row from rows already read (a ROS 2 bag's joint
    /// states): `None` where a row's length is not `joints` or the times decrease.
    pub fn from_rows(
        joints: usize,
        rows: impl IntoIterator<Item = (f64, Vec<f64>)>,
    ) -> Option<Self> {
        let mut log = Self {
            joints,
            times_s: Vec::new(),
            angles_deg: Vec::new(),
        };
        for (time, angles) in rows {
            if angles.len() != joints || log.times_s.last().is_some_and(|&last| time < last) {
                return None;
            }
            log.times_s.push(time);
            log.angles_deg.extend(angles);
        }
        (joints > 0 && !log.times_s.is_empty()).then_some(log)
    }

    /// The number of joints the log gives angles of.
    pub fn joints(&self) -> usize {
        self.joints
    }

    /// The times of the first and the last row, seconds.
    pub fn time_span_s(&self) -> (f64, f64) {
        (
            self.times_s.first().copied().unwrap_or(f64::NAN),
            self.times_s.last().copied().unwrap_or(f64::NAN),
        )
    }

    /// Each joint's median commanded angle (degrees) over the rows from `t0_s` to `t1_s`
    /// (seconds, both included): a median, so that the rows logged as the robot settled or
    /// set off count for little. `None` where the log does not cover the interval: it starts
    /// after `t0_s` or ends before `t1_s`, or has no row within it.
    pub fn angles_during(&self, t0_s: f64, t1_s: f64) -> Option<Vec<f64>> {
        let (first, last) = self.time_span_s();
        if !(t0_s <= t1_s && first <= t0_s && t1_s <= last) {
            return None;
        }
        let start = self.times_s.partition_point(|&time| time < t0_s);
        let end = self.times_s.partition_point(|&time| time <= t1_s);
        if start >= end {
            return None;
        }
        let mut samples = Vec::with_capacity(end - start);
        let medians = (0..self.joints)
            .map(|joint| {
                samples.clear();
                samples.extend((start..end).map(|row| self.angles_deg[row * self.joints + joint]));
                samples.sort_by(f64::total_cmp);
                let middle = samples.len() / 2;
                if samples.len() % 2 == 1 {
                    samples[middle]
                } else {
                    (samples[middle - 1] + samples[middle]) / 2.0
                }
            })
            .collect();
        Some(medians)
    }
}

/// The time column and each joint's column with its degrees per unit, joint 1 first
/// (0-based columns).
fn read_header(
    header: &Line,
    separator: Separator,
    limits: &Limits,
) -> Result<(usize, Vec<(usize, f64)>), ReadError> {
    let mut time = None;
    let mut joints: Vec<Option<(usize, f64)>> = Vec::new();
    for (column, cell) in header.fields(separator)?.iter().enumerate() {
        let name = String::from_utf8_lossy(cell).trim().to_ascii_lowercase();
        match column_kind(&name) {
            Some(Column::Time) => {
                if let Some(earlier) = time.replace(column) {
                    return Err(header.error_at(
                        column + 1,
                        format!(
                            "a second time column, '{name}' (the first is column {})",
                            earlier + 1
                        ),
                        "keep one time column, in seconds",
                    ));
                }
            }
            Some(Column::Joint {
                number,
                degrees_per_unit,
            }) => {
                if number > limits.max_points {
                    return Err(header.error_at(
                        column + 1,
                        format!(
                            "joint {number}, more than the limit of {} joints (Limits::max_points)",
                            limits.max_points
                        ),
                        "number the joints from 1",
                    ));
                }
                if joints.len() < number {
                    joints.resize(number, None);
                }
                if let Some((earlier, _)) = joints[number - 1].replace((column, degrees_per_unit)) {
                    return Err(header.error_at(
                        column + 1,
                        format!(
                            "joint {number} has a second column (the first is column {})",
                            earlier + 1
                        ),
                        "give each joint one angle column",
                    ));
                }
            }
            Some(Column::Other) => {}
            None => {
                return Err(header.error_at(
                    column + 1,
                    format!(
                        "'{}' does not say whether its angles are degrees or radians",
                        shown(cell)
                    ),
                    format!("head the column {name}_deg or {name}_rad"),
                ));
            }
        }
    }
    let time = time.ok_or_else(|| header.error("the log has no time column", HEADER_HINT))?;
    if joints.is_empty() {
        return Err(header.error("the log has no joint angle columns", HEADER_HINT));
    }
    let joints = joints
        .iter()
        .enumerate()
        .map(|(index, joint)| {
            joint.ok_or_else(|| {
                header.error(
                    format!(
                        "joint {} has no column, but joint {} has",
                        index + 1,
                        joints.len()
                    ),
                    "give every joint from 1 up an angle column",
                )
            })
        })
        .collect::<Result<_, _>>()?;
    Ok((time, joints))
}

/// What a lower-case header cell names; `None` for an angle column with no unit.
fn column_kind(name: &str) -> Option<Column> {
    if ["time_s", "time", "t", "timestamp"].contains(&name) {
        return Some(Column::Time);
    }
    let joint_number = |digits: &str| {
        (!digits.is_empty() && digits.bytes().all(|byte| byte.is_ascii_digit()))
            .then(|| digits.parse::<usize>().ok().filter(|&number| number >= 1))
            .flatten()
    };
    let (stem, degrees_per_unit) = if let Some(stem) = name.strip_suffix("_deg") {
        (stem, Some(1.0))
    } else if let Some(stem) = name.strip_suffix("_rad") {
        (stem, Some(180.0 / std::f64::consts::PI))
    } else {
        (name, None)
    };
    if let Some(number) = stem.strip_prefix("joint_").and_then(joint_number) {
        return Some(Column::Joint {
            number,
            degrees_per_unit: degrees_per_unit.unwrap_or(1.0),
        });
    }
    if let Some(number) = stem.strip_prefix('q').and_then(joint_number) {
        return degrees_per_unit.map(|degrees_per_unit| Column::Joint {
            number,
            degrees_per_unit,
        });
    }
    if degrees_per_unit.is_none() && stem.strip_prefix('j').and_then(joint_number).is_some() {
        return None;
    }
    Some(Column::Other)
}

#[cfg(test)]
mod tests {
    use super::super::damaged_copies;
    use super::*;

    fn read(text: &str) -> Result<JointLog, ReadError> {
        JointLog::read(text.as_bytes(), &Limits::default())
    }

    fn error_at(text: &str) -> (u64, Option<usize>) {
        let error = read(text).expect_err("the log is broken");
        (error.line, error.column)
    }

    const LOG: &str = "# controller log\n\
        time_s,q1_deg,q2_deg,mode\n\
        0.0,0,10,auto\n\
        0.5,0,10,auto\n\
        1.0,1,10.2,auto\n\
        1.5,1,10.2,auto\n\
        1.5,1,10.4,auto\n\
        2.0,30,50,auto\n";

    #[test]
    fn medians_over_an_interval() {
        let log = read(LOG).unwrap();
        assert_eq!(log.joints(), 2);
        assert_eq!(log.time_span_s(), (0.0, 2.0));
        assert_eq!(log.angles_during(0.0, 1.0), Some(vec![0.0, 10.0]));
        assert_eq!(log.angles_during(0.9, 1.6), Some(vec![1.0, 10.2]));
        assert_eq!(log.angles_during(1.0, 2.0), Some(vec![1.0, 10.3]));
        assert_eq!(log.angles_during(2.0, 2.0), Some(vec![30.0, 50.0]));
        assert_eq!(log.angles_during(0.6, 0.9), None, "no row within");
        assert_eq!(log.angles_during(-0.1, 1.0), None, "before the log");
        assert_eq!(log.angles_during(1.0, 2.1), None, "after the log");
        assert_eq!(log.angles_during(1.0, 0.5), None, "backwards");
        assert_eq!(log.angles_during(f64::NAN, 1.0), None);
    }

    #[test]
    fn reads_every_header_variant() {
        let radians =
            read("t;q1_rad;q2_rad\r\n0;3.141592653589793;-1.5707963267948966\r\n").unwrap();
        assert_eq!(radians.angles_during(0.0, 0.0), Some(vec![180.0, -90.0]));
        let named = read("Timestamp\tjoint_2\tjoint_1_deg\n0\t20\t10\n").unwrap();
        assert_eq!(named.angles_during(0.0, 0.0), Some(vec![10.0, 20.0]));
        let mixed = read("time,joint_1_rad,q2_deg\n5,0,45\n").unwrap();
        assert_eq!(mixed.angles_during(5.0, 5.0), Some(vec![0.0, 45.0]));
    }

    #[test]
    fn errors_name_line_and_column() {
        assert_eq!(
            error_at(&LOG.replace("1.0,1,10.2", "1.0,1,x")),
            (5, Some(3))
        );
        assert_eq!(
            error_at(&LOG.replace("1.0,1,10.2", "1.0,1,x").replace('\n', "\r\n")),
            (5, Some(3))
        );
        assert_eq!(error_at(&LOG.replace("\n1.0,", "\n0.2,")), (5, Some(1)));
        assert_eq!(error_at(&LOG.replace("2.0,30,50", "2.0,30")), (8, Some(3)));
        assert_eq!(error_at(&LOG.replace("q2_deg", "q2")), (2, Some(3)));
        assert_eq!(error_at(&LOG.replace("q2_deg", "q3_deg")), (2, None));
        assert_eq!(error_at(&LOG.replace("q2_deg", "q1_rad")), (2, Some(3)));
        assert_eq!(error_at(&LOG.replace("mode", "time")), (2, Some(4)));
        assert_eq!(error_at(&LOG.replace("time_s", "clock")), (2, None));
        assert_eq!(error_at("# only a comment\n\ntime_s,q1_deg\n"), (4, None));
        assert_eq!(error_at(""), (1, None));
    }

    #[test]
    fn no_damaged_input_panics() {
        for bytes in damaged_copies(LOG.as_bytes(), 5000) {
            if let Ok(log) = JointLog::read(&bytes, &Limits::default()) {
                let _ = log.angles_during(0.0, 1.0);
            }
        }
    }
}
