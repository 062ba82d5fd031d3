//! Soak of the tire FMU through the C ABI: 16 instances of the packaged `RigidRingTire.fmu` on
//! 4 threads, each stepping 10⁷ communication steps of 1 ms (2.8 simulated hours) over its own
//! random ISO 8608 road (classes B, C, D; 200 m of road repeated), switching between rigid road
//! and dense sand every 3 s, with a slowly varying braking slip and slip angle. Reports the
//! steps, the wall time, the resident memory at the start (all instances initialized) and at
//! the end, any step that was not OK and any non-finite output, and a digest of each
//! instance's final outputs and serialized state: a rerun must print the same digests.
//!
//! `cargo bench -p ring_fmu --bench soak` (`SOAK_STEPS` steps per instance instead of 10⁷;
//! `$RING_FMU` as for the host tests). A benchmark, not a test: it only reports.

// The test master, shared by source with the host tests; the soak uses part of it.
#[allow(dead_code)]
#[path = "../tests/support/mod.rs"]
mod support;

use ring_fmu::direct::{INPUT_DEFAULTS, input_column};
use ring_fmu::vr;
use std::time::Instant;
use support::*;

const INSTANCES: usize = 16;
const THREADS: usize = 4;
const H: f64 = 1e-3;
/// Road: 200 m at 2 cm, repeated; spatial frequencies 0.01 … 10 cycles/m.
const ROAD_DX: f64 = 0.02;
const ROAD_POINTS: usize = 10_000;

/// splitmix64: the roads' phases (deterministic per instance).
fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn rss_kib() -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1)?.parse().ok())
        })
        .unwrap_or(0)
}

fn fnv(h: &mut u64, bytes: &[u8]) {
    for b in bytes {
        *h ^= *b as u64;
        *h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
}

/// One wheel's drive: its road, speed and the low-passed wheel-centre height over it.
struct Drive {
    road: Vec<f64>,
    speed: f64,
    z0: f64,
    /// Low-passed road height under the centre (the wheel follows the road at ≈ 3 Hz).
    zf: f64,
}

impl Drive {
    fn new(k: usize) -> Self {
        let class = ['B', 'C', 'D'][k % 3];
        let dn = 1.0 / (ROAD_POINTS as f64 * ROAD_DX);
        let road =
            ring_model::terrain::iso8608_profile_with(class, uniform(k as u64), ROAD_POINTS, ROAD_DX, 0.01, 10.0, dn)
                .expect("an ISO 8608 class");
        Self {
            road,
            speed: 8.0 + k as f64,
            z0: static_height(18911.0),
            zf: 0.0,
        }
    }

    fn height(&self, x: f64) -> f64 {
        let s = (x / ROAD_DX).rem_euclid(ROAD_POINTS as f64);
        let i = s as usize % ROAD_POINTS;
        let t = s - s.floor();
        self.road[i] * (1.0 - t) + self.road[(i + 1) % ROAD_POINTS] * t
    }

    /// The inputs at step i (and advance the wheel's height filter).
    fn inputs(&mut self, i: usize) -> [f64; ring_fmu::direct::N_INPUTS] {
        let t = i as f64 * H;
        let x = self.speed * t;
        let ground = self.height(x);
        let a = H / (H + 0.05);
        let dz = a * (ground - self.zf);
        self.zf += dz;
        let slip = -0.03 * (1.0 + (0.2 * t).sin()) / 2.0;
        let psi = 0.02 * (0.3 * t).sin();
        let (s, c) = (0.5 * psi).sin_cos();
        let spin = self.speed / 0.502 * (1.0 + slip);
        let surface = ((t / 3.0) as usize % 2) as f64;
        let mut inp = INPUT_DEFAULTS;
        for (r, v) in [
            (vr::POS_X, x),
            (vr::POS_Z, self.z0 + self.zf),
            (vr::ROT_E0, c),
            (vr::ROT_E3, s),
            (vr::VEL_X, self.speed),
            (vr::VEL_Z, dz / H),
            (vr::OMEGA_X, -spin * psi.sin()),
            (vr::OMEGA_Y, spin * psi.cos()),
            (vr::TERRAIN_HEIGHT, ground),
            (vr::TERRAIN_SURFACE, surface),
        ] {
            inp[input_column(r)] = v;
        }
        inp
    }
}

#[derive(Default)]
struct Tally {
    not_ok: u64,
    non_finite: u64,
    digest: u64,
}

fn main() {
    let steps: usize = std::env::var("SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(10_000_000);
    let path = tire_fmu();
    let dir = unpack(&path, "soak");
    let fmu = Fmu::load(&dir, "RigidRingTire");
    let (ins, outs) = (real_input_vrs(), real_output_vrs());
    let mut wheels: Vec<(Inst, Drive)> = (0..INSTANCES)
        .map(|k| {
            let inst = fmu.instance(&format!("soak{k}"));
            let mut d = Drive::new(k);
            init(&inst, 0.0, &d.inputs(0));
            (inst, d)
        })
        .collect();
    let rss0 = rss_kib();
    let t0 = Instant::now();
    let mut tallies: Vec<Tally> = Vec::new();
    std::thread::scope(|sc| {
        let chunks: Vec<_> = wheels
            .chunks_mut(INSTANCES / THREADS)
            .map(|chunk| {
                let (ins, outs) = (&ins, &outs);
                sc.spawn(move || {
                    let mut t: Vec<Tally> = chunk.iter().map(|_| Tally::default()).collect();
                    for i in 0..steps {
                        for ((inst, d), tally) in chunk.iter_mut().zip(&mut t) {
                            let inp = d.inputs(i);
                            if apply(inst, &inp, ins) != OK || inst.do_step(i as f64 * H, H) != OK {
                                tally.not_ok += 1;
                                continue;
                            }
                            let (s, o) = inst.get_real(outs);
                            if s != OK || o.iter().any(|x| !x.is_finite()) {
                                tally.non_finite += 1;
                            }
                        }
                    }
                    for ((inst, _), tally) in chunk.iter_mut().zip(&mut t) {
                        let mut h = 0xcbf2_9ce4_8422_2325u64;
                        let (_, o) = inst.get_real(outs);
                        for x in o {
                            fnv(&mut h, &x.to_bits().to_le_bytes());
                        }
                        let (_, state) = inst.get_state();
                        let (_, bytes) = inst.serialize(state);
                        inst.free_state(state);
                        fnv(&mut h, &bytes);
                        tally.digest = h;
                    }
                    t
                })
            })
            .collect();
        for c in chunks {
            tallies.extend(c.join().expect("a soak thread"));
        }
    });
    let wall = t0.elapsed().as_secs_f64();
    let rss1 = rss_kib();
    let total = (steps * INSTANCES) as f64;
    println!(
        "soak: {INSTANCES} instances on {THREADS} threads, {steps} steps of {H} s each ({total:.3e} steps), wall {wall:.1} s ({:.2} µs per step and thread)",
        wall * THREADS as f64 / total * 1e6
    );
    println!("soak: resident memory {rss0} KiB at the start, {rss1} KiB at the end");
    let not_ok: u64 = tallies.iter().map(|t| t.not_ok).sum();
    let non_finite: u64 = tallies.iter().map(|t| t.non_finite).sum();
    println!("soak: steps not OK {not_ok}, steps with a non-finite output {non_finite}");
    let digests: Vec<String> = tallies.iter().map(|t| format!("{:016x}", t.digest)).collect();
    println!("soak: digests {}", digests.join(" "));
}
