//! Unknown names, and the nearest known one: a user who types `cube_m` is told
//! "unknown object 'cube_m'; did you mean 'cube_m_s'?".
//!
//! Nearness is the Levenshtein edit distance (insertions, deletions and substitutions of one
//! character each cost 1), compared without regard to case. A name is suggested when it is
//! within `max(3, len / 2)` edits of what was typed, or when it starts with what was typed
//! (`sphere` suggests `sphere_s_s`); ties go to the first name in the list's order. When
//! nothing is near, the message lists every known name instead.

use std::fmt;

/// A name that is not in a list (objects, hands, strategies, ...), with the nearest known name.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UnknownName {
    /// what kind of thing was asked for, as the message says it: "object", "hand"
    pub what: &'static str,
    pub name: String,
    pub suggestion: Option<String>,
    /// every known name, in the list's order
    pub known: Vec<String>,
}

impl UnknownName {
    pub fn new<'a>(what: &'static str, name: &str, known: impl IntoIterator<Item = &'a str>) -> UnknownName {
        let known: Vec<String> = known.into_iter().map(str::to_string).collect();
        let suggestion = nearest(name, known.iter().map(String::as_str)).map(str::to_string);
        UnknownName { what, name: name.to_string(), suggestion, known }
    }
}

impl fmt::Display for UnknownName {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "unknown {} '{}'", self.what, self.name)?;
        match &self.suggestion {
            Some(s) => write!(f, "; did you mean '{s}'?"),
            None => write!(f, "; known {}s: {}", self.what, self.known.join(", ")),
        }
    }
}

impl std::error::Error for UnknownName {}

/// The known name nearest to `name` by the rule at the top of this file, if any is near.
pub fn nearest<'a>(name: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    let typed = name.to_lowercase();
    let limit = (typed.chars().count() / 2).max(3);
    let mut best: Option<(usize, &'a str)> = None;
    for candidate in known {
        let lower = candidate.to_lowercase();
        let d = edit_distance(&typed, &lower);
        let near = d <= limit || (!typed.is_empty() && lower.starts_with(&typed));
        if near && best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, candidate));
        }
    }
    best.map(|(_, c)| c)
}

/// Levenshtein distance over characters.
pub fn edit_distance(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    // one row of the dynamic-programming table at a time
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut diagonal = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let above = row[j + 1];
            row[j + 1] = (above + 1).min(row[j] + 1).min(diagonal + usize::from(ca != cb));
            diagonal = above;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance_counts_single_edits() {
        assert_eq!(edit_distance("", ""), 0);
        assert_eq!(edit_distance("abc", ""), 3);
        assert_eq!(edit_distance("kitten", "sitting"), 3);
        assert_eq!(edit_distance("cube_m", "cube_m_s"), 2);
        assert_eq!(edit_distance("flaw", "lawn"), 2);
    }

    #[test]
    fn far_names_get_the_list() {
        let e = UnknownName::new("hand", "xyzzy-long-name", ["robotiq_2f85", "barrett_bh8"]);
        assert_eq!(e.suggestion, None);
        assert_eq!(e.to_string(), "unknown hand 'xyzzy-long-name'; known hands: robotiq_2f85, barrett_bh8");
    }
}
