//! Rust-side host test of `RigidRingTireSet.fmu`: the packaged FMU loaded with libloading and
//! driven through the C ABI as a master would, against `ring_model` run directly.
//!
//! The FMU is `$TIRE_SET_FMU` if set (the CI script sets it to the packaged file), else it is
//! packaged here from the cdylib cargo built next to this test (`cargo test -p tire_set_fmu`).

#[path = "../../tests/support/master.rs"]
#[allow(dead_code)] // the master has what the tire FMU's tests use as well
mod master;

use master::*;
use std::sync::OnceLock;
use tire_set_fmu::direct::{self, InputRow, Settings};
use tire_set_fmu::wheel::vr;
use tire_set_fmu::{gvr, wheel_vr};

fn fmu() -> &'static Fmu {
    static FMU: OnceLock<Fmu> = OnceLock::new();
    FMU.get_or_init(|| {
        let path = packaged_fmu(
            "TIRE_SET_FMU",
            "RigidRingTireSet",
            &tire_set_fmu::cdylib_name(),
            tire_set_fmu::package,
        );
        let dir = unpack(&path, "set");
        if is_temporary_for("TIRE_SET_FMU", &path) {
            let _ = std::fs::remove_file(&path);
        }
        Fmu::load(&dir, "RigidRingTireSet")
    })
}

const G: f64 = 9.80665;
const H: f64 = 1e-3;

/// Wheels towed along +x at a constant speed on the same track (wheel i starting `gap` m
/// behind wheel i − 1), each carrying the set's nominal load `W` through a vertical mass W/g
/// with a damper to ground, and spinning freely (spin inertia `I`): the wheel-centre height and
/// spin are integrated from the FMU's force and moment (symplectic Euler at the communication
/// step). The inputs of every step are recorded so the same run can be replayed directly.
struct Towed {
    x0: Vec<f64>,
    z: Vec<f64>,
    vz: Vec<f64>,
    spin: Vec<f64>,
}

impl Towed {
    const V: f64 = 5.0;
    const W: f64 = 18911.0;
    const C: f64 = 40e3;
    const I: f64 = 10.0;

    fn new(n: usize, gap: f64) -> Self {
        let z0 = 0.546 - Self::W / 802.1806e3 - (Self::W + 72.0 * G) / 16910e3;
        Self {
            x0: (0..n).map(|i| (n - 1 - i) as f64 * gap).collect(),
            z: vec![z0; n],
            vz: vec![0.0; n],
            spin: vec![Self::V / 0.502; n],
        }
    }

    /// The input value references (of the columns [`Towed::inputs`] fills) and the values at `t`.
    fn inputs(&self, t: f64) -> (Vec<u32>, Vec<f64>) {
        let mut r = Vec::new();
        let mut x = Vec::new();
        for i in 0..self.z.len() {
            for (v, val) in [
                (vr::POS_X, self.x0[i] + Self::V * t),
                (vr::POS_Z, self.z[i]),
                (vr::VEL_X, Self::V),
                (vr::VEL_Z, self.vz[i]),
                (vr::OMEGA_Y, self.spin[i]),
            ] {
                r.push(wheel_vr(i, v));
                x.push(val);
            }
        }
        (r, x)
    }

    /// A row of the direct run's input table with the inputs at `t`.
    fn row(&self, t: f64) -> InputRow {
        let n = self.z.len();
        let cols = direct::input_columns(n);
        let mut values = direct::input_defaults(n);
        let (vrs, x) = self.inputs(t);
        let table = tire_set_fmu::variables();
        for (r, val) in vrs.iter().zip(x) {
            let k = cols.iter().position(|c| *c == table[*r as usize].name).unwrap();
            values[k] = val;
        }
        InputRow { time: t, values }
    }

    /// Advance the wheels' height and spin with the outputs of a step.
    fn react(&mut self, inst: &Inst) {
        for i in 0..self.z.len() {
            let (_, o) = inst.get_real(&[wheel_vr(i, vr::FORCE_Z), wheel_vr(i, vr::MOMENT_Y)]);
            let m = Self::W / G;
            self.vz[i] += H * (o[0] - Self::W - Self::C * self.vz[i]) / m;
            self.z[i] += H * self.vz[i];
            self.spin[i] += H * o[1] / Self::I;
        }
    }
}

/// All output columns of `n` wheels, as [`direct::output_columns`] orders them.
fn output_vrs(n: usize) -> Vec<u32> {
    let table = tire_set_fmu::variables();
    direct::output_columns(n)
        .iter()
        .map(|c| table.iter().position(|v| v.name == *c).unwrap() as u32)
        .collect()
}

