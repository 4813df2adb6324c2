//! Marking pixels to line segments and curved pieces.
//!
//! Centre-line pixels are linked into connected components (a small gap allowed). In each
//! component, sequential RANSAC (Fischler and Bolles 1981; seeded, so deterministic) finds the
//! line with most inliers; its inliers are split into runs at gaps, and a run becomes a straight
//! segment (total-least-squares fit) unless a quadratic fit over a wider band around it shows a
//! clear bend (then its pixels go to the curved pool). Collinear segments are then merged
//! across gaps left by players, when the merged fit stays tight. What is left (the centre
//! circle, penalty arcs) is ordered by nearest-neighbour walking and kept as a curved piece when
//! its Douglas-Peucker polyline turns smoothly one way.

use super::ridge::RidgePoint;
use super::FieldParams;
use crate::rng::Rng;

pub(crate) enum Kind {
    Straight { from: (f64, f64), to: (f64, f64) },
    Curved,
}

/// A group in working-image coordinates, points ordered along it.
pub(crate) struct Group {
    pub pts: Vec<(f64, f64)>,
    pub kind: Kind,
}

/// A fitted line: a point on it, unit direction and unit normal.
#[derive(Clone, Copy)]
struct Line {
    c: (f64, f64),
    dir: (f64, f64),
    n: (f64, f64),
}

impl Line {
    fn dist(&self, p: (f64, f64)) -> f64 {
        (p.0 - self.c.0) * self.n.0 + (p.1 - self.c.1) * self.n.1
    }
    fn t(&self, p: (f64, f64)) -> f64 {
        (p.0 - self.c.0) * self.dir.0 + (p.1 - self.c.1) * self.dir.1
    }
    fn at(&self, t: f64) -> (f64, f64) {
        (self.c.0 + t * self.dir.0, self.c.1 + t * self.dir.1)
    }
}

/// Total-least-squares line through points (at least two distinct).
fn fit_line(pts: impl Iterator<Item = (f64, f64)> + Clone) -> Option<Line> {
    let (mut n, mut sx, mut sy) = (0f64, 0f64, 0f64);
    for p in pts.clone() {
        n += 1.0;
        sx += p.0;
        sy += p.1;
    }
    if n < 2.0 {
        return None;
    }
    let c = (sx / n, sy / n);
    let (mut sxx, mut syy, mut sxy) = (0f64, 0f64, 0f64);
    for p in pts {
        let (dx, dy) = (p.0 - c.0, p.1 - c.1);
        sxx += dx * dx;
        syy += dy * dy;
        sxy += dx * dy;
    }
    if sxx + syy <= 1e-12 {
        return None;
    }
    let th = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let dir = (th.cos(), th.sin());
    Some(Line {
        c,
        dir,
        n: (-dir.1, dir.0),
    })
}

struct Grid {
    w: usize,
    h: usize,
    idx: Vec<u32>,
}

impl Grid {
    fn new(pts: &[RidgePoint], w: usize, h: usize) -> Grid {
        let mut idx = vec![u32::MAX; w * h];
        for (i, p) in pts.iter().enumerate() {
            idx[p.gy as usize * w + p.gx as usize] = i as u32;
        }
        Grid { w, h, idx }
    }

    /// Point indices in the (2r+1)^2 window around a point.
    fn around(&self, p: &RidgePoint, r: usize, mut f: impl FnMut(usize)) {
        let (x, y) = (p.gx as usize, p.gy as usize);
        for yy in y.saturating_sub(r)..(y + r + 1).min(self.h) {
            for xx in x.saturating_sub(r)..(x + r + 1).min(self.w) {
                let k = self.idx[yy * self.w + xx];
                if k != u32::MAX {
                    f(k as usize);
                }
            }
        }
    }
}

fn components(pts: &[RidgePoint], member: &[bool], grid: &Grid, r: usize) -> Vec<Vec<usize>> {
    let mut seen = vec![false; pts.len()];
    let mut out = Vec::new();
    let mut stack = Vec::new();
    for s in 0..pts.len() {
        if !member[s] || seen[s] {
            continue;
        }
        seen[s] = true;
        stack.push(s);
        let mut comp = Vec::new();
        while let Some(k) = stack.pop() {
            comp.push(k);
            grid.around(&pts[k], r, |j| {
                if member[j] && !seen[j] {
                    seen[j] = true;
                    stack.push(j);
                }
            });
        }
        out.push(comp);
    }
    out
}

