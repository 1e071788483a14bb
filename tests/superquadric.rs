//! Superquadric shapes and the rigid-body rotation integrator (issue 14's first step): closed
//! forms against independent quadrature and known limits, and the free rigid body against
//! its conservation laws and the symmetric top's exact precession.
use gsa::V3;
use gsa::dem::rotation::Rotation;
use gsa::dem::superquadric::{Superquadric, beta, ln_gamma};
use nalgebra::UnitQuaternion;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// Uniform numbers in [-1, 1) from a seeded linear congruential generator (reproducible).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut seed = seed;
    move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

/// Volume and second moments of the solid f <= 0 by nested Gauss-Legendre quadrature on the
/// shape's own profile: an independent check of the Beta-function forms.
fn quadrature(s: &Superquadric) -> (f64, V3) {
    // Gauss-Legendre nodes on [-1, 1] by Newton on P_n, n = 200.
    let n = 200;
    let mut nodes = Vec::with_capacity(n);
    for i in 0..n {
        let mut x = (std::f64::consts::PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
        let mut dp = 0.0;
        for _ in 0..100 {
            let (mut p0, mut p1) = (1.0, x);
            for k in 2..=n {
                let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                p0 = p1;
                p1 = p2;
            }
            dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
            let dx = p1 / dp;
            x -= dx;
            if dx.abs() < 1e-15 {
                break;
            }
        }
        nodes.push((x, 2.0 / ((1.0 - x * x) * dp * dp)));
    }
    let (a, [n1, n2]) = (s.half_axes, s.blockiness);
    let (mut v, mut m2) = (0.0, V3::zeros());
    // x = a u; y = b v with |v| <= (1 - |u|^n2)^(1/n2); z half-height c (1 - r^n1)^(1/n1).
    for &(u, wu) in &nodes {
        let ymax = (1.0 - u.abs().powf(n2)).max(0.0).powf(1.0 / n2);
        for &(t, wt) in &nodes {
            let vv = t * ymax;
            let r = (u.abs().powf(n2) + vv.abs().powf(n2)).powf(1.0 / n2);
            let h = a.z * (1.0 - r.powf(n1)).max(0.0).powf(1.0 / n1);
            let w = wu * wt * ymax * a.x * a.y;
            let (x, y) = (a.x * u, a.y * vv);
            v += w * 2.0 * h;
            m2 += V3::new(x * x * 2.0 * h, y * y * 2.0 * h, 2.0 * h * h * h / 3.0) * w;
        }
    }
    (v, m2)
}

#[test]
fn superquadric_volume_and_inertia_meet_quadrature_and_the_ellipsoid_and_box_limits() {
    // Gamma and Beta against known values.
    assert!(rel(ln_gamma(0.5).exp(), std::f64::consts::PI.sqrt()) < 1e-13);
    assert!(rel(ln_gamma(5.0).exp(), 24.0) < 1e-13);
    assert!(rel(ln_gamma(0.1).exp(), 9.513_507_698_668_732) < 1e-12);
    assert!(rel(beta(0.5, 0.5), std::f64::consts::PI) < 1e-13);
    // The ellipsoid: 4/3 pi a b c and m (b^2 + c^2) / 5 ...
    let (a, b, c, rho) = (1.0e-3, 0.7e-3, 0.5e-3, 2650.0);
    let e = Superquadric::new(V3::new(a, b, c), 2.0, 2.0).unwrap();
    let v = 4.0 / 3.0 * std::f64::consts::PI * a * b * c;
    assert!(rel(e.volume(), v) < 1e-12, "{} vs {v}", e.volume());
    let m = rho * v;
    let i = e.principal_inertia(rho);
    let want = V3::new(b * b + c * c, a * a + c * c, a * a + b * b) * (m / 5.0);
    for k in 0..3 {
        assert!(rel(i[k], want[k]) < 1e-12, "axis {k}: {} vs {}", i[k], want[k]);
    }
    // ... the sphere's 2/5 m R^2 ...
    let s = Superquadric::sphere(1e-3).unwrap();
    let ms = rho * s.volume();
    assert!(rel(s.principal_inertia(rho).x, 0.4 * ms * 1e-6) < 1e-12);
    // ... and blockier shapes, unequal exponents included, against quadrature. Quadrature
    // converges slowly at the profile's square-root edges: 1e-4 at 200 points.
    for (n1, n2) in [(2.0, 2.0), (4.0, 4.0), (3.0, 6.0), (8.0, 2.5)] {
        let q = Superquadric::new(V3::new(a, b, c), n1, n2).unwrap();
        let (vq, m2) = quadrature(&q);
        assert!(rel(q.volume(), vq) < 1e-4, "n = ({n1}, {n2}): volume {} vs {vq}", q.volume());
        let iq = V3::new(m2.y + m2.z, m2.x + m2.z, m2.x + m2.y) * rho;
        let ic = q.principal_inertia(rho);
        for k in 0..3 {
            assert!(rel(ic[k], iq[k]) < 1e-4, "n = ({n1}, {n2}), axis {k}: {} vs {}", ic[k], iq[k]);
        }
    }
    // Towards the box: 8 a b c and m (b^2 + c^2) / 3 within 1 % at n = 60; a blocky shape
    // holds more than the ellipsoid, less than its box.
    let bx = Superquadric::new(V3::new(a, b, c), 60.0, 60.0).unwrap();
    let vb = 8.0 * a * b * c;
    assert!(rel(bx.volume(), vb) < 0.05 && bx.volume() < vb, "{} vs {vb}", bx.volume());
    let ib = bx.principal_inertia(rho).x / (rho * bx.volume());
    assert!(rel(ib, (b * b + c * c) / 3.0) < 0.05, "{ib}");
    let q4 = Superquadric::new(V3::new(a, b, c), 4.0, 4.0).unwrap();
    assert!(q4.volume() > e.volume() && q4.volume() < vb);
}

#[test]
fn superquadric_surface_points_lie_inside_the_bounding_sphere_and_the_gradient_is_f_s() {
    let q = Superquadric::new(V3::new(1.0, 0.6, 0.4), 5.0, 3.0).unwrap();
    let r = q.bounding_radius();
    for p in surface_samples(&q, 2000, 12345) {
        assert!(p.norm() <= r);
        // The gradient against central differences of f.
        let g = q.gradient(p);
        let h = 1e-6;
        for k in 0..3 {
            let e = V3::ith(k, h);
            let fd = (q.inside_outside(p + e) - q.inside_outside(p - e)) / (2.0 * h);
            assert!((fd - g[k]).abs() < 1e-4 * g.norm(), "{fd} vs {}", g[k]);
        }
        // Outward: the gradient points away from the centre.
        assert!(g.dot(&p) > 0.0);
    }
    assert!(Superquadric::new(V3::new(1.0, 0.0, 1.0), 2.0, 2.0).is_none());
    assert!(Superquadric::new(V3::new(1.0, 1.0, 1.0), 1.5, 2.0).is_none());
    assert!(Superquadric::new(V3::new(1.0, 1.0, f64::NAN), 2.0, 2.0).is_none());
}

#[test]
fn a_free_rigid_body_keeps_its_angular_momentum_and_its_energy_error_falls_as_h_squared() {
    let inertia = V3::new(1.0, 2.0, 3.0);
    // Near the intermediate axis, so the body tumbles (the tennis-racket flip).
    let start = Rotation::new(UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1), V3::new(0.05, 2.0, 0.05));
    let run = |h: f64, t: f64| {
        let mut r = start;
        let (l0, e0) = (r.angular_momentum(), r.energy(inertia));
        let (mut worst_l, mut worst_e, mut worst_q, mut flips) = (0.0f64, 0.0f64, 0.0f64, 0);
        let mut sign = r.pi.y.signum();
        for _ in 0..(t / h).round() as usize {
            r.free(inertia, h);
            worst_l = worst_l.max((r.angular_momentum() - l0).norm() / l0.norm());
            worst_e = worst_e.max((r.energy(inertia) - e0).abs() / e0);
            worst_q = worst_q.max((r.q.quaternion().norm() - 1.0).abs());
            if r.pi.y.signum() != sign {
                sign = r.pi.y.signum();
                flips += 1;
            }
        }
        (worst_l, worst_e, worst_q, flips)
    };
    let (l1, e1, q1, flips) = run(1e-2, 60.0);
    let (l2, e2, _, _) = run(5e-3, 60.0);
    assert!(l1 < 1e-12 && l2 < 1e-12, "angular momentum drift {l1}, {l2}");
    assert!(q1 < 1e-14, "quaternion norm off by {q1}");
    assert!(flips >= 4, "the body flips about its intermediate axis: {flips} flips");
    assert!(e1 < 1e-3, "energy error {e1}");
    let order = (e1 / e2).log2();
    assert!((1.7..2.3).contains(&order), "energy error order {order} ({e1} at h, {e2} at h/2)");
}

