use bifur::problem::Problem;
use std::path::Path;
fn main() {
    let p = Problem::load(Path::new("/work/main/problems/wheelset.json")).unwrap();
    let s = p.system.as_ref();
    for x in [[0.003, 0.0, 0.0, 0.0], [0.0, 0.1, 0.0, 0.0], [0.0, 0.0, 0.001, 0.0], [0.0, 0.0, 0.0, 0.01]] {
        let mut f = vec![0.0; 4]; let mut g = vec![0.0; 4];
        let mx: Vec<f64> = x.iter().map(|v| -v).collect();
        s.rhs(0.0, &x, &p.parameters, &mut f);
        s.rhs(0.0, &mx, &p.parameters, &mut g);
        println!("{:?} {:?} {:?}", x, f, g);
    }
}
