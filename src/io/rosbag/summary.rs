//! A bag's summary as `ros2 bag info` prints it, with each topic's rate.

use std::fmt;
use std::path::PathBuf;

use super::Storage;

/// One topic: its type and how many messages it has, recorded from when to when.
#[derive(Debug, Clone, PartialEq)]
pub struct TopicSummary {
    pub name: String,
    pub type_name: String,
    pub serialization_format: String,
    pub count: u64,
    /// Log times of the first and last message, nanoseconds since the epoch (0 without
    /// messages).
    pub first_ns: u64,
    pub last_ns: u64,
}

impl TopicSummary {
    /// Messages per second over the topic's own span: (count - 1) / span; `None` for fewer
    /// than two messages or no span.
    pub fn rate_hz(&self) -> Option<f64> {
        let span = self.last_ns.checked_sub(self.first_ns)?;
        (self.count >= 2 && span > 0).then(|| (self.count - 1) as f64 * 1e9 / span as f64)
    }

    /// Adds the counts of the same topic in another storage file.
    pub fn merge(&mut self, other: &TopicSummary) {
        if other.count == 0 {
            return;
        }
        if self.count == 0 {
            self.first_ns = other.first_ns;
            self.last_ns = other.last_ns;
        } else {
            self.first_ns = self.first_ns.min(other.first_ns);
            self.last_ns = self.last_ns.max(other.last_ns);
        }
        self.count += other.count;
    }
}

/// A bag: where, in what storage, how large, and its topics.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    pub path: PathBuf,
    pub storage: Storage,
    pub files: Vec<PathBuf>,
    /// The storage files' size.
    pub bytes: u64,
    pub topics: Vec<TopicSummary>,
}

impl Summary {
    pub fn messages(&self) -> u64 {
        self.topics.iter().map(|t| t.count).sum()
    }

    /// The first and last log time of any message, nanoseconds; `None` in an empty bag.
    pub fn span_ns(&self) -> Option<(u64, u64)> {
        let counted = self.topics.iter().filter(|t| t.count > 0);
        let first = counted.clone().map(|t| t.first_ns).min()?;
        let last = counted.map(|t| t.last_ns).max()?;
        Some((first, last))
    }
}

/// A time in nanoseconds since the epoch as UTC calendar time and as seconds.
fn shown_time(ns: u64) -> String {
    let seconds = ns / 1_000_000_000;
    let days = (seconds / 86_400) as i64;
    let of_day = seconds % 86_400;
    // Days since 1970-01-01 to a civil date (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let day_of_era = z - era * 146_097;
    let year_of_era =
        (day_of_era - day_of_era / 1460 + day_of_era / 36_524 - day_of_era / 146_096) / 365;
    let day_of_year = day_of_era - (365 * year_of_era + year_of_era / 4 - year_of_era / 100);
    let mp = (5 * day_of_year + 2) / 153;
    let day = day_of_year - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = year_of_era + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}.{:03} UTC ({}.{:09})",
        of_day / 3600,
        of_day / 60 % 60,
        of_day % 60,
        ns % 1_000_000_000 / 1_000_000,
        seconds,
        ns % 1_000_000_000
    )
}

fn shown_bytes(bytes: u64) -> String {
    match bytes {
        b if b >= 1 << 30 => format!("{:.1} GiB", b as f64 / (1u64 << 30) as f64),
        b if b >= 1 << 20 => format!("{:.1} MiB", b as f64 / (1u64 << 20) as f64),
        b if b >= 1 << 10 => format!("{:.1} KiB", b as f64 / 1024.0),
        b => format!("{b} B"),
    }
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        const LABEL: usize = 19;
        for (i, file) in self.files.iter().enumerate() {
            let label = if i == 0 { "Files:" } else { "" };
            let name = file.file_name().map_or_else(
                || file.display().to_string(),
                |n| n.to_string_lossy().into(),
            );
            writeln!(f, "{label:LABEL$}{name}")?;
        }
        writeln!(f, "{:LABEL$}{}", "Bag size:", shown_bytes(self.bytes))?;
        writeln!(f, "{:LABEL$}{}", "Storage id:", self.storage.identifier())?;
        if let Some((first, last)) = self.span_ns() {
            let duration = (last - first) as f64 / 1e9;
            writeln!(f, "{:LABEL$}{duration:.9}s", "Duration:")?;
            writeln!(f, "{:LABEL$}{}", "Start:", shown_time(first))?;
            writeln!(f, "{:LABEL$}{}", "End:", shown_time(last))?;
        }
        writeln!(f, "{:LABEL$}{}", "Messages:", self.messages())?;
        for (i, topic) in self.topics.iter().enumerate() {
            let label = if i == 0 { "Topic information:" } else { "" };
            let rate = topic
                .rate_hz()
                .map_or_else(|| "-".to_owned(), |r| format!("{r:.3} Hz"));
            writeln!(
                f,
                "{label:LABEL$}Topic: {} | Type: {} | Count: {} | Rate: {rate} | Serialization Format: {}",
                topic.name, topic.type_name, topic.count, topic.serialization_format
            )?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn times_are_shown_as_utc_dates() {
        assert_eq!(
            shown_time(1_700_000_000_123_456_789),
            "2023-11-14 22:13:20.123 UTC (1700000000.123456789)"
        );
        assert_eq!(
            shown_time(951_782_400_000_000_000),
            "2000-02-29 00:00:00.000 UTC (951782400.000000000)"
        );
    }
}