/// The angle (rad) between two orientations: that of the turn b a^-1, in [0, pi].
fn angle_between(a: &UnitQuaternion<f64>, b: &UnitQuaternion<f64>) -> f64 {
    let p = b * a.inverse();
    2.0 * p.vector().norm().atan2(p.scalar().abs())
}

#[test]
fn a_tumbling_body_turns_by_no_more_than_its_turned_bound_which_is_its_paths_length() {
    // The clearance of a pair of grains rests on `Rotation::turned`: the angle between the
    // orientations at two times must never exceed its difference, and it should be the
    // length of the path (the integral of |omega|), not a looser sum of the axes' turns.
    let inertia = V3::new(1.0, 2.0, 3.0);
    for (h, spin, steps) in [(1e-3, 2.0, 20_000usize), (2e-2, 30.0, 400)] {
        // The second case turns by over 1e-2 rad a half step: the library's sine and cosine.
        let mut r = Rotation::new(UnitQuaternion::from_euler_angles(0.3, -0.2, 0.1), V3::new(0.05, spin, 0.05));
        let mut four = [r; 5];
        let (mut qs, mut turned, mut path) = (vec![r.q], vec![r.turned], 0.0);
        for _ in 0..steps {
            let w0 = r.omega(inertia).norm();
            r.free(inertia, h);
            path += 0.5 * (w0 + r.omega(inertia).norm()) * h;
            qs.push(r.q);
            turned.push(r.turned);
            Rotation::free_each(&mut four, &[inertia; 5], h);
        }
        assert!(four.iter().all(|f| *f == r), "four at a time, and the remainder, turn as one");
        let mut worst = 0.0f64;
        for gap in [1, 2, 7, 50, 333, steps / 3] {
            for k in (0..=steps - gap).step_by(gap.max(steps / 400)) {
                let (angle, bound) = (angle_between(&qs[k], &qs[k + gap]), turned[k + gap] - turned[k]);
                assert!(angle <= bound, "turned by {angle} rad over steps {k}..{}, bound {bound}", k + gap);
                if gap == 1 {
                    worst = worst.max(bound / angle);
                }
            }
        }
        // The large steps' path, summed by trapezoids, is itself a percent or so out.
        let (ratio, tol) = (r.turned / path, if h > 1e-2 { 3e-2 } else { 2e-3 });
        assert!((ratio - 1.0).abs() < tol, "turned {} rad along a path of {path} rad (h {h})", r.turned);
        assert!(worst < 1.0 + 1e-6 || h > 1e-2, "a step's bound {worst} times its angle");
    }
}

#[test]
fn a_symmetric_top_precesses_at_its_exact_rate_and_a_torque_spins_a_body_up() {
    // I_1 = I_2: seen from the body, pi_1 + i pi_2 turns at -Omega, Omega = pi_3 (1 / I_3 -
    // 1 / I_1), and pi_3 stays. The split into single axes is second order: the error at h over
    // 10 s falls by four when h halves.
    let inertia = V3::new(2.0, 2.0, 0.5);
    let top = |h: f64| {
        let mut r = Rotation::new(UnitQuaternion::identity(), V3::new(1.0, 0.0, 3.0));
        let n = (10.0 / h).round() as usize;
        for _ in 0..n {
            r.free(inertia, h);
        }
        let t = h * n as f64;
        let omega = 3.0 * (1.0 / inertia.z - 1.0 / inertia.x);
        (r.pi - V3::new((omega * t).cos(), -(omega * t).sin(), 3.0)).norm()
    };
    let (e1, e2) = (top(1e-2), top(5e-3));
    assert!(e1 < 1e-3, "symmetric top off by {e1}");
    let order = (e1 / e2).log2();
    assert!((1.8..2.2).contains(&order), "order {order} ({e1}, {e2})");
    let (h, n) = (1e-2, 1000);
    let t = h * n as f64;
    // A steady torque about a principal axis from rest: L = tau t, angle tau t^2 / (2 I).
    let mut r = Rotation::new(UnitQuaternion::identity(), V3::zeros());
    let tau = V3::new(0.0, 0.0, 0.2);
    for _ in 0..n {
        r.free(inertia, h / 2.0);
        r.kick(tau, h);
        r.free(inertia, h / 2.0);
    }
    assert!((r.angular_momentum() - tau * t).norm() < 1e-12);
    let angle = r.q.angle();
    let exact = (0.2 * t * t / (2.0 * inertia.z)) % (2.0 * std::f64::consts::PI);
    assert!((angle - exact).abs() < 1e-9 || (angle - (2.0 * std::f64::consts::PI - exact)).abs() < 1e-9, "{angle} vs {exact}");
}

/// Points on the surface along random directions from the centre (bisection on f).
fn surface_samples(q: &Superquadric, count: usize, seed: u64) -> Vec<V3> {
    let mut next = uniform(seed);
    let r = q.bounding_radius();
    let mut out = Vec::with_capacity(count);
    while out.len() < count {
        let d = V3::new(next(), next(), next());
        if !(1e-3..=1.0).contains(&d.norm()) {
            continue;
        }
        let d = d.normalize();
        let (mut lo, mut hi) = (0.0, 1.01 * r);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if q.inside_outside(d * mid) < 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        out.push(d * lo);
    }
    out
}

