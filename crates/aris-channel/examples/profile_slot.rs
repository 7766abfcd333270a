//! A fixed workload for profilers: 2000 slots of the paper scenario (N = 40, M = K = 8),
//! channel draw + V + zero forcing + water-filling, or the fading normals alone.
//!
//! Wall-clock benchmarks on shared 2-core machines are noisy; instruction counts are not:
//!
//! ```text
//! cargo build --release -p aris-channel --example profile_slot
//! valgrind --tool=callgrind target/release/examples/profile_slot slot      # or: normals, rand_distr
//! ```
use aris_beamforming::{ZfOptions, ZfWorkspace};
use aris_channel::*;
use aris_dynamics::{EulerAngles, Vec3};
use rand::Rng;

fn main() {
    let mode = std::env::args().nth(1).unwrap_or_else(|| "slot".into());
    let model = ChannelModel::new(ChannelParams::default()).expect("paper defaults are valid");
    let mut rng = channel_rng(2019);
    let users: Vec<Vec3> = (0..8)
        .map(|_| Vec3::new(rng.random_range(0.0..150.0), rng.random_range(0.0..150.0), 0.0))
        .collect();
    let pose = [ArisPose {
        position_m: Vec3::new(60.0, 70.0, 100.0),
        attitude: EulerAngles::new(0.1, -0.15, 0.8),
    }];
    let mut ws = ChannelWorkspace::new(&model, 8, 1);
    let mut zf = ZfWorkspace::new(ZfOptions::default());
    let mut buf = vec![Complex64::default(); 640];
    let mut acc = 0.0;
    for _ in 0..2000 {
        match mode.as_str() {
            "normals" => {
                fill_complex_normal(&mut rng, &mut buf);
                acc += buf[3].re;
            }
            "rand_distr" => {
                for z in buf.iter_mut() {
                    let a: f64 = rng.sample(rand_distr::StandardNormal);
                    let b: f64 = rng.sample(rand_distr::StandardNormal);
                    *z = Complex64::new(a, b);
                }
                acc += buf[3].re;
            }
            "slot" => {
                let ch = ws
                    .draw(&model, &pose, &users, &[0.0, 1.0, 2.0, 3.0], RisMount::Tilted, &mut rng)
                    .unwrap();
                acc += zf.solve(&ch.v, &ch.covered, 1e-12, 20.0).unwrap().sum_rate;
            }
            other => {
                eprintln!("unknown mode `{other}`: use slot, normals or rand_distr");
                std::process::exit(2);
            }
        }
    }
    println!("checksum {acc}");
}
