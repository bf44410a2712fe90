//! Why designs failed, grouped: each failed row's status with its numbers
//! blanked, counted per reason (bounded), and the best design per objective.

/// Distinct failure reasons kept apart; the rest are counted together, so
/// that a table of many different errors cannot grow the tally.
const MAX_REASONS: usize = 100;

/// The reason under which a failed design is counted: its error text with
/// every number replaced by `#` (`"no root after 50 iterations at h=0.0254
/// m"` -> `"no root after # iterations at h=# m"`), so that designs failing
/// the same way at different values count together.
pub fn reason(status: &str) -> String {
    let b = status.as_bytes();
    let mut out = String::with_capacity(status.len());
    let mut i = 0;
    let digit = |j: usize| b.get(j).is_some_and(u8::is_ascii_digit);
    while i < b.len() {
        let c = b[i];
        // a signed number: the sign only where it cannot be a hyphen in a word
        let signed = (c == b'-' || c == b'+')
            && (digit(i + 1) || (b.get(i + 1) == Some(&b'.') && digit(i + 2)))
            && (i == 0 || !b[i - 1].is_ascii_alphanumeric());
        let starts = c.is_ascii_digit() || (c == b'.' && digit(i + 1) && (i == 0 || !digit(i - 1)));
        if !(signed || starts) {
            // copy one character (UTF-8 aware)
            let ch = status[i..].chars().next().expect("in bounds");
            out.push(ch);
            i += ch.len_utf8();
            continue;
        }
        let mut j = i + usize::from(signed);
        while digit(j) {
            j += 1;
        }
        if b.get(j) == Some(&b'.') && digit(j + 1) {
            j += 1;
            while digit(j) {
                j += 1;
            }
        }
        if matches!(b.get(j), Some(b'e' | b'E')) {
            let k = j + 1 + usize::from(matches!(b.get(j + 1), Some(b'+' | b'-')));
            if digit(k) {
                j = k;
                while digit(j) {
                    j += 1;
                }
            }
        }
        out.push('#');
        i = j;
    }
    out
}

/// Failed designs of one reason.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Failure {
    pub reason: String,
    pub count: usize,
    /// The smallest design id that failed so (`design DIR --id` shows it).
    pub first_design_id: usize,
}

/// The best feasible design in one objective.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Best {
    pub objective: String,
    pub design_id: usize,
    pub value: f64,
}

/// What a table says beyond its front: why designs failed, what each
/// constraint removed, the best design per objective.
#[derive(Clone, Debug, Default)]
pub struct Findings {
    /// Most frequent first (then by reason).
    pub failures: Vec<Failure>,
    /// Each constraint and the ok designs outside it (a design outside two
    /// counts for both).
    pub constraint_removed: Vec<(String, usize)>,
    /// Ok designs outside any constraint.
    pub constraint_removed_any: usize,
    pub best: Vec<Best>,
    /// The front's hypervolume, objectives normalised over the front
    /// (`tally::crowd`); None without objectives or when too costly.
    pub hypervolume: Option<f64>,
}

impl Findings {
    /// The lines printed at the end of `sweep`, `merge` and `pareto`.
    pub fn lines(&self) -> Vec<String> {
        let mut v = vec![];
        if !self.failures.is_empty() {
            let n: usize = self.failures.iter().map(|f| f.count).sum();
            v.push(format!("failed: {n} designs, by reason (numbers as #):"));
            for f in &self.failures {
                v.push(format!(
                    "  {:>7}  {} (first: design {})",
                    f.count, f.reason, f.first_design_id
                ));
            }
        }
        if !self.constraint_removed.is_empty() {
            let each: Vec<String> = self
                .constraint_removed
                .iter()
                .map(|(n, c)| format!("{n} {c}"))
                .collect();
            v.push(format!(
                "removed by constraints: {} designs (by each: {})",
                self.constraint_removed_any,
                each.join(", ")
            ));
        }
        for b in &self.best {
            v.push(format!(
                "best {}: {} (design {})",
                b.objective, b.value, b.design_id
            ));
        }
        v
    }
}

/// Failed designs by [`reason`], at most [`MAX_REASONS`] of them apart.
#[derive(Default)]
pub(super) struct Reasons {
    /// reason -> (count, first design id)
    groups: std::collections::HashMap<String, (usize, usize)>,
    other: (usize, usize),
}

impl Reasons {
    pub(super) fn add(&mut self, status: &[u8], id: usize) {
        let r = reason(&String::from_utf8_lossy(status));
        let full = self.groups.len() >= MAX_REASONS;
        let slot = match self.groups.get_mut(&r) {
            Some(g) => g,
            None if full => &mut self.other,
            None => self.groups.entry(r).or_insert((0, usize::MAX)),
        };
        slot.0 += 1;
        slot.1 = slot.1.min(id);
    }

    pub(super) fn finish(self) -> Vec<Failure> {
        let mut v: Vec<Failure> = self
            .groups
            .into_iter()
            .map(|(reason, (count, first))| Failure {
                reason,
                count,
                first_design_id: first,
            })
            .collect();
        v.sort_by(|a, b| b.count.cmp(&a.count).then_with(|| a.reason.cmp(&b.reason)));
        if self.other.0 > 0 {
            v.push(Failure {
                reason: format!("(other reasons: more than {MAX_REASONS} distinct ones)"),
                count: self.other.0,
                first_design_id: self.other.1,
            });
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn failure_reasons_strip_numbers_but_not_words() {
        assert_eq!(
            reason("contact: no root after 50 iterations at h=0.0254 m (-1.5e-3 N)"),
            "contact: no root after # iterations at h=# m (# N)"
        );
        assert_eq!(
            reason("plies.count: must be an even number >= 2, got 3"),
            "plies.count: must be an even number >= #, got #"
        );
        // hyphens in words and the 3 of "A3" : a number only where it stands alone
        assert_eq!(
            reason("non-finite value in A-3 at .5"),
            "non-finite value in A-# at #"
        );
        assert_eq!(reason("θ = 1.0e+2 °"), "θ = # °");
    }
}