#[test]
fn the_support_point_is_the_farthest_surface_point_and_finds_the_deepest_point_on_a_cylinder_wall() {
    // The ellipsoid's support point in closed form: A^2 d / sqrt(d^T A^2 d).
    let e = Superquadric::new(V3::new(1.0, 0.5, 0.25), 2.0, 2.0).unwrap();
    for d in [V3::new(1.0, 2.0, 3.0), V3::new(-0.3, 0.0, 1.0), V3::new(0.0, -1.0, 0.0)] {
        let a2 = e.half_axes.component_mul(&e.half_axes);
        let want = a2.component_mul(&d) / a2.dot(&d.component_mul(&d)).sqrt();
        assert!((e.support(d) - want).norm() < 1e-12, "{:?} vs {want:?}", e.support(d));
    }
    let mut next = uniform(99);
    for (n1, n2) in [(2.0, 2.0), (4.0, 4.0), (3.0, 8.0), (10.0, 2.5)] {
        let q = Superquadric::new(V3::new(0.7e-3, 0.5e-3, 0.4e-3), n1, n2).unwrap();
        let samples = surface_samples(&q, 20_000, 7);
        for _ in 0..50 {
            let d = V3::new(next(), next(), next()).normalize();
            let s = q.support(d);
            // On the surface, with its normal along d, and beyond every sampled point.
            assert!(q.inside_outside(s).abs() < 1e-9, "n = ({n1}, {n2}): f = {}", q.inside_outside(s));
            let g = q.gradient(s).normalize();
            assert!(g.dot(&d) > 1.0 - 1e-9, "n = ({n1}, {n2}): normal {g:?} vs {d:?}");
            let best = samples.iter().map(|x| x.dot(&d)).fold(f64::MIN, f64::max);
            assert!(best <= s.dot(&d) * (1.0 + 1e-12), "a sample beyond the support point");
            assert!(best >= s.dot(&d) * 0.99, "support {} far past the samples' {best}", s.dot(&d));
            // The support function in closed form is the support point's reach, in any
            // octant and at any length of d.
            for flip in [V3::new(1.0, 1.0, 1.0), V3::new(-1.0, 1.0, -1.0), V3::new(1.0, -1.0, -1.0)] {
                let dd = d.component_mul(&flip) * 3.7;
                let (h, want) = (q.support_value(dd), dd.dot(&q.support(dd)));
                assert!((h - want).abs() <= 1e-12 * want, "n = ({n1}, {n2}): h {h} vs {want}");
            }
        }
        // A turned grain near the wall of a 37.5 mm drum: the farthest point from the axis
        // against the samples, and a sphere's exact |c| + R.
        let rot = UnitQuaternion::from_euler_angles(0.4, 1.1, -0.7);
        let centre = V3::new(0.030, -0.020, 0.004);
        let (x, r) = q.farthest_from_axis(centre, &rot).unwrap();
        let best = samples
            .iter()
            .map(|p| {
                let w = centre + rot * p;
                (w.x * w.x + w.y * w.y).sqrt()
            })
            .fold(f64::MIN, f64::max);
        assert!(best <= r + 1e-15, "n = ({n1}, {n2}): a sample {best} beyond {r}");
        assert!(r - best < 0.01 * q.half_axes.min(), "n = ({n1}, {n2}): {r} vs the samples' {best}");
        // The cheap bound that spares the climbs lies over them, by at most R_b^2 / rho.
        let bound = q.farthest_from_axis_bound(centre, &rot);
        let rb = q.bounding_radius();
        assert!(bound >= r && bound - r <= rb * rb / centre.xy().norm(), "n = ({n1}, {n2}): bound {bound} vs {r}");
        assert!((q.inside_outside(rot.inverse() * (x - centre))).abs() < 1e-9);
    }
    let s = Superquadric::sphere(0.6e-3).unwrap();
    let c = V3::new(0.03, 0.01, 0.0);
    let (_, r) = s.farthest_from_axis(c, &UnitQuaternion::identity()).unwrap();
    assert!((r - (c.norm() + 0.6e-3)).abs() < 1e-15);
    assert!(s.farthest_from_axis_bound(c, &UnitQuaternion::identity()) >= r);
    assert!(s.farthest_from_axis(V3::new(0.0, 0.0, 0.01), &UnitQuaternion::identity()).is_none());
}

#[test]
fn a_blocky_grain_lying_on_a_face_against_the_cylinder_meets_it_at_its_deepest_edge_not_the_face_middle() {
    // The +x face of a blocky grain faces the axis's outward direction: the face's middle is
    // flatter than the 10 mm wall, so the points off it, towards the face's edges, reach
    // further out, by about 0.26 um here. The face's curve in the x-y plane, sampled finely,
    // gives the true depth; a climb that stops at the middle (a stationary point) falls short.
    let (a, b, n) = (0.6e-3, 0.5e-3, 4.0);
    let shape = Superquadric::new(V3::new(a, b, 0.4e-3), n, n).unwrap();
    for turn in [0.0, 0.02, -0.05] {
        let q = UnitQuaternion::from_euler_angles(0.0, 0.0, turn);
        let centre = V3::new(10e-3 - a, 0.0, 0.0);
        let deepest_sampled = (0..=200_000)
            .map(|k| {
                let y = b * (-1.0 + k as f64 / 100_000.0);
                let x = a * (1.0 - (y / b).abs().powf(n)).max(0.0).powf(1.0 / n);
                let p = centre + q * V3::new(x, y, 0.0);
                (p.x * p.x + p.y * p.y).sqrt()
            })
            .fold(f64::MIN, f64::max);
        let middle = (centre + q * V3::new(a, 0.0, 0.0)).xy().norm();
        let (x, r) = shape.farthest_from_axis(centre, &q).unwrap();
        eprintln!("turned {turn} rad: deepest {r:.9e} m, sampled {deepest_sampled:.9e} m, the face's middle {middle:.9e} m");
        // To 1e-12 m (1e-6 of a micrometre overlap): the depth is flat about the deepest
        // point of a near-flat face, so the climb's last moves leave it a little short.
        assert!(r >= deepest_sampled - 1e-12 && r <= deepest_sampled + 1e-9, "turned {turn}: {r} against {deepest_sampled}");
        assert!((shape.inside_outside(q.inverse() * (x - centre))).abs() < 1e-9);
        if turn == 0.0 {
            assert!(deepest_sampled - middle > 1e-7, "the edges lie {} deeper", deepest_sampled - middle);
        }
    }
}

#[test]
fn the_cylinder_climb_reaches_the_deepest_point_beside_a_face_as_flat_as_the_wall() {
    // A grain turned about the axis direction so that the wall's radial line meets its +x
    // face anywhere from the middle to past the edge: beside the middle the face is nearly as
    // flat as the wall, where the deepest points lie, and a climb that turns onto its support
    // point each pass converges there at a rate near 1 (before the secant, a fifth of the
    // prototype's climbs stopped at their cap of 8 passes, short). The truth: the face's
    // curve in the x-y plane (the deepest point lies in it, by symmetry), sampled and then
    // refined by a golden-section search about the best sample.
    let depth = |centre: V3, q: &UnitQuaternion<f64>, a: f64, b: f64, n: f64, y: f64| {
        let x = a * (1.0 - (y / b).abs().powf(n)).max(0.0).powf(1.0 / n);
        (centre + q * V3::new(x, y, 0.0)).xy().norm()
    };
    let mut worst = 0.0f64;
    for (radius, n) in [(10e-3, 4.0), (0.0389, 4.0), (0.0389, 3.0), (0.0389, 6.0)] {
        let (a, b) = (0.6e-3, 0.5e-3);
        let shape = Superquadric::new(V3::new(a, b, 0.4e-3), n, n).unwrap();
        for k in 0..=40 {
            let turn = -0.4 + 0.8 * k as f64 / 40.0;
            let q = UnitQuaternion::from_euler_angles(0.0, 0.0, turn);
            let centre = V3::new(radius - a, 0.0, 0.0);
            let f = |y: f64| depth(centre, &q, a, b, n, y);
            let m = 20_000;
            let ys = |i: usize| b * (-1.0 + 2.0 * i as f64 / m as f64);
            let i_best = (0..=m).max_by(|&i, &j| f(ys(i)).total_cmp(&f(ys(j)))).unwrap();
            let (mut lo, mut hi) = (ys(i_best.saturating_sub(1)), ys((i_best + 1).min(m)));
            let g = 0.5 * (5f64.sqrt() - 1.0);
            for _ in 0..200 {
                let (p1, p2) = (hi - g * (hi - lo), lo + g * (hi - lo));
                if f(p1) < f(p2) { lo = p1 } else { hi = p2 }
            }
            let truth = f(0.5 * (lo + hi)).max(f(ys(i_best)));
            let (x, r) = shape.farthest_from_axis(centre, &q).unwrap();
            // On the surface, never beyond the truth (rounding aside), and short of it by
            // under 1e-14 m: 1e-7 of a 0.1 um overlap.
            assert!((shape.inside_outside(q.inverse() * (x - centre))).abs() < 1e-9);
            assert!(r <= truth + 1e-15, "R {radius}, n {n}, turned {turn}: {r} beyond {truth}");
            assert!(truth - r < 1e-14, "R {radius}, n {n}, turned {turn}: {:.3e} m short", truth - r);
            worst = worst.max(truth - r);
        }
    }
    eprintln!("largest shortfall of the climb against the refined samples: {worst:.2e} m");
}

