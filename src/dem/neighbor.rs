//! Neighbour search: a cell list with a Verlet skin.
//!
//! Every pair whose gap is below the skin `s` is a candidate contact. The candidate
//! list is rebuilt only when some ball may have closed that margin since the last
//! build: when `2 max|Δx_ball| ≥ s` (ball-ball) or `max|Δx_ball| + max|Δ(p·n)_wall| ≥ s`
//! (ball-wall; for a cylinder `Δ(p·n)` is `|ΔR_c| + |Δp|`). Between builds the force loop visits only the candidates, so the cost
//! per step is O(N).
//!
//! The build bins balls into cubic cells of edge `2 R_max + s` by a counting sort and
//! visits, for ball `i` in index order, the 27 cells around it; each ball's partners
//! `j > i` are sorted, so the key list comes out sorted by `(i, j)` whatever the cell
//! layout. Pebbles of one clump are never candidates of each other. Ball-wall
//! candidates are tested directly (walls are few).

use crate::dem::world::ball::{Balls, NO_BODY};
use crate::dem::world::wall::Wall;
use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Neighbour-search state. The reference positions are part of the simulation state
/// (they decide when the next rebuild happens, hence the auto time step), so they are
/// checkpointed; the cell arrays are scratch.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Neighbor {
    /// Ball positions at the last build.
    pub ref_pos: Vec<DVec3>,
    /// Wall offsets `p·n` at the last build.
    pub wall_ref: Vec<f64>,
    /// Wall points at the last build (cylinders' translation).
    #[serde(default)]
    pub wall_ref_point: Vec<DVec3>,
    /// Number of builds so far.
    pub builds: u64,
    /// Force a rebuild at the next opportunity (balls or radii changed).
    pub dirty: bool,
    #[serde(skip)]
    cell_start: Vec<u32>,
    #[serde(skip)]
    cell_items: Vec<u32>,
    #[serde(skip)]
    cell_of: Vec<u32>,
    #[serde(skip)]
    partners: Vec<u32>,
    /// Ball-ball candidate keys of the last build, sorted.
    #[serde(skip)]
    pub keys_bb: Vec<(u32, u32)>,
    /// Ball-wall candidate keys of the last build, sorted.
    #[serde(skip)]
    pub keys_bw: Vec<(u32, u32)>,
}

impl Neighbor {
    /// Does the skin rule call for a rebuild?
    pub fn needs_rebuild(&self, balls: &Balls, walls: &[Wall], skin: f64) -> bool {
        if self.dirty || self.ref_pos.len() != balls.len() || self.wall_ref.len() != walls.len() {
            return true;
        }
        let mut max2 = 0.0f64;
        for (x, r) in balls.pos.iter().zip(&self.ref_pos) {
            max2 = max2.max((*x - *r).length_squared());
        }
        let max_ball = libm::sqrt(max2);
        let mut max_wall = 0.0f64;
        for (k, (w, r)) in walls.iter().zip(&self.wall_ref).enumerate() {
            let mut m = (w.reference_measure() - r).abs();
            if w.radius().is_some() {
                m += (w.point - self.wall_ref_point[k]).length();
            }
            max_wall = max_wall.max(m);
        }
        2.0 * max_ball >= skin || max_ball + max_wall >= skin
    }

    /// Rebuild the candidate key lists (`keys_bb`, `keys_bw`) for skin `skin`.
    /// `extra` are ball-ball pairs that must be candidates whatever their gap
    /// (bonded pairs); it must be sorted and unique.
    pub fn build(&mut self, balls: &Balls, walls: &[Wall], skin: f64, extra: &[(u32, u32)]) {
        self.builds += 1;
        self.dirty = false;
        self.ref_pos.clear();
        self.ref_pos.extend_from_slice(&balls.pos);
        self.wall_ref.clear();
        self.wall_ref
            .extend(walls.iter().map(|w| w.reference_measure()));
        self.wall_ref_point.clear();
        self.wall_ref_point.extend(walls.iter().map(|w| w.point));
        self.keys_bb.clear();
        self.keys_bw.clear();
        if balls.is_empty() {
            return;
        }
        let grid = Grid::layout(balls, skin);
        self.bin_balls(balls, &grid);
        self.ball_pairs(balls, &grid, skin, extra);
        for i in 0..balls.len() {
            let (x, r) = (balls.pos[i], balls.radius[i]);
            for (w, wall) in walls.iter().enumerate() {
                if wall.geometry(x).1 - r < skin {
                    self.keys_bw.push((i as u32, w as u32));
                }
            }
        }
    }

    /// Counting sort of the balls into the cells of `grid`: `cell_of` each ball's
    /// cell, `cell_items[cell_start[c]..cell_start[c + 1]]` the balls of cell `c` in
    /// index order.
    fn bin_balls(&mut self, balls: &Balls, grid: &Grid) {
        let n = balls.len();
        let ncell = grid.count();
        self.cell_start.clear();
        self.cell_start.resize(ncell + 1, 0);
        self.cell_of.clear();
        for x in &balls.pos {
            let idx = grid.index(grid.coords(*x));
            self.cell_of.push(idx as u32);
            self.cell_start[idx + 1] += 1;
        }
        for k in 0..ncell {
            self.cell_start[k + 1] += self.cell_start[k];
        }
        self.cell_items.clear();
        self.cell_items.resize(n, 0);
        // Fill using a running cursor per cell (reuse `partners` as cursor storage).
        self.partners.clear();
        self.partners.extend_from_slice(&self.cell_start[..ncell]);
        for i in 0..n {
            let c = self.cell_of[i] as usize;
            self.cell_items[self.partners[c] as usize] = i as u32;
            self.partners[c] += 1;
        }
    }

