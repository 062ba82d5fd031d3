use ring_model::*;
use ring_model::virtual_tests::*;

#[test]
fn quick_identify() {
    let set = ParamSet::load(&std::env::var("SET").unwrap_or("rhd_315_80r22_5_corrected".into())).unwrap();
    let mk = |s: &str| Context::new(&set, s, 18911.0, ModelOptions::default(), ScenarioConfig::default(), 1e-3, 5e-4).unwrap();
    let t0 = std::time::Instant::now();
    let reps = identify_all(&[mk("rigid_road"), mk("dense_sand")]).unwrap();
    for r in &reps {
        for q in &r.quantities {
            println!("{:10} {:12} {:22} {:>14.6e} set {:>14.6e} diff {:>8.3}%  {}", r.surface, r.test, q.key, q.value, q.set_value.unwrap_or(f64::NAN), q.rel_diff().unwrap_or(f64::NAN)*100.0, q.note);
        }
    }
    println!("elapsed {:?}", t0.elapsed());
    for s in ["rigid_road"] {
        let c = mk(s);
        for f in [cleat as fn(&Context)->Result<Report,TestError>, road, brake] {
            let r = f(&c).unwrap();
            for q in &r.quantities { println!("{} {} {} = {}", s, r.test, q.key, q.value); }
            for (k, v) in &r.lists { println!("{} {} {:?}", r.test, k, v); }
        }
    }
}
