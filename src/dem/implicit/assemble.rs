//! The unknowns, the tangent stiffness and the residual of the quasi-static problem
//! (see [`super`] for the equations).

use crate::dem::contacts::NO_BOND;
use crate::dem::world::World;
use crate::dem::world::ball::NO_BODY;
use crate::dem::world::clump::ClumpLoad;
use crate::laws::parallel_bond;
use glam::{DMat3, DVec3};

/// "No body": a ball end fixed in all six degrees of freedom, or a wall that does not move.
pub(crate) const NONE: u32 = u32::MAX;

/// A 6 × 6 block, row-major.
pub(crate) type Block = [[f64; 6]; 6];

/// The unknowns: six per body. Bodies are the free balls (not pebbles, not fixed in
/// all six), in ball order; then the clumps; then the servo walls (one unknown, the
/// displacement along the wall's normal; its other five are pinned).
#[derive(Clone, Debug, Default)]
pub(crate) struct Dofs {
    /// Body of each ball (a pebble's is its clump's), or [`NONE`].
    pub ball_body: Vec<u32>,
    /// Body of each wall, or [`NONE`].
    pub wall_body: Vec<u32>,
    /// What each body is.
    pub kind: Vec<BodyKind>,
    /// Reference point of each body (ball centre, clump centroid, a wall's point), m.
    pub centre: Vec<DVec3>,
    /// Pinned degrees of freedom of each body (bit 0..2 translation, 3..5 rotation).
    pub pinned: Vec<u8>,
}

/// What a body is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BodyKind {
    /// Ball index.
    Ball(u32),
    /// Clump index.
    Clump(u32),
    /// Servo wall: wall index and servo index.
    Wall(u32, u32),
}

impl Dofs {
    /// Number of bodies.
    pub fn bodies(&self) -> usize {
        self.kind.len()
    }

    /// Number the world's bodies.
    pub fn of(w: &World) -> Dofs {
        let b = &w.balls;
        let mut d = Dofs {
            ball_body: vec![NONE; b.len()],
            wall_body: vec![NONE; w.walls.len()],
            ..Default::default()
        };
        for i in 0..b.len() {
            if b.body[i] != NO_BODY || b.fixity[i].0 == 0b11_1111 {
                continue;
            }
            d.ball_body[i] = d.kind.len() as u32;
            d.kind.push(BodyKind::Ball(i as u32));
            d.centre.push(b.pos[i]);
            d.pinned.push(b.fixity[i].0);
        }
        for (c, cl) in w.clumps.iter().enumerate() {
            let body = d.kind.len() as u32;
            for &p in &cl.pebbles {
                d.ball_body[p as usize] = body;
            }
            d.kind.push(BodyKind::Clump(c as u32));
            d.centre.push(cl.pos);
            d.pinned.push(0);
        }
        for (s, sv) in w.servos.iter().enumerate() {
            let wi = sv.wall as usize;
            if d.wall_body[wi] != NONE {
                continue;
            }
            d.wall_body[wi] = d.kind.len() as u32;
            d.kind.push(BodyKind::Wall(wi as u32, s as u32));
            d.centre.push(w.walls[wi].point);
            d.pinned.push(0b11_1110);
        }
        d
    }
}

/// `S(r)`, the matrix of `v ↦ r × v`.
#[inline]
fn skew(r: DVec3) -> DMat3 {
    DMat3::from_cols(
        DVec3::new(0.0, r.z, -r.y),
        DVec3::new(-r.z, 0.0, r.x),
        DVec3::new(r.y, -r.x, 0.0),
    )
}

/// One end of a contact: its body and how the body's six unknowns move the contact
/// point, `δ = G q` with `G` 3 × 6 (row-major).
#[derive(Clone, Copy)]
struct End {
    body: u32,
    g: [[f64; 6]; 3],
    /// The end's rotation enters the bond's relative rotation with this sign (0 for a
    /// wall).
    rot_sign: f64,
}

impl End {
    /// A ball or clump end with lever `r` (contact point less the body's reference
    /// point) and sign `s` (+1 for B, −1 for A): `δ = s (u − S(r) θ)`.
    fn body(body: u32, r: DVec3, s: f64) -> End {
        let sk = skew(r);
        let mut g = [[0.0; 6]; 3];
        for (row, gr) in g.iter_mut().enumerate() {
            gr[row] = s;
            for c in 0..3 {
                gr[3 + c] = -s * sk.col(c)[row];
            }
        }
        End {
            body,
            g,
            rot_sign: s,
        }
    }

    /// A servo wall end: the wall moves by `z n_w`, so `δ = −z n_w` at the ball's side.
    fn wall(body: u32, nw: DVec3) -> End {
        let mut g = [[0.0; 6]; 3];
        for (row, gr) in g.iter_mut().enumerate() {
            gr[0] = -nw[row];
        }
        End {
            body,
            g,
            rot_sign: 0.0,
        }
    }
}

/// The block-sparse lower triangle of the stiffness: block `(row, col)` with
/// `row ≥ col`, kept sorted by `(col, row)`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Blocks {
    /// `(col, row)` body pairs, sorted.
    pub keys: Vec<(u32, u32)>,
    /// The blocks, `K[6 row + i][6 col + j] = vals[k][i][j]`.
    pub vals: Vec<Block>,
}