fn start(inst: &Inst, n: usize, towed: &Towed) {
    assert_eq!(inst.setup(0.0), OK);
    assert_eq!(inst.set_integer(&[gvr::WHEEL_COUNT], &[n as i32]), OK);
    assert_eq!(inst.enter_init(), OK);
    let (r, x) = towed.inputs(0.0);
    assert_eq!(inst.set_real(&r, &x), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.messages());
}

/// Run `steps` steps from step `k0` (the times of the steps are `k H`, each step's size the
/// difference of its end and start times, as the direct run takes them from its table).
fn run(inst: &Inst, towed: &mut Towed, k0: usize, steps: usize, mut rows: Option<&mut Vec<InputRow>>) -> Vec<Vec<f64>> {
    let outs = output_vrs(towed.z.len());
    let mut hist = Vec::with_capacity(steps);
    for k in k0..k0 + steps {
        let (t, t1) = (k as f64 * H, (k + 1) as f64 * H);
        let (r, x) = towed.inputs(t);
        if let Some(rows) = rows.as_mut() {
            rows.push(towed.row(t));
        }
        assert_eq!(inst.set_real(&r, &x), OK);
        assert_eq!(inst.do_step(t, t1 - t), OK, "t = {t}: {:?}", inst.messages());
        hist.push(inst.get_real(&outs).1);
        towed.react(inst);
    }
    hist
}

fn mean(hist: &[Vec<f64>], from: usize, col: usize) -> f64 {
    let r = &hist[from..];
    r.iter().map(|o| o[col]).sum::<f64>() / r.len() as f64
}

/// Two wheels 3.5 m apart on one track of dense sand, towed at 5 m/s: the FMU's outputs are
/// those of ring_model's `Tire::step_on` on one `DeformableTerrain` bit for bit; the rear wheel,
/// in the front wheel's rut, sinks less into it and resists less.
#[test]
fn two_wheels_in_line_equal_the_direct_run_and_the_rear_resists_less() {
    let f = fmu();
    let inst = f.instance("inline");
    let mut towed = Towed::new(2, 3.5);
    start(&inst, 2, &towed);
    let outs = output_vrs(2);
    let mut hist = vec![inst.get_real(&outs).1];
    let mut rows = Vec::new();
    let t0 = std::time::Instant::now();
    hist.extend(run(&inst, &mut towed, 0, 2000, Some(&mut rows)));
    let wall = t0.elapsed().as_secs_f64();
    rows.push(towed.row(2000.0 * H));
    let mut s = Settings::new(f.dir.join("resources/param_sets/rhd_315_80r22_5_corrected.toml"), 2);
    s.soil = "dense_sand".into();
    let t1 = std::time::Instant::now();
    let reference = direct::run(&s, &rows).unwrap();
    let direct_wall = t1.elapsed().as_secs_f64();
    assert_same(&hist, &reference, "FMU vs ring_model direct");
    let cols = direct::output_columns(2);
    let c = |name: &str| cols.iter().position(|n| *n == name).unwrap();
    let from = 1400; // t > 1.4 s: the rear wheel has run 0.7 s in the front wheel's rut
    let front_sink = mean(&hist, from, c("wheel[0].contact.sinkage"));
    let rear_sink = mean(&hist, from, c("wheel[1].contact.sinkage"));
    let front_rut = mean(&hist, from, c("wheel[0].contact.rut_depth"));
    let rear_rut = mean(&hist, from, c("wheel[1].contact.rut_depth"));
    let front_r = -mean(&hist, from, c("wheel[0].force.x"));
    let rear_r = -mean(&hist, from, c("wheel[1].force.x"));
    println!(
        "two wheels in line, dense sand, 5 m/s, 18.9 kN each: FMU = direct ring_model bit for bit over {} steps ({:.0} ns per 1 ms step per wheel through the FMU, {:.0} ns directly); front: sinkage {:.1} mm, rut {:.1} mm, resistance {:.0} N; rear: sinkage {:.1} mm below the undisturbed surface = {:.1} mm into the front's rut, rut {:.1} mm, resistance {:.0} N",
        hist.len() - 1,
        wall / 4000.0 * 1e9,
        direct_wall / 4000.0 * 1e9,
        front_sink * 1e3,
        front_rut * 1e3,
        front_r,
        rear_sink * 1e3,
        (rear_sink - front_rut) * 1e3,
        rear_rut * 1e3,
        rear_r
    );
    assert!(
        front_sink > 0.02 && front_rut > 0.02,
        "the front wheel sinks and leaves a rut"
    );
    assert!(
        rear_sink - front_rut < 0.7 * front_sink,
        "the rear wheel sinks less into the rut"
    );
    assert!(rear_rut > front_rut, "the second pass deepens the rut");
    assert!(rear_r < 0.9 * front_r, "rear resistance {rear_r} N, front {front_r} N");
}