    /// The ball-ball keys: for each ball `i` in index order, its partners `j > i`
    /// within the skin in the 27 cells around it, with its forced pairs from `extra`,
    /// sorted and unique.
    fn ball_pairs(&mut self, balls: &Balls, grid: &Grid, skin: f64, extra: &[(u32, u32)]) {
        let mut extra_k = 0usize;
        for i in 0..balls.len() {
            self.partners.clear();
            self.near_partners(balls, grid, skin, i);
            // Forced pairs of ball i.
            while extra_k < extra.len() && extra[extra_k].0 as usize == i {
                self.partners.push(extra[extra_k].1);
                extra_k += 1;
            }
            self.partners.sort_unstable();
            self.partners.dedup();
            for &j in &self.partners {
                self.keys_bb.push((i as u32, j));
            }
        }
    }

    /// Push onto `partners` every ball `j > i` of the 27 cells around ball `i`, not a
    /// pebble of `i`'s clump, whose gap to `i` is below `skin`.
    #[inline]
    fn near_partners(&mut self, balls: &Balls, grid: &Grid, skin: f64, i: usize) {
        let dims = grid.dims;
        let xi = balls.pos[i];
        let ri = balls.radius[i];
        let bi = balls.body[i];
        let c = grid.coords(xi);
        for dz in -1i64..=1 {
            let z = c[2] as i64 + dz;
            if z < 0 || z >= dims[2] as i64 {
                continue;
            }
            for dy in -1i64..=1 {
                let y = c[1] as i64 + dy;
                if y < 0 || y >= dims[1] as i64 {
                    continue;
                }
                for dx in -1i64..=1 {
                    let x = c[0] as i64 + dx;
                    if x < 0 || x >= dims[0] as i64 {
                        continue;
                    }
                    let idx = grid.index([x as usize, y as usize, z as usize]);
                    let (s, e) = (
                        self.cell_start[idx] as usize,
                        self.cell_start[idx + 1] as usize,
                    );
                    for &j in &self.cell_items[s..e] {
                        if (j as usize) <= i || (bi != NO_BODY && balls.body[j as usize] == bi) {
                            continue;
                        }
                        let cut = ri + balls.radius[j as usize] + skin;
                        if (balls.pos[j as usize] - xi).length_squared() < cut * cut {
                            self.partners.push(j);
                        }
                    }
                }
            }
        }
    }
}

/// The cell layout of one build: cubes of edge `cell` from the lower corner `lo` of
/// the balls' bounding box, `dims` along x, y, z.
struct Grid {
    lo: DVec3,
    cell: f64,
    dims: [usize; 3],
}

impl Grid {
    /// Cells of edge `2 R_max + skin` over the balls' bounding box, coarsened by
    /// factors of 1.26 until there are at most `4 N + 64` of them.
    fn layout(balls: &Balls, skin: f64) -> Grid {
        let n = balls.len();
        let mut lo = DVec3::splat(f64::INFINITY);
        let mut hi = DVec3::splat(f64::NEG_INFINITY);
        let mut rmax = 0.0f64;
        for (x, r) in balls.pos.iter().zip(&balls.radius) {
            lo = lo.min(*x);
            hi = hi.max(*x);
            rmax = rmax.max(*r);
        }
        let mut cell = 2.0 * rmax + skin;
        let extent = hi - lo;
        let max_cells = 4 * n + 64;
        let dims = loop {
            // Saturating: a far-flung ball (|x| ~ 1e19 m) must coarsen the grid, not
            // overflow (found by tests/fuzz01_inputs.rs).
            let d = [
                ((extent.x / cell) as usize).saturating_add(1),
                ((extent.y / cell) as usize).saturating_add(1),
                ((extent.z / cell) as usize).saturating_add(1),
            ];
            if d[0].saturating_mul(d[1]).saturating_mul(d[2]) <= max_cells {
                break d;
            }
            cell *= 1.26;
        };
        Grid { lo, cell, dims }
    }

    /// The number of cells.
    #[inline]
    fn count(&self) -> usize {
        self.dims[0] * self.dims[1] * self.dims[2]
    }

    /// The cell coordinates of point `x` (clamped into the grid).
    #[inline]
    fn coords(&self, x: DVec3) -> [usize; 3] {
        let c = (x - self.lo) / self.cell;
        [
            (c.x as usize).min(self.dims[0] - 1),
            (c.y as usize).min(self.dims[1] - 1),
            (c.z as usize).min(self.dims[2] - 1),
        ]
    }

    /// The linear index of the cell at coordinates `c`.
    #[inline]
    fn index(&self, c: [usize; 3]) -> usize {
        c[0] + self.dims[0] * (c[1] + self.dims[1] * c[2])
    }
}