#[test]
fn the_midway_point_finds_the_overlap_of_spheres_and_ellipsoids_exactly_and_of_blocky_pairs_as_brute_force_does() {
    use gsa::dem::midway::{Placed, pair_contact};
    let id = UnitQuaternion::identity();
    // Spheres: the overlap r_A + r_B - |d| along the line of centres, the gap when apart, and
    // the common scale |d| / (r_A + r_B).
    let (sa, sb) = (Superquadric::sphere(0.6e-3).unwrap(), Superquadric::sphere(0.5e-3).unwrap());
    let c0 = V3::new(1e-3, 2e-3, 3e-3);
    for gap in [-0.05e-3, 0.02e-3] {
        let d = V3::new(0.3, -0.4, 0.866).normalize() * (1.1e-3 + gap);
        let a = Placed { shape: &sa, centre: c0, q: id };
        let b = Placed { shape: &sb, centre: c0 + d, q: id };
        let c = pair_contact(&a, &b);
        assert!(c.converged, "{c:?}");
        assert!((c.overlap + gap).abs() < 1e-15, "{} vs {}", c.overlap, -gap);
        assert!((c.normal + d.normalize()).norm() < 1e-12, "normal from B towards A");
        assert!((c.level - d.norm() / 1.1e-3).abs() < 1e-12);
        assert_eq!(c.overlap > 0.0, c.level < 1.0);
    }
    // Aligned ellipsoids along x: a_A + a_B - d.
    let ea = Superquadric::new(V3::new(0.8e-3, 0.4e-3, 0.3e-3), 2.0, 2.0).unwrap();
    let c = pair_contact(
        &Placed { shape: &ea, centre: V3::zeros(), q: id },
        &Placed { shape: &ea, centre: V3::new(1.55e-3, 0.0, 0.0), q: id },
    );
    assert!(c.converged && (c.overlap - 0.05e-3).abs() < 1e-15 && (c.normal + V3::x()).norm() < 1e-12, "{c:?}");
    // Turned blocky pairs, touching by 2 % of their size or 2 % apart.
    let mut next = uniform(5);
    let shapes = [
        Superquadric::new(V3::new(0.7e-3, 0.5e-3, 0.4e-3), 4.0, 4.0).unwrap(),
        Superquadric::new(V3::new(0.6e-3, 0.6e-3, 0.35e-3), 3.0, 6.0).unwrap(),
        Superquadric::new(V3::new(0.5e-3, 0.45e-3, 0.6e-3), 8.0, 2.5).unwrap(),
    ];
    let mut worst = 0;
    for k in 0..30 {
        let (ia, ib) = (k % 3, (k + 1) % 3);
        let qa = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let qb = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let dir = V3::new(next(), next(), next()).normalize();
        let a = Placed { shape: &shapes[ia], centre: V3::zeros(), q: qa };
        // B moved along dir until the common scale is 0.98 or 1.02 (bisection on it).
        let want = if k % 5 == 4 { 1.02 } else { 0.98 };
        let (mut lo, mut hi) = (0.0, 3e-3);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            let l = pair_contact(&a, &Placed { shape: &shapes[ib], centre: dir * mid, q: qb }).level;
            if l < want { lo = mid } else { hi = mid }
        }
        let b = Placed { shape: &shapes[ib], centre: dir * lo, q: qb };
        let c = pair_contact(&a, &b);
        assert!(c.converged, "pair {k}: not converged in {} iterations", c.iterations);
        worst = worst.max(c.iterations);
        assert_eq!(c.overlap > 0.0, c.level < 1.0, "pair {k}: {c:?}");
        // The surface points lie on their surfaces, on one line along the normal.
        assert!((a.gauge(c.points[0]) - 1.0).abs() < 1e-11 && (b.gauge(c.points[1]) - 1.0).abs() < 1e-11);
        let chord = c.points[0] - c.points[1];
        assert!((chord - c.normal * chord.dot(&c.normal)).norm() < 1e-15, "pair {k}");
        // The normal is each surface's own (up to sign) where the line meets it, within the
        // turn of a 2 % overlap.
        let na = a.gauge_gradient(c.points[0]).normalize();
        let nb = b.gauge_gradient(c.points[1]).normalize();
        assert!((na + c.normal).norm() < 0.1 && (nb - c.normal).norm() < 0.1, "pair {k}: {na:?} {nb:?} {:?}", c.normal);
        // Brute force: the level is min over x of max(g_A, g_B). Random points around the
        // centres' midpoint, around the best so far, the radius shrunk when none is better:
        // no point does better than the midway point, and the search comes down to it.
        let minmax = |x: V3| a.gauge(x).max(b.gauge(x));
        let (mut x, mut radius) = ((a.centre + b.centre) * 0.5, 0.5e-3);
        let mut best = minmax(x);
        while radius > 1e-10 {
            let mut better = false;
            for _ in 0..200 {
                let y = x + V3::new(next(), next(), next()) * radius;
                let m = minmax(y);
                assert!(m >= c.level - 1e-12, "pair {k}: {m} below {} at {y:?}", c.level);
                if m < best {
                    (x, best, better) = (y, m, true);
                }
            }
            if !better {
                radius *= 0.8;
            }
        }
        assert!(best - c.level < 1e-5, "pair {k}: brute force {best} above {}", c.level);
        // The same pair seen from B: the same overlap, the opposite normal.
        let r = pair_contact(&b, &a);
        assert!((r.overlap - c.overlap).abs() < 1e-12 * 1e-3 && (r.normal + c.normal).norm() < 1e-9, "pair {k}");
    }
    // The gauge's closed-form Hessian against central differences of its gradient, and the
    // gradient against differences of the gauge, at points around a turned blocky shape.
    let q = UnitQuaternion::from_euler_angles(0.3, -1.1, 2.0);
    for (i, shape) in shapes.iter().enumerate() {
        let p = Placed { shape, centre: V3::new(1e-3, -2e-3, 0.5e-3), q };
        for _ in 0..50 {
            let x = p.centre + V3::new(next(), next(), next()) * 0.8e-3;
            let h = 1e-9;
            let (g, hess) = (p.gauge_gradient(x), p.gauge_hessian(x));
            for k in 0..3 {
                let mut e = V3::zeros();
                e[k] = h;
                let dg = (p.gauge(x + e) - p.gauge(x - e)) / (2.0 * h);
                assert!((dg - g[k]).abs() < 1e-6 * g.norm(), "shape {i}: gradient {k}");
                let dh = (p.gauge_gradient(x + e) - p.gauge_gradient(x - e)) / (2.0 * h);
                assert!((dh - hess.column(k)).norm() < 1e-5 * hess.norm(), "shape {i}: Hessian column {k}: {dh:?} vs {:?}", hess.column(k));
            }
        }
    }
    // Flat faces meeting (n = 10 boxes side by side, offset sideways): a near-singular Newton
    // matrix, still converged, the overlap that of the faces.
    let boxy = Superquadric::new(V3::new(0.5e-3, 0.5e-3, 0.5e-3), 10.0, 10.0).unwrap();
    for side in [0.0, 0.1e-3, 0.3e-3] {
        let a = Placed { shape: &boxy, centre: V3::zeros(), q: id };
        let b = Placed { shape: &boxy, centre: V3::new(0.98e-3, side, -0.5 * side), q: id };
        let c = pair_contact(&a, &b);
        assert!(c.converged, "side {side}: {c:?}");
        worst = worst.max(c.iterations);
        assert!((c.overlap - 0.02e-3).abs() < 1e-3 * 0.02e-3, "side {side}: {}", c.overlap);
        assert!((c.normal + V3::x()).norm() < 1e-3, "side {side}: {:?}", c.normal);
    }
    assert!(worst <= 12, "worst {worst} iterations");
}

