//! Closed sets chosen by name (on the command line, in scene files): one
//! lookup with one error message that lists the valid names and, for a
//! typo, the closest one ("did you mean").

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
                "unknown {what} `{name}` (expected one of {}){}",
                names.join(", "),
                did_you_mean(name, &names)
            )
        })
}

/// "; did you mean `X`?" for the name of `names` closest to `name`, when it
/// is a likely typo of it (see [`closest`]); empty otherwise.
pub fn did_you_mean(name: &str, names: &[&str]) -> String {
    closest(name, names).map_or_else(String::new, |n| format!("; did you mean `{n}`?"))
}

/// The name of `names` closest to `name` in edit distance (insertions,
/// deletions, substitutions of characters), if it is at most a third of the
/// longer name's length (at least 1): a typo, not another word.
pub fn closest<'a>(name: &str, names: &[&'a str]) -> Option<&'a str> {
    let (best, distance) = names
        .iter()
        .map(|&n| (n, edit_distance(name, n)))
        .min_by_key(|&(_, d)| d)?;
    let longer = name.chars().count().max(best.chars().count());
    (distance > 0 && distance <= (longer / 3).max(1)).then_some(best)
}

/// Levenshtein's distance between `a` and `b`, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != cb);
            diagonal = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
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
        assert_eq!(
            parse_name(&all, "twp", name_of, "number"),
            Err("unknown number `twp` (expected one of one, two); did you mean `two`?".to_string())
        );
    }

    #[test]
    fn typos_are_matched_and_other_words_are_not() {
        let names = [
            "uniform-hemisphere",
            "theta-phi",
            "cosine",
            "mis",
            "light-solid-angle",
        ];
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("θφ", "θ"), 1);
        assert_eq!(closest("cosnie", &names), Some("cosine"));
        assert_eq!(closest("theta_phi", &names), Some("theta-phi"));
        assert_eq!(
            closest("light-solidangle", &names),
            Some("light-solid-angle")
        );
        assert_eq!(closest("mi", &names), Some("mis"));
        assert_eq!(closest("bsdf", &names), None);
        assert_eq!(
            closest("cosine", &names),
            None,
            "an exact name is not a typo"
        );
        assert_eq!(did_you_mean("path", &names), "");
    }
}
