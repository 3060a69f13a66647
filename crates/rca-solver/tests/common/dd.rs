//! Double-double arithmetic (≈ 32 significant digits) and a dense Gaussian elimination in it:
//! the extended-precision reference of the stiff-case tests. Only the operations the
//! reference needs; no claim of full IEEE-style correctness beyond that.

#![allow(
    dead_code,
    missing_docs,
    clippy::should_implement_trait,
    clippy::unwrap_used
)]

#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Dd {
    pub hi: f64,
    pub lo: f64,
}

fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

fn quick_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

impl Dd {
    pub const ZERO: Dd = Dd { hi: 0.0, lo: 0.0 };

    pub fn from(x: f64) -> Dd {
        Dd { hi: x, lo: 0.0 }
    }

    pub fn to_f64(self) -> f64 {
        self.hi + self.lo
    }

    pub fn add(self, o: Dd) -> Dd {
        let (s, e) = two_sum(self.hi, o.hi);
        let (t, f) = two_sum(self.lo, o.lo);
        let (s, e) = quick_two_sum(s, e + t);
        let (hi, lo) = quick_two_sum(s, e + f);
        Dd { hi, lo }
    }

    pub fn neg(self) -> Dd {
        Dd {
            hi: -self.hi,
            lo: -self.lo,
        }
    }

    pub fn sub(self, o: Dd) -> Dd {
        self.add(o.neg())
    }

    pub fn mul(self, o: Dd) -> Dd {
        let p = self.hi * o.hi;
        let e = self.hi.mul_add(o.hi, -p);
        let e = e + (self.hi * o.lo + self.lo * o.hi);
        let (hi, lo) = quick_two_sum(p, e);
        Dd { hi, lo }
    }

    pub fn div(self, o: Dd) -> Dd {
        let q1 = self.hi / o.hi;
        let r = self.sub(o.mul(Dd::from(q1)));
        let q2 = r.hi / o.hi;
        let r = r.sub(o.mul(Dd::from(q2)));
        let q3 = r.hi / o.hi;
        let (hi, lo) = quick_two_sum(q1, q2);
        Dd { hi, lo }.add(Dd::from(q3))
    }

    pub fn abs(self) -> Dd {
        if self.hi < 0.0 { self.neg() } else { self }
    }
}

/// Resistance between node `src` (1 V) and `snk` (0 V) of a resistor network given by
/// conductances `(a, b, g)` on `n` nodes, every node connected to a terminal; computed by
/// Gaussian elimination with partial pivoting in double-double on the reduced Laplacian.
pub fn resistance_dd(n: usize, edges: &[(usize, usize, f64)], src: usize, snk: usize) -> f64 {
    let free: Vec<usize> = (0..n).filter(|&v| v != src && v != snk).collect();
    let mut index = vec![usize::MAX; n];
    for (k, &v) in free.iter().enumerate() {
        index[v] = k;
    }
    let m = free.len();
    let mut a = vec![vec![Dd::ZERO; m + 1]; m];
    let mut direct = Dd::ZERO;
    let mut to_sink: Vec<(usize, Dd)> = Vec::new();
    for &(x, y, g) in edges {
        let gd = Dd::from(g);
        for (p, q) in [(x, y), (y, x)] {
            if index[p] == usize::MAX {
                continue;
            }
            let i = index[p];
            a[i][i] = a[i][i].add(gd);
            if index[q] != usize::MAX {
                a[i][index[q]] = a[i][index[q]].sub(gd);
            } else if q == src {
                a[i][m] = a[i][m].add(gd);
            } else {
                to_sink.push((i, gd));
            }
        }
        if (x == src && y == snk) || (x == snk && y == src) {
            direct = direct.add(gd);
        }
    }
    for c in 0..m {
        let p = (c..m)
            .max_by(|&x, &y| a[x][c].abs().to_f64().total_cmp(&a[y][c].abs().to_f64()))
            .unwrap();
        a.swap(c, p);
        let pivot = a[c][c];
        for r in c + 1..m {
            if a[r][c].hi == 0.0 {
                continue;
            }
            let f = a[r][c].div(pivot);
            for k in c..=m {
                let t = f.mul(a[c][k]);
                a[r][k] = a[r][k].sub(t);
            }
        }
    }
    let mut v = vec![Dd::ZERO; m];
    for c in (0..m).rev() {
        let mut s = a[c][m];
        for k in c + 1..m {
            s = s.sub(a[c][k].mul(v[k]));
        }
        v[c] = s.div(a[c][c]);
    }
    let mut i_sink = direct;
    for (i, g) in to_sink {
        i_sink = i_sink.add(g.mul(v[i]));
    }
    Dd::from(1.0).div(i_sink).to_f64()
}
