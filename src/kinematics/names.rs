//! Close names, for errors about a link that does not exist.

/// Up to `count` names from `candidates` that look like `wanted`, closest first.
pub(crate) fn close_names<'a>(
    wanted: &str,
    candidates: impl IntoIterator<Item = &'a str>,
    count: usize,
) -> Vec<String> {
    let wanted_lower = wanted.to_lowercase();
    let mut scored: Vec<(usize, &str)> = candidates
        .into_iter()
        .map(|name| {
            let lower = name.to_lowercase();
            let contains = lower.contains(&wanted_lower) || wanted_lower.contains(&lower);
            let distance = edit_distance(&wanted_lower, &lower);
            (if contains { 0 } else { distance }, name)
        })
        .filter(|(score, name)| *score <= (wanted.len().max(name.len()) / 2).max(1))
        .collect();
    scored.sort();
    scored
        .into_iter()
        .take(count)
        .map(|(_, n)| n.to_string())
        .collect()
}

/// Levenshtein distance between two strings, by characters.
fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let substitution = diagonal + usize::from(ca != *cb);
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
    fn distances() {
        assert_eq!(edit_distance("tool0", "tool0"), 0);
        assert_eq!(edit_distance("tool1", "tool0"), 1);
        assert_eq!(edit_distance("", "abc"), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
    }

    #[test]
    fn suggestions() {
        let links = ["base_link", "link_1", "link_2", "tool0", "flange"];
        assert_eq!(close_names("tool1", links, 3), vec!["tool0"]);
        assert_eq!(close_names("link1", links, 2), vec!["link_1", "link_2"]);
        assert!(close_names("zzzzzzzz", links, 3).is_empty());
    }
}
