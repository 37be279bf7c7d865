//! The scene files of the bad-input corpus (`tests/bad_inputs/scene_*.toml`): each is its own
//! error, at its own line, with what was expected; none panics.

use granmod::ParseErrorKind;
use granmod::app::scene::Scene;
use std::path::Path;

fn bad(name: &str) -> granmod::Error {
    let path = Path::new("tests/bad_inputs").join(name);
    match Scene::read(&path) {
        Ok(s) => panic!("{name} parsed: {s:?}"),
        Err(e) => {
            assert!(e.to_string().contains(name), "{name}: {e}");
            e
        }
    }
}

fn scene_error(name: &str, line: usize, says: &str) {
    let e = bad(name);
    assert!(
        matches!(e.parse_kind(), Some(ParseErrorKind::Scene { .. })),
        "{name}: {e}"
    );
    assert_eq!(e.line(), Some(line), "{name}: {e}");
    assert!(e.to_string().contains(says), "{name}: {e}");
}

#[test]
fn scene_wrong_type() {
    scene_error("scene_wrong_type.toml", 6, "invalid type");
}

#[test]
fn scene_unknown_key() {
    scene_error("scene_unknown_key.toml", 10, "unknown field `rotation`");
}

#[test]
fn scene_bad_frames() {
    scene_error("scene_bad_frames.toml", 3, "every:K");
}

#[test]
fn scene_not_toml() {
    scene_error("scene_not_toml.toml", 3, "");
}

#[test]
fn scene_missing_input() {
    scene_error("scene_missing_input.toml", 1, "missing field `input`");
}

#[test]
fn scene_bad_switch() {
    scene_error("scene_bad_switch.toml", 10, "\"auto\"");
}

#[test]
fn scene_unknown_law() {
    scene_error("scene_unknown_law.toml", 5, "unknown variant `hooke`");
}

#[test]
fn scene_short_periodic() {
    scene_error("scene_short_periodic.toml", 10, "");
}

#[test]
fn scene_binary() {
    let e = bad("scene_binary.toml");
    // Random bytes are not UTF-8: the read fails with an I/O error naming the file.
    assert!(matches!(e, granmod::Error::Io { .. }), "{e}");
    assert!(e.to_string().contains("UTF-8"), "{e}");
}

/// A valid scene whose dump does not exist: the error names the dump.
#[test]
fn scene_with_a_missing_dump() {
    let s = Scene::from_toml(
        "[input]\ndump = \"no/such/packing.dump\"\n[law]\nkind = \"linear\"\nkn = 1.0\nks = 1.0\n",
        Path::new("ok.toml"),
    )
    .unwrap();
    let e = granmod::app::scene::run::run(&s, Default::default()).unwrap_err();
    assert!(e.to_string().contains("no/such/packing.dump"), "{e}");
}

/// A loading without the network response (or without a per-particle output) is refused
/// before any data is read, with what to change.
#[test]
fn a_loading_needs_the_network_and_a_particle_output() {
    let base = "[input]\ndump = \"a.dump\"\n[law]\nkind = \"linear\"\nkn = 1.0\nks = 1.0\n";
    for (extra, says) in [
        (
            "[estimates]\nnetwork = false\n[output]\nloading = \"shear-xy\"\nvtu = \"p.vtu\"\n",
            "estimates.network = true",
        ),
        ("[output]\nloading = \"uniaxial\"\n", "output.vtu"),
    ] {
        let s = Scene::from_toml(&format!("{base}{extra}"), Path::new("s.toml")).unwrap();
        let e = s.validate().unwrap_err();
        assert!(e.to_string().contains(says), "{e}");
    }
}
