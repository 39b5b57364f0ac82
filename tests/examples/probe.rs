use sdem_dynamics::{DeriveOptions, Model};
use sdem_poly::Poly;
fn tiny(p: &Poly, rel: f64) -> usize {
    let max = p.terms().map(|(c, _)| c.abs()).fold(0.0, f64::max);
    p.terms().filter(|(c, _)| c.abs() < rel * max).count()
}
fn main() {
    let n: usize = std::env::args().nth(1).unwrap().parse().unwrap();
    let robot = sdem_num::fixtures::random_chain(12, n);
    let t = std::time::Instant::now();
    let model = Model::derive(&robot, &DeriveOptions::default()).unwrap();
    println!("{}\n{:?}", model.report, t.elapsed());
    for rel in [1e-14, 1e-12, 1e-10] {
        let d: usize = model.mass_matrix.as_ref().unwrap().entries().iter().map(|p| tiny(p, rel)).sum();
        let tau: usize = model.inverse_dynamics.as_ref().unwrap().iter().map(|p| tiny(p, rel)).sum();
        let y: usize = model.regressor.as_ref().unwrap().entries().iter().map(|p| tiny(p, rel)).sum();
        let f: usize = model.frames.iter().map(|f| f.jacobian_world.as_ref().unwrap().entries().iter().map(|p| tiny(p, rel)).sum::<usize>()).sum();
        println!("rel {rel:e}: tiny terms D {d} tau {tau} Y {y} Jw {f}");
    }
}