/// Two superquadric grains under their contact alone, drift-kick-drift with the rotation
/// split (the solver's scheme): positions, velocities and rotations after `steps` steps of `h`.
fn collide(
    law: &gsa::dem::contact::LinearSpringDashpot,
    shape: &Superquadric,
    start: [(V3, V3, Rotation); 2],
    h: f64,
    steps: usize,
) -> ([(V3, V3, Rotation); 2], usize) {
    use gsa::dem::contact::ContactHistory;
    use gsa::dem::midway::Placed;
    use gsa::dem::midway::Precision;
    use gsa::dem::shaped::{ShapedBody, shaped_pair_force};
    let (m, inertia) = (2600.0 * shape.volume(), shape.principal_inertia(2600.0));
    let radius = (shape.volume() * 3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    let mut s = start;
    let (mut hist, mut warm, mut touching, mut reach) = (ContactHistory::default(), None, 0, 0.0);
    for _ in 0..steps {
        for (x, v, r) in s.iter_mut() {
            *x += *v * (0.5 * h);
            r.free(inertia, 0.5 * h);
        }
        let body = |k: usize| ShapedBody {
            placed: Placed { shape, centre: s[k].0, q: s[k].2.q },
            vel: s[k].1,
            omega: s[k].2.omega(inertia),
            mass: m,
            radius,
        };
        let (f, c) = shaped_pair_force(law, &body(0), &body(1), warm, &mut hist, &mut reach, h, Precision::Solver);
        warm = Some((c.midway, c.mu));
        match f {
            Some(f) => {
                touching += 1;
                s[0].1 += f.force * (h / m);
                s[1].1 -= f.force * (h / m);
                s[0].2.kick(f.torque_a, h);
                s[1].2.kick(f.torque_b, h);
            }
            None => (hist, reach) = (ContactHistory::default(), 0.0),
        }
        for (x, v, r) in s.iter_mut() {
            *x += *v * (0.5 * h);
            r.free(inertia, 0.5 * h);
        }
    }
    (s, touching)
}

#[test]
fn two_superquadrics_rebound_with_the_restitution_asked_for_and_keep_momentum_and_angular_momentum() {
    use gsa::dem::contact::{ContactLaw, LinearSpringDashpot, Collision};
    let shape = Superquadric::new(V3::new(0.6e-3, 0.5e-3, 0.4e-3), 6.0, 6.0).unwrap();
    let m = 2600.0 * shape.volume();
    let rest = Rotation::new(UnitQuaternion::identity(), V3::zeros());
    // Head-on, faces square: the rebound speed along the common normal is e times the
    // approach speed, no spin.
    for e in [0.5, 0.75, 0.95] {
        let law = LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, e, 0.5, 0.0);
        let t_c = law.contact_time(&Collision::lightest(0.5 * m, 0.5e-3));
        let h = t_c / 100.0;
        let v = 0.05;
        let start = [
            (V3::zeros(), V3::new(v, 0.0, 0.0), rest),
            (V3::new(1.2e-3 + 2e-6, 0.0, 0.0), V3::new(-v, 0.0, 0.0), rest),
        ];
        let (end, touching) = collide(&law, &shape, start, h, 400);
        assert!((50..300).contains(&touching), "e {e}: {touching} steps in contact");
        let rebound = (end[1].1 - end[0].1).x / (2.0 * v);
        assert!((rebound - e).abs() < 5e-3, "e {e}: rebound {rebound}");
        assert!(end[0].2.pi.norm() < 1e-20 && (end[0].1.y.abs() + end[0].1.z.abs()) < 1e-15, "e {e}: spun {:?}", end[0].2.pi);
    }
    // Oblique, off-centre, turned, with friction: momentum and angular momentum about the
    // origin are kept to rounding (the torques are the forces' moments about each centre from
    // the contact point), and the kinetic energy falls.
    let law = LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, 0.75, 0.5, 0.0);
    let inertia = shape.principal_inertia(2600.0);
    let h = law.contact_time(&Collision::lightest(0.5 * m, 0.5e-3)) / 100.0;
    let qa = UnitQuaternion::from_euler_angles(0.4, -0.2, 1.1);
    let qb = UnitQuaternion::from_euler_angles(-1.0, 0.7, 0.3);
    // B starts 2 um short of touching along the offset direction (bisection on the level).
    let dir = V3::new(1.0, 0.3, -0.08).normalize();
    let (mut lo, mut hi) = (0.0, 3e-3);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let a = gsa::dem::midway::Placed { shape: &shape, centre: V3::zeros(), q: qa };
        let b = gsa::dem::midway::Placed { shape: &shape, centre: dir * mid, q: qb };
        if gsa::dem::midway::pair_contact(&a, &b).level < 1.0 { lo = mid } else { hi = mid }
    }
    let start = [
        (V3::zeros(), V3::new(0.04, 0.01, 0.0), Rotation::new(qa, inertia.component_mul(&V3::new(5.0, -3.0, 8.0)))),
        (dir * (hi + 2e-6), V3::new(-0.04, 0.0, 0.005), Rotation::new(qb, V3::zeros())),
    ];
    let books = |s: &[(V3, V3, Rotation); 2]| {
        let p = (s[0].1 + s[1].1) * m;
        let l = s.iter().map(|(x, v, r)| x.cross(&(v * m)) + r.angular_momentum()).sum::<V3>();
        let ke = s.iter().map(|(_, v, r)| 0.5 * m * v.norm_squared() + r.energy(inertia)).sum::<f64>();
        (p, l, ke)
    };
    let (p0, l0, ke0) = books(&start);
    let (end, touching) = collide(&law, &shape, start, h, 1000);
    assert!(touching > 20, "{touching} steps in contact");
    let (p1, l1, ke1) = books(&end);
    assert!((p1 - p0).norm() < 1e-12 * p0.norm(), "momentum {p0:?} -> {p1:?}");
    assert!((l1 - l0).norm() < 1e-9 * l0.norm(), "angular momentum {l0:?} -> {l1:?}");
    assert!(ke1 < ke0 && ke1 > 0.3 * ke0, "kinetic energy {ke0} -> {ke1}");
    assert!(end[1].2.pi.norm() > 1e-3 * start[0].2.pi.norm(), "the off-centre blow spins B");
}

#[test]
fn a_superquadric_meets_the_cylinder_at_its_farthest_point_and_rebounds_from_an_end_wall() {
    use gsa::dem::contact::{Collision, ContactLaw, LinearSpringDashpot};
    use gsa::dem::midway::Placed;
    use gsa::dem::shaped::{ShapedBody, shaped_wall_forces};
    use gsa::dem::walls::{CylinderWalls, WallHistory, WallMotion};
    let shape = Superquadric::new(V3::new(0.6e-3, 0.5e-3, 0.4e-3), 6.0, 4.0).unwrap();
    let (m, inertia) = (2600.0 * shape.volume(), shape.principal_inertia(2600.0));
    let radius = (shape.volume() * 3.0 / (4.0 * std::f64::consts::PI)).cbrt();
    let law = LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, 0.75, 0.5, 0.0);
    let cyl = CylinderWalls { radius: 10e-3, length: 20e-3 };
    let wall = WallMotion { centre: V3::new(1e-3, -2e-3, 0.0), velocity: V3::zeros(), spin: 3.0 };
    // Pressed into the spinning cylinder, turned: the overlap is the deepest surface point's
    // (against sampled surface points), the wall gets the opposite force, and the moments
    // about the axis balance.
    let samples = surface_samples(&shape, 20_000, 3);
    let mut next = uniform(8);
    let mut touched = 0;
    for k in 0..10 {
        let q = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let angle = 6.0 * next();
        let centre = wall.centre + V3::new(angle.cos(), angle.sin(), 0.0) * 9.5e-3 + V3::new(0.0, 0.0, 10e-3);
        let g = ShapedBody { placed: Placed { shape: &shape, centre, q }, vel: V3::new(0.01, 0.0, 0.0), omega: V3::new(0.0, 5.0, 0.0), mass: m, radius };
        let far = samples
            .iter()
            .map(|x| { let p = centre + q * x - wall.centre; (p.x * p.x + p.y * p.y).sqrt() })
            .fold(0.0, f64::max);
        let mut hist = WallHistory::default();
        let Some(w) = shaped_wall_forces(&law, &cyl, &wall, &g, true, &mut hist, 1e-6, None) else {
            assert!(far < cyl.radius, "case {k}: a sampled point is {} past the wall", far - cyl.radius);
            continue;
        };
        // The overlap from the normal spring's energy, k_n delta^2 / 2: at least the samples'
        // depth (they lie inside), and within their spacing of it.
        let delta = (2.0 * w.spring.normal / 600.0).sqrt();
        assert_eq!(w.touches_cylinder, delta > 0.0, "case {k}");
        assert!(delta >= far - cyl.radius - 1e-12 && delta < (far - cyl.radius).max(0.0) + 2e-6, "case {k}: {delta} vs {}", far - cyl.radius);
        if w.touches_cylinder {
            // Pushed inwards, towards the axis.
            let towards = V3::new(wall.centre.x - centre.x, wall.centre.y - centre.y, 0.0).normalize();
            assert!(w.f.dot(&towards) > 0.0, "case {k}");
            touched += 1;
        }
        assert!((w.f + w.on_wall).norm() < 1e-15, "case {k}");
        let arm = centre - wall.centre;
        let about_axis = arm.x * w.f.y - arm.y * w.f.x + w.torque.z;
        assert!((about_axis + w.torque_on_wall).abs() < 1e-12 * w.f.norm() * cyl.radius, "case {k}: {about_axis} vs {}", w.torque_on_wall);
    }
    assert!(touched >= 3, "{touched} of 10 touch");
    // Dropped flat onto the z = 0 wall: rebound e times the impact speed, no spin.
    let h = law.contact_time(&Collision::lightest(m, radius)) / 100.0;
    let (mut x, mut v) = (V3::new(0.0, 0.0, 0.4e-3 + 1e-6), V3::new(0.0, 0.0, -0.05));
    let mut rot = Rotation::new(UnitQuaternion::identity(), V3::zeros());
    let mut hist = WallHistory::default();
    let still = WallMotion { centre: V3::zeros(), velocity: V3::zeros(), spin: 0.0 };
    let mut touching = 0;
    for _ in 0..400 {
        x += v * (0.5 * h);
        rot.free(inertia, 0.5 * h);
        let g = ShapedBody { placed: Placed { shape: &shape, centre: x, q: rot.q }, vel: v, omega: rot.omega(inertia), mass: m, radius };
        if let Some(w) = shaped_wall_forces(&law, &cyl, &still, &g, true, &mut hist, h, None) {
            touching += (w.f.norm() > 0.0) as usize;
            v += w.f * (h / m);
            rot.kick(w.torque, h);
        }
        x += v * (0.5 * h);
        rot.free(inertia, 0.5 * h);
    }
    assert!(touching > 30, "{touching} steps in contact");
    assert!((v.z / 0.05 - 0.75).abs() < 5e-3, "rebound {}", v.z / 0.05);
    assert!(rot.pi.norm() < 1e-20 && v.x.abs() + v.y.abs() < 1e-15);
}

