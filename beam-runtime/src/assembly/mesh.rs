//! Index maps between element coordinates and the global vectors, and the structural patterns
//! of the assembled matrices.
//!
//! Element `k` couples nodes `k` and `k + 1`; its coordinate `a` (0..6) is global coordinate
//! `3 k + a - 3` of `q`, and does not exist for `k = 0, a < 3` (the clamped hub node).

/// Every `(a, b)` of a 6 x 6 block, row by row.
pub const FULL_BLOCK: &[(usize, usize)] = &{
    let mut v = [(0, 0); 36];
    let mut i = 0;
    while i < 36 {
        v[i] = (i / 6, i % 6);
        i += 1;
    }
    v
};

/// Global index in `q` of coordinate `a` of element `k`; `None` at the clamped hub node.
#[inline]
pub fn global(k: usize, a: usize) -> Option<usize> {
    (3 * k + a).checked_sub(3)
}

/// Where element `k`'s 6 x 6 block starts in a matrix of the elastic coordinates, and how
/// many of its leading rows and columns (the clamped node's) it skips: the arguments of
/// [`BandMatrix::add_block`](crate::band::BandMatrix::add_block).
#[inline]
pub fn block_origin(k: usize) -> (usize, usize) {
    match global(k, 0) {
        Some(g) => (g, 0),
        None => (0, 3),
    }
}

/// The coordinates of element `k` gathered from `q` (zero at the clamped node).
#[inline]
pub fn gather(q: &[f64], k: usize) -> [f64; 6] {
    let mut e = [0.0; 6];
    if k > 0 {
        e[..3].copy_from_slice(&q[3 * k - 3..3 * k]);
    }
    e[3..].copy_from_slice(&q[3 * k..3 * k + 3]);
    e
}

/// Adds the element vector `fe` of element `k` into `out`.
#[inline]
pub fn scatter(out: &mut [f64], k: usize, fe: &[f64; 6]) {
    let first = if k == 0 { 3 } else { 0 };
    let base = 3 * k;
    for a in first..6 {
        out[base + a - 3] += fe[a];
    }
}

/// `sum_a x_a y_a`.
#[inline]
pub fn dot6(x: &[f64; 6], y: &[f64; 6]) -> f64 {
    x[0] * y[0] + x[1] * y[1] + x[2] * y[2] + x[3] * y[3] + x[4] * y[4] + x[5] * y[5]
}

/// Calls `f(global a, global b, local a, local b)` for every entry of `local` that exists in
/// element `k` (both coordinates off the clamped node).
#[inline]
pub fn for_each_entry(
    k: usize,
    local: &[(usize, usize)],
    mut f: impl FnMut(usize, usize, usize, usize),
) {
    for &(a, b) in local {
        if let (Some(ga), Some(gb)) = (global(k, a), global(k, b)) {
            f(ga, gb, a, b);
        }
    }
}

/// The sizes of the element-relative quantities each elastic coordinate enters the forces
/// through, written into `scale` (length `3 elements`): for an axial or transverse coordinate
/// the larger difference to its neighbouring nodes' (the clamped node counts as zero), for a
/// rotation the larger difference to the chord slope of its two elements (element length `l`).
pub fn relative_scale(q: &[f64], l: f64, scale: &mut [f64]) {
    let n = q.len();
    let at = |g: isize| if g < 0 { 0.0 } else { q[g as usize] };
    for g in 0..n {
        let gi = g as isize;
        scale[g] = if g % 3 < 2 {
            let left = (q[g] - at(gi - 3)).abs();
            let right = if g + 3 < n {
                (q[g + 3] - q[g]).abs()
            } else {
                0.0
            };
            left.max(right)
        } else {
            // Chord slopes of the elements before and after the node.
            let left = (q[g] - (q[g - 1] - at(gi - 4)) / l).abs();
            let right = if g + 2 < n {
                (q[g] - (q[g + 2] - q[g - 1]) / l).abs()
            } else {
                0.0
            };
            left.max(right)
        };
    }
}