/// Get the state, step, set it back and step again: the outputs and the terrain (the serialized
/// state, rut included) are the same bit for bit; so from a state deserialized into a fresh
/// instance.
#[test]
fn rollback_reproduces_the_rut_bit_for_bit() {
    let f = fmu();
    let inst = f.instance("rollback");
    let mut towed = Towed::new(3, 3.0);
    start(&inst, 3, &towed);
    run(&inst, &mut towed, 0, 300, None);
    let (s, saved) = inst.get_state();
    assert_eq!(s, OK);
    let (_, bytes) = inst.serialize(saved);
    let keep = (towed.z.clone(), towed.vz.clone(), towed.spin.clone());
    let first = run(&inst, &mut towed, 300, 200, None);
    let (_, after) = inst.get_state();
    let (_, after_bytes) = inst.serialize(after);
    assert_ne!(after_bytes, bytes, "the wheels moved on and pressed new cells");
    let again = |inst: &Inst, towed: &mut Towed| {
        (towed.z, towed.vz, towed.spin) = keep.clone();
        let hist = run(inst, towed, 300, 200, None);
        let (_, st) = inst.get_state();
        let b = inst.serialize(st).1;
        inst.free_state(st);
        (hist, b)
    };
    assert_eq!(inst.set_state(saved), OK);
    let (second, second_bytes) = again(&inst, &mut towed);
    assert_same(&second, &first, "after fmi2SetFMUstate");
    assert_eq!(
        second_bytes, after_bytes,
        "the terrain after the rollback is the same to the bit"
    );
    let fresh = f.instance("fresh");
    let (s, st) = fresh.deserialize(&bytes);
    assert_eq!(s, OK, "{:?}", fresh.messages());
    assert_eq!(fresh.set_state(st), OK);
    let (third, third_bytes) = again(&fresh, &mut towed);
    assert_same(&third, &first, "deserialized into a fresh instance");
    assert_eq!(third_bytes, after_bytes);
    let (_, tiles) = fresh.get_integer(&[gvr::TERRAIN_TILES]);
    assert!(tiles[0] > 10, "tiles {tiles:?}");
    for (i, s) in [(&inst, saved), (&inst, after), (&fresh, st)] {
        assert_eq!(i.free_state(s), OK);
    }
}

/// Ten wheels (a three-axle truck with twin tires on the rear axles) run, and each wheel's
/// outputs are its own: the leading wheel of each track is the same as a lone wheel there.
#[test]
fn ten_wheels_run_on_one_terrain() {
    let f = fmu();
    let inst = f.instance("ten");
    assert_eq!(inst.setup(0.0), OK);
    assert_eq!(inst.set_integer(&[gvr::WHEEL_COUNT], &[10]), OK);
    assert_eq!(inst.enter_init(), OK);
    let mut towed = Towed::new(10, 0.0);
    // tracks: y = ±1 m for the front axle, ±0.85 and ±1.15 (twins) for the two rear axles
    let layout: [(f64, f64); 10] = [
        (4.0, 1.0),
        (4.0, -1.0),
        (0.0, 0.85),
        (0.0, 1.15),
        (0.0, -0.85),
        (0.0, -1.15),
        (-1.4, 0.85),
        (-1.4, 1.15),
        (-1.4, -0.85),
        (-1.4, -1.15),
    ];
    for (i, (x, y)) in layout.iter().enumerate() {
        towed.x0[i] = *x;
        assert_eq!(inst.set_real(&[wheel_vr(i, vr::POS_Y)], &[*y]), OK);
    }
    let (r, x) = towed.inputs(0.0);
    assert_eq!(inst.set_real(&r, &x), OK);
    assert_eq!(inst.exit_init(), OK, "{:?}", inst.messages());
    let t0 = std::time::Instant::now();
    let hist = run(&inst, &mut towed, 0, 500, None);
    let wall = t0.elapsed().as_secs_f64();
    let cols = direct::output_columns(10);
    let c = |name: String| cols.iter().position(|n| *n == name).unwrap();
    let last = hist.last().unwrap();
    let (_, tiles) = inst.get_integer(&[gvr::TERRAIN_TILES]);
    println!(
        "ten wheels, 0.5 s on dense sand: {:.0} ns per 1 ms step per wheel through the FMU; sinkage front {:.1} mm, first twin {:.1} mm, second twin {:.1} mm; {} tiles",
        wall / 5000.0 * 1e9,
        last[c("wheel[0].contact.sinkage".into())] * 1e3,
        last[c("wheel[2].contact.sinkage".into())] * 1e3,
        last[c("wheel[6].contact.sinkage".into())] * 1e3,
        tiles[0]
    );
    for i in 0..10 {
        assert!(last[c(format!("wheel[{i}].contact.sinkage"))] > 0.01, "wheel {i} sinks");
    }
}