impl Blocks {
    fn index(&self, row: u32, col: u32) -> usize {
        let key = if row >= col { (col, row) } else { (row, col) };
        self.keys.binary_search(&key).expect("block in the pattern")
    }

    /// Add `Gaᵀ C Gb` (and for `a = b` the symmetric whole) for every pair of ends.
    fn add(&mut self, ends: &[End], c: &DMat3, d: &DMat3) {
        for ea in ends {
            for eb in ends {
                if ea.body < eb.body {
                    continue;
                }
                // block (row = ea.body, col = eb.body) = Gaᵀ C Gb + rotation part
                let k = self.index(ea.body, eb.body);
                let mut cg = [[0.0; 6]; 3];
                for (r, cgr) in cg.iter_mut().enumerate() {
                    for (j, v) in cgr.iter_mut().enumerate() {
                        *v = (0..3).map(|m| c.col(m)[r] * eb.g[m][j]).sum();
                    }
                }
                let blk = &mut self.vals[k];
                for (i, row) in blk.iter_mut().enumerate() {
                    for (j, v) in row.iter_mut().enumerate() {
                        *v += (0..3).map(|m| ea.g[m][i] * cg[m][j]).sum::<f64>();
                    }
                }
                let s = ea.rot_sign * eb.rot_sign;
                if s != 0.0 {
                    for i in 0..3 {
                        for j in 0..3 {
                            blk[3 + i][3 + j] += s * d.col(j)[i];
                        }
                    }
                }
            }
        }
    }
}

/// `k_n n nᵀ + k_s (I − n nᵀ)`.
#[inline]
fn split(n: DVec3, kn: f64, ks: f64) -> DMat3 {
    let nn = DMat3::from_cols(n * n.x, n * n.y, n * n.z);
    nn * (kn - ks) + DMat3::IDENTITY * ks
}

/// The shear tangent of a sliding contact: `k_s` across the slip direction `t` (the
/// shear force's) in the contact plane, nothing along it, `k_s (I − n nᵀ − t tᵀ)`.
fn slide_tangent(n: DVec3, fs: DVec3, ks: f64) -> DMat3 {
    let f = fs - n * fs.dot(n);
    let len = f.length();
    if len == 0.0 {
        return DMat3::ZERO;
    }
    let t = f / len;
    let outer = |a: DVec3| DMat3::from_cols(a * a.x, a * a.y, a * a.z);
    (DMat3::IDENTITY - outer(n) - outer(t)) * ks
}

/// The radial return's tangent factor across the slip direction, `μF_n/|T| = |F_s|/|T|`
/// (Simo & Hughes 1998, §2.2: the consistent tangent of the return mapping), for the
/// sliding contact `k` of a list whose return-mapping state is `rm`; 1 outside a solve.
fn cone_factor(w: &World, rm: &[[DVec3; 2]], k: usize, fs: DVec3) -> f64 {
    if !w.return_map.on {
        return 1.0;
    }
    let t = rm[k][1].length();
    if t > 0.0 {
        (fs.length() / t).min(1.0)
    } else {
        1.0
    }
}

/// One ball-ball or ball-wall element of the stiffness, with its ends.
struct Element {
    ends: [Option<End>; 2],
    c: DMat3,
    d: DMat3,
}

/// Visit every element of the current state (see [`super`], "Stiffness").
fn elements(w: &World, dofs: &Dofs, mut visit: impl FnMut(Element)) {
    let b = &w.balls;
    let end = |i: usize, xc: DVec3, s: f64| -> Option<End> {
        let body = dofs.ball_body[i];
        (body != NONE).then(|| End::body(body, xc - dofs.centre[body as usize], s))
    };
    for k in 0..w.contacts.len() {
        let (i, j) = (w.contacts.a[k] as usize, w.contacts.b[k] as usize);
        let r = &w.contacts.rec[k];
        let bond = (r.bond != NO_BOND)
            .then(|| &w.bonds.rec[r.bond as usize])
            .filter(|br| br.intact);
        if !r.active && bond.is_none() {
            continue;
        }
        let d = b.pos[j] - b.pos[i];
        let dist = d.length();
        let n = if dist > 0.0 { d / dist } else { DVec3::Z };
        let overlap = b.radius[i] + b.radius[j] - dist;
        let xc = b.pos[i] + n * (b.radius[i] - 0.5 * overlap);
        let (mut kn, mut ks) = (0.0, 0.0);
        let mut sliding = DMat3::ZERO;
        if r.active {
            kn += r.params.kn;
            if r.slipping {
                sliding = slide_tangent(
                    n,
                    r.fs,
                    r.params.ks * cone_factor(w, &w.return_map.bb, k, r.fs),
                );
            } else {
                ks += r.params.ks;
            }
        }
        let mut rot = DMat3::ZERO;
        if let Some(br) = bond {
            let a = parallel_bond::area(br.radius);
            kn += br.kn * a;
            ks += br.ks * a;
            rot = split(
                n,
                br.ks * parallel_bond::polar(br.radius),
                br.kn * parallel_bond::inertia(br.radius),
            );
        }
        let ends = [end(i, xc, -1.0), end(j, xc, 1.0)];
        if ends[0].is_some() && ends[1].is_some() && dofs.ball_body[i] == dofs.ball_body[j] {
            continue;
        }
        visit(Element {
            ends,
            c: split(n, kn, ks) + sliding,
            d: rot,
        });
    }
    for k in 0..w.wall_contacts.len() {
        let r = &w.wall_contacts.rec[k];
        if !r.active {
            continue;
        }
        let (i, wi) = (w.wall_contacts.a[k] as usize, w.wall_contacts.b[k] as usize);
        let wall = &w.walls[wi];
        let (n, h) = wall.geometry(b.pos[i]);
        let overlap = b.radius[i] - h;
        let xc = b.pos[i] - n * (b.radius[i] - 0.5 * overlap);
        let (ks, sliding) = if r.slipping {
            (
                0.0,
                slide_tangent(
                    n,
                    r.fs,
                    r.params.ks * cone_factor(w, &w.return_map.bw, k, r.fs),
                ),
            )
        } else {
            (r.params.ks, DMat3::ZERO)
        };
        let wb = dofs.wall_body[wi];
        let wall_end = (wb != NONE).then(|| End::wall(wb, wall.normal));
        visit(Element {
            ends: [end(i, xc, 1.0), wall_end],
            c: split(n, r.params.kn, ks) + sliding,
            d: DMat3::ZERO,
        });
    }
}

