use osc_sim::scenarios::passive_vs_decoupling::*;
use osc_sim::scenarios::ScenarioReport;
fn main() {
    let c = PassiveVsDecouplingConfig::default();
    let t = std::time::Instant::now();
    let r = run(&c).unwrap();
    println!("{}  {:?}", r.summary(), t.elapsed());
    println!("{:?} {:?}", r.passive_translation_gains, r.passive_rotation_gains);
}