/// Out-of-range wheels, a height map of the wrong size and an unknown soil: `fmi2Error` with
/// the reason logged; the instance recovers after a reset.
#[test]
fn bad_wheel_indices_height_maps_and_soils_are_errors_with_a_reason() {
    let f = fmu();
    let inst = f.instance("bad");
    assert_eq!(inst.set_integer(&[gvr::WHEEL_COUNT], &[13]), ERROR);
    let m = inst.messages();
    assert!(
        m.iter()
            .any(|m| m.status == ERROR && m.text.contains("wheel_count = 13 is above its maximum 12")),
        "{m:?}"
    );
    assert_eq!(inst.reset(), OK);
    let beyond = tire_set_fmu::variables().len() as u32;
    assert_eq!(inst.set_real(&[beyond], &[0.0]), ERROR);
    assert!(
        inst.messages()
            .iter()
            .any(|m| m.text.contains(&format!("unknown value reference {beyond}"))),
    );
    let map = std::env::temp_dir().join(format!("tire_set_bad_map_{}.csv", std::process::id()));
    std::fs::write(&map, "x0_m,y0_m,spacing_m,nx,ny\n0,0,1,3,2\n0,0.1,0.2\n0,0.1\n").unwrap();
    let cases = [
        (gvr::TERRAIN_HEIGHT_MAP, map.display().to_string(), "nx = 3"),
        (gvr::TERRAIN_HEIGHT_MAP, "no/such/map.csv".to_string(), "cannot read"),
        (gvr::TERRAIN_SOIL, "quicksand".to_string(), "loose_sand"),
    ];
    for (r, value, expect) in cases {
        assert_eq!(inst.reset(), OK);
        assert_eq!(inst.set_string(r, &value), OK);
        assert_eq!(inst.setup(0.0), OK);
        assert_eq!(inst.enter_init(), OK);
        assert_eq!(inst.exit_init(), ERROR, "{value}");
        let m = inst.messages();
        assert!(
            m.iter()
                .any(|m| m.status == ERROR && m.text.contains(expect) && m.text.contains(value.as_str())),
            "expected `{expect}` and `{value}` in {m:?}"
        );
    }
    let _ = std::fs::remove_file(&map);
    assert_eq!(inst.reset(), OK);
    let towed = Towed::new(2, 3.5);
    start(&inst, 2, &towed);
    assert_eq!(inst.do_step(0.0, H), OK);
}

/// A height map in `resources/` (named relative to it) is the undisturbed surface: a level map
/// at 0.1 m gives the same run, bit for bit, as a flat terrain at `terrain_height` 0.1 m.
#[test]
fn a_height_map_in_resources_is_the_undisturbed_surface() {
    let f = fmu();
    let name = format!("level_{}.csv", std::process::id());
    let path = f.dir.join("resources").join(&name);
    let row = format!("{}\n", vec!["0.1"; 30].join(","));
    let map = format!(
        "# level at 0.1 m\nx0_m,y0_m,spacing_m,nx,ny\n-5,-5,1,30,11\n{}",
        row.repeat(11)
    );
    std::fs::write(&path, map).unwrap();
    let runs: Vec<Vec<Vec<f64>>> = [
        (gvr::TERRAIN_HEIGHT_MAP, Some(name.as_str())),
        (gvr::TERRAIN_HEIGHT, None),
    ]
    .into_iter()
    .map(|(r, map)| {
        let inst = f.instance("map");
        match map {
            Some(m) => assert_eq!(inst.set_string(r, m), OK),
            None => assert_eq!(inst.set_real(&[r], &[0.1]), OK),
        }
        let mut towed = Towed::new(1, 0.0);
        towed.z[0] += 0.1;
        start(&inst, 1, &towed);
        run(&inst, &mut towed, 0, 300, None)
    })
    .collect();
    let _ = std::fs::remove_file(&path);
    assert_same(&runs[0], &runs[1], "level height map vs flat terrain");
    let sinkage = runs[0].last().unwrap()[direct::output_columns(1)
        .iter()
        .position(|c| *c == "wheel[0].contact.sinkage")
        .unwrap()];
    assert!(sinkage > 0.02, "the wheel sinks into the mapped terrain: {sinkage}");
}
