//! Overlaps of near-touching spheres, and of spheres and the analytic surfaces, against an
//! extended-precision reference computed from the same doubles (`tests/reference/
//! exact_overlap.py`, Python's `decimal` at 60 digits): coordinates in 0.01–0.2 m chosen so
//! that their differences are not exact in double, overlaps from 1e-14 r to 0.5 r.

use std::io::Write;
use std::process::{Command, Stdio};

use rca_contacts::{PeriodicCell, find_pairs, find_pairs_periodic, find_surface_contacts};
use rca_scene::{CylinderGeom, ElectrodeGeom, Geometry, PlaneGeom};

/// Overlap fractions of the smaller radius.
const FRACTIONS: [f64; 11] = [
    1e-14, 1e-13, 1e-12, 1e-10, 1e-8, 1e-6, 1e-4, 1e-3, 1e-2, 0.1, 0.5,
];

struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    fn unit(&mut self) -> [f64; 3] {
        loop {
            let v = [0; 3].map(|_| self.range(-1.0, 1.0));
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }
}

/// One case: its reference line and what rca gives (`None`: no contact) and what the plain
/// double formula gives.
struct Case {
    line: String,
    rca: Option<f64>,
    plain: f64,
    fraction: f64,
}

fn hex(xs: &[f64]) -> String {
    xs.iter()
        .map(|&x| format!("{}", HexF(x)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// A double as Python's `float.hex` reads it (`0x1.8p-3`), exactly.
struct HexF(f64);

impl std::fmt::Display for HexF {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let x = self.0;
        if x == 0.0 {
            return write!(f, "{}0x0p+0", if x.is_sign_negative() { "-" } else { "" });
        }
        let bits = x.to_bits();
        let sign = if bits >> 63 == 1 { "-" } else { "" };
        let exp = ((bits >> 52) & 0x7ff) as i64;
        let man = bits & ((1u64 << 52) - 1);
        // Normal doubles only (the cases never reach subnormals).
        assert!(exp != 0 && exp != 0x7ff);
        write!(f, "{sign}0x1.{man:013x}p{:+}", exp - 1023)
    }
}

fn pair_cases(rng: &mut Lcg) -> Vec<Case> {
    let mut out = Vec::new();
    for &fraction in &FRACTIONS {
        for _ in 0..24 {
            let (ra, rb) = (rng.range(0.004, 0.02), rng.range(0.004, 0.02));
            let a = [0; 3].map(|_| rng.range(0.01, 0.2));
            let u = rng.unit();
            let dist = ra + rb - fraction * ra.min(rb);
            let b = [0, 1, 2].map(|k| a[k] + u[k] * dist);
            let pos = [a, b];
            let found = find_pairs(&pos, &[ra, rb], &[0, 1]);
            let plain = ra + rb
                - ((b[0] - a[0]).powi(2) + (b[1] - a[1]).powi(2) + (b[2] - a[2]).powi(2)).sqrt();
            out.push(Case {
                line: format!(
                    "pair {}",
                    hex(&[a[0], a[1], a[2], b[0], b[1], b[2], ra, rb])
                ),
                rca: found.first().map(|c| c.delta),
                plain,
                fraction,
            });
        }
    }
    out
}

/// Pairs that touch through a periodic face of a tilted cell: `b` is placed one or two edges
/// away from the image that touches `a`.
fn image_cases(rng: &mut Lcg) -> Vec<Case> {
    let cell = PeriodicCell {
        lo: [0.0113, 0.0097, 0.0121],
        len: [0.1871, 0.1733, 0.1659],
        tilt: [0.0413, -0.0291, 0.0377],
        periodic: [true; 3],
    };
    let edges = [
        [cell.len[0], 0.0, 0.0],
        [cell.tilt[0], cell.len[1], 0.0],
        [cell.tilt[1], cell.tilt[2], cell.len[2]],
    ];
    let mut out = Vec::new();
    for &fraction in &FRACTIONS {
        for k in 0..24 {
            let (ra, rb) = (rng.range(0.004, 0.02), rng.range(0.004, 0.02));
            let a = [0; 3].map(|_| rng.range(0.012, 0.15));
            let u = rng.unit();
            let dist = ra + rb - fraction * ra.min(rb);
            let n = [
                [1.0, 0.0, 0.0],
                [0.0, -1.0, 0.0],
                [0.0, 0.0, 1.0],
                [1.0, 1.0, -1.0],
            ][k % 4];
            let b = [0, 1, 2]
                .map(|m| a[m] + u[m] * dist + (0..3).map(|j| n[j] * edges[j][m]).sum::<f64>());
            let found = find_pairs_periodic(&[a, b], &[ra, rb], &[0, 1], &cell).unwrap();
            let d = cell.minimum_image(a, b);
            let plain = ra + rb - (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            let [lx, ly, lz] = cell.len;
            let [xy, xz, yz] = cell.tilt;
            out.push(Case {
                line: format!(
                    "image {}",
                    hex(&[
                        a[0], a[1], a[2], b[0], b[1], b[2], ra, rb, lx, ly, lz, xy, xz, yz, n[0],
                        n[1], n[2]
                    ])
                ),
                rca: found.first().map(|c| c.delta),
                plain,
                fraction,
            });
        }
    }
    out
}

fn surface(g: &Geometry, p: [f64; 3], r: f64) -> Option<f64> {
    find_surface_contacts(g, &[p], &[r], &[0])
        .first()
        .map(|c| c.delta)
}

fn surface_cases(rng: &mut Lcg) -> Vec<Case> {
    let mut out = Vec::new();
    let electrode = ElectrodeGeom {
        axis: [0.1031, 0.0877],
        tip_z: 0.0512,
        radius: 0.0419,
    };
    let cylinder = CylinderGeom {
        axis: [0.1013, 0.0991],
        radius: 0.0937,
    };
    for &fraction in &FRACTIONS {
        for k in 0..24 {
            let r = rng.range(0.004, 0.02);
            let delta = fraction * r;
            let (g, p, line) = match k % 4 {
                0 => {
                    // A tilted plane, the particle up to 0.1 m along it from its point.
                    let n = rng.unit();
                    let q = [0; 3].map(|_| rng.range(0.01, 0.2));
                    let t = rng.unit();
                    let tn = t[0] * n[0] + t[1] * n[1] + t[2] * n[2];
                    let along = rng.range(0.0, 0.1);
                    let p =
                        [0, 1, 2].map(|m| q[m] + n[m] * (r - delta) + (t[m] - tn * n[m]) * along);
                    let line = format!(
                        "plane {}",
                        hex(&[p[0], p[1], p[2], q[0], q[1], q[2], n[0], n[1], n[2], r])
                    );
                    let g = Geometry::Plane(PlaneGeom {
                        point: q,
                        normal: n,
                    });
                    (g, p, line)
                }
                1 | 2 => {
                    let e = electrode;
                    let cz = e.tip_z + e.radius;
                    let p = if k % 4 == 1 {
                        // The tip: a direction in the lower half.
                        let mut u = rng.unit();
                        u[2] = -u[2].abs();
                        [0, 1, 2]
                            .map(|m| [e.axis[0], e.axis[1], cz][m] + u[m] * (e.radius + r - delta))
                    } else {
                        // The shaft, above the tip's centre.
                        let phi = rng.range(0.0, std::f64::consts::TAU);
                        let rho = e.radius + r - delta;
                        [
                            e.axis[0] + rho * phi.cos(),
                            e.axis[1] + rho * phi.sin(),
                            cz + rng.range(0.001, 0.1),
                        ]
                    };
                    let line = format!(
                        "electrode {}",
                        hex(&[p[0], p[1], p[2], e.axis[0], e.axis[1], e.tip_z, e.radius, r])
                    );
                    (Geometry::Electrode(e), p, line)
                }
                _ => {
                    let c = cylinder;
                    let phi = rng.range(0.0, std::f64::consts::TAU);
                    let rho = c.radius - r + delta;
                    let p = [
                        c.axis[0] + rho * phi.cos(),
                        c.axis[1] + rho * phi.sin(),
                        rng.range(0.01, 0.2),
                    ];
                    let line = format!(
                        "cylinder {}",
                        hex(&[p[0], p[1], p[2], c.axis[0], c.axis[1], c.radius, r])
                    );
                    (Geometry::Cylinder(c), p, line)
                }
            };
            out.push(Case {
                line,
                rca: surface(&g, p, r),
                plain: r - g.distance(p),
                fraction,
            });
        }
    }
    out
}

/// The reference overlaps, one per case, from the Python helper. `None` (test skipped) without
/// a Python 3, unless `RCA_REQUIRE_PYTHON=1`.
fn reference(cases: &[Case]) -> Option<Vec<f64>> {
    let py = std::env::var("RCA_PYTHON").unwrap_or_else(|_| "python3".to_string());
    let script = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/reference/exact_overlap.py");
    let Ok(mut child) = Command::new(&py)
        .arg(&script)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .spawn()
    else {
        assert!(
            std::env::var("RCA_REQUIRE_PYTHON").as_deref() != Ok("1"),
            "RCA_REQUIRE_PYTHON=1 but {py} does not run"
        );
        eprintln!("skipped: no {py} for the extended-precision reference");
        return None;
    };
    let input: String = cases.iter().map(|c| format!("{}\n", c.line)).collect();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(input.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let values: Vec<f64> = text
        .lines()
        .map(|l| l.split_whitespace().next().unwrap().parse().unwrap())
        .collect();
    assert_eq!(values.len(), cases.len());
    Some(values)
}

/// Each case within `1e-12` of the reference, contacts where and only where the reference
/// overlap is positive; returns the largest relative error of rca and of the plain formula
/// over the cases with overlaps at or below `1e-12 r`.
fn check(cases: &[Case], want: &[f64]) -> (f64, f64) {
    let (mut worst, mut worst_plain) = (0.0f64, 0.0f64);
    for (c, &w) in cases.iter().zip(want) {
        match c.rca {
            Some(got) => {
                assert!(
                    w > 0.0,
                    "{}: rca finds overlap {got:e}, the reference {w:e}",
                    c.line
                );
                let e = ((got - w) / w).abs();
                assert!(e <= 1e-12, "{}: {got:e} vs {w:e} (relative {e:e})", c.line);
                worst = worst.max(e);
                if c.fraction <= 1e-12 {
                    worst_plain = worst_plain.max(((c.plain - w) / w).abs());
                }
            }
            None => assert!(
                w <= 0.0,
                "{}: rca finds no contact, the reference {w:e}",
                c.line
            ),
        }
    }
    (worst, worst_plain)
}

/// Checks `cases` against the reference and prints what was measured.
fn assert_cases(what: &str, cases: &[Case]) {
    let Some(want) = reference(cases) else { return };
    let (worst, plain) = check(cases, &want);
    let contacts = cases.iter().filter(|c| c.rca.is_some()).count();
    eprintln!(
        "{what}: {contacts} of {} touch; worst relative error {worst:.1e} (the plain formula: {plain:.1e} at overlaps ≤ 1e-12 r)",
        cases.len()
    );
    assert!(contacts >= cases.len() - 24, "{contacts}");
    // The test has teeth: the plain double formula is far off on the smallest overlaps.
    assert!(plain > 1e-6, "{plain:e}");
}

#[test]
fn pair_overlaps_equal_the_60_digit_reference() {
    assert_cases("pairs", &pair_cases(&mut Lcg(2026)));
}

#[test]
fn overlaps_through_a_triclinic_periodic_face_equal_the_60_digit_reference() {
    assert_cases("images", &image_cases(&mut Lcg(1812)));
}

#[test]
fn surface_overlaps_equal_the_60_digit_reference() {
    assert_cases("surfaces", &surface_cases(&mut Lcg(1912)));
}
