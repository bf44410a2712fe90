//! Exact Pareto filter (README "Sweep file"): a point is on the front unless
//! another is at least as good in every objective and strictly better in
//! one; identical points are all kept (weak non-dominance).
//!
//! Sort-based: in lexicographic order a dominator always comes before the
//! point it dominates, so one sweep suffices. Two objectives: a running
//! minimum, O(n log n). Three: a staircase of (f2, f3) in a B-tree,
//! O(n log n). More: each point against the front so far (Kung's idea,
//! O(n * front)).

use std::cmp::Ordering;
use std::collections::BTreeMap;

/// Indices of the non-dominated rows of `points` (all objectives minimised;
/// negate the ones to maximise), in increasing index order.
pub fn front(points: &[Vec<f64>]) -> Vec<usize> {
    let d = points.first().map_or(0, Vec::len);
    if d == 0 {
        // no objectives: nothing dominates anything
        return (0..points.len()).collect();
    }
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    front_flat(&flat, d)
}

/// [`front`] of `values.len() / d` points stored row after row (`d`
/// objectives each, `d >= 1`): no allocation per point.
pub(crate) fn front_flat(values: &[f64], d: usize) -> Vec<usize> {
    assert!(d >= 1, "at least one objective");
    if values.is_empty() {
        return vec![];
    }
    let n = values.len() / d;
    let pt = |i: usize| &values[i * d..(i + 1) * d];
    let lex = |a: &[f64], b: &[f64]| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| *o != Ordering::Equal)
            .unwrap_or(Ordering::Equal)
    };
    // sorted on the first objective's total-order key held beside the index
    // (no indirection for most comparisons), the rest breaking ties
    let mut keyed: Vec<(i64, usize)> = (0..n).map(|i| (total_key(values[i * d]), i)).collect();
    keyed.sort_unstable_by(|a, b| {
        a.0.cmp(&b.0)
            .then_with(|| lex(&pt(a.1)[1..], &pt(b.1)[1..]))
    });
    let order: Vec<usize> = keyed.into_iter().map(|(_, i)| i).collect();
    let mut keep = vec![false; n];
    // groups of identical points share one verdict and never dominate each other
    let mut g = 0;
    let mut staircase = Staircase::default();
    let mut best2 = f64::INFINITY;
    let mut kept: Vec<usize> = vec![];
    while g < n {
        let mut e = g + 1;
        while e < n && lex(pt(order[e]), pt(order[g])) == Ordering::Equal {
            e += 1;
        }
        let p = pt(order[g]);
        let dominated = match d {
            1 => g > 0,
            2 => best2 <= p[1],
            3 => staircase.dominates(p[1], p[2]),
            _ => kept.iter().any(|&q| weakly_better(pt(q), p)),
        };
        if !dominated {
            for &i in &order[g..e] {
                keep[i] = true;
            }
            match d {
                2 => best2 = best2.min(p[1]),
                3 => staircase.insert(p[1], p[2]),
                _ => kept.push(order[g]),
            }
        }
        g = e;
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Points looked at, over all peels, beyond which [`levels`] gives up.
const LEVELS_WORK: usize = 200_000_000;

/// The non-domination level of each of `values.len() / d` points (pymoo's
/// and NSGA-II's "rank"): 1 for the front, 2 for the front of the rest, and
/// so on; identical points share a level. One and two objectives by a sort
/// (two: each point joins the first level whose last point, in the order of
/// the first objective, does not dominate it, found by bisection: O(n log n),
/// Jensen 2003); more by peeling fronts, None past [`LEVELS_WORK`].
pub(crate) fn levels(values: &[f64], d: usize) -> Option<Vec<usize>> {
    assert!(d >= 1, "at least one objective");
    let n = values.len() / d;
    let pt = |i: usize| &values[i * d..(i + 1) * d];
    let mut level = vec![0usize; n];
    if d <= 2 {
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| {
            let (p, q) = (pt(a), pt(b));
            p[0].total_cmp(&q[0])
                .then_with(|| p[d - 1].total_cmp(&q[d - 1]))
        });
        // each level's last point (its smallest second objective so far)
        let mut last: Vec<usize> = vec![];
        for &i in &order {
            let p = pt(i);
            let beats = |q: &[f64]| q != p && q[0] <= p[0] && q[d - 1] <= p[d - 1];
            let k = last.partition_point(|&j| beats(pt(j)));
            if k == last.len() {
                last.push(i);
            } else {
                last[k] = i;
            }
            level[i] = k + 1;
        }
        return Some(level);
    }
    let mut left: Vec<usize> = (0..n).collect();
    let (mut l, mut work) = (0, 0usize);
    while !left.is_empty() {
        l += 1;
        work += left.len();
        if work > LEVELS_WORK {
            return None;
        }
        let flat: Vec<f64> = left.iter().flat_map(|&i| pt(i).iter().copied()).collect();
        let front = front_flat(&flat, d);
        let mut on = vec![false; left.len()];
        for &k in &front {
            on[k] = true;
            level[left[k]] = l;
        }
        let mut k = 0;
        left.retain(|_| {
            k += 1;
            !on[k - 1]
        });
    }
    Some(level)
}