/// Assemble the stiffness of the current state into `blocks` (pattern and values).
pub(crate) fn assemble(w: &World, dofs: &Dofs, blocks: &mut Blocks) {
    blocks.keys.clear();
    for body in 0..dofs.bodies() as u32 {
        blocks.keys.push((body, body));
    }
    elements(w, dofs, |e| {
        if let [Some(a), Some(b)] = e.ends
            && a.body != b.body
        {
            blocks.keys.push((a.body.min(b.body), a.body.max(b.body)));
        }
    });
    blocks.keys.sort_unstable();
    blocks.keys.dedup();
    blocks.vals.clear();
    blocks.vals.resize(blocks.keys.len(), [[0.0; 6]; 6]);
    elements(w, dofs, |e| match e.ends {
        [Some(a), Some(b)] => blocks.add(&[a, b], &e.c, &e.d),
        [Some(a), None] | [None, Some(a)] => blocks.add(&[a], &e.c, &e.d),
        [None, None] => {}
    });
}

/// The residual of the current state, six entries per body: the unbalanced force and
/// moment (contact and bond forces, weight, applied loads) of balls and clumps, and a
/// servo wall's target force less the balls' compression on it. Pinned entries are 0.
/// Also returns, per body, the applied-force scale `A_b` of the ratios and a lever
/// `ℓ_b` for moments (a ball's radius; a clump's radius of gyration `sqrt(tr I/m)`).
pub(crate) fn residual(
    w: &World,
    dofs: &Dofs,
    r: &mut Vec<f64>,
    scale: &mut Vec<(f64, f64)>,
    loads: &mut Vec<ClumpLoad>,
) {
    let b = &w.balls;
    let g = w.settings.gravity;
    r.clear();
    r.resize(6 * dofs.bodies(), 0.0);
    scale.clear();
    scale.resize(dofs.bodies(), (0.0, 0.0));
    let mut cursor = 0usize;
    loads.clear();
    if !w.clumps.is_empty() {
        w.gather_clump_loads(w.time, loads);
    }
    for (body, kind) in dofs.kind.iter().enumerate() {
        let (f, m, a, lever) = match *kind {
            BodyKind::Ball(i) => {
                let i = i as usize;
                let (lf, lm) = w.loads_on(i, w.time, &mut cursor);
                let f = b.force[i] + g * b.mass[i] + lf;
                let a = b.force_mag[i] + (g * b.mass[i]).length() + lf.length();
                (f, b.moment[i] + lm, a, b.radius[i])
            }
            BodyKind::Clump(c) => {
                let (cl, l) = (&w.clumps[c as usize], &loads[c as usize]);
                let f = l.force + l.applied_force + g * cl.mass;
                let a = l.force_mag + (g * cl.mass).length() + l.applied_force.length();
                let lever = (cl.moments.element_sum() / cl.mass).sqrt();
                (f, l.moment + l.applied_moment, a, lever)
            }
            BodyKind::Wall(wi, s) => {
                let wall = &w.walls[wi as usize];
                let target = w.servos[s as usize].target_force;
                r[6 * body] = target + wall.force.dot(wall.normal);
                scale[body] = (target.abs(), 0.0);
                continue;
            }
        };
        let pin = dofs.pinned[body];
        for c in 0..3 {
            if pin & (1 << c) == 0 {
                r[6 * body + c] = f[c];
            }
            if pin & (1 << (c + 3)) == 0 {
                r[6 * body + 3 + c] = m[c];
            }
        }
        scale[body] = (a, lever);
    }
}