/// Sorts and deduplicates a pattern.
fn finish(mut v: Vec<(usize, usize)>) -> Vec<(usize, usize)> {
    v.sort_unstable();
    v.dedup();
    v
}

/// The structural non-zeros of `dF/dy` of a prescribed-rotation beam with state `[q, q']`
/// (`n = 3 elements`): the identity block `dq'/dq'` and, per element, the local patterns of
/// `df/dq` and `df/dq'` (the full element block of `df/dq'` with damping).
pub fn prescribed_jacobian_pattern(
    elements: usize,
    local_q: &[(usize, usize)],
    local_qd: &[(usize, usize)],
    damped: bool,
) -> Vec<(usize, usize)> {
    let n = 3 * elements;
    let mut v: Vec<(usize, usize)> = (0..n).map(|i| (i, n + i)).collect();
    let qd = if damped { FULL_BLOCK } else { local_qd };
    for k in 0..elements {
        for_each_entry(k, local_q, |i, j, _, _| v.push((n + i, j)));
        for_each_entry(k, qd, |i, j, _, _| v.push((n + i, n + j)));
    }
    finish(v)
}

/// `pattern` with element `k`'s full block added to `df/dq` and to `df/dq'`: rows from `row0`,
/// columns from `col_q` and `col_qd` (a lumped mass's terms, which couple every coordinate of
/// its element).
pub fn with_element_block(
    mut pattern: Vec<(usize, usize)>,
    k: usize,
    (row0, col_q, col_qd): (usize, usize, usize),
) -> Vec<(usize, usize)> {
    for_each_entry(k, FULL_BLOCK, |i, j, _, _| {
        pattern.push((row0 + i, col_q + j));
        pattern.push((row0 + i, col_qd + j));
    });
    finish(pattern)
}

/// `pattern` with the column `col` over the rows `rows` added (gravity's hub-angle column).
pub fn with_column(
    mut pattern: Vec<(usize, usize)>,
    rows: std::ops::Range<usize>,
    col: usize,
) -> Vec<(usize, usize)> {
    pattern.extend(rows.map(|i| (i, col)));
    finish(pattern)
}

/// The structural non-zeros of the mass `diag(I, M)` of a prescribed-rotation beam.
pub fn prescribed_mass_pattern(elements: usize) -> Vec<(usize, usize)> {
    let n = 3 * elements;
    let mut v: Vec<(usize, usize)> = (0..n).map(|i| (i, i)).collect();
    for k in 0..elements {
        for_each_entry(k, FULL_BLOCK, |i, j, _, _| v.push((n + i, n + j)));
    }
    finish(v)
}

/// The structural non-zeros of `dF/dy` of a free-hub beam with state `[theta, q, w, q']`
/// (`o = 3 elements + 1` coordinates): the identity block, the whole hub row (the torque law
/// may read any state component), the hub-rate column of the elastic rows and the element
/// patterns.
pub fn free_jacobian_pattern(
    elements: usize,
    local_q: &[(usize, usize)],
    local_qd: &[(usize, usize)],
    damped: bool,
) -> Vec<(usize, usize)> {
    let o = 3 * elements + 1;
    let mut v: Vec<(usize, usize)> = (0..o).map(|i| (i, o + i)).collect();
    v.extend((0..2 * o).map(|j| (o, j)));
    let qd = if damped { FULL_BLOCK } else { local_qd };
    for k in 0..elements {
        for a in 0..6 {
            if let Some(ga) = global(k, a) {
                v.push((o + 1 + ga, o));
            }
        }
        for_each_entry(k, local_q, |i, j, _, _| v.push((o + 1 + i, 1 + j)));
        for_each_entry(k, qd, |i, j, _, _| v.push((o + 1 + i, o + 1 + j)));
    }
    finish(v)
}