/// Least-squares fit d = a + b u + c u^2 with u = (t - m) / s; returns (a, b, c, m, s).
fn quadratic_fit(td: &[(f64, f64)]) -> Option<(f64, f64, f64, f64, f64)> {
    if td.len() < 5 {
        return None;
    }
    let m = td.iter().map(|p| p.0).sum::<f64>() / td.len() as f64;
    let s = td
        .iter()
        .map(|p| (p.0 - m).abs())
        .fold(0.0, f64::max)
        .max(1e-9);
    let mut a = nalgebra::Matrix3::<f64>::zeros();
    let mut b = nalgebra::Vector3::<f64>::zeros();
    for &(t, d) in td {
        let u = (t - m) / s;
        let v = nalgebra::Vector3::new(1.0, u, u * u);
        a += v * v.transpose();
        b += v * d;
    }
    let x = a.lu().solve(&b)?;
    x.iter()
        .all(|v| v.is_finite())
        .then_some((x[0], x[1], x[2], m, s))
}

/// The curvature coefficient c of d = a + b t + c t^2 fitted to (t, d) pairs.
fn quadratic_coefficient(td: &[(f64, f64)]) -> Option<f64> {
    quadratic_fit(td).map(|(_, _, c, _, s)| c / (s * s))
}

struct Seg {
    line: Line,
    pts: Vec<(f64, f64)>,
    t0: f64,
    t1: f64,
}

fn make_seg(pts: Vec<(f64, f64)>) -> Option<Seg> {
    let line = fit_line(pts.iter().copied())?;
    let mut pts = pts;
    pts.sort_by(|a, b| line.t(*a).total_cmp(&line.t(*b)));
    let t0 = line.t(*pts.first()?);
    let t1 = line.t(*pts.last()?);
    Some(Seg { line, pts, t0, t1 })
}

/// True when the run bends: a quadratic over the marking points within `curve_band_px` of the
/// line around the run (beyond gaps too: players cut arcs into short pieces), refitted once
/// without its outliers, has a sagitta above `curve_min_sagitta_px` and a radius below
/// `straight_min_radius_px`.
fn run_is_curved(line: &Line, run_t: (f64, f64), cand: &[(f64, f64)], p: &FieldParams) -> bool {
    let ext = (run_t.1 - run_t.0).clamp(40.0, 120.0);
    let mut td: Vec<(f64, f64)> = cand
        .iter()
        .map(|&q| (line.t(q), line.dist(q)))
        .filter(|&(t, d)| d.abs() <= p.curve_band_px && t >= run_t.0 - ext && t <= run_t.1 + ext)
        .collect();
    let Some(c) = quadratic_coefficient(&td) else {
        return false;
    };
    // One robust refit: drop points more than 1 px off the first quadratic.
    let fit = quadratic_fit(&td);
    if let Some((a, b, c0, m, sc)) = fit {
        td.retain(|&(t, d)| {
            let u = (t - m) / sc;
            (a + b * u + c0 * u * u - d).abs() <= 1.0
        });
    }
    let c = quadratic_coefficient(&td).unwrap_or(c);
    let (lo, hi) = td
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), q| {
            (l.min(q.0), h.max(q.0))
        });
    let span = (hi - lo).max(0.0);
    let sagitta = c.abs() * (0.5 * span).powi(2);
    let radius = 0.5 / c.abs().max(1e-12);
    sagitta >= p.curve_min_sagitta_px && radius < p.straight_min_radius_px
}

