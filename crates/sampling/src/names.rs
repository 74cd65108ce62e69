//! Closed sets chosen by name (on the command line, in scene files): one
//! lookup with one error message that lists the valid names.

/// The member of `all` whose `name_of` is `name`, or an error naming `what`
/// was asked for and listing the valid names.
pub fn parse_name<T: Copy>(
    all: &[T],
    name: &str,
    name_of: impl Fn(T) -> &'static str,
    what: &str,
) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|&member| name_of(member) == name)
        .ok_or_else(|| {
            let names: Vec<_> = all.iter().map(|&member| name_of(member)).collect();
            format!(
                "unknown {what} `{name}` (expected one of {})",
                names.join(", ")
            )
        })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_members_and_lists_the_names_otherwise() {
        let all = [1u8, 2];
        let name_of = |n: u8| if n == 1 { "one" } else { "two" };
        assert_eq!(parse_name(&all, "two", name_of, "number"), Ok(2));
        assert_eq!(
            parse_name(&all, "three", name_of, "number"),
            Err("unknown number `three` (expected one of one, two)".to_string())
        );
    }
}
