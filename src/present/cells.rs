//! The cells of every table people read, text and HTML alike: numbers to a fixed number of
//! decimals with what stands where there is none, a value with its sigma, and joint lists.
//! One place, so that the text table, the HTML page and the plots print a number alike.

/// `value` to `decimals`, or `missing` where there is none.
fn fixed_or(value: Option<f64>, decimals: usize, missing: &str) -> String {
    value.map_or_else(|| missing.to_string(), |v| format!("{v:.decimals$}"))
}

/// A table cell: the value, or the paper's asterisk where it is undetermined.
pub fn cell(value: Option<f64>, decimals: usize) -> String {
    fixed_or(value, decimals, "*")
}

/// A value with its standard deviation when there is one: "962.24 +-0.41".
pub fn cell_std(value: Option<f64>, std: Option<f64>, decimals: usize) -> String {
    match (value, std) {
        (Some(v), Some(s)) => format!("{v:.decimals$} +-{s:.decimals$}"),
        _ => cell(value, decimals),
    }
}

/// A standard deviation's cell in the HTML tables: its value, or a dash for a method that
/// gives none.
pub fn sigma_cell(std: Option<f64>, decimals: usize) -> String {
    fixed_or(std, decimals, "–")
}

/// A pose's polar error as the tables show it: "-" for the methods without one.
pub fn polar_cell(error: Option<f64>) -> String {
    error.map_or_else(|| "-".to_string(), |e| format!("{e:.2e}"))
}

/// Two significant digits, without float noise: 0.70, 12, 0.035 (a plot's tick labels).
pub fn two_significant(v: f64) -> String {
    if v <= 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (1 - v.log10().floor() as i32).max(0) as usize;
    format!("{v:.decimals$}")
}

/// Joint (or pose) numbers as a list: "3, 4, 5, 6" (empty for none).
pub fn joint_list<T: std::fmt::Display>(numbers: impl IntoIterator<Item = T>) -> String {
    let list: Vec<String> = numbers.into_iter().map(|n| n.to_string()).collect();
    list.join(", ")
}

/// Joint numbers as a list, or "none".
pub fn joint_list_or_none(joints: impl IntoIterator<Item = u32>) -> String {
    let list = joint_list(joints);
    if list.is_empty() {
        "none".to_string()
    } else {
        list
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_print_what_stands_for_a_missing_value() {
        assert_eq!(cell(Some(962.2449), 2), "962.24");
        assert_eq!(cell(None, 2), "*");
        assert_eq!(cell_std(Some(962.2449), Some(0.4149), 2), "962.24 +-0.41");
        assert_eq!(cell_std(Some(1.0), None, 1), "1.0");
        assert_eq!(sigma_cell(None, 2), "–");
        assert_eq!(polar_cell(Some(0.00123)), "1.23e-3");
        assert_eq!(polar_cell(None), "-");
        assert_eq!(
            [0.7, 12.0, 0.035, 0.0].map(two_significant),
            ["0.70", "12", "0.035", "0"]
        );
        assert_eq!(joint_list([3, 4, 5]), "3, 4, 5");
        assert_eq!(joint_list(Vec::<u32>::new()), "");
        assert_eq!(joint_list_or_none([]), "none");
    }
}