/// Runs sequential RANSAC in one component; returns the straight segments found and pushes
/// the rest of its points to `pool`.
fn ransac_component(
    pts: &[RidgePoint],
    cand: &[(f64, f64)],
    comp: &[usize],
    p: &FieldParams,
    rng: &mut Rng,
    pool: &mut Vec<usize>,
) -> Vec<Seg> {
    let xy = |k: usize| (pts[k].x as f64, pts[k].y as f64);
    let mut active: Vec<usize> = comp.to_vec();
    let mut segs = Vec::new();

    while active.len() >= p.min_segment_points.max(2) {
        let mut best: Option<(usize, Line)> = None;
        for _ in 0..p.ransac_iterations {
            let (a, b) = (
                xy(active[rng.below(active.len())]),
                xy(active[rng.below(active.len())]),
            );
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let d = (dx * dx + dy * dy).sqrt();
            if d < 4.0 {
                continue;
            }
            let dir = (dx / d, dy / d);
            let line = Line {
                c: a,
                dir,
                n: (-dir.1, dir.0),
            };
            let count = active
                .iter()
                .filter(|&&k| line.dist(xy(k)).abs() <= p.inlier_tol_px)
                .count();
            if best.as_ref().is_none_or(|b| count > b.0) {
                best = Some((count, line));
            }
        }
        let Some((count, line)) = best else { break };
        if count < p.min_segment_points {
            break;
        }
        let inl: Vec<usize> = active
            .iter()
            .copied()
            .filter(|&k| line.dist(xy(k)).abs() <= p.inlier_tol_px)
            .collect();
        let line = fit_line(inl.iter().map(|&k| xy(k))).unwrap_or(line);
        let mut inl: Vec<(f64, usize)> = active
            .iter()
            .copied()
            .filter(|&k| line.dist(xy(k)).abs() <= p.inlier_tol_px)
            .map(|k| (line.t(xy(k)), k))
            .collect();
        if inl.is_empty() {
            // The refit moved away from every point: drop the hypothesis' inliers.
            break;
        }
        inl.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut removed = vec![];
        let mut start = 0;
        for i in 1..=inl.len() {
            if i < inl.len() && inl[i].0 - inl[i - 1].0 <= p.max_gap_px {
                continue;
            }
            let run = &inl[start..i];
            start = i;
            let len = run[run.len() - 1].0 - run[0].0;
            let ok = run.len() >= p.min_segment_points
                && len >= p.min_segment_len_px
                && run.len() as f64 >= p.min_density_per_px * len;
            let ids: Vec<usize> = run.iter().map(|r| r.1).collect();
            if ok && !run_is_curved(&line, (run[0].0, run[run.len() - 1].0), cand, p) {
                if let Some(s) = make_seg(ids.iter().map(|&k| xy(k)).collect()) {
                    segs.push(s);
                }
            } else {
                pool.extend_from_slice(&ids);
            }
            removed.extend(ids);
        }
        removed.sort_unstable();
        active.retain(|k| removed.binary_search(k).is_err());
    }
    pool.extend(active);
    segs
}

/// Merges collinear segments separated by small gaps while the merged fit stays tight.
fn merge_segments(mut segs: Vec<Seg>, p: &FieldParams) -> Vec<Seg> {
    let cos_max = p.merge_angle_deg.to_radians().cos();
    loop {
        segs.sort_by(|a, b| (b.t1 - b.t0).total_cmp(&(a.t1 - a.t0)));
        let mut merged = None;
        'outer: for i in 0..segs.len() {
            for j in i + 1..segs.len() {
                let (a, b) = (&segs[i], &segs[j]);
                let cos = (a.line.dir.0 * b.line.dir.0 + a.line.dir.1 * b.line.dir.1).abs();
                if cos < cos_max {
                    continue;
                }
                let (b0, b1) = (b.line.at(b.t0), b.line.at(b.t1));
                if a.line.dist(b0).abs() > p.merge_offset_px
                    || a.line.dist(b1).abs() > p.merge_offset_px
                {
                    continue;
                }
                let (s0, s1) = {
                    let (u, v) = (a.line.t(b0), a.line.t(b1));
                    (u.min(v), u.max(v))
                };
                let gap = (s0 - a.t1).max(a.t0 - s1);
                if gap > p.merge_gap_px {
                    continue;
                }
                let all: Vec<(f64, f64)> = a.pts.iter().chain(&b.pts).copied().collect();
                let Some(line) = fit_line(all.iter().copied()) else {
                    continue;
                };
                if all.iter().all(|&q| line.dist(q).abs() <= p.merge_tol_px) {
                    merged = Some((i, j, all));
                    break 'outer;
                }
            }
        }
        let Some((i, j, all)) = merged else { break };
        segs.swap_remove(j);
        segs.swap_remove(i);
        if let Some(s) = make_seg(all) {
            segs.push(s);
        }
    }
    segs
}

