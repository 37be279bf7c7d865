//! How many Monte Carlo sweeps the 3D random groups need: the piece-wise over best-fit `E`
//! (at `Ks/Kn = 0.1`, 800 groups) for each `N^a` against the sweeps per group. The value
//! stops moving (beyond the spread between seeds) once the chains forget their icosahedral
//! start. Run: `cargo run --release --example group_mixing`.

use granmod::cell::Dim;
use granmod::groups::{GroupOptions, random_groups};

fn main() -> granmod::Result<()> {
    let sweeps = [100, 400, 1600, 6400];
    print!("N^a ");
    for s in sweeps {
        print!("{:>16}", format!("{s} sweeps"));
    }
    println!();
    for n in [4, 5, 7, 9, 10, 11] {
        print!("{n:>3} ");
        for s in sweeps {
            let mut vals = Vec::new();
            for seed in 1..=4 {
                let mut o = GroupOptions::new(Dim::Three, n, 0.5, 0.75, seed);
                o.sweeps = s;
                let e = random_groups(&o, 800)?.estimates(1.0, 0.1, Default::default())?;
                vals.push(e.piecewise.moduli.youngs / e.best_fit.moduli.youngs);
            }
            let m = vals.iter().sum::<f64>() / vals.len() as f64;
            let sd = (vals.iter().map(|v| (v - m).powi(2)).sum::<f64>() / 3.0).sqrt();
            print!("{:>16}", format!("{m:.4}±{sd:.4}"));
        }
        println!();
    }
    Ok(())
}
