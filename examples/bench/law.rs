//! Cost of the grain-grain contact law per contact: one contact at a time (`force`, as the walls
//! call it) and four side by side (`force4`, as the pair stage calls it), on the same contacts.
//! 4096 contacts of sand grains about 1 mm across (the default material: k_n 600 N/m, e 0.75,
//! mu 0.7, mu_r 0.1, eta_r 0.3) loaded as in a resting bed (overlaps 2-60 nm, relative speeds up
//! to 2 mm/s, spins up to 2 rad/s, dt 5.36e-6 s), their spring histories set so that about one
//! in five slides. Prints nanoseconds per contact for each path and checks that both give
//! the same forces bit for bit.
//! Run: cargo run --release --example law_bench
use gsa::V3;
use gsa::dem::contact::{COLUMN, ContactColumns, ContactForce, ContactHistory, ContactInput, ContactLaw, LinearSpringDashpot};
use std::hint::black_box;
use std::time::Instant;

#[inline(always)]
fn one_at_a_time(law: &LinearSpringDashpot, c: &[ContactInput], h: &mut [ContactHistory], o: &mut [ContactForce]) {
    for ((c, h), o) in c.iter().zip(h.iter_mut()).zip(o.iter_mut()) {
        *o = law.force(black_box(c), h);
    }
}

#[inline(always)]
fn four_at_a_time(law: &LinearSpringDashpot, c: &[ContactInput], h: &mut [ContactHistory], o: &mut [ContactForce]) {
    let mut cols = ContactColumns::new(c[0].dt);
    for ((c, h), o) in c.chunks(COLUMN).zip(h.chunks_mut(COLUMN)).zip(o.chunks_mut(COLUMN)) {
        cols.clear();
        for (c, h) in c.iter().zip(h.iter()) {
            cols.push(c, h);
        }
        law.force_columns(black_box(&mut cols));
        for (k, (h, o)) in h.iter_mut().zip(o.iter_mut()).enumerate() {
            (*h, *o) = (cols.history(k), cols.force(k));
        }
    }
}

/// One pass over fresh histories, one contact at a time or in columns (`four`), in the build
/// the pair stage runs here: x86-64-v3 where the CPU has it (as gsa's hot stages choose),
/// else the baseline.
fn run(law: &LinearSpringDashpot, c: &[ContactInput], h0: &[ContactHistory], o: &mut [ContactForce], four: bool) {
    #[inline(always)]
    fn pass(law: &LinearSpringDashpot, c: &[ContactInput], h: &mut [ContactHistory], o: &mut [ContactForce], four: bool) {
        if four { four_at_a_time(law, c, h, o) } else { one_at_a_time(law, c, h, o) }
    }
    let mut h = h0.to_vec();
    #[cfg(target_arch = "x86_64")]
    {
        #[target_feature(enable = "avx2,bmi1,bmi2,fma,lzcnt,movbe,popcnt,f16c")]
        unsafe fn v3(law: &LinearSpringDashpot, c: &[ContactInput], h: &mut [ContactHistory], o: &mut [ContactForce], four: bool) {
            pass(law, c, h, o, four)
        }
        if gsa::dem::kernels() == "x86-64-v3" {
            // SAFETY: kernels() reports that the CPU has every feature enabled above.
            unsafe { v3(law, c, &mut h, o, four) };
            black_box(&h);
            return;
        }
    }
    pass(law, c, &mut h, o, four);
    black_box(&h);
}

fn main() {
    let mut seed = 2026u64;
    let mut next = move || {
        seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (seed >> 11) as f64 / (1u64 << 53) as f64
    };
    let law = LinearSpringDashpot::new(600.0, 600.0 * 2.0 / 7.0, 0.75, 0.7, 0.1).with_rolling_damping(0.3);
    let n = 4096;
    let unit = |next: &mut dyn FnMut() -> f64| V3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize();
    let mut inputs = Vec::with_capacity(n);
    let mut hists = Vec::with_capacity(n);
    for _ in 0..n {
        let normal = unit(&mut next);
        let m_eff = 0.5e-6 + 0.4e-6 * next();
        let r_eff = 0.25e-3 + 0.1e-3 * next();
        inputs.push(ContactInput {
            overlap: 2e-9 + 58e-9 * next(),
            normal,
            v_rel: unit(&mut next) * (2e-3 * next()),
            w_rel: unit(&mut next) * (2.0 * next()),
            m_eff,
            r_eff,
            i_roll: 0.7 * m_eff * r_eff * r_eff,
            dt: 5.36e-6,
        });
        // Spring lengths up to 1.25x the Coulomb limit at a typical load: about one in five
        // is over it and slides.
        let t = unit(&mut next);
        let xi = (t - normal * t.dot(&normal)) * (1.25 * 0.7 * 600.0 * 30e-9 / 171.4 * next());
        let th = (t - normal * t.dot(&normal)) * (1e-5 * next());
        hists.push(ContactHistory { xi, theta: th });
    }
    let reps = 400;
    let mut out1 = vec![ContactForce::default(); n];
    let mut out4 = vec![ContactForce::default(); n];
    let mut best1 = f64::INFINITY;
    let mut best4 = f64::INFINITY;
    for _ in 0..5 {
        let t0 = Instant::now();
        for _ in 0..reps {
            run(&law, &inputs, &hists, &mut out1, false);
        }
        best1 = best1.min(t0.elapsed().as_secs_f64());
        let t0 = Instant::now();
        for _ in 0..reps {
            run(&law, &inputs, &hists, &mut out4, true);
        }
        best4 = best4.min(t0.elapsed().as_secs_f64());
    }
    let bits = |f: &ContactForce| {
        [f.f_n, f.f_t.x, f.f_t.y, f.f_t.z, f.m_r.x, f.m_r.y, f.m_r.z, f.spring.total(), f.loss.sliding, f.loss.rolling]
            .map(f64::to_bits)
    };
    let same = out1.iter().zip(&out4).all(|(a, b)| bits(a) == bits(b));
    let sliding = out1.iter().filter(|f| f.loss.sliding > 0.0).count();
    let per = 1e9 / (reps * n) as f64;
    println!(
        "law on {n} contacts ({sliding} sliding), kernels {}: one at a time {:.1} ns/contact, four at a time {:.1} ns/contact; same bits: {same}",
        gsa::dem::kernels(),
        best1 * per,
        best4 * per
    );
}