/// Douglas-Peucker simplification; returns the kept vertex indices.
fn douglas_peucker(pts: &[(f64, f64)], tol: f64) -> Vec<usize> {
    let mut keep = vec![false; pts.len()];
    if pts.is_empty() {
        return vec![];
    }
    keep[0] = true;
    keep[pts.len() - 1] = true;
    let mut stack = vec![(0usize, pts.len() - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (pts[a], pts[b]);
        let (dx, dy) = (pb.0 - pa.0, pb.1 - pa.1);
        let l = (dx * dx + dy * dy).sqrt().max(1e-9);
        let (mut far, mut fi) = (0.0, a);
        for (i, q) in pts.iter().enumerate().take(b).skip(a + 1) {
            let d = ((q.0 - pa.0) * dy - (q.1 - pa.1) * dx).abs() / l;
            if d > far {
                far = d;
                fi = i;
            }
        }
        if far > tol {
            keep[fi] = true;
            stack.push((a, fi));
            stack.push((fi, b));
        }
    }
    (0..pts.len()).filter(|&i| keep[i]).collect()
}

/// The stretches of an ordered chain that turn smoothly one way (arcs): the chain is cut at
/// the Douglas-Peucker vertices where it turns too sharply or changes the direction of turning;
/// stretches that do not turn at all (straight) are left out. Returns index ranges.
fn smooth_pieces(chain: &[(f64, f64)], p: &FieldParams) -> Vec<std::ops::Range<usize>> {
    let v = douglas_peucker(chain, 1.0);
    let mut out = Vec::new();
    if v.len() < 3 {
        return out;
    }
    let (mut start, mut sign, mut turns) = (v[0], 0.0, 0usize);
    for w in v.windows(3) {
        let (a, b, c) = (chain[w[0]], chain[w[1]], chain[w[2]]);
        let (u, t) = ((b.0 - a.0, b.1 - a.1), (c.0 - b.0, c.1 - b.1));
        let ang = (u.0 * t.1 - u.1 * t.0)
            .atan2(u.0 * t.0 + u.1 * t.1)
            .to_degrees();
        let sharp = ang.abs() > p.max_turn_deg;
        let flip = ang.abs() >= 2.0 && sign != 0.0 && ang.signum() != sign;
        if sharp || flip {
            if turns > 0 {
                out.push(start..w[1] + 1);
            }
            start = w[1];
            sign = if sharp { 0.0 } else { ang.signum() };
            turns = usize::from(!sharp);
        } else if ang.abs() >= 2.0 {
            sign = ang.signum();
            turns += 1;
        }
    }
    if turns > 0 {
        out.push(start..v[v.len() - 1] + 1);
    }
    out
}

/// Orders a pool component into chains by nearest-neighbour walking.
fn chains(pts: &[RidgePoint], comp: &[usize], in_pool: &[bool], grid: &Grid) -> Vec<Vec<usize>> {
    let mut used = std::collections::HashSet::new();
    let mut out = Vec::new();
    let d2 = |a: usize, b: usize| {
        let (pa, pb) = (&pts[a], &pts[b]);
        ((pa.x - pb.x) as f64).powi(2) + ((pa.y - pb.y) as f64).powi(2)
    };
    let mut remaining: Vec<usize> = comp.to_vec();
    while let Some(&seed) = remaining.first() {
        // Start at the far end of the chain from an arbitrary point.
        let start = *remaining
            .iter()
            .max_by(|&&a, &&b| d2(seed, a).total_cmp(&d2(seed, b)))
            .unwrap_or(&seed);
        let mut chain = vec![start];
        used.insert(start);
        let mut cur = start;
        loop {
            let mut best: Option<(f64, usize)> = None;
            for r in [2usize, 4] {
                grid.around(&pts[cur], r, |j| {
                    if in_pool[j] && !used.contains(&j) {
                        let d = d2(cur, j);
                        if best.is_none_or(|b| d < b.0) {
                            best = Some((d, j));
                        }
                    }
                });
                if best.is_some() {
                    break;
                }
            }
            let Some((_, j)) = best else { break };
            used.insert(j);
            chain.push(j);
            cur = j;
        }
        remaining.retain(|k| !used.contains(k));
        out.push(chain);
    }
    out
}

/// Straight segments and curved pieces of the marking pixels, in working-image coordinates.
pub(crate) fn group_points(pts: &[RidgePoint], w: usize, h: usize, p: &FieldParams) -> Vec<Group> {
    if pts.is_empty() || w == 0 || h == 0 {
        return vec![];
    }
    let grid = Grid::new(pts, w, h);
    let all = vec![true; pts.len()];
    let mut rng = Rng::new(p.seed);
    let mut pool = Vec::new();
    let mut segs = Vec::new();
    // Bends are measured against every marking point.
    let cand: Vec<(f64, f64)> = pts.iter().map(|q| (q.x as f64, q.y as f64)).collect();
    for comp in components(pts, &all, &grid, p.link_radius_px) {
        if comp.len() < p.min_component_points {
            continue;
        }
        segs.extend(ransac_component(pts, &cand, &comp, p, &mut rng, &mut pool));
    }
    let upright_cos = p.upright_within_deg.to_radians().cos();
    let segs: Vec<Seg> = merge_segments(segs, p)
        .into_iter()
        .filter(|s| s.t1 - s.t0 >= p.min_upright_len_px || s.line.dir.1.abs() < upright_cos)
        .collect();
    let mut groups: Vec<Group> = segs
        .into_iter()
        .map(|s| Group {
            kind: Kind::Straight {
                from: s.line.at(s.t0),
                to: s.line.at(s.t1),
            },
            pts: s.pts,
        })
        .collect();
    let mut in_pool = vec![false; pts.len()];
    for &k in &pool {
        in_pool[k] = true;
    }
    for comp in components(pts, &in_pool, &grid, p.link_radius_px) {
        if comp.len() < p.min_curve_points {
            continue;
        }
        for chain in chains(pts, &comp, &in_pool, &grid) {
            if chain.len() < p.min_curve_points {
                continue;
            }
            let all_xy: Vec<(f64, f64)> = chain
                .iter()
                .map(|&k| (pts[k].x as f64, pts[k].y as f64))
                .collect();
            for r in smooth_pieces(&all_xy, p) {
                let xy = &all_xy[r];
                let path: f64 = xy
                    .windows(2)
                    .map(|w| ((w[0].0 - w[1].0).powi(2) + (w[0].1 - w[1].1).powi(2)).sqrt())
                    .sum();
                if xy.len() < p.min_curve_points
                    || path < p.min_segment_len_px
                    || (xy.len() as f64) < p.min_density_per_px * path
                {
                    continue;
                }
                groups.push(Group {
                    pts: xy.to_vec(),
                    kind: Kind::Curved,
                });
            }
        }
    }
    reclassify_arc_chords(&mut groups, p);
    groups
}

/// A straight group that continues a curved one at one of its ends, in about the same
/// direction, is a flat stretch of that arc (the far side of a projected centre circle is
/// nearly straight): it becomes curved too.
fn reclassify_arc_chords(groups: &mut [Group], p: &FieldParams) {
    let cos_max = 25f64.to_radians().cos();
    // End points and end directions of the curved groups.
    let mut ends: Vec<((f64, f64), (f64, f64))> = Vec::new();
    for g in groups.iter().filter(|g| matches!(g.kind, Kind::Curved)) {
        let n = g.pts.len();
        if n < 6 {
            continue;
        }
        for (a, b) in [(g.pts[0], g.pts[5]), (g.pts[n - 1], g.pts[n - 6])] {
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let l = (dx * dx + dy * dy).sqrt().max(1e-9);
            ends.push((a, (dx / l, dy / l)));
        }
    }
    for g in groups.iter_mut() {
        let Kind::Straight { from, to } = g.kind else {
            continue;
        };
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let l = (dx * dx + dy * dy).sqrt().max(1e-9);
        let dir = (dx / l, dy / l);
        let joins = ends.iter().any(|&(e, d)| {
            let near = [from, to]
                .iter()
                .any(|q| (q.0 - e.0).powi(2) + (q.1 - e.1).powi(2) <= p.arc_join_px.powi(2));
            near && (d.0 * dir.0 + d.1 * dir.1).abs() >= cos_max
        });
        if joins {
            g.kind = Kind::Curved;
        }
    }
}