/// A turned, elongated, blocky grain of the pair tests (half-axes about 1, 0.7, 0.4 mm;
/// n1 2-4, n2 2-10), from `next` (uniform in [-1, 1]).
fn blocky_grain(next: &mut dyn FnMut() -> f64) -> Superquadric {
    let h = V3::new(1.0 + 0.2 * next(), 0.7 + 0.2 * next(), 0.4 + 0.1 * next()) * 1e-3;
    Superquadric::new(h, 3.0 + next(), 6.0 + 4.0 * next()).unwrap()
}

/// An orientation turned by up to 3 rad about each axis, from `next`.
fn random_turn(next: &mut dyn FnMut() -> f64) -> UnitQuaternion<f64> {
    UnitQuaternion::from_scaled_axis(V3::new(next(), next(), next()) * 3.0)
}

#[test]
fn the_box_test_never_rejects_an_overlapping_pair_and_rejects_most_that_are_apart() {
    use gsa::dem::midway::{Placed, boxes_apart, pair_contact};
    let mut next = uniform(99);
    let (mut rejected, mut apart, mut unconverged) = (0, 0, 0);
    for k in 0..4000 {
        let (sa, sb) = (blocky_grain(&mut next), blocky_grain(&mut next));
        let a = Placed { shape: &sa, centre: V3::zeros(), q: random_turn(&mut next) };
        // Centres within the bounding spheres' reach, where the box test is asked.
        let dir = V3::new(next(), next(), next()).normalize();
        let reach = sa.bounding_radius() + sb.bounding_radius();
        let b = Placed { shape: &sb, centre: dir * reach * (0.6 + 0.4 * (0.5 + 0.5 * next())), q: random_turn(&mut next) };
        let c = pair_contact(&a, &b);
        if !c.converged {
            unconverged += 1;
            if unconverged < 4 {
                eprintln!("pair {k}: residual {:e} level {} iterations {} overlap {:e} mu {} shapes {:?} {:?} dist/reach {}", c.residual, c.level, c.iterations, c.overlap, c.mu, sa, sb, b.centre.norm() / reach);
            }
            continue;
        }
        if boxes_apart(&a, &b) {
            rejected += 1;
            assert!(c.level > 1.0, "pair {k}: the boxes are apart but the grains overlap (lambda {})", c.level);
        }
        apart += (c.level > 1.0) as usize;
    }
    eprintln!("{rejected} of {apart} pairs apart rejected by their boxes, of 4000 ({unconverged} not converged, left out)");
    assert!(unconverged < 8, "{unconverged} of 4000 did not converge from any start");
    assert!(rejected * 3 > apart, "{rejected} of {apart}");
}

#[test]
fn the_box_plane_and_scale_gaps_never_exceed_the_distance_between_two_grains() {
    use gsa::dem::midway::{Placed, boxes_gap, direction_gap, level_gap, pair_contact, plane_gap};
    let mut next = uniform(5);
    let mut tested = [0usize; 4];
    let mut share = [0.0f64; 4];
    for k in 0..3000 {
        let (sa, sb) = (blocky_grain(&mut next), blocky_grain(&mut next));
        let a = Placed {
            shape: &sa,
            centre: V3::zeros(),
            q: random_turn(&mut next),
        };
        let dir = V3::new(next(), next(), next()).normalize();
        let reach = sa.bounding_radius() + sb.bounding_radius();
        let b = Placed {
            shape: &sb,
            centre: dir * reach * (0.5 + 0.3 * (1.0 + next())),
            q: random_turn(&mut next),
        };
        let c = pair_contact(&a, &b);
        if !c.converged || c.level <= 1.0 {
            continue;
        }
        // Each bound, when it claims a gap: B moved that far towards A along the normal
        // (the direction of the least distance, near enough) must not overlap A. The gap
        // along the normal line is an upper bound on the distance, so each bound's share of
        // it is at most 1.
        let along = -c.overlap;
        // The normal as the solver keeps it, in single precision and turned by up to 0.05
        // rad since (any direction must bound the gap truly).
        let turn = UnitQuaternion::from_scaled_axis(V3::new(next(), next(), next()) * 0.03);
        let kept = (turn * -c.normal).cast::<f32>().cast::<f64>().normalize();
        for (n, gap) in [
            boxes_gap(&a, &b),
            plane_gap(&a, &b, c.midway),
            level_gap(&a, &b, c.level),
            direction_gap(&a, &b, kept),
        ]
        .into_iter()
        .enumerate()
        {
            if gap <= 0.0 {
                continue;
            }
            tested[n] += 1;
            share[n] += gap / along;
            assert!(
                gap <= along * (1.0 + 1e-9),
                "pair {k}, bound {n}: gap {gap:e} m beyond the {along:e} m along the normal"
            );
            let moved = Placed {
                centre: b.centre + c.normal * gap,
                ..b
            };
            let m = pair_contact(&a, &moved);
            assert!(
                m.level >= 1.0 - 1e-9,
                "pair {k}, bound {n}: moved by its gap {gap:e} m, the grains overlap (lambda {})",
                m.level
            );
        }
    }
    eprintln!(
        "pairs with a gap by boxes, plane, scale, kept normal: {:?}; mean share of the gap along the normal: {:.2} {:.2} {:.2} {:.2}",
        tested,
        share[0] / tested[0] as f64,
        share[1] / tested[1] as f64,
        share[2] / tested[2] as f64,
        share[3] / tested[3] as f64
    );
    assert!(tested.iter().all(|&t| t > 300), "{tested:?}");
}

