//! The automatic network row: the direct solver up to `NETWORK_AUTO_LIMIT` particles, CG above
//! it up to `NETWORK_CG_AUTO_LIMIT`, nothing beyond; an explicitly asked-for row keeps the
//! scene's solver; `--explain` (the plan's `Display`) names the switch.

use granmod::config::Switch;
use granmod::contact::ContactLaw;
use granmod::contact::law::Tangential;
use granmod::estimate::network::Solver;
use granmod::io::{FrameSelection, ReadOptions, read_packing};
use granmod::plan::{NETWORK_AUTO_LIMIT, NETWORK_CG_AUTO_LIMIT};
use granmod::{AnalysisConfig, Plan};

fn config() -> AnalysisConfig {
    AnalysisConfig::new(ContactLaw::Linear {
        kn: 1e5,
        ks: Tangential::Ratio(0.3),
    })
}

#[test]
fn the_automatic_row_switches_to_cg_above_the_direct_limit() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("fixtures/lmp_hooke_history/packing.dump.gz");
    let base = read_packing(&path, FrameSelection::Last, &ReadOptions::default()).unwrap();
    let small = Plan::for_packing(&config(), &base);
    assert!(base.len() <= NETWORK_AUTO_LIMIT);
    assert_eq!(small.network.as_ref().unwrap().solver, Solver::Direct);
    assert!(!small.to_string().contains("automatic:"), "{small}");
    // 3³ tiles of 2000: 54 000 particles, between the two limits.
    let big = granmod::tile::tile(&base, [3, 3, 3]).unwrap();
    assert!(big.len() > NETWORK_AUTO_LIMIT && big.len() <= NETWORK_CG_AUTO_LIMIT);
    let plan = Plan::for_packing(&config(), &big);
    assert!(matches!(
        plan.network.as_ref().unwrap().solver,
        Solver::Cg { .. }
    ));
    let text = plan.to_string();
    assert!(
        text.contains("above the direct solver's automatic limit"),
        "{text}"
    );
    let mut asked = config();
    asked.estimates.network = Switch::On;
    let plan = Plan::for_packing(&asked, &big);
    assert_eq!(plan.network.as_ref().unwrap().solver, Solver::Direct);
}
