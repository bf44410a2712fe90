//! What users of other optimisation tools read off a front (docs/model.md
//! §14.1): the objectives normalised over the front, NSGA-II's crowding
//! distance and the hypervolume. Every objective here is minimised (negate
//! the ones to maximise).

/// Each objective scaled to [0, 1] over `front`: 0 at its best value there,
/// 1 at its worst; an objective constant over the front is 0 everywhere.
pub(crate) fn normalised(front: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let d = front.first().map_or(0, Vec::len);
    let mut lo = vec![f64::INFINITY; d];
    let mut hi = vec![f64::NEG_INFINITY; d];
    for p in front {
        for k in 0..d {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    front
        .iter()
        .map(|p| {
            (0..d)
                .map(|k| {
                    let span = hi[k] - lo[k];
                    if span > 0.0 {
                        (p[k] - lo[k]) / span
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect()
}

/// NSGA-II's crowding distance (Deb et al. 2002) of each point of a front:
/// per objective, the points sorted (ties by index), the two ends infinite
/// and each other point the gap between its neighbours over the objective's
/// range, summed over the objectives. A front of one or two points is
/// infinite throughout (as pymoo has it).
pub(crate) fn crowding_distance(front: &[Vec<f64>]) -> Vec<f64> {
    let n = front.len();
    if n <= 2 {
        return vec![f64::INFINITY; n];
    }
    let x = normalised(front);
    let mut cd = vec![0.0; n];
    let d = x[0].len();
    for k in 0..d {
        let v: Vec<f64> = x.iter().map(|p| p[k]).collect();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| v[a].total_cmp(&v[b]).then(a.cmp(&b)));
        cd[order[0]] = f64::INFINITY;
        cd[order[n - 1]] = f64::INFINITY;
        for w in order.windows(3) {
            cd[w[1]] += v[w[2]] - v[w[0]];
        }
    }
    cd
}

/// The hypervolume's reference point in the normalised objectives.
pub(crate) const HV_REFERENCE: f64 = 1.1;

/// Work above which [`hypervolume`] is not computed (the slicing is
/// O(n^(d-1)) for d >= 3).
const HV_WORK: f64 = 1e8;

/// The volume dominated by `points` and bounded by `reference` (every
/// objective minimised): slicing along the last objective (Lebesgue measure
/// by dimension sweep), exact; None when the work would exceed [`HV_WORK`].
pub(crate) fn hypervolume(points: &[Vec<f64>], reference: &[f64]) -> Option<f64> {
    let d = reference.len();
    let inside: Vec<&[f64]> = points
        .iter()
        .map(Vec::as_slice)
        .filter(|p| p.iter().zip(reference).all(|(x, r)| x < r))
        .collect();
    if d == 0 || inside.is_empty() {
        return Some(0.0);
    }
    if d >= 3 && (inside.len() as f64).powi(d as i32 - 1) > HV_WORK {
        return None;
    }
    Some(sweep(inside, reference))
}

fn sweep(mut points: Vec<&[f64]>, reference: &[f64]) -> f64 {
    let d = reference.len();
    match d {
        1 => reference[0] - points.iter().map(|p| p[0]).fold(f64::INFINITY, f64::min),
        2 => {
            points.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
            let (mut area, mut y) = (0.0, reference[1]);
            for p in points {
                if p[1] < y {
                    area += (reference[0] - p[0]) * (y - p[1]);
                    y = p[1];
                }
            }
            area
        }
        _ => {
            points.sort_by(|a, b| a[d - 1].total_cmp(&b[d - 1]));
            let mut volume = 0.0;
            for i in 0..points.len() {
                let top = points.get(i + 1).map_or(reference[d - 1], |p| p[d - 1]);
                let depth = top - points[i][d - 1];
                if depth > 0.0 {
                    let slice: Vec<&[f64]> = points[..=i].iter().map(|p| &p[..d - 1]).collect();
                    volume += depth * sweep(slice, &reference[..d - 1]);
                }
            }
            volume
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{RngExt, SeedableRng};

    /// The hypervolume by inclusion and exclusion over every subset: the
    /// union of the boxes [p, r] is the alternating sum of their
    /// intersections, each the box of the subset's componentwise maximum.
    fn by_subsets(points: &[Vec<f64>], r: &[f64]) -> f64 {
        let n = points.len();
        let mut v = 0.0;
        for mask in 1u32..(1 << n) {
            let members: Vec<&Vec<f64>> = (0..n)
                .filter(|i| mask >> i & 1 == 1)
                .map(|i| &points[i])
                .collect();
            let corner: Vec<f64> = (0..r.len())
                .map(|k| {
                    members
                        .iter()
                        .map(|p| p[k])
                        .fold(f64::NEG_INFINITY, f64::max)
                })
                .collect();
            let box_volume: f64 = corner
                .iter()
                .zip(r)
                .map(|(c, r)| (r - c).max(0.0))
                .product();
            v += if members.len() % 2 == 1 {
                box_volume
            } else {
                -box_volume
            };
        }
        v
    }

    #[test]
    fn the_hypervolume_is_the_union_of_the_boxes() {
        // closed forms: one point, a staircase of two
        assert_eq!(hypervolume(&[vec![0.5, 0.5, 0.5]], &[1.0; 3]), Some(0.125));
        let two = [vec![0.0, 0.5], vec![0.5, 0.0]];
        assert_eq!(hypervolume(&two, &[1.0, 1.0]), Some(0.75));
        // points beyond the reference add nothing
        assert_eq!(hypervolume(&[vec![1.5, 0.0]], &[1.0, 1.0]), Some(0.0));
        // random sets of 2, 3 and 4 objectives, dominated points among them
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for d in 2..=4 {
            for n in [1, 3, 7, 10] {
                let pts: Vec<Vec<f64>> = (0..n)
                    .map(|_| (0..d).map(|_| rng.random_range(0.0..1.2)).collect())
                    .collect();
                let r = vec![HV_REFERENCE; d];
                let got = hypervolume(&pts, &r).unwrap();
                let want = by_subsets(&pts, &r);
                assert!(
                    (got - want).abs() <= 1e-12 * want.max(1.0),
                    "d {d} n {n}: {got} vs {want}"
                );
            }
        }
    }

    #[test]
    fn crowding_distance_has_its_closed_form_on_an_even_front() {
        // f2 = 1 - f1 at steps h: each interior point's neighbours are 2h
        // apart in both objectives (range 1), the ends infinite
        let n = 11;
        let h = 1.0 / (n - 1) as f64;
        let front: Vec<Vec<f64>> = (0..n)
            .map(|i| vec![i as f64 * h, 1.0 - i as f64 * h])
            .collect();
        let cd = crowding_distance(&front);
        assert!(cd[0].is_infinite() && cd[n - 1].is_infinite());
        for c in &cd[1..n - 1] {
            assert!((c - 4.0 * h).abs() < 1e-12, "{c}");
        }
        // a point crowded by a near twin gets the least distance
        let mut crowded = front.clone();
        crowded.push(vec![0.5 + 1e-3, 0.5 - 1e-3]);
        let cd = crowding_distance(&crowded);
        let least = (0..cd.len())
            .min_by(|&a, &b| cd[a].total_cmp(&cd[b]))
            .unwrap();
        assert!(least == 5 || least == n, "{cd:?}");
        assert_eq!(crowding_distance(&front[..2]), vec![f64::INFINITY; 2]);
    }
}
