//! The `mcrender` command line as a library: the argument sets of `render`,
//! `merge`, `info` and the lab, and what runs them. The binary (`main.rs`)
//! parses the command line into them; the Python package and `compare
//! --variant` parse option lists with the same parsers, so every front end
//! has one meaning and one error message per option.

pub mod info;
pub mod lab;
pub mod merge_command;
pub mod output;
pub mod render_command;
pub mod render_options;
pub mod scene_args;
pub mod settings_json;
pub mod state_file;
pub mod workers;

/// The error and its causes on one line, `: `-separated, skipping a cause whose
/// text its parent already shows (some errors print their source themselves).
pub fn one_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string().replace(['\n', '\r'], " ");
        if line.ends_with(text.as_str()) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// A clap error as one line: its message without the usage block, lines
/// joined by `; `, and a pointer to `--help`.
pub fn clap_error_line(error: &clap::Error) -> String {
    let text = error.render().to_string();
    let message = text
        .lines()
        .map(str::trim)
        .take_while(|line| !line.starts_with("Usage:") && !line.starts_with("For more information"))
        .filter(|line| !line.is_empty())
        .map(|line| line.strip_prefix("error: ").unwrap_or(line))
        .collect::<Vec<_>>()
        .join("; ");
    format!("{message} (see `mcrender --help`)")
}

/// `x` with 3 significant digits: fixed notation from 10⁻² to 10⁴,
/// scientific (`1.23e-5`) outside; `-` for a non-finite value.
pub fn significant(x: f64) -> String {
    if !x.is_finite() {
        return "-".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    let magnitude = x.abs().log10().floor() as i32;
    if (-2..4).contains(&magnitude) {
        let decimals = (2 - magnitude).max(0) as usize;
        format!("{x:.decimals$}")
    } else {
        format!("{x:.2e}")
    }
}