/// An integer whose order is `f64::total_cmp`'s.
fn total_key(x: f64) -> i64 {
    let b = x.to_bits() as i64;
    b ^ (((b >> 63) as u64) >> 1) as i64
}

/// q <= p in every objective (q != p is known from the sort).
fn weakly_better(q: &[f64], p: &[f64]) -> bool {
    q.iter().zip(p).all(|(a, b)| a <= b)
}

/// Non-dominated (f2, f3) pairs seen so far: f2 increasing, f3 decreasing.
#[derive(Default)]
struct Staircase {
    steps: BTreeMap<Key, f64>,
}

#[derive(Clone, Copy, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, o: &Self) -> Option<Ordering> {
        Some(self.cmp(o))
    }
}
impl Ord for Key {
    fn cmp(&self, o: &Self) -> Ordering {
        self.0.total_cmp(&o.0)
    }
}

impl Staircase {
    /// Is there a seen pair with f2 <= a and f3 <= b?
    fn dominates(&self, a: f64, b: f64) -> bool {
        self.steps
            .range(..=Key(a))
            .next_back()
            .is_some_and(|(_, &f3)| f3 <= b)
    }

    fn insert(&mut self, a: f64, b: f64) {
        // drop the steps the new pair covers
        let covered: Vec<Key> = self
            .steps
            .range(Key(a)..)
            .take_while(|(_, f3)| **f3 >= b)
            .map(|(k, _)| *k)
            .collect();
        for k in covered {
            self.steps.remove(&k);
        }
        self.steps.insert(Key(a), b);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_peel_the_fronts_as_the_definition_does() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for d in 1..=4 {
            for trial in 0..20 {
                let n = 1 + trial * 7;
                // few distinct values: ties and identical points abound
                let v: Vec<f64> = (0..n * d).map(|_| rng.random_range(0..5) as f64).collect();
                let got = levels(&v, d).unwrap();
                // by the definition: peel the front of what is left
                let mut want = vec![0; n];
                let mut left: Vec<usize> = (0..n).collect();
                let mut l = 0;
                while !left.is_empty() {
                    l += 1;
                    let pts: Vec<Vec<f64>> = left
                        .iter()
                        .map(|&i| v[i * d..(i + 1) * d].to_vec())
                        .collect();
                    let f = front(&pts);
                    for &k in &f {
                        want[left[k]] = l;
                    }
                    left = left
                        .iter()
                        .enumerate()
                        .filter(|(k, _)| !f.contains(k))
                        .map(|(_, &i)| i)
                        .collect();
                }
                assert_eq!(got, want, "d {d} n {n}");
            }
        }
    }
    use rand::{RngExt, SeedableRng};

    fn brute(points: &[Vec<f64>]) -> Vec<usize> {
        (0..points.len())
            .filter(|&i| {
                !points.iter().any(|q| {
                    q.iter().zip(&points[i]).all(|(a, b)| a <= b)
                        && q.iter().zip(&points[i]).any(|(a, b)| a < b)
                })
            })
            .collect()
    }

    #[test]
    fn matches_brute_force_with_ties_and_duplicates() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for d in 1..=5 {
            for trial in 0..60 {
                let n = 1 + trial * 7 % 200;
                // small integer grid: many ties and exact duplicates
                let span = if trial % 2 == 0 { 5 } else { 1000 };
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..d).map(|_| rng.random_range(0..span) as f64).collect())
                    .collect();
                assert_eq!(front(&pts), brute(&pts), "d {d} trial {trial}");
            }
        }
    }

    #[test]
    fn keeps_identical_points_and_drops_dominated_ones() {
        let pts = vec![
            vec![1.0, 2.0],
            vec![1.0, 2.0],
            vec![2.0, 2.0],
            vec![0.5, 3.0],
        ];
        assert_eq!(front(&pts), vec![0, 1, 3]);
    }
}
