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
pub mod scene_args;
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
