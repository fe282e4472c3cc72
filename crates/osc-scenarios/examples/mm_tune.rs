use osc_core::macro_mini::NullSpaceGradient;
use osc_core::operational::controllers::ServoGains;
use osc_scenarios::ScenarioReport;
use osc_scenarios::macro_mini::{MacroMiniConfig, run};
fn main() {
    let a: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let mut c = MacroMiniConfig::default();
    c.gradient = if a[0] > 0.5 { NullSpaceGradient::Unweighted } else { NullSpaceGradient::MassWeighted };
    c.mid_range_gain = a[1];
    c.dissipation = a[2];
    c.gains = ServoGains::critically_damped(a[3]).unwrap();
    c.step = [a[4], a[5], 0.0];
    let r = run(&c).unwrap();
    println!("{}", r.summary());
}
