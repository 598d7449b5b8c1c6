//! How much the built-in frame's twist stiffness and lives change between Vlasov torsion
//! (warping of the open rails, the default) and St Venant torsion (no warping), on the same
//! road and loads.
//!
//! `cargo run --release -p haulsim --example frame_torsion -- [ROAD_LENGTH_M] [BOSS_HEIGHT_M]`
//! (defaults 1000 m, 0.04 m). The figures are recorded in docs/frame.md.

use haulsim::{NoProgress, Pipeline, RunSinks, Scenario};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let length: f64 = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(1000.0);
    let height: f64 = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0.04);
    let mut rows = Vec::new();
    for torsion in ["vlasov", "saint-venant"] {
        let text = format!(
            "[road]\nlength = {length}\n[road.bosses]\nheight = {height}\n[fatigue]\nstructure = \"frame\"\n[frame]\ntorsion = \"{torsion}\"\n[output]\ntime_histories = \"none\"\nroad_files = \"none\"\n"
        );
        let p = Pipeline::new(Scenario::from_toml(&text, torsion)?)?;
        let twist = p.frame_analysis()?.twist_stiffness().unwrap_or(f64::NAN);
        let r = p.run(RunSinks::default(), &NoProgress)?;
        let regions = r.damage.regions();
        rows.push((torsion, twist, regions));
    }
    println!(
        "built-in frame, {length} m road, bosses H = {height} m: twist stiffness (front spring pair, inertia relief) and the life of each region's weakest point"
    );
    println!(
        "twist stiffness: vlasov {:.2} kN m/deg, saint-venant {:.2} kN m/deg, ratio {:.2}",
        rows[0].1 * std::f64::consts::PI / 180.0 / 1e3,
        rows[1].1 * std::f64::consts::PI / 180.0 / 1e3,
        rows[0].1 / rows[1].1
    );
    println!(
        "{:<34} {:>14} {:>14} {:>8}  weakest point (vlasov / saint-venant)",
        "region", "vlasov [km]", "st venant [km]", "ratio"
    );
    for r in &rows[0].2 {
        let sv = rows[1].2.iter().find(|q| q.region == r.region);
        let (l2, loc2) = sv.map_or((f64::NAN, ""), |q| (q.life_km, q.location.as_str()));
        println!(
            "{:<34} {:>14.4e} {:>14.4e} {:>8.3}  {} / {}",
            r.region,
            r.life_km,
            l2,
            l2 / r.life_km,
            r.location,
            loc2
        );
    }
    Ok(())
}