/// The structural non-zeros of the free-hub mass `diag(I, [[J + m_tt, R^T], [R, M]])`.
pub fn free_mass_pattern(elements: usize) -> Vec<(usize, usize)> {
    let (n, o) = (3 * elements, 3 * elements + 1);
    let mut v: Vec<(usize, usize)> = (0..=o).map(|i| (i, i)).collect();
    for g in 0..n {
        v.push((o, o + 1 + g));
        v.push((o + 1 + g, o));
    }
    for k in 0..elements {
        for_each_entry(k, FULL_BLOCK, |i, j, _, _| v.push((o + 1 + i, o + 1 + j)));
    }
    finish(v)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gather_and_scatter_are_adjoint() {
        let q: Vec<f64> = (0..12).map(|i| i as f64 + 1.0).collect();
        assert_eq!(gather(&q, 0), [0.0, 0.0, 0.0, 1.0, 2.0, 3.0]);
        assert_eq!(gather(&q, 2), [4.0, 5.0, 6.0, 7.0, 8.0, 9.0]);
        // <scatter(fe), q> = <fe, gather(q)> for every element.
        for k in 0..4 {
            let fe = [1.5, -2.0, 0.25, 3.0, 7.0, -1.0];
            let mut out = vec![0.0; 12];
            scatter(&mut out, k, &fe);
            let lhs: f64 = out.iter().zip(&q).map(|(a, b)| a * b).sum();
            assert_eq!(lhs, dot6(&fe, &gather(&q, k)));
        }
        assert_eq!(global(0, 2), None);
        assert_eq!(global(0, 3), Some(0));
        assert_eq!(global(3, 5), Some(11));
    }

    #[test]
    fn the_relative_scale_of_a_rigid_rotation_is_the_chord_step() {
        // v = 0.1 x, psi = 0.1 on nodes x = 0.5, 1.0, 1.5 (l = 0.5), u = 2 everywhere.
        let q = [2.0, 0.05, 0.1, 2.0, 0.1, 0.1, 2.0, 0.15, 0.1];
        let mut s = [0.0; 9];
        relative_scale(&q, 0.5, &mut s);
        for node in 0..3 {
            // u: the jump from the clamped node only at the first node.
            assert_eq!(s[3 * node], if node == 0 { 2.0 } else { 0.0 });
            assert!((s[3 * node + 1] - 0.05).abs() < 1e-15);
            // The rotations equal the chord slopes.
            assert!(s[3 * node + 2] < 1e-15, "node {node}: {}", s[3 * node + 2]);
        }
    }

    #[test]
    fn patterns_have_the_element_bands() {
        let p = prescribed_jacobian_pattern(4, FULL_BLOCK, &[(0, 0)], false);
        let n = 12;
        assert!(p.windows(2).all(|w| w[0] < w[1]));
        assert!(p.iter().all(|&(i, j)| i < 2 * n && j < 2 * n));
        // Half-bandwidth 5 in both blocks: 3 coordinates per node, two nodes per element.
        assert!(p
            .iter()
            .filter(|&&(i, _)| i >= n)
            .all(|&(i, j)| (i - n).abs_diff(j % n) <= 5));
        assert!(p.contains(&(n, 0)) && p.contains(&(n + 11, 6)) && !p.contains(&(n, 6)));
        let damped = prescribed_jacobian_pattern(4, FULL_BLOCK, &[(0, 0)], true);
        assert!(damped.len() > p.len() && damped.contains(&(n + 1, n + 2)));
        let m = prescribed_mass_pattern(4);
        // The identity, and four element blocks less the clamped node's rows and columns of
        // element 0 (27 entries) and the three shared nodes' 3 x 3 overlaps.
        assert_eq!(m.len(), n + 4 * 36 - 27 - 3 * 9);
        let f = free_jacobian_pattern(2, FULL_BLOCK, FULL_BLOCK, false);
        let o = 7;
        assert!((0..2 * o).all(|j| f.contains(&(o, j))));
        assert!(f.contains(&(o + 1, o)) && f.contains(&(o + 6, 1)));
        let fm = free_mass_pattern(2);
        assert!(fm.contains(&(o, o + 6)) && fm.contains(&(o + 6, o)) && fm.contains(&(o, o)));
    }
}