#[test]
fn the_solvers_powers_agree_with_libm_and_two_grains_turn_as_one_each() {
    use gsa::dem::superquadric::power;
    // exp2(y log2 x) against pow over the bases and exponents the gauges and support points
    // raise (exponents n - 2, 1 / n, n / (n - 1) and the like for n in [2, 100]).
    let mut next = uniform(17);
    let mut worst = 0.0f64;
    for _ in 0..200_000 {
        let x = 0.5 + 0.5 * (next() + 1.0);
        let y = -2.0 + 50.0 * (next() + 1.0);
        worst = worst.max(rel(power(x, y), x.powf(y)));
    }
    assert!(worst < 2e-14, "power differs from pow by {worst:e} for bases in [0.5, 1.5]");
    // pow's values at a zero base: 1 for a zero exponent (an ellipsoid's u^(n - 2) on an
    // axis), 0 for a positive one; and a sphere's exponents, exact.
    assert_eq!(power(0.0, 0.0), 1.0);
    assert_eq!(power(0.0, 1.5), 0.0);
    assert_eq!(power(0.3, 0.0), 1.0);
    assert_eq!(power(4.0, 0.5), 2.0);
    // The stages turn grains two at a time: each must come out as from its own free turn,
    // bit for bit, whatever its neighbour.
    let shape = Superquadric::new(V3::new(1.0e-3, 0.8e-3, 0.6e-3), 3.0, 2.5).unwrap();
    let inertia = shape.principal_inertia(2650.0);
    let other = V3::new(inertia.y, inertia.z * 1.3, inertia.x * 0.7);
    let turn = |s: f64| Rotation::new(UnitQuaternion::from_euler_angles(0.3 * s, -0.7, 1.1 * s), V3::new(2e-9, -5e-9, 3e-9) * s);
    let (mut a, mut b) = (turn(1.0), turn(-2.0));
    let (mut a1, mut b1) = (a, b);
    for _ in 0..1000 {
        Rotation::free_two(&mut a, &mut b, inertia, other, 5e-6);
        a1.free(inertia, 5e-6);
        b1.free(other, 5e-6);
    }
    assert_eq!((a, b), (a1, b1), "two grains turned together differ from each turned alone");
    assert!(a.q.angle_to(&turn(1.0).q) > 1e-3, "the grain has not turned: the check is empty");
}

#[test]
fn a_shape_read_back_is_sound_only_with_its_ranges_and_a_bound_that_holds_it() {
    // Shapes as a state file carries them: every shape the solver makes passes, and one whose
    // bounding radius was cut below its largest half-axis (it would no longer hold the grain,
    // and the neighbour list would miss its contacts) or whose exponent left the range fails.
    let mut next = uniform(23);
    for _ in 0..200 {
        let a = 1e-3 * (1.0 + 0.5 * next());
        let n = [2.0 + 3.0 * (next() + 1.0), 2.0 + 3.0 * (next() + 1.0)];
        let s = Superquadric::new(V3::new(a, a * (0.8 + 0.2 * next()), a * (0.6 + 0.1 * next())), n[0], n[1]).unwrap();
        assert!(s.is_sound(), "a shape the solver made is refused: {s:?}");
        let mut v = serde_json::to_value(s).unwrap();
        v["bound"] = serde_json::json!(0.9 * a);
        let cut: Superquadric = serde_json::from_value(v.clone()).unwrap();
        assert!(!cut.is_sound(), "a bound inside the grain passes");
        v["bound"] = serde_json::json!(s.bounding_radius());
        v["blockiness"] = serde_json::json!([1.5, n[1]]);
        let flat: Superquadric = serde_json::from_value(v).unwrap();
        assert!(!flat.is_sound(), "an exponent below 2 passes");
    }
}

#[test]
fn carried_cylinder_climbs_keep_the_deepest_point_of_a_tumbling_grain() {
    use gsa::dem::walls::ClimbTrack;
    // Blocky grains tumbling against the walls of the 10 mm drum and the 38.9 mm container,
    // at 1e-4 to 1e-2 rad a step (20 to 2000 rad/s at a 5 us step) about a random axis, the
    // centre carried round the axis at 1e-4 rad a step: each step climbed on from the last
    // step's ends at ClimbTrack's cadence, and, to compare, by the search from the radial
    // directions. Faces turn flat against the wall and away, so deepest points are born and
    // overtake each other; the carried climbs must not miss one. (With a search only every
    // 4e-3, 6e-3 or 2e-2 rad of turn they fell short here by up to 1.6e-8, 1.3e-7 and 1.4e-6 m.)
    let mut next = uniform(41);
    let (mut steps, mut carried, mut slow, mut slow_carried) = (0usize, 0usize, 0usize, 0usize);
    let (mut short, mut deeper) = (0.0f64, 0.0f64);
    for case in 0..32 {
        let n = [2.5, 3.0, 4.0, 6.0][case % 4];
        let h = V3::new(0.6e-3 + 0.2e-3 * next(), 0.45e-3 + 0.1e-3 * next(), 0.35e-3 + 0.05e-3 * next());
        let shape = Superquadric::new(h, n, n).unwrap();
        let wall = if case % 2 == 0 { 10e-3 } else { 19.45e-3 };
        let axis = V3::new(next(), next(), next()).normalize();
        let rate = [1e-4, 1e-3, 3e-3, 1e-2][(case / 2) % 4];
        let mut q = UnitQuaternion::from_euler_angles(3.0 * next(), 3.0 * next(), 3.0 * next());
        let step_turn = UnitQuaternion::from_scaled_axis(axis * rate);
        let mut track = ClimbTrack::default();
        let angle0 = 3.0 * next();
        for k in 0..400 {
            let angle = angle0 + k as f64 * 1e-4;
            let centre = V3::new(angle.cos(), angle.sin(), 0.0) * (wall - h.y);
            let searched = shape.farthest_from_axis(centre, &q).unwrap().1;
            let turn = rate + 1e-4;
            let d = shape.farthest_from_axis_tracked(centre, &q, track.starts(turn)).unwrap();
            track.after(d.ends, d.searched, turn);
            steps += 1;
            carried += !d.searched as usize;
            if rate == 1e-4 {
                slow += 1;
                slow_carried += !d.searched as usize;
            }
            // The two agree to the climbs' own shortfall (1e-11 of the size, a few 1e-15 m).
            short = short.max(searched - d.distance);
            deeper = deeper.max(d.distance - searched);
            q = step_turn * q;
        }
    }
    eprintln!("{steps} steps, {carried} carried on ({slow_carried} of {slow} at 1e-4 rad a step): at most {short:.2e} m short of the search, {deeper:.2e} m deeper");
    assert!(short < 1e-13 && deeper < 1e-13, "short {short:e}, deeper {deeper:e}");
    // The climbs are carried on where the grain turns slowly.
    assert!(slow_carried * 20 >= slow * 17, "{slow_carried} of {slow}");
}

/// The solver's starts off the midway point: for each of 2000 turned blocky pairs in reach
/// of each other (A at the origin, B 0.55 to 0.75 of the two bounding radii's sum away) whose
/// exact midway contact converged, `each` with the pair's index, A, B, that contact and a
/// start off it by up to `dx` (m) a coordinate and `dmu` of its multiplier.
fn off_starts(
    seed: u64,
    dx: f64,
    dmu: f64,
    mut each: impl FnMut(usize, &gsa::dem::midway::Placed, &gsa::dem::midway::Placed, &gsa::dem::midway::PairContact, V3, f64),
) {
    use gsa::dem::midway::{Placed, pair_contact};
    let mut next = uniform(seed);
    for k in 0..2000 {
        let (sa, sb) = (blocky_grain(&mut next), blocky_grain(&mut next));
        let a = Placed { shape: &sa, centre: V3::zeros(), q: random_turn(&mut next) };
        let dir = V3::new(next(), next(), next()).normalize();
        let reach = sa.bounding_radius() + sb.bounding_radius();
        let b = Placed { shape: &sb, centre: dir * reach * (0.55 + 0.2 * next()), q: random_turn(&mut next) };
        let exact = pair_contact(&a, &b);
        if !exact.converged {
            continue;
        }
        let x = exact.midway + V3::new(next(), next(), next()) * dx;
        let mu = exact.mu * (1.0 + dmu * next());
        each(k, &a, &b, &exact, x, mu);
    }
}

/// The angle between two unit vectors (rad).
fn angle(u: V3, v: V3) -> f64 {
    u.cross(&v).norm().atan2(u.dot(&v))
}

