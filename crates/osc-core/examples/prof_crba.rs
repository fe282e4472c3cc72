use osc_core::Model;
use osc_core::dynamics::mass_matrix;
fn main() {
    let which = std::env::args().nth(1).unwrap_or("panda".into());
    let urdf = osc_models::urdf(&which).unwrap();
    let model = Model::from_urdf_str(urdf).unwrap();
    let mut data = model.create_data();
    let n = model.dof();
    let mut s = 0.0;
    let mut q = vec![0.3; n];
    for k in 0..20000 {
        for i in 0..n {
            q[i] = ((k * 7 + i * 13) % 100) as f64 * 0.03 - 1.5;
        }
        s += mass_matrix(&model, &mut data, &q).unwrap()[(0, 0)];
    }
    println!("{s}");
}