/// The solver's unchecked Newton step (`midway::LINEAR_STEP`): from a start a little off the
/// midway point of a turned blocky pair, the contact it reports after one step matches the
/// exact one to the residual squared, far closer than the start itself was.
#[test]
fn the_solvers_unchecked_newton_step_lands_on_the_exact_midway_contact() {
    use gsa::dem::midway::{Precision, pair_contact_with};
    let (mut stepped, mut at_start, mut after) = (0usize, 0.0f64, 0.0f64);
    let (mut worst_normal, mut worst_level) = (0.0f64, 0.0f64);
    // Starts some nanometres and 1e-5 of mu off, as the last step's prediction is.
    off_starts(17, 2e-9, 1e-5, |k, a, b, exact, x, mu| {
        let c = pair_contact_with(a, b, x, mu, Precision::Solver);
        if c.residual > 1e-4 {
            return;
        }
        assert!(c.converged && c.iterations == 1, "pair {k}: {} iterations from residual {:e}", c.iterations, c.residual);
        stepped += 1;
        let start_normal = -a.gauge_gradient(x).normalize();
        let (e0, e1) = (angle(start_normal, exact.normal), angle(c.normal, exact.normal));
        at_start += e0;
        after += e1;
        worst_normal = worst_normal.max(e1);
        worst_level = worst_level.max((c.level - exact.level).abs());
        // The midway point itself, to the same order.
        assert!((c.midway - exact.midway).norm() < 1e-10, "pair {k}: midway point off by {:e} m", (c.midway - exact.midway).norm());
    });
    eprintln!(
        "{stepped} unchecked steps: normal off by {:.2e} rad at the start, {:.2e} after (mean), worst {worst_normal:.2e}; lambda worst {worst_level:.2e}",
        at_start / stepped as f64,
        after / stepped as f64
    );
    assert!(stepped > 1500, "only {stepped} starts under 1e-4");
    assert!(after < 1e-3 * at_start, "the step moved the normal from {at_start:e} to {after:e} (sums)");
    assert!(worst_normal < 1e-7, "normal off by up to {worst_normal:e} rad after the step");
    assert!(worst_level < 1e-12, "lambda off by up to {worst_level:e}");
}

/// The solver's second round: from a start too far for the unchecked step (its residual
/// over `midway::LINEAR_STEP`, as a pair's the clearance passed for some steps is), the
/// Newton step's end taken as a start of its own, checked there, lands on the exact midway
/// contact to within the solver's tolerance, as the checked iteration did.
#[test]
fn the_solvers_second_round_from_a_far_start_lands_on_the_exact_midway_contact() {
    use gsa::dem::midway::{Precision, pair_contact_with};
    let (mut far, mut second, mut worst_normal, mut worst_level) = (0usize, 0usize, 0.0f64, 0.0f64);
    // Starts some hundred nanometres and a per cent of mu off.
    off_starts(29, 3e-7, 1e-2, |k, a, b, exact, x, mu| {
        let c = pair_contact_with(a, b, x, mu, Precision::Solver);
        if pair_contact_with(a, b, x, mu, Precision::Exact).iterations < 2 {
            return;
        }
        far += 1;
        assert!(c.converged, "pair {k}: not converged");
        second += (c.iterations == 2) as usize;
        worst_normal = worst_normal.max(angle(c.normal, exact.normal));
        worst_level = worst_level.max((c.level - exact.level).abs());
    });
    eprintln!("{far} far starts, {second} solved by the second round; normal off by up to {worst_normal:.2e} rad, lambda by {worst_level:.2e}");
    assert!(far > 1000, "only {far} far starts");
    assert!(second * 2 > far, "only {second} of {far} solved by the second round");
    // The solver's tolerance, 1e-5, on the normal; lambda to its square.
    assert!(worst_normal < 1e-5, "normal off by up to {worst_normal:e} rad");
    assert!(worst_level < 1e-10, "lambda off by up to {worst_level:e}");
}

/// The solver's contacts four at a time in vector lanes (`midway::solver_contacts`) are, bit
/// for bit, what one pair at a time gives: for starts a little off the midway point (the
/// lanes' unchecked step), farther (the second round), far off (a lane that goes on by
/// checked steps), none (the cold start), and pairs apart, in groups of every size.
#[test]
fn the_solvers_contacts_in_lanes_are_those_of_one_pair_at_a_time_bit_for_bit() {
    use gsa::dem::midway::{Placed, Precision, SolverPair, pair_contact, pair_contact_or_restart, solver_contacts};
    let mut next = uniform(23);
    let shapes: Vec<_> = (0..2 * 1003).map(|_| blocky_grain(&mut next)).collect();
    let mut pairs = Vec::new();
    for k in 0..1003 {
        let (sa, sb) = (&shapes[2 * k], &shapes[2 * k + 1]);
        let a = Placed { shape: sa, centre: V3::zeros(), q: random_turn(&mut next) };
        let dir = V3::new(next(), next(), next()).normalize();
        let reach = sa.bounding_radius() + sb.bounding_radius();
        // Most in contact, some apart.
        let b = Placed { shape: sb, centre: dir * reach * (0.55 + 0.45 * next()), q: random_turn(&mut next) };
        let exact = pair_contact(&a, &b);
        let start = match k % 7 {
            0 => None,
            1 => Some((exact.midway + V3::new(next(), next(), next()) * 1e-4, exact.mu * 1.3)),
            // Too far for the unchecked step, near enough for the second round.
            2 => Some((exact.midway + V3::new(next(), next(), next()) * 3e-7, exact.mu * (1.0 + 1e-2 * next()))),
            _ => Some((exact.midway + V3::new(next(), next(), next()) * 2e-9, exact.mu * (1.0 + 1e-5 * next()))),
        };
        pairs.push(SolverPair { a, b, start });
    }
    let bits = |c: &gsa::dem::midway::PairContact| {
        let v = |x: V3| [x.x.to_bits(), x.y.to_bits(), x.z.to_bits()];
        let scalars = [c.overlap, c.mu, c.level, c.reach, c.residual].map(f64::to_bits);
        let points = [v(c.normal), v(c.point), v(c.points[0]), v(c.points[1]), v(c.midway)];
        (scalars, points, [c.iterations, c.restarts], c.converged)
    };
    let mut out = Vec::new();
    let (mut touching, mut unchecked, mut second) = (0, 0, 0);
    for len in [1, 2, 3, 5, 1003] {
        solver_contacts(&pairs[..len], &mut out);
        assert_eq!(out.len(), len);
        for (k, (p, c)) in pairs.iter().zip(&out).enumerate() {
            let one = pair_contact_or_restart(&p.a, &p.b, p.start, Precision::Solver);
            assert_eq!(bits(c), bits(&one), "pair {k} of {len}");
            if len == 1003 {
                touching += (c.overlap > 0.0) as usize;
                unchecked += (c.iterations == 1 && p.start.is_some()) as usize;
                second += (c.iterations == 2 && k % 7 == 2) as usize;
            }
        }
    }
    eprintln!("{touching} of 1003 touching, {unchecked} taken by the unchecked step, {second} by the second round");
    assert!(touching > 300 && unchecked > 500 && second > 100, "{touching} touching, {unchecked} unchecked, {second} second");
    // The gaps along a direction, four at a time, against one at a time.
    use gsa::dem::midway::{direction_gap, direction_gaps};
    let tests: Vec<_> = pairs
        .iter()
        .map(|p| (p.a, p.b, (p.b.centre - p.a.centre + V3::new(next(), next(), next()) * 1e-4).normalize()))
        .collect();
    let mut gaps = Vec::new();
    let mut apart = 0;
    for len in [1, 2, 3, 5, 1003] {
        direction_gaps(&tests[..len], &mut gaps);
        assert_eq!(gaps.len(), len);
        for (k, ((a, b, u), g)) in tests.iter().zip(&gaps).enumerate() {
            assert_eq!(g.to_bits(), direction_gap(a, b, *u).to_bits(), "test {k} of {len}");
            apart += (len == 1003 && *g > 0.0) as usize;
        }
    }
    assert!(apart > 100, "only {apart} of 1003 found apart along their line of centres");
}
